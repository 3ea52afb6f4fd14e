"""The simulated suction nozzle: when it seals (aligned, flat, clear of edges), pressure, lifting, losing the seal.

A bare pybullet client with HIRO and a few hand-placed bodies below its nozzle (no scene): blocks of
the object database (checked by their faces) and plain boxes (checked by probe rays).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pybullet as p
import pytest
from clutterbt.backends import objectdb
from clutterbt.backends.frames import matrix_to_quaternion, pose_matrix
from clutterbt.backends.protocols import Suction
from clutterbt.backends.robot_model import hiro_model
from clutterbt.backends.sim.arm import SimArm
from clutterbt.backends.sim.suction import (
    ALIGNMENT_TOLERANCE_DEG,
    ATMOSPHERIC_KPA,
    HOLDING_FORCE,
    OPEN_NOZZLE_KPA,
    PRESSURE_TIME_CONSTANT,
    SEALED_KPA,
    SimSuction,
)
from clutterbt.backends.types import ActionStatus

from tests.backends.simtools import DT, BareRig, load_robot, tool_offset_move

Array = npt.NDArray[np.float64]
DB = objectdb.load_blocks()


def rot_x(deg: float) -> Array:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@dataclass
class Rig(BareRig):
    arm: SimArm
    blocks: dict[int, objectdb.ObjectModel]
    suction: SimSuction | None = None

    def tip(self) -> Array:
        return self.robot.link_pose("suction_tip")

    def block(
        self, model_id: int, *, rotation: Array, point: Sequence[float], at: Sequence[float], mass: float | None = None, static: bool = False
    ) -> int:
        """A block of the database whose object-frame ``point`` is at world ``at``, turned by ``rotation``."""
        model = DB.objects[model_id]
        vertices, _, _ = objectdb.mesh(model)
        shape = p.createCollisionShape(p.GEOM_MESH, vertices=vertices.tolist(), physicsClientId=self.client)
        position = np.asarray(at) - rotation @ np.asarray(point)
        body = int(
            p.createMultiBody(
                0.0 if static else (mass if mass is not None else model.mass_kg(DB.density_kg_m3)),
                shape,
                basePosition=position.tolist(),
                baseOrientation=matrix_to_quaternion(rotation).tolist(),
                physicsClientId=self.client,
            )
        )
        self.blocks[body] = model
        return body

    def pedestal(self, top: Sequence[float], half: float = 0.02) -> int:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[half, half, top[2] / 2], physicsClientId=self.client)
        return int(p.createMultiBody(0.0, shape, basePosition=[top[0], top[1], top[2] / 2], physicsClientId=self.client))

    def start(self) -> SimSuction:
        self.suction = SimSuction(self.robot, self.clock, self.log, self.blocks)
        return self.suction

    def step(self, n: int = 1) -> None:
        assert self.suction is not None
        for _ in range(n):
            self.arm.pre_step()
            p.stepSimulation(physicsClientId=self.client)
            self.clock.tick()
            self.arm.post_step()
            self.suction.post_step()

    def move_tip(self, dx: Sequence[float]) -> None:
        """Move the nozzle's tip by ``dx`` (m, world) from where it is, keeping its orientation; wait for the end."""
        handle = self.arm.execute(tool_offset_move(self.arm, self.robot.model, dx))
        for _ in range(round(10.0 / DT)):
            if handle.status().done:
                break
            self.step()
        assert handle.status() in (ActionStatus.SUCCEEDED, ActionStatus.FAILED), handle

    def position(self, body: int) -> Array:
        return np.asarray(p.getBasePositionAndOrientation(body, physicsClientId=self.client)[0])


@pytest.fixture
def rig() -> Iterator[Rig]:
    model = hiro_model()
    client, clock, log, robot = load_robot(model)
    yield Rig(client, clock, log, robot, SimArm(robot, model.arms["right"], clock, log), {})
    p.disconnect(physicsClientId=client)


def cube_on_pedestal(rig: Rig, gap: float = 0.001, offset: Sequence[float] = (0.0, 0.0)) -> int:
    """A 50 mm cube resting on a pedestal, its top face ``gap`` below the nozzle's tip, ``offset`` (m) sideways."""
    tip = rig.tip()[:3, 3]
    top = np.array([tip[0] + offset[0], tip[1] + offset[1], tip[2] - gap])
    rig.pedestal((top[0], top[1], top[2] - 0.05))
    body = rig.block(1, rotation=np.eye(3), point=(0.0, 0.0, 0.025), at=top)
    return body


