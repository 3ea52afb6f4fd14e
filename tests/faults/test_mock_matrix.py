"""Node-level faults by the executive's ``--mock`` substitution: a leaf that fails, or runs forever, and the tree still ends cleanly.

Each action leaf of the shipped trees' lifts, sweeps and grasps is replaced in turn by a node that
FAILS, then by one that stays RUNNING forever (a motion that never ends, as far as the tree can
tell). The run must end by the tree's own bounds (its timeouts around every attempt, its retries):
never by the run's maximum duration, with no node left RUNNING and every end-of-run invariant holding.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive.api import run_tree
from clutterbt.executive.running.build import MockRule

from tests.faults.conftest import APPLE_WIDTH

FIND = {"target": {"model": 1}, "max_lifts": 2, "max_sweeps": 1}
GRASP = {"max_relocations": 1, "max_cycles": 2}

LEAVES = [
    ("find_in_bin", "*/UsableFrame/*/Perceive"),
    ("clear_then_grasp", "*/Cycle/*/PerceiveTable"),
    ("find_in_bin", "*/LiftAndVerify/*/Approach"),
    ("find_in_bin", "*/LiftAndVerify/*/LiftALittle"),
    ("find_in_bin", "*/LiftAndVerify/*/CheckSeal"),
    ("find_in_bin", "*/LiftAndVerify/*/VerifyHeld"),
    ("find_in_bin", "*/LiftAndVerify/*/Transfer"),
    ("find_in_bin", "*/SweepOnce/*/Push"),
    ("find_in_bin", "*/SweepOnce/*/LeftHome"),
    ("clear_then_grasp", "*/GraspTarget/*/Approach"),
    ("clear_then_grasp", "*/GraspTarget/*/Close"),
    ("clear_then_grasp", "*/GraspTarget/*/Holding"),
]
"""(tree, glob of the leaf's path): the motions and tool actions of each attempt."""


@pytest.mark.parametrize("status", ["FAILURE", "RUNNING"])
@pytest.mark.parametrize(("tree", "glob"), LEAVES, ids=[f"{t}:{g.rsplit('/', 1)[-1]}" for t, g in LEAVES])
def test_a_leaf_that_fails_or_never_ends_is_bounded_by_the_tree(
    tree: str, glob: str, status: str, bin_frames: Path, table_frames: Path, tmp_path: Path
) -> None:
    robot, frames, params, options = (
        ("hiro", bin_frames, FIND, {}) if tree == "find_in_bin" else ("mico2", table_frames, GRASP, {"grasp_width": APPLE_WIDTH})
    )
    out = tmp_path / "run"
    result = run_tree(
        tree,
        params=params,
        backend=robot,
        backend_options={"frames": str(frames), **options},
        out_dir=out,
        mocks=[MockRule.parse(f"{glob}={status}")],
        max_duration=1500,
        render=False,
    )
    summary: dict[str, Any] = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["mocked"], "the rule matched a leaf"
    assert result.outcome in ("SUCCESS", "FAILURE"), f"ended by the run's limit, not the tree's: {result.outcome}: {result.reason}"
    assert summary["invariants_hold"], [c for c in summary["invariants"] if not c["holds"]]
    assert "RUNNING" not in result.statuses.values()
