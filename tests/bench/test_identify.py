"""The identify benchmark's scoring on hand-made cases, and both benchmarks' CLI smoke runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from clutterbt.bench.identify import (
    METHODS,
    MODEL_IDS,
    classify_case,
    identify_figures,
    match_estimate,
    score_case,
    score_scene,
    tally,
)
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from numpy.typing import NDArray

CLI = [str(Path(sys.executable).with_name("clutterbt"))]
"""The venv's ``clutterbt`` console script."""


def estimate(oid: int, pixels: list[tuple[int, int]], probabilities: dict[int, float]) -> ObjectEstimate:
    """A fake object estimate over ``pixels`` (row, col)."""
    return ObjectEstimate(
        id=oid,
        colour="red",
        surfaces=(),
        probabilities=probabilities,
        pose=np.eye(4),
        extent=np.zeros(3),
        pixels=np.asarray(pixels, dtype=np.int64).reshape(-1, 2),
    )


def segmentation() -> NDArray[np.int32]:
    """A 10 x 10 frame: body 5 in rows 0-4, body 6 in rows 5-9 cols 0-4, body 7 nowhere."""
    seg = np.full((10, 10), -1, dtype=np.int32)
    seg[0:5, :] = 5
    seg[5:10, 0:5] = 6
    return seg


def block(rows: range, cols: range) -> list[tuple[int, int]]:
    """Every (row, col) of ``rows`` x ``cols``."""
    return [(r, c) for r in rows for c in cols]


def test_split_at_20_80_95_percent() -> None:
    assert classify_case(1.0) == "unoccluded"
    assert classify_case(0.95) == "unoccluded"
    assert classify_case(0.949) is None
    assert classify_case(0.81) is None
    assert classify_case(0.80) == "occluded"
    assert classify_case(0.5) == "occluded"
    assert classify_case(0.20) == "occluded"
    assert classify_case(0.19) is None
    assert classify_case(0.0) is None


def test_overlap_picks_the_right_object() -> None:
    seg = segmentation()
    small = estimate(0, block(range(0, 2), range(0, 2)), {1: 1.0})  # 4 px of body 5
    big = estimate(1, block(range(2, 6), range(0, 10)), {2: 1.0})  # 30 px of body 5, 5 of body 6
    other = estimate(2, block(range(6, 10), range(0, 5)), {3: 1.0})  # 20 px of body 6
    objects = [small, big, other]
    assert match_estimate(objects, seg == 5) is big
    assert match_estimate(objects, seg == 6) is other
    assert match_estimate(objects, seg == 7) is None
    # out-of-image and duplicate pixels are ignored / counted once
    dup = estimate(3, [(0, 0)] * 100 + [(-1, 3), (20, 20)], {4: 1.0})
    assert match_estimate([small, dup], seg == 5) is small


def test_top_k_and_undetected() -> None:
    seg = segmentation()
    ranked = estimate(0, block(range(0, 5), range(0, 10)), {3: 0.5, 1: 0.3, 2: 0.15, 4: 0.05})
    assert score_case([ranked], seg == 5, 3) == {1: True, 3: True}
    assert score_case([ranked], seg == 5, 2) == {1: False, 3: True}
    assert score_case([ranked], seg == 5, 4) == {1: False, 3: False}
    assert score_case([ranked], seg == 6, 3) == {1: False, 3: False}  # no overlap: undetected = wrong
    assert score_case([], seg == 5, 3) == {1: False, 3: False}


def test_score_scene_and_figures() -> None:
    seg = segmentation()
    good = SceneEstimate((estimate(0, block(range(0, 5), range(0, 10)), {1: 0.9, 2: 0.1}),), np.zeros((0, 3)), 0.0)
    bad = SceneEstimate((estimate(0, block(range(0, 5), range(0, 10)), {2: 0.6, 3: 0.3, 1: 0.1}),), np.zeros((0, 3)), 0.0, "no_occlusion_aware")
    blocks = [(5, 1, 0.5), (6, 2, 0.97), (7, 3, 0.9)]  # occluded, un-occluded (undetected), not counted
    cases = score_scene(0, {"proposed": good, "no_occlusion_aware": bad, "proposed_colour": good}, seg, blocks)
    assert [(c.model, c.kind) for c in cases] == [(1, "occluded"), (2, "unoccluded")]
    result = tally(1, cases + cases)  # the quota keeps one of each
    assert result.count(1, "occluded") == 1
    figures = identify_figures(result, MODEL_IDS)
    assert set(figures["methods"]) == set(METHODS)
    assert figures["methods"]["proposed"]["occluded"] == {"top1": 1.0, "top3": 1.0, "cases": 1}
    assert figures["methods"]["no_occlusion_aware"]["occluded"] == {"top1": 0.0, "top3": 1.0, "cases": 1}
    assert figures["methods"]["proposed"]["unoccluded"]["top3"] == 0.0
    assert figures["per_object"]["2"]["proposed"]["unoccluded"] == {"top1": 0, "top3": 0, "cases": 1}
    assert figures["per_object"]["3"]["proposed"]["occluded"]["cases"] == 0
    assert result.full([1]) is False


def _run(args: list[str], path: Path) -> dict[str, object]:
    """``clutterbt bench ARGS --json PATH`` in a subprocess; the JSON it wrote."""
    done = subprocess.run([*CLI, "bench", *args, "--json", str(path)], capture_output=True, text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr
    data: dict[str, object] = json.loads(path.read_text())
    return data


def test_cli_identify(tmp_path: Path) -> None:
    data = _run(["identify", "--cases", "1", "--max-scenes", "1"], tmp_path / "identify.json")
    assert data["benchmark"] == "identify"
    assert data["scenes_used"] == 1
    methods = data["methods"]
    per_object = data["per_object"]
    assert isinstance(methods, dict)
    assert isinstance(per_object, dict)
    for method in METHODS:
        for kind in ("occluded", "unoccluded"):
            assert set(methods[method][kind]) == {"top1", "top3", "cases"}
            for model in MODEL_IDS:
                assert set(per_object[str(model)][method][kind]) == {"top1", "top3", "cases"}


def test_cli_perceive_speed(tmp_path: Path) -> None:
    data = _run(["perceive-speed", "--frames", "2", "--scenes", "1"], tmp_path / "speed.json")
    assert data["benchmark"] == "perceive-speed"
    assert isinstance(data["median_ms"], float)
    assert data["median_ms"] > 0
    stages = data["stages"]
    assert isinstance(stages, dict)
    assert {f"{s}_ms" for s in ("mask", "colour", "surfaces", "occlusion", "identify", "objects")} <= set(stages)
    assert data["frame_size"] == [512, 424]