def test_it_seals_on_an_aligned_face_and_the_pressure_drops(rig: Rig) -> None:
    cube = cube_on_pedestal(rig)
    suction = rig.start()
    assert isinstance(suction, Suction)
    rig.step(30)
    assert suction.pressure_kpa() == pytest.approx(ATMOSPHERIC_KPA)
    rig.move_tip((0.0, 0.0, -0.0025))  # press onto the face
    assert suction.attached_body() is None  # the vacuum is off
    suction.set(True)
    assert suction.is_on
    rig.step(2)
    assert suction.attached_body() == cube, suction.refusal
    assert suction.holding_force() == pytest.approx(HOLDING_FORCE)
    assert pytest.approx(math.pi * 0.01**2 * (ATMOSPHERIC_KPA - SEALED_KPA) * 1e3) == HOLDING_FORCE
    # first-order lag towards the sealed level
    t_seal = rig.clock.now()
    p_seal = suction.pressure_kpa()
    rig.step(round(PRESSURE_TIME_CONSTANT / DT))
    expected = SEALED_KPA + (p_seal - SEALED_KPA) * math.exp(-(rig.clock.now() - t_seal) / PRESSURE_TIME_CONSTANT)
    assert suction.pressure_kpa() == pytest.approx(expected, abs=0.5)
    rig.step(round(0.5 / DT))
    assert suction.pressure_kpa() < 35.0


def test_the_block_is_lifted_with_the_nozzle_and_drops_when_suction_goes_off(rig: Rig) -> None:
    cube = cube_on_pedestal(rig)
    suction = rig.start()
    rig.step(10)
    start = rig.position(cube)  # at rest on its pedestal
    rig.move_tip((0.0, 0.0, -0.0025))
    suction.set(True)
    rig.step(round(0.5 / DT))
    rig.move_tip((0.0, 0.0, 0.08))
    assert suction.attached_body() == cube
    lifted = rig.position(cube)
    assert lifted[2] - start[2] == pytest.approx(0.08, abs=0.005)
    assert np.linalg.norm(lifted[:2] - start[:2]) < 0.005
    assert 0.5 < suction.load() < HOLDING_FORCE  # about its weight, 0.86 N
    assert rig.log.take_faults() == []
    suction.set(False)
    assert suction.attached_body() is None
    rig.step(round(1.0 / DT))
    dropped = rig.position(cube)
    assert dropped[2] == pytest.approx(start[2], abs=0.003)  # back on its pedestal
    assert suction.pressure_kpa() > 0.99 * ATMOSPHERIC_KPA  # recovered
    assert rig.log.take_faults() == []


def test_the_pressure_stays_at_the_open_level_when_nothing_seals(rig: Rig) -> None:
    suction = rig.start()
    suction.set(True)
    rig.step(round(1.0 / DT))
    assert suction.attached_body() is None
    assert suction.pressure_kpa() == pytest.approx(OPEN_NOZZLE_KPA, abs=0.01)
    suction.set(False)
    rig.step(round(1.0 / DT))
    assert suction.pressure_kpa() == pytest.approx(ATMOSPHERIC_KPA, abs=0.01)


def test_no_seal_when_the_nozzle_is_40_degrees_off_the_face_normal(rig: Rig) -> None:
    tip = rig.tip()
    rotation = tip[:3, :3] @ rot_x(180.0 + 40.0)  # the cube's +z face towards the nozzle, tilted 40 deg
    rim = tip[:3, 3] - 0.01 * tip[:3, 1]  # the point of the nozzle's rim that touches that face
    rig.block(1, rotation=rotation, point=(0.0, 0.0, 0.025 - 0.0005), at=rim, static=True)
    suction = rig.start()
    suction.set(True)
    rig.step(10)
    assert suction.attached_body() is None
    assert "deg off" in suction.refusal
    assert f"tolerance {ALIGNMENT_TOLERANCE_DEG:.0f} deg" in suction.refusal
    assert "40." in suction.refusal or "39." in suction.refusal


def test_a_small_misalignment_within_the_tolerance_still_seals(rig: Rig) -> None:
    tip = rig.tip()
    rotation = tip[:3, :3] @ rot_x(180.0 + 10.0)
    rim = tip[:3, 3] - 0.01 * tip[:3, 1]
    body = rig.block(1, rotation=rotation, point=(0.0, 0.0, 0.025 - 0.0005), at=rim, static=True)
    suction = rig.start()
    suction.set(True)
    rig.step(3)
    assert suction.attached_body() == body, suction.refusal


def test_no_seal_on_an_edge(rig: Rig) -> None:
    tip = rig.tip()[:3, 3]
    # aligned, but the nozzle's centre only 4 mm from the top face's edge: the lip hangs over it
    rig.block(1, rotation=np.eye(3), point=(0.025 - 0.004, 0.0, 0.025), at=tip - [0.0, 0.0, 0.0005], static=True)
    suction = rig.start()
    suction.set(True)
    rig.step(5)
    assert suction.attached_body() is None
    assert "mm from face" in suction.refusal
    assert "edge" in suction.refusal
    clearance = float(suction.refusal.split(" is ")[1].split(" mm")[0])
    assert clearance == pytest.approx(4.0, abs=0.3)


