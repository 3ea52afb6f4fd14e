"""Every fault class on each shipped tree, at the contract of the stub drivers: the outcome, its reason, the invariants, the log.

Each run is a real episode on a fake controller (perception and planning at work on recorded
frames; every motion validated and played): only the fault is injected. A run must end in the
outcome a careful operator would reach (recovered, or stopped with the fault named in the task's
words), with every end-of-run invariant holding, ``events.jsonl`` and ``summary.json`` complete,
and the injected fault in the log.

On recorded frames the HIRO cannot see a lifted block held (the frames do not change), so
``find_in_bin`` without faults ends "gave up" within its limits: a recovered fault ends the same way.
The MICO2 run holds the apple without faults.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive.api import run_tree
from clutterbt.executive.running.runner import RunResult

from tests.faults.conftest import APPLE_WIDTH

FIND = {"target": {"model": 1}, "max_lifts": 3, "max_sweeps": 2}
"""Small limits: three lifts and two sweeps are enough for every escalation at its default of 3."""

SIMPLE = {"target": {"model": 1}, "max_lifts": 3}
GRASP = {"max_relocations": 1, "max_cycles": 2}


def _run(
    tree: str, robot: str, frames: Path, out: Path, faults: str, params: dict[str, Any], **options: Any
) -> tuple[RunResult, dict[str, Any], list[dict[str, Any]]]:
    fault_file = out.parent / f"{out.name}.faults.yaml"
    fault_file.write_text(faults, encoding="utf-8")
    result = run_tree(
        tree,
        params=params,
        backend="faults",
        backend_options={"backend": robot, "frames": str(frames), "faults": str(fault_file), **options},
        out_dir=out,
        max_duration=900,
        render=False,
    )
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    events = [json.loads(line) for line in (out / "events.jsonl").read_text(encoding="utf-8").splitlines()]
    assert events[-1]["event"] == "end", "the log is complete"
    assert events[-1]["outcome"] == result.outcome
    assert (summary["outcome"], summary["reason"]) == (result.outcome, result.reason)
    assert summary["invariants_hold"], [c for c in summary["invariants"] if not c["holds"]]
    assert "Traceback" not in result.reason
    assert " raised " not in result.reason.replace("raised a driver error", ""), "a failure, not a bug"
    return result, summary, events


def _injected(events: list[dict[str, Any]]) -> list[str]:
    return [e["fault"] for e in events if e["event"] == "fault" and e.get("injected")]


# -- find_in_bin on the HIRO ------------------------------------------------------------------------------

FIND_CASES = [
    ("suction_never_seals", "- fault: suction_never_seals", "FAILURE", "suction did not seal on 3 lifts in a row: check the vacuum supply"),
    ("pressure_stuck", "- {fault: pressure_stuck, kpa: 101.3}", "FAILURE", "suction did not seal on 3 lifts in a row"),
    ("seal_lost", "- {fault: seal_lost, after: 0.2}", "FAILURE", "suction did not seal on 3 lifts in a row"),
    ("frame_dropped", "- fault: frame_dropped", "FAILURE", "the head camera gave no usable frame on 3 captures in a row"),
    ("depth_nan", "- fault: depth_nan", "FAILURE", "the head camera gave no usable frame on 3 captures in a row"),
    ("rgb_black", "- fault: rgb_black", "FAILURE", "the head camera gave no usable frame on 3 captures in a row"),
    ("frame_stale", "- fault: frame_stale", "FAILURE", "the head camera gave no usable frame on 3 captures in a row"),
    ("frame_wrong_size", "- fault: frame_wrong_size", "FAILURE", "the head camera gave no usable frame on 3 captures in a row"),
    ("frame_dropped", "- {fault: frame_dropped, at_call: 1}", "FAILURE", "gave up: 3 lifts and 2 sweeps used, the target not held"),
    ("protective_stop", "- {fault: protective_stop, device: right, at_call: 2}", "FAILURE", "gave up: "),
    ("protective_stop", "- {fault: protective_stop, device: left}", "FAILURE", "gave up: "),
    ("action_never_finishes", "- {fault: action_never_finishes, device: right, at_call: 1}", "FAILURE", "gave up: "),
    ("action_never_finishes", "- {fault: action_never_finishes, device: left, at_call: 1}", "FAILURE", "gave up: "),
    ("backend_exception", "- {fault: backend_exception, device: right, at_call: 5}", "FAILURE", "gave up: "),
    ("planner_timeout", "- {fault: planner_timeout, device: PlanSuction}", "FAILURE", "gave up: 3 lifts and 2 sweeps used"),
    ("ik_failure", "- {fault: ik_failure, device: PlanSweep, at_call: 1}", "FAILURE", "gave up: "),
    ("disconnect", "- {fault: disconnect, at_time: 20}", "FAILURE", "the robot failed: "),
]


@pytest.mark.parametrize(("fault", "entry", "outcome", "reason"), FIND_CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(FIND_CASES)])
def test_find_in_bin_under_each_fault(bin_frames: Path, tmp_path: Path, fault: str, entry: str, outcome: str, reason: str) -> None:
    result, summary, events = _run("find_in_bin", "hiro", bin_frames, tmp_path / "run", f"faults:\n  {entry}\n", FIND)
    assert result.outcome == outcome, result.reason
    assert reason in result.reason, result.reason
    assert fault in _injected(events)
    assert result.exit_code == 1
    assert summary["backend"]["name"] == "faults(hiro)"


def test_suction_that_never_seals_stops_the_search_early(bin_frames: Path, tmp_path: Path) -> None:
    """The issue's case: before escalation, 11 lifts and 10 sweeps (332 s of robot time) were spent on a dry vacuum."""
    result, summary, events = _run(
        "find_in_bin", "hiro", bin_frames, tmp_path / "run", "faults:\n  - fault: suction_never_seals\n", {"target": {"model": 1}}
    )
    assert result.reason == "suction did not seal on 3 lifts in a row: check the vacuum supply"
    assert _injected(events) == ["suction_never_seals"] * 3
    assert summary["actions_by_type"]["CheckSeal"] == 3
    assert result.clock_time < 120.0, result.clock_time
    report = (tmp_path / "run" / "report.html").read_text(encoding="utf-8")
    assert report.count('class="fault"') == 3, "each injected fault is a cross on the timeline"
    assert "Faults and end-of-run checks" in report
    assert "VIOLATED" not in report


