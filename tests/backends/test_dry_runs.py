"""Dry runs: the two papers' trees on the stub drivers, on frames recorded from the sim, checked by their command logs.

Perception and planning do their real work; every motion is validated by the driver kit and played
by the fake controller; ``commands.jsonl`` says what the robot would have been told. The tests read
it back and check what a person would: the robot's own joint names, every posture and point within
the limits (positions, and velocities and accelerations by finite differences), each motion
starting where the last one left the arm, and the order of the tool commands. A dry run whose
planner would break a limit stops before anything is sent, with that error as its outcome.
"""

from __future__ import annotations

import importlib.util
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import py_trees
import pytest
from clutterbt.backends.driver.commandlog import COMMANDS_FILE, read_command_log
from clutterbt.backends.hiro import config as hiro_config
from clutterbt.backends.mico2 import config as mico2_config
from clutterbt.backends.robot_model import hiro_model, mico2_model
from clutterbt.backends.types import JointTrajectory
from clutterbt.executive.api import run_tree
from clutterbt.executive.running.runner import RunResult

Array = npt.NDArray[np.float64]

VELOCITY_MARGIN, ACCELERATION_MARGIN = 1.05, 1.10
"""The kit's margins: what the robot is sent must be within them."""


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def _dry_run(tree: str, backend: str, frames: Path, out: Path, params: dict[str, Any], max_duration: float) -> tuple[RunResult, list[dict[str, Any]]]:
    result = run_tree(
        tree, params=params, backend=backend, backend_options={"frames": str(frames)}, out_dir=out, max_duration=max_duration, render=False
    )
    records, notes = read_command_log(out / COMMANDS_FILE)
    assert notes == []
    return result, records


def _check_motion(name: str, samples: Array, dt: float, names: tuple[str, ...], start: Array, limits: Any) -> Array:
    """``samples`` (K, J) sent every ``dt`` from ``start`` (J,): within every limit and continuous with the start; returns the last sample."""
    lower = np.array([limits[n].lower for n in names])
    upper = np.array([limits[n].upper for n in names])
    vmax = np.array([limits[n].velocity for n in names])
    amax = np.array([limits[n].acceleration for n in names])
    assert np.all(samples >= lower - 1e-6), f"{name}: below a lower limit"
    assert np.all(samples <= upper + 1e-6), f"{name}: beyond an upper limit"
    path = np.vstack([start[None, :], samples])
    velocity = np.diff(path, axis=0) / dt
    assert np.all(np.abs(velocity) <= vmax * VELOCITY_MARGIN + 1e-6), f"{name}: velocity {np.max(np.abs(velocity) / vmax):.2f} x the limit"
    acceleration = np.diff(velocity, axis=0) / dt
    assert np.all(np.abs(acceleration) <= amax * ACCELERATION_MARGIN + 1e-4), (
        f"{name}: acceleration {np.max(np.abs(acceleration) / amax):.2f} x the limit"
    )
    return samples[-1]


# -- paper A on the HIRO ----------------------------------------------------------------------------

FIND_CUBE = {"target": {"model": 1}, "max_sweeps": 1, "max_lifts": 1}
"""Seed 2's bin holds a cube found at P >= 0.9: one lift (verified from the recorded frames it cannot be: put aside), one sweep."""


def test_find_in_bin_on_the_hiro_tells_it_hironx_calls_within_its_limits(bin_frames: Path, tmp_path: Path) -> None:
    result, records = _dry_run("find_in_bin", "hiro", bin_frames, tmp_path, FIND_CUBE, 300)
    # The recording does not change when the robot acts: the lifted cube cannot be seen held, it is put
    # aside, the sweep is made, and the limits of the search end it.
    assert result.outcome == "FAILURE", result.reason
    assert result.reason == "gave up: 1 lifts and 1 sweeps used, the target not held"
    assert all(r["call"] is not None for r in records), "nothing was refused"
    assert records[0]["call"] == "setInterpolationMode"
    assert records[0]["args"] == {"mode": "LINEAR"}

    model = hiro_model()
    groups = dict(hiro_config.HIRONX_GROUPS)
    where = {g: np.array([model.home[n] for n in names]) for g, names in groups.items()}
    patterns = 0
    for record in records:
        if record["call"] == "playPatternOfGroup":
            gname, pos, tm = record["args"]["gname"], np.array(record["args"]["pos"]), record["args"]["tm"]
            assert gname in groups
            assert pos.shape[1] == len(groups[gname])
            assert tm == [hiro_config.PATTERN_PERIOD] * len(pos)
            where[gname] = _check_motion(
                f"#{record['seq']} {gname}", pos, hiro_config.PATTERN_PERIOD, groups[gname], where[gname], model.joint_limits
            )
            patterns += 1
        elif record["call"] == "clearOfGroup":
            assert record["args"]["gname"] in groups
    assert patterns >= 10
    np.testing.assert_allclose(where["rarm"], [model.home[n] for n in groups["rarm"]], atol=1e-5)  # both arms home at the end
    np.testing.assert_allclose(where["larm"], [model.home[n] for n in groups["larm"]], atol=1e-5)

    def step(record: dict[str, Any]) -> str:
        if record["call"] == "writeDigitalOutputWithMask":
            draw_in, blow_off = record["args"]["dout"][24], record["args"]["dout"][25]
            return {(1, 0): "vacuum", (0, 1): "blow-off", (0, 0): "keep"}[(draw_in, blow_off)]
        return str(record["args"].get("gname", record["call"]))

    steps = [step(r) for r in records[1:]]
    vacuum, blow = steps.index("vacuum"), steps.index("blow-off")
    assert steps[:vacuum] == ["rarm", "rarm"]  # approach, descend; then the vacuum
    assert steps[vacuum + 1] == "rarm"  # lift a little (the seal checked by the pressure)
    assert vacuum < blow < steps.index("keep")  # let go (put aside), then both valves closed
    assert set(steps[vacuum + 1 : blow]) == {"rarm"}  # lift, rise clear, show it to the camera, carry it aside
    first_larm = steps.index("larm")
    assert first_larm > blow  # the sweep comes after the lift
    assert steps[first_larm:].count("larm") >= 5  # approach, enter, push, retreat, home

    report = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "Robot commands" in report
    assert "playPatternOfGroup" in report
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["backend"]["name"] == "hiro"
    assert summary["backend"]["commands_sent"] == len(records)