def test_no_seal_on_a_cylinders_curved_side(rig: Rig) -> None:
    tip = rig.tip()[:3, 3]
    lying = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # the column's axis along world x
    rig.block(6, rotation=lying, point=(0.0, 0.0, 0.0), at=tip - [0.0, 0.0, 0.015 - 0.0005], static=True)
    suction = rig.start()
    suction.set(True)
    rig.step(5)
    assert suction.attached_body() is None
    assert "curved" in suction.refusal


def test_a_flat_body_that_is_not_a_block_is_probed_with_rays(rig: Rig) -> None:
    tip = rig.tip()[:3, 3]
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.04, 0.04, 0.01], physicsClientId=rig.client)
    flat = int(p.createMultiBody(0.0, shape, basePosition=(tip - [0.0, 0.0, 0.0105]).tolist(), physicsClientId=rig.client))
    suction = rig.start()
    suction.set(True)
    rig.step(3)
    assert suction.attached_body() == flat, suction.refusal


def test_a_box_edge_that_is_not_a_block_does_not_seal(rig: Rig) -> None:
    tip = rig.tip()[:3, 3]
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.04, 0.04, 0.01], physicsClientId=rig.client)
    # the box's +x edge 3 mm past the nozzle's axis: part of the rim is over the void
    p.createMultiBody(0.0, shape, basePosition=(tip - [0.04 - 0.003, 0.0, 0.0105]).tolist(), physicsClientId=rig.client)
    suction = rig.start()
    suction.set(True)
    rig.step(3)
    assert suction.attached_body() is None
    assert "edge" in suction.refusal


def test_an_overloaded_seal_is_lost_with_a_fault(rig: Rig) -> None:
    tip = rig.tip()[:3, 3]
    top = tip + np.array([0.0, 0.0, 0.0003])  # touching the nozzle
    rig.pedestal((top[0], top[1], top[2] - 0.05))
    heavy = rig.block(1, rotation=np.eye(3), point=(0.0, 0.0, 0.025), at=top, mass=4.0)  # 39 N > 22.4 N
    suction = rig.start()
    suction.set(True)
    rig.step(round(0.5 / DT))
    assert suction.attached_body() == heavy
    start = rig.position(heavy)
    rig.move_tip((0.0, 0.0, 0.05))
    assert suction.attached_body() is None
    faults = rig.log.take_faults()
    assert [f.code for f in faults] == ["lost_seal"]
    assert faults[0].message.startswith("lost seal:")
    assert faults[0].device == "suction"
    rig.step(240)
    assert rig.position(heavy)[2] == pytest.approx(start[2], abs=0.005)  # it stayed behind
    assert suction.pressure_kpa() > 95.0  # open again: the pressure rose back


def test_the_seal_does_not_form_while_the_vacuum_is_off_and_forms_when_switched_on(rig: Rig) -> None:
    cube = cube_on_pedestal(rig)
    suction = rig.start()
    rig.move_tip((0.0, 0.0, -0.0025))
    rig.step(48)
    assert suction.attached_body() is None
    assert suction.pressure_kpa() == pytest.approx(ATMOSPHERIC_KPA)
    suction.set(True)
    rig.step(1)
    assert suction.attached_body() == cube


def test_the_constraint_holds_the_block_at_its_relative_pose(rig: Rig) -> None:
    cube = cube_on_pedestal(rig)
    suction = rig.start()
    rig.move_tip((0.0, 0.0, -0.0025))
    suction.set(True)
    rig.step(60)
    assert not suction.carrying  # pressed on: contact holds it
    rig.move_tip((0.0, 0.0, 0.01))
    assert suction.carrying
    relative = np.linalg.inv(rig.tip()) @ pose_matrix(*p.getBasePositionAndOrientation(cube, physicsClientId=rig.client))
    rig.move_tip((0.05, -0.03, 0.06))
    after = np.linalg.inv(rig.tip()) @ pose_matrix(*p.getBasePositionAndOrientation(cube, physicsClientId=rig.client))
    np.testing.assert_allclose(after[:3, 3], relative[:3, 3], atol=1e-3)
    np.testing.assert_allclose(after[:3, :3], relative[:3, :3], atol=0.02)


def test_a_carried_block_pressed_back_down_is_held_by_contact_then_carried_again(rig: Rig) -> None:
    cube = cube_on_pedestal(rig)
    suction = rig.start()
    rig.move_tip((0.0, 0.0, -0.0025))
    suction.set(True)
    rig.step(2)
    rig.move_tip((0.0, 0.0, 0.02))
    assert suction.carrying
    rig.move_tip((0.0, 0.0, -0.0215))  # put it back down and press it on its pedestal
    rig.step(60)
    assert suction.attached_body() == cube
    assert not suction.carrying
    assert rig.log.take_faults() == []
    rig.move_tip((0.0, 0.0, 0.03))
    assert suction.carrying
    assert suction.attached_body() == cube
    assert rig.log.take_faults() == []
