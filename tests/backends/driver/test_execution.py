"""Playing trajectories in time: progress, success, cancel with a stop, superseding, refusals.

On the driver kit's kinematic arm (measured = commanded, no simulator): what a stub driver's
fake controller does, and what the sim's arm does through its motors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.driver.action import TrajectoryAction
from clutterbt.backends.driver.clock import StepClock
from clutterbt.backends.driver.devicelog import DeviceLog
from clutterbt.backends.driver.execution import TrajectoryExecutor
from clutterbt.backends.driver.kinematic import KinematicArm
from clutterbt.backends.protocols import ActionHandle
from clutterbt.backends.robot_model import JointLimits
from clutterbt.backends.types import ActionStatus, JointTrajectory

from tests.backends.driver.test_devicelog import Events
from tests.backends.moves import smooth_move

Array = npt.NDArray[np.float64]
DT = 1.0 / 240.0
NAMES = ("a", "b")
LIMITS = {"a": JointLimits("a", -2.0, 2.0, 0.5, 1.0, 5.0), "b": JointLimits("b", -2.0, 2.0, 0.5, 2.0, 5.0)}
AMAX = np.array([1.0, 2.0])


@dataclass
class Rig:
    """A kinematic arm on its own clock and log, with every event kept."""

    clock: StepClock
    log: DeviceLog
    arm: KinematicArm
    sink: Events = field(default_factory=Events)

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.clock.tick()
            self.arm.update()

    def run(self, handle: ActionHandle, timeout: float = 20.0) -> None:
        for _ in range(round(timeout / DT)):
            if handle.status().done:
                return
            self.step()
        raise AssertionError(f"still running after {timeout} s: {handle}")

    def kinds(self, kind: str) -> list[dict[str, object]]:
        return [fields for k, fields in self.sink.events if k == kind]


@pytest.fixture
def rig() -> Rig:
    clock = StepClock(DT)
    log = DeviceLog(clock.now)
    rig = Rig(clock, log, KinematicArm("arm", NAMES, LIMITS, clock, log, np.zeros(2)))
    log.attach(rig.sink)
    return rig


def _move(rig: Rig, delta: Array | list[float], scale: float = 0.8) -> JointTrajectory:
    here = rig.arm.state().positions
    return smooth_move(NAMES, here, here + np.asarray(delta), LIMITS, scale=scale)


# ----------------------------------------------------------------------------------------------
# Progress and success


def test_a_played_trajectory_moves_the_joints_along_it_and_reports_its_progress(rig: Rig) -> None:
    move = _move(rig, [0.4, -0.3])
    handle = rig.arm.execute(move)
    assert handle.status() is ActionStatus.RUNNING
    assert handle.progress() == 0.0
    assert rig.arm.busy
    steps = math.ceil(move.duration / DT - 1e-9)  # the step at which the end is reached
    previous = 0.0
    for k in range(1, steps):
        rig.step()
        state = rig.arm.state()
        expected_q, expected_v = move.sample(k * DT)
        np.testing.assert_allclose(state.positions, expected_q, atol=1e-12)
        np.testing.assert_allclose(state.velocities, expected_v, atol=1e-12)
        assert state.stamp == pytest.approx(k * DT)
        assert handle.progress() == pytest.approx(k * DT / move.duration)
        assert handle.progress() > previous
        previous = handle.progress()
        assert handle.status() is ActionStatus.RUNNING
    rig.step()
    assert handle.status() is ActionStatus.SUCCEEDED
    assert handle.reason == ""
    assert handle.progress() == 1.0
    np.testing.assert_array_equal(rig.arm.state().positions, move.positions[-1])
    np.testing.assert_array_equal(rig.arm.state().velocities, np.zeros(2))
    assert not rig.arm.busy


def test_a_success_is_reported_once_and_the_arm_then_holds(rig: Rig) -> None:
    handle = rig.arm.execute(_move(rig, [0.2, 0.2]))
    rig.run(handle)
    goal = rig.arm.state().positions
    rig.step(480)
    assert [(c["device"], c["what"]) for c in rig.kinds("command")] == [("arm", "execute")]
    assert [(r["what"], r["status"]) for r in rig.kinds("result")] == [("execute", "succeeded")]
    np.testing.assert_array_equal(rig.arm.state().positions, goal)
    assert handle.status() is ActionStatus.SUCCEEDED


def test_the_clock_may_jump_many_steps_between_updates(rig: Rig) -> None:
    move = _move(rig, [0.3, 0.1])
    handle = rig.arm.execute(move)
    rig.clock.skip(60)
    rig.arm.update()
    np.testing.assert_allclose(rig.arm.state().positions, move.sample(60 * DT)[0], atol=1e-12)
    assert handle.progress() == pytest.approx(60 * DT / move.duration)
    rig.clock.skip(round(move.duration / DT) + 10)
    rig.arm.update()
    assert handle.status() is ActionStatus.SUCCEEDED
    np.testing.assert_array_equal(rig.arm.state().positions, move.positions[-1])


def test_a_single_waypoint_succeeds_at_the_next_update(rig: Rig) -> None:
    handle = rig.arm.execute(JointTrajectory(NAMES, np.array([0.0]), np.zeros((1, 2))))
    assert handle.status() is ActionStatus.RUNNING
    rig.step()
    assert handle.status() is ActionStatus.SUCCEEDED


# ----------------------------------------------------------------------------------------------
# Cancel


def test_cancel_stops_within_the_acceleration_limits_and_holds_where_it_stopped(rig: Rig) -> None:
    move = _move(rig, [1.2, -1.0], scale=0.95)
    handle = rig.arm.execute(move)
    rig.step(round(move.duration / 2 / DT))
    moving = rig.arm.state().velocities
    assert np.all(np.abs(moving) > 0.3)
    handle.cancel()
    assert handle.status() is ActionStatus.CANCELLED
    assert handle.reason == "cancelled"
    assert rig.arm.busy  # stopping
    handle.cancel()  # idempotent
    velocities = [moving]
    for _ in range(round(0.6 / DT)):
        rig.step()
        velocities.append(rig.arm.state().velocities)
    v = np.array(velocities)
    assert np.all(np.abs(np.diff(v, axis=0)) / DT <= AMAX + 1e-9)  # no joint decelerates harder than it may
    stopped_at = [int(np.argmax(np.abs(v[:, j]) == 0.0)) for j in range(2)]
    assert stopped_at[0] == stopped_at[1] > 0  # together, and not at once
    assert np.all(np.sign(v[: stopped_at[0], :]) == np.sign(moving))  # along the direction it was moving
    assert not rig.arm.busy
    stopped = rig.arm.state().positions
    rig.step(240)
    np.testing.assert_array_equal(rig.arm.state().positions, stopped)
    np.testing.assert_array_equal(rig.arm.state().velocities, np.zeros(2))
    assert np.max(np.abs(stopped - move.positions[-1])) > 0.1  # short of the goal
    assert [(r["status"], r["reason"]) for r in rig.kinds("result")] == [("cancelled", "cancelled")]


def test_cancel_after_the_end_does_nothing(rig: Rig) -> None:
    handle = rig.arm.execute(_move(rig, [0.1, 0.0]))
    rig.run(handle)
    handle.cancel()
    assert handle.status() is ActionStatus.SUCCEEDED
    assert [r["status"] for r in rig.kinds("result")] == ["succeeded"]


# ----------------------------------------------------------------------------------------------
# Superseding and refusals


def test_a_new_trajectory_supersedes_the_running_one(rig: Rig) -> None:
    first = rig.arm.execute(_move(rig, [0.5, 0.5]))
    rig.step(60)
    here = rig.arm.state().positions
    second_move = _move(rig, [-0.2, 0.1])
    second = rig.arm.execute(second_move)
    assert first.status() is ActionStatus.CANCELLED
    assert first.reason == "superseded by a new trajectory"
    assert second.status() is ActionStatus.RUNNING
    rig.step()
    np.testing.assert_allclose(rig.arm.state().positions, second_move.sample(DT)[0], atol=1e-12)  # no stop in between
    rig.run(second)
    assert second.status() is ActionStatus.SUCCEEDED
    np.testing.assert_allclose(rig.arm.state().positions, here + np.array([-0.2, 0.1]), atol=1e-12)
    assert [(r["status"], r["reason"]) for r in rig.kinds("result")] == [("cancelled", "superseded by a new trajectory"), ("succeeded", "")]


def test_a_refused_trajectory_fails_at_once_records_a_fault_and_leaves_the_running_one_alone(rig: Rig) -> None:
    running = rig.arm.execute(_move(rig, [0.5, 0.5]))
    rig.step(10)
    too_far = smooth_move(NAMES, rig.arm.state().positions, np.array([2.5, 0.0]), LIMITS)
    refused = rig.arm.execute(too_far)
    assert refused.status() is ActionStatus.FAILED
    assert refused.reason.startswith("joint a: ")
    assert "beyond the upper limit 2.0000 rad" in refused.reason
    assert refused.progress() == 0.0
    faults = rig.log.take_faults()
    assert [(f.code, f.device, f.message) for f in faults] == [("position_limit", "arm", refused.reason)]
    assert faults[0].stamp == pytest.approx(10 * DT)
    assert rig.kinds("result") == [{"device": "arm", "what": "execute", "status": "failed", "reason": refused.reason}]
    assert running.status() is ActionStatus.RUNNING
    rig.run(running)
    assert running.status() is ActionStatus.SUCCEEDED


def test_a_trajectory_must_start_where_the_joints_are(rig: Rig) -> None:
    refused = rig.arm.execute(smooth_move(NAMES, np.array([0.1, 0.0]), np.array([0.2, 0.0]), LIMITS))
    assert refused.status() is ActionStatus.FAILED
    assert "waypoint 0 is 0.1000 rad but the joint is at 0.0000 rad" in refused.reason
    assert [f.code for f in rig.log.take_faults()] == ["start_mismatch"]
    np.testing.assert_array_equal(rig.arm.state().positions, np.zeros(2))


def test_a_rejected_handle_is_failed_with_its_reason() -> None:
    handle = TrajectoryAction.rejected("no")
    assert handle.status() is ActionStatus.FAILED
    assert handle.reason == "no"
    assert isinstance(handle, ActionHandle)
    handle.cancel()
    assert handle.status() is ActionStatus.FAILED


# ----------------------------------------------------------------------------------------------
# The executor with a measurement that lags (what the sim's arm judges)


def test_a_driver_judges_each_step_and_may_fail_the_trajectory() -> None:
    clock = StepClock(DT)
    log = DeviceLog(clock.now)
    measured = np.zeros(2)
    executor = TrajectoryExecutor("arm", NAMES, LIMITS, clock, log, measured.copy)
    move = smooth_move(NAMES, measured, np.array([0.3, 0.3]), LIMITS)
    handle = executor.execute(move)
    setpoint = executor.command()
    assert setpoint is not None
    np.testing.assert_array_equal(setpoint.positions, move.positions[0])
    clock.tick()
    running = executor.poll()
    assert running is not None
    assert running.step == 1
    assert not running.ended
    executor.fail("path_tolerance", "blocked")
    assert handle.status() is ActionStatus.FAILED
    assert handle.reason == "blocked"
    assert executor.command() is None  # the driver holds the arm where it is
    assert executor.poll() is None
    assert not executor.busy
    assert [(f.code, f.message) for f in log.take_faults()] == [("path_tolerance", "blocked")]


def test_setpoints_after_the_end_are_the_goal_at_rest_until_the_driver_succeeds() -> None:
    clock = StepClock(DT)
    executor = TrajectoryExecutor("arm", NAMES, LIMITS, clock, DeviceLog(clock.now), np.zeros(2).copy)
    move = smooth_move(NAMES, np.zeros(2), np.array([0.1, 0.0]), LIMITS)
    handle = executor.execute(move)
    clock.skip(round(move.duration / DT) + 50)
    for _ in range(3):
        setpoint = executor.command()
        assert setpoint is not None
        np.testing.assert_array_equal(setpoint.positions, move.positions[-1])
        np.testing.assert_array_equal(setpoint.velocities, np.zeros(2))
        running = executor.poll()
        assert running is not None
        assert running.ended
        clock.tick()
    assert handle.status() is ActionStatus.RUNNING
    upcoming = executor.upcoming(10)
    assert upcoming is not None
    assert upcoming.shape == (1, 2)
    hold = executor.succeed()
    assert handle.status() is ActionStatus.SUCCEEDED
    # the goal to hold: the final waypoint at rest, since no setpoint follows
    assert hold is not None
    np.testing.assert_array_equal(hold.positions, move.positions[-1])
    np.testing.assert_array_equal(hold.velocities, np.zeros(2))
    assert executor.command() is None
    assert executor.upcoming(10) is None
    assert executor.succeed() is None
