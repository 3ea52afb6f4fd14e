"""The simulated arm: the driver kit's checks and playback on pybullet's motors; tracking, cancel, blocking.

The pure parts (validation, sampling, playback, the stopping plan) are specified in
``tests/backends/driver``; these tests check what the sim adds: motors that track the command, the
path and goal tolerances against the measured joints, and the kit's behaviour through physics.
A bare pybullet client with the robot only (no scene, no renderer): each test loads its own robot
(~20 ms), so tests do not depend on each other.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pybullet as p
import pytest
from clutterbt.backends.driver.validation import START_TOLERANCE
from clutterbt.backends.protocols import ActionHandle, Arm
from clutterbt.backends.robot_model import RobotModel, forward_kinematics, hiro_model, mico2_model
from clutterbt.backends.sim import arm as arm_module
from clutterbt.backends.sim.arm import PATH_TOLERANCE, TRACKING_TOLERANCE, SimArm
from clutterbt.backends.types import ActionStatus, JointTrajectory

from tests.backends.simtools import DT, BareRig, load_robot, offset_ik, run_until_done, smooth_move

Array = npt.NDArray[np.float64]


@dataclass
class Rig(BareRig):
    arms: dict[str, SimArm]

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            for a in self.arms.values():
                a.pre_step()
            p.stepSimulation(physicsClientId=self.client)
            self.clock.tick()
            for a in self.arms.values():
                a.post_step()

    def run(self, handle: ActionHandle, timeout: float = 20.0) -> None:
        run_until_done(handle, self.step, timeout)


def make_rig(model: RobotModel) -> Rig:
    client, clock, log, robot = load_robot(model)
    return Rig(client, clock, log, robot, {name: SimArm(robot, group, clock, log) for name, group in model.arms.items()})


@pytest.fixture
def hiro() -> Iterator[Rig]:
    rig = make_rig(hiro_model())
    yield rig
    p.disconnect(physicsClientId=rig.client)


@pytest.fixture
def mico() -> Iterator[Rig]:
    rig = make_rig(mico2_model())
    yield rig
    p.disconnect(physicsClientId=rig.client)


# ----------------------------------------------------------------------------------------------
# Execution


def test_sim_arm_is_an_arm(hiro: Rig) -> None:
    right = hiro.arms["right"]
    assert isinstance(right, Arm)
    assert right.joint_names == tuple(f"RARM_JOINT{i}" for i in range(6))
    assert right.tool_frame == "suction_tip"
    state = right.state()
    assert state.positions.shape == (6,)
    assert state.velocities.shape == (6,)
    np.testing.assert_allclose(state.positions, [hiro.robot.model.home[n] for n in right.joint_names], atol=1e-9)
    expected = hiro.robot.model.base_pose @ forward_kinematics(hiro.robot.model, hiro.robot.model.home, "suction_tip")
    np.testing.assert_allclose(right.tool_pose(), expected, atol=1e-6)


def test_a_rejected_trajectory_fails_at_once_and_records_a_fault(hiro: Rig) -> None:
    right = hiro.arms["right"]
    q0 = right.state().positions
    q1 = q0.copy()
    q1[2] = 0.3  # RARM_JOINT2's upper limit is 0
    handle = right.execute(smooth_move(right.joint_names, q0, q1, right.limits))
    assert handle.status() is ActionStatus.FAILED
    assert "RARM_JOINT2" in handle.reason
    assert "upper limit" in handle.reason
    faults = hiro.log.take_faults()
    assert [(f.code, f.device) for f in faults] == [("position_limit", "right")]
    assert faults[0].message == handle.reason
    hiro.step(24)
    np.testing.assert_allclose(right.state().positions, q0, atol=1e-4)  # nothing moved


def test_execution_tracks_the_command_within_the_tracking_tolerance(hiro: Rig) -> None:
    right = hiro.arms["right"]
    model = hiro.robot.model
    q0 = right.state().positions
    q1 = offset_ik(model, model.home, right.joint_names, right.tool_frame, (0.06, 0.03, -0.08))
    traj = smooth_move(right.joint_names, q0, q1, right.limits, scale=0.95)
    handle = right.execute(traj)
    start = hiro.clock.now()
    errors = []
    while not handle.status().done:
        hiro.step()
        wanted, _ = traj.sample(hiro.clock.now() - start)
        errors.append(float(np.max(np.abs(right.state().positions - wanted))))
        assert 0.0 <= handle.progress() <= 1.0
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    assert handle.progress() == 1.0
    assert max(errors) <= TRACKING_TOLERANCE
    assert max(errors) < 1e-3  # in practice: the motors follow to a small fraction of the tolerance
    assert np.max(np.abs(right.state().positions - q1)) <= TRACKING_TOLERANCE
    assert hiro.clock.now() - start <= traj.duration + 0.1
    expected = model.base_pose @ forward_kinematics(model, dict(zip(right.joint_names, q1, strict=True)), right.tool_frame)
    np.testing.assert_allclose(right.tool_pose()[:3, 3], expected[:3, 3], atol=2e-3)


def test_the_mico2_arm_tracks_its_trajectory_too(mico: Rig) -> None:
    arm = mico.arms["arm"]
    model = mico.robot.model
    q0 = arm.state().positions
    q1 = offset_ik(model, model.home, arm.joint_names, arm.tool_frame, (0.05, -0.05, 0.05))
    traj = smooth_move(arm.joint_names, q0, q1, arm.limits, scale=0.95)
    handle = arm.execute(traj)
    start = mico.clock.now()
    worst = 0.0
    while not handle.status().done:
        mico.step()
        worst = max(worst, float(np.max(np.abs(arm.state().positions - traj.sample(mico.clock.now() - start)[0]))))
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    assert worst <= TRACKING_TOLERANCE


def test_cancel_decelerates_within_the_limits_then_holds(hiro: Rig) -> None:
    right = hiro.arms["right"]
    q0 = right.state().positions
    q1 = q0 + np.array([0.4, -0.4, -0.4, 0.4, 0.4, 0.4])
    traj = smooth_move(right.joint_names, q0, q1, right.limits)
    handle = right.execute(traj)
    hiro.step(round(traj.duration / 2 / DT))
    moving = right.state().velocities
    assert np.max(np.abs(moving)) > 0.2
    handle.cancel()
    assert handle.status() is ActionStatus.CANCELLED
    assert handle.reason == "cancelled"
    handle.cancel()  # idempotent
    previous = right.state().velocities
    amax = np.array([right.limits[n].acceleration for n in right.joint_names])
    for _ in range(round(0.6 / DT)):
        hiro.step()
        velocity = right.state().velocities
        assert np.all(np.abs(velocity - previous) / DT <= amax * 1.25 + 0.5)  # decelerates, no slam stop
        previous = velocity
    stopped = right.state().positions
    hiro.step(120)
    assert np.max(np.abs(right.state().positions - stopped)) < 1e-4
    assert np.max(np.abs(right.state().velocities)) < 1e-3
    assert np.max(np.abs(stopped - q1)) > 0.1  # it stopped short of the goal
    assert not right.busy


def test_a_new_trajectory_supersedes_the_running_one(hiro: Rig) -> None:
    left = hiro.arms["left"]
    q0 = left.state().positions
    first = left.execute(smooth_move(left.joint_names, q0, q0 + 0.2, left.limits))
    hiro.step(30)
    here = left.state().positions
    second = left.execute(smooth_move(left.joint_names, here, here - 0.1, left.limits))
    assert first.status() is ActionStatus.CANCELLED
    assert "superseded" in first.reason
    hiro.run(second)
    assert second.status() is ActionStatus.SUCCEEDED, second.reason
    np.testing.assert_allclose(left.state().positions, here - 0.1, atol=TRACKING_TOLERANCE)


def test_a_trajectory_must_start_where_the_arm_is(hiro: Rig) -> None:
    head = hiro.arms["head"]
    q0 = head.state().positions + START_TOLERANCE * 2
    handle = head.execute(smooth_move(head.joint_names, q0, q0 + 0.1, head.limits))
    assert handle.status() is ActionStatus.FAILED
    assert "waypoint 0" in handle.reason
    assert "start tolerance" in handle.reason
    ok = head.execute(smooth_move(head.joint_names, head.state().positions + START_TOLERANCE / 2, head.state().positions + 0.1, head.limits))
    hiro.run(ok)
    assert ok.status() is ActionStatus.SUCCEEDED, ok.reason


def _obstacle(rig: Rig, top_z: float, xy: Sequence[float]) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.06, 0.06, 0.02], physicsClientId=rig.client)
    return int(p.createMultiBody(0.0, shape, basePosition=[xy[0], xy[1], top_z - 0.02], physicsClientId=rig.client))


def test_a_blocked_motion_fails_with_the_joint_that_did_not_reach_the_goal(hiro: Rig) -> None:
    right = hiro.arms["right"]
    model = hiro.robot.model
    tip = right.tool_pose()[:3, 3]
    _obstacle(hiro, tip[2] - 0.01, tip[:2])  # 1 cm below the nozzle
    q1 = offset_ik(model, model.home, right.joint_names, right.tool_frame, (0.0, 0.0, -0.03))
    handle = right.execute(smooth_move(right.joint_names, right.state().positions, q1, right.limits))
    hiro.run(handle)
    assert handle.status() is ActionStatus.FAILED
    assert handle.reason.startswith("did not reach the goal: joint RARM_JOINT")
    assert "off by" in handle.reason
    assert "rad" in handle.reason
    assert [f.code for f in hiro.log.take_faults()] == ["goal_tolerance"]
    assert right.tool_pose()[2, 3] > tip[2] - 0.012  # the obstacle held the nozzle


def test_a_motion_blocked_far_from_its_path_fails_at_once(hiro: Rig) -> None:
    right = hiro.arms["right"]
    model = hiro.robot.model
    tip = right.tool_pose()[:3, 3]
    _obstacle(hiro, tip[2] - 0.01, tip[:2])
    q1 = offset_ik(model, model.home, right.joint_names, right.tool_frame, (0.0, 0.0, -0.15))
    traj = smooth_move(right.joint_names, right.state().positions, q1, right.limits)
    handle = right.execute(traj)
    start = hiro.clock.now()
    hiro.run(handle)
    assert handle.status() is ActionStatus.FAILED
    assert "tracking error" in handle.reason
    assert f"path tolerance {PATH_TOLERANCE}" in handle.reason
    assert hiro.clock.now() - start < traj.duration
    assert [f.code for f in hiro.log.take_faults()] == ["path_tolerance"]
    here = right.state().positions
    hiro.step(120)
    assert np.max(np.abs(right.state().positions - here)) < 0.02  # it holds where it was stopped


def test_a_single_waypoint_trajectory_succeeds_in_place(hiro: Rig) -> None:
    waist = hiro.arms["waist"]
    q = waist.state().positions
    handle = waist.execute(JointTrajectory(waist.joint_names, np.array([0.0]), q[None, :]))
    assert handle.status() is ActionStatus.RUNNING
    hiro.step(2)
    assert handle.status() is ActionStatus.SUCCEEDED


def test_module_documents_its_tolerances() -> None:
    doc = arm_module.__doc__ or ""
    for name in ("TRACKING_TOLERANCE", "PATH_TOLERANCE", "SETTLE_TIMEOUT"):
        assert name in doc


class _Events:
    """An event sink that keeps every event (kind and fields)."""

    def __init__(self) -> None:
        self.events: list[tuple[str, dict[str, object]]] = []

    def emit(self, event: str, **fields: object) -> None:
        self.events.append((event, fields))


def test_a_success_is_reported_once_and_then_the_arm_just_holds(hiro: Rig) -> None:
    # The arm used to keep checking a succeeded trajectory at every physics step until the next
    # execute: a result event per step, and the joints measured for nothing.
    events = _Events()
    hiro.log.attach(events)
    right = hiro.arms["right"]
    model = hiro.robot.model
    q1 = offset_ik(model, model.home, right.joint_names, right.tool_frame, (0.03, 0.0, -0.03))
    handle = right.execute(smooth_move(right.joint_names, right.state().positions, q1, right.limits, scale=0.95))
    hiro.run(handle)
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    hiro.step(round(1.5 / DT))  # longer than the settle timeout: the handle must stay SUCCEEDED
    results = [fields for kind, fields in events.events if kind == "result"]
    assert [r["status"] for r in results] == ["succeeded"]
    assert handle.status() is ActionStatus.SUCCEEDED
    assert not right.busy
    assert np.max(np.abs(right.state().positions - q1)) <= TRACKING_TOLERANCE


def test_after_a_success_the_motors_hold_the_final_waypoint_at_rest(hiro: Rig) -> None:
    # A trajectory usually succeeds at its last step, when the last command given was the sample
    # before the goal with its feed-forward velocity. The arm must then be given the goal at rest:
    # it settles on the final waypoint, not on the sample before it.
    right = hiro.arms["right"]
    model = hiro.robot.model
    q1 = offset_ik(model, model.home, right.joint_names, right.tool_frame, (0.05, 0.02, -0.04))
    handle = right.execute(smooth_move(right.joint_names, right.state().positions, q1, right.limits, scale=0.95))
    hiro.run(handle)
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    hiro.step(round(1.0 / DT))
    state = right.state()
    # Measured on this move: 5.6e-6 rad off the goal (the motors' steady error under gravity) with
    # the goal commanded at rest, 9.8e-6 rad when the motors kept the sample before the goal.
    assert np.max(np.abs(state.positions - q1)) < 7.5e-6
    assert np.max(np.abs(state.velocities)) < 1e-6
