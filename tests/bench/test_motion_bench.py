"""The motion benchmark's summary on hand-made samples, and one in-process smoke run (1 scene, few queries)."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np
from clutterbt.bench.motion import BENCHMARK, TARGETS_MS, MotionStats, pregrasp_pose, summarize
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface, ObjectEstimate, SurfaceIdentity


def _numbers(figures: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """Every number of ``figures`` by dotted key (booleans excluded)."""
    out: dict[str, float] = {}
    for key, value in figures.items():
        if isinstance(value, dict):
            out.update(_numbers(value, f"{prefix}{key}."))
        elif isinstance(value, int | float) and not isinstance(value, bool):
            out[f"{prefix}{key}"] = float(value)
    return out


def test_summarize_medians_rates_and_empty_samples() -> None:
    stats = MotionStats(plan_ms=[3.0, 1.0, 2.0], plan_failures=["no path"], straight=2, timing_ms=0.5)
    stats.sweep_ms = {1: [10.0, 30.0, 20.0], 2: []}
    figures = summarize(stats, scenes=1)
    assert figures["plan_ms"] == 2.0
    assert figures["plan_success_rate"] == 0.75
    assert figures["plan_queries"] == 4
    assert figures["straight_line_share"] == round(2 / 3, 4)
    assert figures["sweep_ms"] == {"criterion1": 20.0, "criterion2": None}
    assert figures["suction_plan_ms"] is None
    assert figures["suction_success_rate"] is None
    assert figures["ompl"]["plan_ms"] is None
    assert figures["ompl"]["check_share"] is None
    json.dumps(figures)  # JSON-able


def test_pregrasp_pose_points_the_nozzle_down_above_the_top() -> None:
    points = np.array([[0.4, 0.0, 0.05], [0.5, 0.1, 0.07], [0.45, 0.05, 0.06]])
    pixels = np.zeros((3, 2), dtype=np.int64)
    surface = DetectedSurface(0, "red", "plane", points, pixels, points.mean(axis=0), np.array([0.0, 0.0, 1.0]))
    identity = SurfaceIdentity(surface, occluded=False, fit=None, probabilities={1: 1.0})
    obj = ObjectEstimate(0, "red", (identity,), {1: 1.0}, np.eye(4), np.zeros(3), np.zeros((0, 2), dtype=np.int64))
    pose = pregrasp_pose(obj, 0.06)
    assert pose is not None
    np.testing.assert_allclose(pose[:3, 3], [0.45, 0.05, 0.13])
    np.testing.assert_allclose(pose[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)  # tool +z (out of the nozzle) down
    empty = ObjectEstimate(1, "red", (), {1: 1.0}, np.eye(4), np.zeros(3), np.zeros((0, 2), dtype=np.int64))
    assert pregrasp_pose(empty) is None


def test_smoke_run_in_process() -> None:
    parser = argparse.ArgumentParser()
    BENCHMARK.configure(parser)
    args = parser.parse_args(["--scenes", "1", "--max-goals", "2", "--max-suction", "2"])
    args.seed = 0
    result = BENCHMARK.run(args)
    figures = result.figures
    json.dumps(figures)
    for key in (
        "plan_ms",
        "plan_success_rate",
        "plan_queries",
        "timing_ms",
        "sweep_ms",
        "suction_plan_ms",
        "suction_success_rate",
        "ompl",
        "targets_ms",
    ):
        assert key in figures, key
    assert set(figures["sweep_ms"]) == {"criterion1", "criterion2"}
    assert figures["scenes"] == 1
    assert 0 < figures["plan_queries"] <= 4
    numbers = _numbers(figures)
    for key in ("plan_ms", "timing_ms", "sweep_ms.criterion1", "sweep_ms.criterion2", "suction_plan_ms", "ompl.plan_ms", "ompl.solve_ms"):
        assert key in numbers, f"{key} missing or null"
        assert math.isfinite(numbers[key]), (key, numbers[key])
        assert numbers[key] > 0.0, (key, numbers[key])
    assert 0.0 < figures["plan_success_rate"] <= 1.0
    assert figures["targets_ms"] == TARGETS_MS
    assert result.table.row_count > 0
