"""Early sleep: a scene whose objects have stopped going anywhere is put to sleep after 0.5 s, not Bullet's 2 s."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest
from clutterbt.backends.sim.settle import SettleParams, Settler, turn_angles

DT = 1.0 / 240.0


@pytest.fixture
def client() -> Iterator[int]:
    cid = int(p.connect(p.DIRECT))
    p.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
    p.setPhysicsEngineParameter(fixedTimeStep=DT, physicsClientId=cid)
    plane = p.createCollisionShape(p.GEOM_BOX, halfExtents=[1.0, 1.0, 0.01], physicsClientId=cid)
    p.createMultiBody(0.0, plane, basePosition=[0.0, 0.0, -0.01], physicsClientId=cid)
    yield cid
    p.disconnect(physicsClientId=cid)


def _box(cid: int, x: float) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.02, 0.02, 0.02], physicsClientId=cid)
    # as the scene's blocks are made (scenes.py): maximal coordinates, sleeping enabled
    body = int(
        p.createMultiBody(0.1, shape, basePosition=[x, 0.0, 0.021], useMaximalCoordinates=True, flags=p.URDF_ENABLE_SLEEPING, physicsClientId=cid)
    )
    p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=cid)
    return body


def _asleep(cid: int, body: int) -> bool:
    linear, angular = p.getBaseVelocity(body, physicsClientId=cid)
    return all(v == 0.0 for v in (*linear, *angular))


def _steps_until_asleep(cid: int, bodies: list[int], settler: Settler | None, limit_s: float = 4.0) -> float | None:
    for k in range(round(limit_s / DT)):
        p.stepSimulation(physicsClientId=cid)
        if settler is not None:
            settler.post_step()
        if all(_asleep(cid, b) for b in bodies):
            return (k + 1) * DT
    return None


def test_turn_angles_are_the_rotation_between_quaternions_whatever_their_sign() -> None:
    q = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, math.sin(0.25), math.cos(0.25)]])
    assert turn_angles(q, q) == pytest.approx([0.0, 0.0], abs=1e-6)
    assert turn_angles(q, -q) == pytest.approx([0.0, 0.0], abs=1e-6)
    assert turn_angles(q[[0]], q[[1]]) == pytest.approx([0.5])


def test_a_resting_box_sleeps_within_a_second_with_early_sleep_and_after_two_without(client: int) -> None:
    box = _box(client, 0.0)
    early = _steps_until_asleep(client, [box], Settler(client, [box], DT))
    assert early is not None
    assert early <= 1.0

    other = _box(client, 0.3)
    late = _steps_until_asleep(client, [other], None)
    assert late is not None
    assert late >= 2.0


def test_a_sliding_box_keeps_moving(client: int) -> None:
    box = _box(client, 0.0)
    p.changeDynamics(box, -1, lateralFriction=0.0, physicsClientId=client)
    p.resetBaseVelocity(box, [0.01, 0.0, 0.0], physicsClientId=client)  # 10 mm/s: 2.5 mm per check
    settler = Settler(client, [box], DT)
    assert _steps_until_asleep(client, [box], settler, limit_s=2.0) is None
    assert settler.forced == 0


def test_an_excluded_body_is_left_alone_and_does_not_keep_the_others_awake(client: int) -> None:
    held, resting = _box(client, 0.0), _box(client, 0.3)
    p.changeDynamics(held, -1, lateralFriction=0.0, physicsClientId=client)
    p.resetBaseVelocity(held, [0.01, 0.0, 0.0], physicsClientId=client)
    settler = Settler(client, [held, resting], DT, exclude=lambda: (held,))
    asleep_at = _steps_until_asleep(client, [resting], settler, limit_s=2.0)
    assert asleep_at is not None
    assert asleep_at <= 1.0
    assert not _asleep(client, held)


def test_params_are_checked() -> None:
    with pytest.raises(ValueError, match="period_s"):
        SettleParams(period_s=0.0)