def test_a_long_hung_motion_is_halted_by_the_lifts_timeout_and_cancelled(bin_frames: Path, tmp_path: Path) -> None:
    _, _, events = _run(
        "find_in_bin", "hiro", bin_frames, tmp_path / "run", "faults:\n  - {fault: action_never_finishes, device: right, at_call: 1}\n", FIND
    )
    timeouts = [e for e in events if e["event"] == "status" and e["node"].endswith("/LiftInTime") and e["new"] == "FAILURE"]
    assert len(timeouts) == 1
    approach = [e for e in events if e["event"] == "status" and e["node"].endswith("/Lift/Approach")]
    assert approach[0]["new"] == "RUNNING"
    assert any(e["old"] == "RUNNING" and e["new"] == "INVALID" for e in approach), "halted, not left running"


def test_the_fake_controllers_own_faults_come_from_the_same_file(bin_frames: Path, tmp_path: Path) -> None:
    """A joint group blocked inside the robot (not at the contract): the driver's tracking check finds it, the tree recovers."""
    result, summary, events = _run("find_in_bin", "hiro", bin_frames, tmp_path / "run", 'faults: []\ncontroller: "blocked:right@4"\n', FIND)
    assert result.outcome == "FAILURE"
    assert result.reason.startswith("gave up: ")
    assert summary["backend"]["inner"]["options"]["faults"] == "blocked:right@4"
    assert any(e["event"] == "fault" and e.get("what") == "path_tolerance" and e.get("device") == "right" for e in events)


# -- find_in_bin_simple on the HIRO ---------------------------------------------------------------------

