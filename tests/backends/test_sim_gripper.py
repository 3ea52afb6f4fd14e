"""The simulated MICO2 gripper: closing on a cup detects the grasp, on nothing it does not; open, cancel, lift.

A bare pybullet client with the MICO2 at home and, when a test wants one, a table object standing on a
static pedestal so that its grasp height is at the gripper's grasp centre.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pybullet as p
import pytest
from clutterbt.backends.protocols import ActionHandle, Gripper
from clutterbt.backends.robot_model import MICO2_MAX_OPENING, mico2_model
from clutterbt.backends.sim import table_world
from clutterbt.backends.sim.arm import SimArm
from clutterbt.backends.sim.gripper import MIN_GRASP_WIDTH, SimGripper
from clutterbt.backends.table_objects import load_table_objects
from clutterbt.backends.types import ActionStatus

from tests.backends.simtools import DT, BareRig, load_robot, offset_ik, run_until_done, smooth_move


@dataclass
class Rig(BareRig):
    arm: SimArm
    gripper: SimGripper

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.arm.pre_step()
            p.stepSimulation(physicsClientId=self.client)
            self.clock.tick()
            self.arm.post_step()
            self.gripper.post_step()

    def run(self, handle: ActionHandle, timeout: float = 5.0) -> None:
        run_until_done(handle, self.step, timeout)

    def place(self, cls: str, tmp: Path) -> int:
        """A ``cls`` object on a pedestal, its grasp height at the grasp centre (between the open fingers)."""
        model = load_table_objects()[cls]
        centre = self.robot.link_pose("mico_end_effector")[:3, 3]
        base = float(centre[2]) - model.grasp_height_m
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.05, 0.05, base / 2], physicsClientId=self.client)
        p.createMultiBody(0.0, shape, basePosition=[centre[0], centre[1], base / 2], physicsClientId=self.client)
        placed = table_world.create_table_object(table_world.ShapeCache(self.client, tmp), model, (float(centre[0]), float(centre[1])), 0.0, z=base)
        self.step(24)
        return placed.body_id


@pytest.fixture
def rig() -> Iterator[Rig]:
    model = mico2_model()
    client, clock, log, robot = load_robot(model)
    yield Rig(client, clock, log, robot, SimArm(robot, model.arms["arm"], clock, log), SimGripper(robot, clock, log))
    p.disconnect(physicsClientId=client)


def test_it_is_a_gripper_and_starts_open(rig: Rig) -> None:
    assert isinstance(rig.gripper, Gripper)
    assert rig.gripper.width() == pytest.approx(MICO2_MAX_OPENING, abs=1e-6)
    assert not rig.gripper.grasp_detected()
    assert rig.gripper.held_body() is None


def test_closing_on_a_cup_stalls_on_it_and_detects_the_grasp(rig: Rig, tmp_path: Path) -> None:
    cup = rig.place("cup", tmp_path)
    handle = rig.gripper.close()
    assert handle.status() is ActionStatus.RUNNING
    rig.run(handle)
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    assert handle.progress() == 1.0
    width = rig.gripper.width()
    assert MIN_GRASP_WIDTH < width < MICO2_MAX_OPENING
    assert width == pytest.approx(load_table_objects()["cup"].grasp_width_m, abs=0.006)
    assert rig.gripper.grasp_detected()
    assert rig.gripper.held_body() == cup
    assert rig.log.take_faults() == []


def test_a_grasped_cup_is_lifted_with_the_arm(rig: Rig, tmp_path: Path) -> None:
    cup = rig.place("cup", tmp_path)
    rig.run(rig.gripper.close())
    z0 = p.getBasePositionAndOrientation(cup, physicsClientId=rig.client)[0][2]
    model = rig.robot.model
    q1 = offset_ik(model, model.home, rig.arm.joint_names, rig.arm.tool_frame, (0.0, 0.0, 0.06))
    lift = rig.arm.execute(smooth_move(rig.arm.joint_names, rig.arm.state().positions, q1, rig.arm.limits))
    rig.run(lift, timeout=10.0)
    assert lift.status() is ActionStatus.SUCCEEDED, lift.reason
    rig.step(60)
    assert p.getBasePositionAndOrientation(cup, physicsClientId=rig.client)[0][2] - z0 == pytest.approx(0.06, abs=0.01)
    assert rig.gripper.grasp_detected()
    opened = rig.gripper.open()
    rig.run(opened)
    rig.step(120)
    assert not rig.gripper.grasp_detected()
    assert p.getBasePositionAndOrientation(cup, physicsClientId=rig.client)[0][2] < z0 + 0.01  # dropped back


def test_closing_on_nothing_meets_and_reports_no_grasp(rig: Rig) -> None:
    handle = rig.gripper.close()
    rig.run(handle)
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    assert rig.gripper.width() < MIN_GRASP_WIDTH
    assert not rig.gripper.grasp_detected()
    assert rig.gripper.held_body() is None
    # about 85 mm at 2 x 40 mm/s, plus the stall time
    assert rig.clock.now() == pytest.approx(MICO2_MAX_OPENING / 0.08 + 0.1, abs=0.3)


def test_open_after_close_opens_fully(rig: Rig) -> None:
    rig.run(rig.gripper.close())
    handle = rig.gripper.open()
    rig.run(handle)
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    rig.step(24)
    assert rig.gripper.width() == pytest.approx(MICO2_MAX_OPENING, abs=0.002)
    assert not rig.gripper.grasp_detected()


def test_cancel_stops_the_fingers_where_they_are(rig: Rig) -> None:
    handle = rig.gripper.close()
    rig.step(round(0.4 / DT))
    handle.cancel()
    assert handle.status() is ActionStatus.CANCELLED
    width = rig.gripper.width()
    assert 0.02 < width < 0.07
    rig.step(120)
    assert rig.gripper.width() == pytest.approx(width, abs=0.002)
    assert not rig.gripper.grasp_detected()


def test_a_new_command_supersedes_the_running_one(rig: Rig) -> None:
    closing = rig.gripper.close()
    rig.step(24)
    opening = rig.gripper.open()
    assert closing.status() is ActionStatus.CANCELLED
    assert "superseded" in closing.reason
    rig.run(opening)
    assert opening.status() is ActionStatus.SUCCEEDED
