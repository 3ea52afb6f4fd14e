"""Shared fixtures of paper B's tests: one hand-placed table scene, captured once for the whole package."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.skills.clear_then_grasp.tablestage import BOX, FIG7, Scene, TableStage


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
