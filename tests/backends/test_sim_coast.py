"""Coasting: free-space motion is taken without physics steps, and everything that can touch is still stepped."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from clutterbt.backends.frames import invert, pose_matrix
from clutterbt.backends.sim.backend import SimBackend
from clutterbt.backends.sim.coast import Coaster, CoastParams, excursion_bound
from clutterbt.backends.sim.factory import create
from clutterbt.backends.types import ActionStatus

from tests.backends.simtools import Array, move_tool, press_and_seal


def _pose(backend: SimBackend, body: int) -> Array:
    return pose_matrix(*p.getBasePositionAndOrientation(body, physicsClientId=backend.client_id))


def test_the_excursion_bound_sums_each_joints_turn_times_its_padded_lever_arm() -> None:
    assert excursion_bound(np.array([0.1, -0.2]), np.array([0.5, 0.1]), 0.1) == pytest.approx(0.1 * 0.6 + 0.2 * 0.2)
    assert excursion_bound(np.zeros(3), np.ones(3), 0.15) == 0.0


def test_params_are_checked() -> None:
    with pytest.raises(ValueError, match="horizon_m"):
        CoastParams(horizon_m=0.01, margin_m=0.02)


def test_a_scene_rests_when_asleep_or_slow_at_two_checks_running() -> None:
    client = int(p.connect(p.DIRECT))
    try:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.02, 0.02, 0.02], physicsClientId=client)
        block = int(p.createMultiBody(0.1, shape, basePosition=[0.0, 0.0, 0.02], useMaximalCoordinates=True, physicsClientId=client))
        robot = int(p.createMultiBody(0.0, shape, basePosition=[1.0, 0.0, 0.02], physicsClientId=client))
        coaster = Coaster(client, robot, [block], [])

        def push(speed: float) -> None:
            p.resetBaseVelocity(block, [speed, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=client)

        push(0.02)
        assert not coaster.at_rest(None, step=0, recent=24)  # moving
        push(0.002)
        assert not coaster.at_rest(None, step=12, recent=24)  # slow, but not yet twice
        assert coaster.at_rest(None, step=24, recent=24)
        assert not coaster.at_rest(None, step=100, recent=24)  # the check before is too old
        push(0.0)
        assert coaster.at_rest(None, step=101, recent=24)  # still: zero velocity
        push(0.02)
        assert coaster.at_rest(block, step=200, recent=24)  # the carried body may move
    finally:
        p.disconnect(physicsClientId=client)


def test_a_free_space_move_is_coasted_and_ends_where_the_stepped_one_does() -> None:
    ends: dict[bool, tuple[Array, float, float]] = {}
    for coast in (False, True):
        with create({"world": "bin", "seed": 3, "n_blocks": 6, "renderer": "tiny", "coast": coast}) as backend:
            arm = backend.arms["left"]
            status, took = move_tool(backend, arm, (0.05, 0.05, 0.08))
            assert status is ActionStatus.SUCCEEDED
            ends[coast] = (arm.state().positions, took, float(backend.info()["coasted_s"]))
    (q_stepped, t_stepped, none), (q_coasted, t_coasted, coasted) = ends[False], ends[True]
    assert none == 0.0
    assert coasted > 0.8 * t_coasted
    assert np.abs(q_coasted - q_stepped).max() < 2e-3
    assert t_coasted == pytest.approx(t_stepped, abs=0.1)


def test_a_move_through_a_block_is_stepped_where_it_comes_near_and_pushes_the_block() -> None:
    with create({"world": "bin", "seed": 3, "n_blocks": 6, "renderer": "tiny"}) as backend:
        arm, client = backend.arms["right"], backend.client_id
        block = backend.scene.objects[0].body_id
        lo, hi = p.getAABB(block, -1, physicsClientId=client)
        tip = arm.tool_pose()[:3, 3]
        # on the table right below the nozzle
        p.resetBasePositionAndOrientation(block, [tip[0], tip[1], (hi[2] - lo[2]) / 2 + 0.001], [0.0, 0.0, 0.0, 1.0], physicsClientId=client)
        backend.advance(1.0)
        before = _pose(backend, block)
        top = p.getAABB(block, -1, physicsClientId=client)[1][2]
        status, took = move_tool(backend, arm, (0.0, 0.0, top - tip[2] - 0.03))  # 3 cm into it
        moved = float(np.linalg.norm(_pose(backend, block)[:3, 3] - before[:3, 3]))
        coasted = float(backend.info()["coasted_s"])
    assert moved > 0.02  # the nozzle met it: had the move been coasted through, it would not have moved
    assert 0.5 < coasted < took - 0.5  # the way down was coasted, the last part stepped
    assert status is ActionStatus.SUCCEEDED


def test_a_carried_block_coasts_with_the_nozzle_tip() -> None:
    for seed in range(6):
        with create({"world": "bin", "seed": seed, "n_blocks": 12, "renderer": "tiny"}) as backend:
            body = press_and_seal(backend)
            if body is None:
                continue
            arm = backend.arms["right"]
            assert backend.suction_attached() == body
            assert move_tool(backend, arm, (0.0, 0.0, 0.15))[0] is ActionStatus.SUCCEEDED  # out of the pile
            held_in_tool = invert(arm.tool_pose()) @ _pose(backend, body)
            coasted = float(backend.info()["coasted_s"])
            assert move_tool(backend, arm, (-0.1, -0.1, 0.0))[0] is ActionStatus.SUCCEEDED  # through free space, carrying
            assert float(backend.info()["coasted_s"]) - coasted > 0.5
            assert backend.suction_attached() == body
            after = invert(arm.tool_pose()) @ _pose(backend, body)
            assert np.abs(after[:3, 3] - held_in_tool[:3, 3]).max() < 1e-3
            assert [f.code for f in backend.faults()] == []
            return
    pytest.skip("no generated pile had a large block face pointing up")