SIMPLE_CASES = [
    ("suction_never_seals", "- fault: suction_never_seals", "suction did not seal on 3 lifts in a row: check the vacuum supply"),
    ("seal_lost", "- {fault: seal_lost, after: 0.2}", "suction did not seal on 3 lifts in a row"),
    ("pressure_stuck", "- fault: pressure_stuck", "suction did not seal on 3 lifts in a row"),
    ("frame_dropped", "- fault: frame_dropped", "the head camera gave no usable frame on 3 captures in a row"),
    ("depth_nan", "- fault: depth_nan", "the head camera gave no usable frame on 3 captures in a row"),
    ("rgb_black", "- fault: rgb_black", "the head camera gave no usable frame on 3 captures in a row"),
    ("frame_stale", "- fault: frame_stale", "the head camera gave no usable frame on 3 captures in a row"),
    ("frame_wrong_size", "- fault: frame_wrong_size", "the head camera gave no usable frame on 3 captures in a row"),
    ("protective_stop", "- {fault: protective_stop, device: right, at_call: 1}", "gave up: 3 lifts made, the target not held"),
    ("action_never_finishes", "- {fault: action_never_finishes, device: right, at_call: 2}", "gave up: 3 lifts made, the target not held"),
    ("backend_exception", "- {fault: backend_exception, device: suction, at_call: 2}", "gave up: 3 lifts made, the target not held"),
    ("disconnect", "- {fault: disconnect, at_time: 8}", "the robot failed: "),
]


@pytest.mark.parametrize(("fault", "entry", "reason"), SIMPLE_CASES, ids=[c[0] for c in SIMPLE_CASES])
def test_find_in_bin_simple_under_faults(bin_frames: Path, tmp_path: Path, fault: str, entry: str, reason: str) -> None:
    result, _, events = _run("find_in_bin_simple", "hiro", bin_frames, tmp_path / "run", f"faults:\n  {entry}\n", SIMPLE)
    assert result.outcome == "FAILURE", result.reason
    assert reason in result.reason, result.reason
    assert fault in _injected(events)


# -- clear_then_grasp on the MICO2 ------------------------------------------------------------------------

GRASP_CASES = [
    ("none", "[]", "SUCCESS", "holding the apple after 0 relocations"),
    ("gripper_closes_on_nothing", "- fault: gripper_closes_on_nothing", "FAILURE", "the gripper closed on nothing on 2 grasps in a row"),
    ("gripper_closes_on_nothing", "- {fault: gripper_closes_on_nothing, at_call: 1}", "SUCCESS", "holding the apple"),
    ("gripper_slip", "- {fault: gripper_slip, at_call: 1, after: 0.5}", "SUCCESS", "holding the apple"),
    ("gripper_slip", "- {fault: gripper_slip, after: 0.5}", "FAILURE", "could not hold the apple: 2 grasp attempts failed"),
    ("protective_stop", "- {fault: protective_stop, at_call: 1}", "SUCCESS", "holding the apple"),
    ("action_never_finishes", "- {fault: action_never_finishes, at_call: 1}", "SUCCESS", "holding the apple"),
    ("frame_dropped", "- fault: frame_dropped", "FAILURE", "camera overhead: no frame"),
    ("depth_nan", "- fault: depth_nan", "FAILURE", "camera overhead: no depth"),
    ("rgb_black", "- fault: rgb_black", "FAILURE", "camera overhead: the colour image is black"),
    ("frame_stale", "- fault: frame_stale", "FAILURE", "camera overhead: a stale frame"),
    ("frame_wrong_size", "- fault: frame_wrong_size", "FAILURE", "camera overhead: a frame of the wrong size"),
    ("frame_dropped", "- {fault: frame_dropped, at_call: 1}", "SUCCESS", "holding the apple"),
    ("backend_exception", "- {fault: backend_exception, device: gripper}", "FAILURE", "could not hold the apple: 2 grasp attempts failed"),
    ("planner_timeout", "- {fault: planner_timeout, device: PlanGrasp, at_call: 1}", "SUCCESS", "holding the apple"),
    ("ik_failure", "- {fault: ik_failure, device: PlanGrasp}", "FAILURE", "could not hold the apple: 2 grasp attempts failed"),
    ("disconnect", "- {fault: disconnect, at_time: 5}", "FAILURE", "the robot failed: "),
]


@pytest.mark.parametrize(("fault", "entry", "outcome", "reason"), GRASP_CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(GRASP_CASES)])
def test_clear_then_grasp_under_each_fault(table_frames: Path, tmp_path: Path, fault: str, entry: str, outcome: str, reason: str) -> None:
    faults = f"faults: {entry}\n" if entry == "[]" else f"faults:\n  {entry}\n"
    result, _, events = _run("clear_then_grasp", "mico2", table_frames, tmp_path / "run", faults, GRASP, grasp_width=APPLE_WIDTH)
    assert result.outcome == outcome, result.reason
    assert reason in result.reason, result.reason
    if fault != "none":
        assert fault in _injected(events)
