"""Specification of the planning kinematics: chain FK, IK and Cartesian paths (HIRO and MICO2)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from clutterbt.backends.robot_model import RobotModel, forward_kinematics, hiro_model, mico2_model
from clutterbt.skills.core.planning.kinematics import (
    arm_chain,
    cartesian_path,
    interpolate_poses,
    linear_tool_path,
    rotation_exp,
    rotation_log,
    solve_ik,
)

HIRO = hiro_model()
MICO2 = mico2_model()


def _world_fk(model: RobotModel, arm: str, q: np.ndarray) -> np.ndarray:
    positions = dict(model.home)
    positions.update(zip(model.arms[arm].joints, q, strict=True))
    return model.base_pose @ forward_kinematics(model, positions, model.arms[arm].tool_frame)


def _rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(rotation_log(a[:3, :3].T @ b[:3, :3])))


@pytest.mark.parametrize(("model", "arm"), [(HIRO, "right"), (HIRO, "left"), (HIRO, "head"), (MICO2, "arm")])
def test_chain_fk_equals_the_urdf_forward_kinematics_in_the_world(model: RobotModel, arm: str) -> None:
    chain = arm_chain(model, arm)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(chain.lower, chain.upper)
        np.testing.assert_allclose(chain.fk(q), _world_fk(model, arm, q), atol=1e-12)


def test_chain_follows_the_waist_position_it_was_built_with() -> None:
    chain = arm_chain(HIRO, "right", {"CHEST_JOINT0": 0.4})
    q = chain.home_q(HIRO)
    positions = dict(HIRO.home, CHEST_JOINT0=0.4)
    expected = HIRO.base_pose @ forward_kinematics(HIRO, positions, "suction_tip")
    np.testing.assert_allclose(chain.fk(q), expected, atol=1e-12)


def test_jacobian_matches_finite_differences() -> None:
    chain = arm_chain(HIRO, "right")
    q = chain.home_q(HIRO)
    pose, jac = chain.fk_jacobian(q)
    eps = 1e-7
    for i in range(chain.dof):
        dq = q.copy()
        dq[i] += eps
        moved = chain.fk(dq)
        np.testing.assert_allclose((moved[:3, 3] - pose[:3, 3]) / eps, jac[:3, i], atol=1e-5)
        np.testing.assert_allclose(rotation_log(moved[:3, :3] @ pose[:3, :3].T) / eps, jac[3:, i], atol=1e-5)


def test_rotation_log_inverts_exp_up_to_pi() -> None:
    rng = np.random.default_rng(0)
    for angle in (0.0, 1e-6, 0.5, 2.0, math.pi - 1e-4, math.pi):
        axis = rng.normal(size=3)
        rotvec = axis / np.linalg.norm(axis) * angle
        np.testing.assert_allclose(rotation_exp(rotation_log(rotation_exp(rotvec))), rotation_exp(rotvec), atol=1e-6)


@pytest.mark.parametrize(("model", "arm"), [(HIRO, "right"), (HIRO, "left"), (MICO2, "arm")])
def test_ik_round_trips_random_reachable_poses_to_tolerance(model: RobotModel, arm: str) -> None:
    chain = arm_chain(model, arm)
    rng = np.random.default_rng(11)
    home = chain.home_q(model)
    solved = 0
    for k in range(20):
        # Reachable targets near the working region: the home pose perturbed by up to ~0.6 rad per joint.
        q_true = np.clip(home + rng.uniform(-0.6, 0.6, chain.dof), chain.lower, chain.upper)
        target = chain.fk(q_true)
        result = solve_ik(model, arm, target, home, seed=k, chain=chain)
        if result.q is None:
            continue
        solved += 1
        reached = _world_fk(model, arm, result.q)
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) <= 1e-3
        assert _rotation_angle(reached, target) <= 1e-2
        assert chain.within_limits(result.q)
    assert solved == 20


def test_ik_restarts_reach_most_poses_of_uniformly_random_configurations() -> None:
    # Far from the seed the first descent may end in a local minimum: the seeded restarts recover most.
    chain = arm_chain(HIRO, "right")
    rng = np.random.default_rng(4)
    results = []
    for k in range(30):
        target = chain.fk(rng.uniform(chain.lower, chain.upper))
        result = solve_ik(HIRO, "right", target, chain.home_q(HIRO), seed=k, chain=chain)
        if result.q is not None:
            reached = _world_fk(HIRO, "right", result.q)
            assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) <= 1e-3
            assert _rotation_angle(reached, target) <= 1e-2
        results.append(result.ok)
    assert np.mean(results) >= 0.9


def test_ik_with_a_free_tool_axis_aligns_only_the_nozzle_axis() -> None:
    chain = arm_chain(HIRO, "right")
    home = chain.home_q(HIRO)
    target = chain.fk(home)
    target[:3, 3] += (0.1, 0.05, -0.08)
    target[:3, :3] = target[:3, :3] @ rotation_exp(np.array([0.0, 0.0, 1.2]))  # a roll about the nozzle's z
    result = solve_ik(HIRO, "right", target, home, free_axis_rotation=True, chain=chain)
    assert result.q is not None
    reached = chain.fk(result.q)
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) <= 1e-3
    assert math.acos(min(1.0, float(reached[:3, 2] @ target[:3, 2]))) <= 1e-2


def test_ik_of_an_unreachable_pose_fails_with_a_reason() -> None:
    chain = arm_chain(HIRO, "right")
    target = chain.fk(chain.home_q(HIRO))
    target[:3, 3] = (1.5, -0.3, 0.2)  # ~1.5 m away: beyond the ~0.7 m reach
    result = solve_ik(HIRO, "right", target, chain.home_q(HIRO), restarts=3, seed=0, chain=chain)
    assert result.q is None
    assert not result.ok
    assert "did not converge" in result.reason
    assert result.error[0] > 0.5
    assert result.attempts == 4


def test_ik_is_deterministic_for_a_seed() -> None:
    chain = arm_chain(HIRO, "left")
    rng = np.random.default_rng(5)
    target = chain.fk(rng.uniform(chain.lower, chain.upper))
    a = solve_ik(HIRO, "left", target, chain.home_q(HIRO), seed=7, chain=chain)
    b = solve_ik(HIRO, "left", target, chain.home_q(HIRO), seed=7, chain=chain)
    assert a.attempts == b.attempts
    if a.q is not None:
        assert b.q is not None
        np.testing.assert_array_equal(a.q, b.q)


def test_ik_near_the_seed_is_fast() -> None:
    chain = arm_chain(HIRO, "right")
    home = chain.home_q(HIRO)
    rng = np.random.default_rng(2)
    targets = [chain.fk(np.clip(home + rng.uniform(-0.3, 0.3, 6), chain.lower, chain.upper)) for _ in range(20)]
    start = time.perf_counter()
    results = [solve_ik(HIRO, "right", t, home, chain=chain) for t in targets]
    per_solve = (time.perf_counter() - start) / len(targets)
    assert all(r.ok for r in results)
    assert per_solve < 0.02  # ~2 ms on an idle machine; generous for loaded CI


def test_linear_tool_path_is_evenly_spaced_with_constant_orientation() -> None:
    start = HIRO.base_pose @ forward_kinematics(HIRO, HIRO.home, "suction_tip")
    poses = linear_tool_path(start, np.array([0.0, 0.0, -2.0]), 0.1, 0.03)
    assert len(poses) == 5  # ceil(0.1 / 0.03) = 4 steps of 2.5 cm
    np.testing.assert_allclose(poses[0], start)
    np.testing.assert_allclose(poses[-1][:3, 3], start[:3, 3] + (0.0, 0.0, -0.1), atol=1e-12)
    for pose in poses:
        np.testing.assert_allclose(pose[:3, :3], start[:3, :3])
    with pytest.raises(ValueError, match="non-zero direction"):
        linear_tool_path(start, np.zeros(3), 0.1, 0.01)


def test_interpolated_poses_are_linear_in_position_and_slerp_in_rotation() -> None:
    a = np.eye(4)
    b = np.eye(4)
    b[:3, :3] = rotation_exp(np.array([0.0, 0.0, 1.0]))
    b[:3, 3] = (1.0, 0.0, 0.0)
    mid = interpolate_poses(a, b, 0.5)
    np.testing.assert_allclose(mid[:3, 3], (0.5, 0.0, 0.0))
    np.testing.assert_allclose(mid[:3, :3], rotation_exp(np.array([0.0, 0.0, 0.5])), atol=1e-12)


def test_cartesian_descent_of_the_hiro_nozzle_keeps_orientation_and_moves_linearly() -> None:
    chain = arm_chain(HIRO, "right")
    home = chain.home_q(HIRO)
    start = chain.fk(home)
    poses = linear_tool_path(start, np.array([0.0, 0.0, -1.0]), 0.10, 0.01)
    result = cartesian_path(HIRO, "right", home, poses, max_joint_step_rad=0.05)
    assert result.path is not None, result.reason
    assert result.fraction == 1.0
    np.testing.assert_array_equal(result.path[0], home)
    assert np.max(np.abs(np.diff(result.path, axis=0))) <= 0.05
    tips = [_world_fk(HIRO, "right", q) for q in result.path]
    for tip in tips:
        offset = tip[:3, 3] - start[:3, 3]
        assert np.linalg.norm(offset[:2]) <= 1e-3  # on the vertical line through the start
        assert -0.1 - 1e-3 <= offset[2] <= 1e-3
        assert _rotation_angle(tip, start) <= 5e-3
    assert tips[-1][2, 3] == pytest.approx(start[2, 3] - 0.10, abs=5e-4)
    heights = np.array([tip[2, 3] for tip in tips])
    assert np.all(np.diff(heights) < 1e-4)  # monotonic descent


def test_cartesian_path_reports_where_it_stops_when_out_of_reach() -> None:
    chain = arm_chain(HIRO, "right")
    home = chain.home_q(HIRO)
    poses = linear_tool_path(chain.fk(home), np.array([1.0, 0.0, 0.0]), 1.5, 0.05)
    result = cartesian_path(HIRO, "right", home, poses)
    assert result.path is None
    assert "cartesian path" in result.reason
    assert 0.0 < result.fraction < 1.0
    assert len(result.partial) >= 2
