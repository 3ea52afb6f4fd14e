"""Overlays of a simulated capture: frame-sized images that differ where surfaces are; the perceive command's files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from clutterbt.backends.objectdb import load_blocks
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.skills.find_in_bin.perception.colour import colour_clusters, container_mask, rgb_on_depth
from clutterbt.skills.find_in_bin.perception.overlays import cluster_overlay, object_overlay, surface_overlay
from clutterbt.skills.find_in_bin.perception.pipeline import estimate_scene
from clutterbt.skills.find_in_bin.perception.types import SceneEstimate

BIN_WORLD = shipped_workspace("bin")
BIN = BIN_WORLD.container
TABLE = BIN_WORLD.table
assert BIN is not None

DB = load_blocks()
NAMES = {i: m.name for i, m in DB.objects.items()}


@pytest.fixture(scope="module")
def scene() -> tuple[RGBDFrame, SceneEstimate]:
    """Seed 1, six blocks in the bin: one head capture and its estimate."""
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "bin", "seed": 1, "n_blocks": 6})
    try:
        frame = backend.cameras["head"].capture()
    finally:
        backend.close()
    return frame, estimate_scene(frame, workspace=BIN_WORLD, db=DB)


def _check(frame: RGBDFrame, image: np.ndarray, where: np.ndarray) -> None:
    base = rgb_on_depth(frame)
    assert image.dtype == np.uint8
    assert image.shape == (*frame.depth.shape, 3)
    changed = np.any(image != base, axis=2)
    assert changed[where].mean() > 0.5
    assert np.array_equal(rgb_on_depth(frame), base)  # the frame is untouched


def test_overlays_frame_sized_and_mark_surfaces(scene: tuple[RGBDFrame, SceneEstimate]) -> None:
    frame, estimate = scene
    assert estimate.objects
    where = np.zeros(frame.depth.shape, dtype=bool)
    for obj in estimate.objects:
        where[obj.pixels[:, 0], obj.pixels[:, 1]] = True
    clusters = colour_clusters(frame, container_mask(frame, BIN, TABLE), DB.colours)
    assert clusters
    _check(frame, cluster_overlay(frame, clusters), np.logical_or.reduce([c.mask for c in clusters]))
    _check(frame, surface_overlay(frame, estimate), where)
    _check(frame, object_overlay(frame, estimate, NAMES), where)
    big = object_overlay(frame, estimate, NAMES, scale=2)
    assert big.shape == (2 * frame.depth.shape[0], 2 * frame.depth.shape[1], 3)


def test_perceive_command_writes_files(tmp_path: Path) -> None:
    cli = Path(sys.executable).with_name("clutterbt")
    out = tmp_path / "out"
    run = subprocess.run(
        [str(cli), "perceive", "--world", "bin", "--seed", "1", "--n-blocks", "6", "-o", str(out)],
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    names = ["clusters.png", "surfaces.png", "objects.png", "summary.json"]
    assert run.stdout.split() == [str(out / n) for n in names]
    import cv2

    for name in names[:3]:
        image = cv2.imread(str(out / name))
        assert image is not None
        assert image.size > 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["objects"]
    assert all(1 <= len(o["top3"]) <= 3 and isinstance(o["occluded"], bool) for o in summary["objects"])


@pytest.mark.parametrize("args", [["--world", "table"], ["--method", "nope"]])
def test_perceive_command_bad_input(tmp_path: Path, args: list[str]) -> None:
    cli = Path(sys.executable).with_name("clutterbt")
    run = subprocess.run([str(cli), "perceive", *args, "-o", str(tmp_path / "o")], check=False, capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert len([line for line in run.stderr.splitlines() if "error" in line]) == 1


def test_perceive_command_bad_directory(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    cli = Path(sys.executable).with_name("clutterbt")
    run = subprocess.run([str(cli), "perceive", "-o", str(blocker / "sub")], check=False, capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert "cannot create" in run.stderr
