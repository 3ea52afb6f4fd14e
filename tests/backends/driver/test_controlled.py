"""An arm behind a controller: validated trajectories go to the controller whole, refusals never do, cancel tells it to stop.

The controller here is the kit's fake joint group (the kinematic arm a stub driver's fake
controller uses), so the arm is judged on joints that really move (or, blocked, do not).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.driver.clock import StepClock
from clutterbt.backends.driver.commandlog import CommandLog
from clutterbt.backends.driver.controlled import ControlledArm
from clutterbt.backends.driver.devicelog import DeviceLog
from clutterbt.backends.driver.fake import FakeJointGroup, postures_trajectory
from clutterbt.backends.driver.refusal import CommandRefused, RefusalPolicy
from clutterbt.backends.driver.sampling import SampledTrajectory
from clutterbt.backends.driver.tracking import PATH_TOLERANCE
from clutterbt.backends.robot_model import JointLimits
from clutterbt.backends.types import ActionStatus

from tests.backends.moves import smooth_move

Array = npt.NDArray[np.float64]
DT = 0.01
NAMES = ("a", "b")
LIMITS = {"a": JointLimits("a", -2.0, 2.0, 0.5, 1.0, 5.0), "b": JointLimits("b", -2.0, 2.0, 0.5, 2.0, 5.0)}


class Controller:
    """A JointController over a fake joint group on the same clock: it keeps what it was sent."""

    def __init__(self, clock: StepClock) -> None:
        self.group = FakeJointGroup("g", NAMES, LIMITS, clock, np.zeros(2))
        self.followed: list[SampledTrajectory] = []
        self.stops: list[SampledTrajectory] = []
        self.servo_off = False

    def follow(self, plan: SampledTrajectory, replace: bool) -> None:
        self.followed.append(plan)
        self.group.play(postures_trajectory(NAMES, self.group.positions, plan.positions[1:], np.full(plan.last, DT), self.group.velocities))

    def stop(self, plan: SampledTrajectory) -> None:
        self.stops.append(plan)
        self.group.stop()

    def measure(self) -> tuple[Array, Array]:
        return self.group.positions, self.group.velocities

    def fault(self) -> tuple[str, str] | None:
        return ("servo_off", "servos off") if self.servo_off else None


class Rig:
    def __init__(self, mode: str = "fail") -> None:
        self.clock = StepClock(DT)
        self.log = DeviceLog(self.clock.now)
        self.commands = CommandLog("toy", self.clock.now)
        self.controller = Controller(self.clock)
        policy = RefusalPolicy("toy", "stop" if mode == "stop" else "fail", self.commands)
        self.arm = ControlledArm("arm", NAMES, "tool", LIMITS, self.clock, self.log, self.controller, lambda: np.eye(4), policy)

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.clock.tick()
            self.controller.group.update()
            self.arm.update()


def test_an_accepted_trajectory_goes_to_the_controller_whole_and_succeeds_at_its_goal() -> None:
    rig = Rig()
    move = smooth_move(NAMES, np.zeros(2), np.array([0.4, -0.2]), LIMITS)
    handle = rig.arm.execute(move)
    assert handle.status() is ActionStatus.RUNNING
    (plan,) = rig.controller.followed
    assert plan.last == math.ceil(move.duration / DT - 1e-9)  # every 10 ms sample, sent at once
    rig.step(plan.last // 2)
    assert 0.4 < handle.progress() < 0.6
    np.testing.assert_allclose(rig.arm.state().positions, plan.positions[plan.last // 2], atol=1e-9)
    rig.step(plan.last - plan.last // 2)
    assert handle.status() is ActionStatus.SUCCEEDED
    np.testing.assert_allclose(rig.arm.state().positions, [0.4, -0.2], atol=1e-9)


def test_a_refused_trajectory_is_never_sent_and_fails_or_stops_by_the_policy() -> None:
    rig = Rig("fail")
    too_far = smooth_move(NAMES, np.zeros(2), np.array([2.5, 0.0]), LIMITS)
    handle = rig.arm.execute(too_far)
    assert handle.status() is ActionStatus.FAILED
    assert "joint a" in handle.reason
    assert "upper limit 2.0000 rad" in handle.reason
    assert rig.controller.followed == []
    (refusal,) = rig.commands.records
    assert not refusal.sent
    assert refusal.refused == handle.reason
    stopping = Rig("stop")
    with pytest.raises(CommandRefused, match=r"toy: refused before sending: arm: execute: joint a: .* upper limit 2\.0000 rad"):
        stopping.arm.execute(too_far)
    assert stopping.controller.followed == []
    with pytest.raises(CommandRefused, match="not sent: the driver stopped at an earlier refusal"):
        stopping.arm.execute(smooth_move(NAMES, np.zeros(2), np.array([0.1, 0.0]), LIMITS))
    assert stopping.controller.followed == []


def test_cancel_tells_the_controller_to_stop_and_the_joints_stop_where_they_were() -> None:
    rig = Rig()
    handle = rig.arm.execute(smooth_move(NAMES, np.zeros(2), np.array([1.0, 0.5]), LIMITS))
    rig.step(150)
    here = rig.arm.state().positions
    assert 0.05 < here[0] < 0.95
    handle.cancel()
    assert handle.status() is ActionStatus.CANCELLED
    (stop,) = rig.controller.stops
    np.testing.assert_allclose(stop.positions[0], here, atol=1e-9)
    rig.step(100)  # the stop takes at most velocity / acceleration = 0.5 s
    stopped = rig.arm.state().positions
    rig.step(50)
    np.testing.assert_allclose(rig.arm.state().positions, stopped, atol=1e-12)
    # where the stopping plan ends, to the difference between the driver's velocity (the trajectory's) and
    # the controller's (the last 10 ms step's), from which each computes the same kind of stop
    np.testing.assert_allclose(stopped, stop.positions[-1], atol=1e-3)
    assert float(np.max(np.abs(stopped - here))) < 0.5 * 0.5 * 0.5  # within v^2 / 2a of where the cancel came
    assert not rig.arm.busy


def test_a_blocked_group_fails_its_trajectory_by_the_tracking_rule_and_is_told_to_hold() -> None:
    rig = Rig()
    handle = rig.arm.execute(smooth_move(NAMES, np.zeros(2), np.array([1.0, 0.0]), LIMITS))
    rig.step(100)
    rig.controller.group.frozen = True
    for _ in range(400):
        rig.step()
        if handle.status().done:
            break
    assert handle.status() is ActionStatus.FAILED
    assert "tracking error: joint a off its command by" in handle.reason
    assert f"(path tolerance {PATH_TOLERANCE} rad): blocked?" in handle.reason
    assert [f.code for f in rig.log.take_faults()] == ["path_tolerance"]
    assert rig.controller.stops  # told to hold


def test_a_fault_the_controller_reports_fails_the_trajectory_at_once() -> None:
    rig = Rig()
    handle = rig.arm.execute(smooth_move(NAMES, np.zeros(2), np.array([1.0, 0.0]), LIMITS))
    rig.step(10)
    rig.controller.servo_off = True
    rig.step()
    assert handle.status() is ActionStatus.FAILED
    assert handle.reason == "servos off"
