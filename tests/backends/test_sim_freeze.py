"""Freezing the far blocks: objects at rest far from everything that moves are static until something comes near."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest
from clutterbt.backends.sim.freeze import FreezeParams, Freezer, box_distances

DT = 1.0 / 240.0


@pytest.fixture
def client() -> Iterator[int]:
    cid = int(p.connect(p.DIRECT))
    p.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
    plane = p.createCollisionShape(p.GEOM_BOX, halfExtents=[1.0, 1.0, 0.01], physicsClientId=cid)
    p.createMultiBody(0.0, plane, basePosition=[0.0, 0.0, -0.01], physicsClientId=cid)
    yield cid
    p.disconnect(physicsClientId=cid)


def _box(cid: int, x: float, mass: float = 0.1) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.02, 0.02, 0.02], physicsClientId=cid)
    return int(p.createMultiBody(mass, shape, basePosition=[x, 0.0, 0.02], useMaximalCoordinates=True, physicsClientId=cid))


def _mass(cid: int, body: int) -> float:
    return float(p.getDynamicsInfo(body, -1, physicsClientId=cid)[0])


def _step(cid: int, freezer: Freezer, seconds: float) -> None:
    for _ in range(round(seconds / DT)):
        p.stepSimulation(physicsClientId=cid)
        freezer.post_step()


def test_box_distances_are_zero_for_overlaps_and_euclidean_between_corners() -> None:
    lo = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    hi = lo + 1.0
    assert box_distances(lo, hi, np.array([[0.5, 0.5, 0.5]]), np.array([[3.0, 0.6, 0.6]])).tolist() == [0.0, 0.0]
    far = box_distances(lo, hi, np.array([[4.0, 4.0, 0.0]]), np.array([[5.0, 5.0, 1.0]]))
    assert far == pytest.approx([np.hypot(3.0, 3.0), np.hypot(1.0, 3.0)])
    assert np.isinf(box_distances(lo, hi, np.zeros((0, 3)), np.zeros((0, 3)))).all()


def test_a_far_box_is_frozen_a_near_one_is_not_and_it_thaws_when_the_robot_comes(client: int) -> None:
    robot = _box(client, 0.0, mass=0.0)  # stands in for the robot: its bounding box is what is active
    near, far = _box(client, 0.07), _box(client, 0.5)
    freezer = Freezer(client, [near, far], robot, DT)
    _step(client, freezer, 0.5)
    assert freezer.frozen == {far}
    assert _mass(client, far) == 0.0
    assert _mass(client, near) == pytest.approx(0.1)
    p.resetBasePositionAndOrientation(robot, [0.44, 0.0, 0.02], [0.0, 0.0, 0.0, 1.0], physicsClientId=client)
    _step(client, freezer, 0.1)
    assert far not in freezer.frozen
    assert _mass(client, far) == pytest.approx(0.1)  # its own mass back


def test_a_held_body_is_never_frozen(client: int) -> None:
    robot = _box(client, 0.0, mass=0.0)
    held = _box(client, 0.5)
    freezer = Freezer(client, [held], robot, DT, exclude=lambda: (held,))
    _step(client, freezer, 0.5)
    assert not freezer.frozen


def test_params_are_checked() -> None:
    with pytest.raises(ValueError, match="period_s"):
        FreezeParams(period_s=0.0)


def test_a_box_inside_a_links_bounding_box_but_far_from_the_link_itself_is_frozen(client: int) -> None:
    # A rod along the diagonal, at the blocks' height: its axis-aligned box spans 0.44 m x 0.44 m, and a block in its corner is 0.24 m from it.
    rod_shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.01, 0.01], physicsClientId=client)
    turn = p.getQuaternionFromEuler([0.0, 0.0, np.pi / 4])
    rod = int(p.createMultiBody(0.0, rod_shape, basePosition=[0.0, 0.0, 0.03], baseOrientation=turn, physicsClientId=client))
    corner = _box(client, 0.0)
    p.resetBasePositionAndOrientation(corner, [0.19, -0.19, 0.02], [0.0, 0.0, 0.0, 1.0], physicsClientId=client)
    rod_lo, rod_hi = p.getAABB(rod, -1, physicsClientId=client)
    lo, hi = p.getAABB(corner, -1, physicsClientId=client)
    assert box_distances(np.array([lo]), np.array([hi]), np.array([rod_lo]), np.array([rod_hi]))[0] < 0.06  # by boxes, near
    freezer = Freezer(client, [corner], rod, DT)
    _step(client, freezer, 0.5)
    assert freezer.frozen == {corner}
    assert p.getBaseVelocity(corner, physicsClientId=client) == ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))  # frozen at rest