def test_a_dry_run_whose_plan_breaks_a_limit_stops_before_sending_with_that_error(
    bin_frames: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A planner timing its motions twice too fast (a bug): the first motion is refused, nothing is sent, the run ends saying why."""
    from clutterbt.skills.core.planning import timing

    original = timing.time_path

    def twice_too_fast(*args: Any, **kwargs: Any) -> JointTrajectory:
        traj = original(*args, **kwargs)
        return JointTrajectory(traj.joint_names, traj.times / 2.0, traj.positions, traj.velocities * 2.0, traj.accelerations * 4.0)

    monkeypatch.setattr(timing, "time_path", twice_too_fast)
    result, records = _dry_run("find_in_bin", "hiro", bin_frames, tmp_path, FIND_CUBE, 60)
    assert result.outcome == "ERROR"
    assert "Approach raised CommandRefused: hiro: refused before sending: right: execute: joint RARM_JOINT" in result.reason
    assert "exceeds the limit" in result.reason
    assert [r["call"] for r in records] == ["setInterpolationMode", None]  # the refusal, and nothing after it
    assert records[1]["refused"] in result.reason


# -- paper B on the MICO2 ---------------------------------------------------------------------------

DETECTOR = importlib.util.find_spec("clutterbt.skills.clear_then_grasp.detection") is not None


@pytest.mark.skipif(not DETECTOR, reason="paper B's SSD detector is not installed yet (it lands with the ssd branch)")
def test_clear_then_grasp_on_the_mico2_tells_it_kinova_goals_within_its_limits(table_frames: Path, tmp_path: Path) -> None:
    result, records = _dry_run("clear_then_grasp", "mico2", table_frames, tmp_path, {"max_relocations": 1, "max_cycles": 2}, 300)
    assert result.outcome in ("SUCCESS", "FAILURE"), result.reason
    assert records, "the arm was told something"
    assert all(r["call"] is not None for r in records), "nothing was refused"
    model = mico2_model()
    names = model.arms["arm"].joints
    where = np.array([model.home[n] for n in names])
    kinova_names = [mico2_config.JOINT_NAMES[n] for n in names]
    steps: list[str] = []
    for record in records:
        if record["call"] == "FollowJointTrajectory":
            trajectory = record["args"]["trajectory"]
            assert record["args"]["action"] == "/m1n6s200/follow_joint_trajectory"
            assert trajectory["joint_names"] == kinova_names
            points = trajectory["points"]
            times = np.array([p["time_from_start"] for p in points])
            np.testing.assert_allclose(np.diff(np.concatenate([[0.0], times])), mico2_config.CONTROL_PERIOD, atol=1e-9)
            velocities = np.array([p["velocities"] for p in points])
            integrated = where + np.cumsum(velocities * mico2_config.CONTROL_PERIOD, axis=0)  # what kinova-ros' controller does
            np.testing.assert_allclose(integrated, np.array([p["positions"] for p in points]), atol=1e-4)
            where = _check_motion(f"#{record['seq']}", integrated, mico2_config.CONTROL_PERIOD, names, where, model.joint_limits)
            steps.append("arm")
        elif record["call"] == "SetFingersPosition":
            fingers = record["args"]["fingers"]
            assert fingers["finger3"] == 0.0
            steps.append("open" if fingers["finger1"] == 0.0 else "close")
    assert "close" in steps
    first_close = steps.index("close")
    assert "open" in steps[:first_close]  # open before closing on anything
    assert steps[first_close - 1] == "arm"  # the approach, then the close
    assert steps[first_close + 1] == "arm"  # then the lift
    report = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "Robot commands" in report
    assert "FollowJointTrajectory" in report
