"""Shared fixtures of paper B's tests: one hand-placed table scene, captured once for the whole package."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import pytest
from clutterbt.backends.types import RGBDFrame

from tests.skills.clear_then_grasp.tablestage import Placed, TableStage

FIG7 = {
    "apple": ("apple", (0.50, 0.00), 0.0, "red"),
    "white cup": ("cup", (0.50, 0.10), 0.3, "white"),
    "pink cup": ("cup", (0.60, -0.02), 1.1, "pink"),
    "bottle": ("bottle", (0.45, -0.25), 0.0, "green"),
    "banana": ("banana", (0.66, 0.22), 0.4, "yellow"),
}
"""Paper B's Fig. 7 on the sim's table: the apple is the target, a white and a pink cup stand 2.3-2.5 cm
from it (taller), a bottle and a banana far away; plus a tall box far away (not a detector class)."""
BOX = ((0.06, 0.08, 0.25), (0.42, 0.27), 0.5)


@dataclass(frozen=True)
class Scene:
    """The captured stage: the stage (its backend still open), the frame, and the placed objects by name."""

    stage: TableStage
    frame: RGBDFrame
    truth: dict[str, Placed]


@pytest.fixture(scope="package")
def fig7() -> Iterator[Scene]:
    """The Fig. 7 layout, captured once (the arm at home, in view)."""
    stage = TableStage()
    try:
        truth = {name: stage.place(label, xy, yaw, colour) for name, (label, xy, yaw, colour) in FIG7.items()}
        truth["box"] = stage.place_box(*BOX)
        yield Scene(stage, stage.capture(), truth)
    finally:
        stage.close()
