"""Ruckig timing of joint polylines: on the path, within every limit, accepted by the arm's driver."""

from __future__ import annotations

import numpy as np
import pytest
from clutterbt.backends.driver.sampling import sample_dense
from clutterbt.backends.driver.validation import TrajectoryRejection, check_trajectory
from clutterbt.backends.robot_model import JointLimits, hiro_model
from clutterbt.backends.types import JointTrajectory
from clutterbt.skills.core.planning.timing import benchmark_timing, reverse_trajectory, time_path
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

MODEL = hiro_model()
NAMES = MODEL.arms["right"].joints
LIMITS = MODEL.joint_limits
LOWER = np.array([LIMITS[n].lower for n in NAMES])
UPPER = np.array([LIMITS[n].upper for n in NAMES])
VMAX = np.array([LIMITS[n].velocity for n in NAMES])
AMAX = np.array([LIMITS[n].acceleration for n in NAMES])
JMAX = np.array([LIMITS[n].jerk for n in NAMES])
STEP = 1e-3  # s, the dense sampling of the checks


def random_path(seed: int, waypoints: int) -> FloatArray:
    return np.random.default_rng(seed).uniform(LOWER, UPPER, size=(waypoints, len(NAMES)))


def dense(trajectory: JointTrajectory) -> tuple[FloatArray, FloatArray, FloatArray]:
    times = np.append(np.arange(0.0, trajectory.duration, STEP), trajectory.duration)
    # The arm's vectorised twin of JointTrajectory.sample (same Hermite interpolation).
    positions, velocities = sample_dense(trajectory, times)
    return times, positions, velocities


def distance_to_polyline(points: FloatArray, path: FloatArray) -> FloatArray:
    """(M,) distance of each point to the nearest segment of the polyline ``path`` (N, J)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.einsum("mkj,kj->mk", points[:, None, :] - a[None], ab) / np.maximum(np.einsum("kj,kj->k", ab, ab), 1e-300)
    nearest = a[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
    return np.asarray(np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1))


def assert_within_limits(trajectory: JointTrajectory, scale_v: float = 1.0, scale_a: float = 1.0) -> None:
    """Velocity, acceleration and jerk within the limits everywhere, sampled every millisecond.

    The trajectory is piecewise polynomial, so the difference quotients below are averages of the
    next derivative over the step: bounded by its limit exactly (up to rounding), not approximately.
    """
    _, _, velocity = dense(trajectory)
    v, a, j = VMAX * scale_v, AMAX * scale_a, JMAX * scale_a
    tolerance = 1e-6
    assert np.all(np.abs(velocity) <= v * (1 + tolerance))
    acceleration = np.diff(velocity, axis=0)[:-1] / STEP  # the last step is shorter
    assert np.all(np.abs(acceleration) <= a * (1 + tolerance))
    jerk = np.diff(velocity[:-1], n=2, axis=0) / STEP**2
    assert np.all(np.abs(jerk) <= j * (1 + tolerance))
    assert np.all(np.abs(trajectory.velocities) <= v * (1 + tolerance))
    assert np.all(np.abs(trajectory.accelerations) <= a * (1 + tolerance))


@pytest.mark.parametrize("seed", range(5))
def test_a_random_path_is_timed_within_every_limit_on_the_polyline_and_accepted_by_the_arm(seed: int) -> None:
    path = random_path(seed, waypoints=6)

    trajectory = time_path(path, NAMES, LIMITS)

    assert trajectory.joint_names == NAMES
    np.testing.assert_array_equal(trajectory.positions[0], path[0])
    np.testing.assert_array_equal(trajectory.positions[-1], path[-1])
    for at_rest in (trajectory.velocities[[0, -1]], trajectory.accelerations[[0, -1]]):
        np.testing.assert_array_equal(at_rest, 0.0)
    assert_within_limits(trajectory)
    _, positions, _ = dense(trajectory)
    assert distance_to_polyline(positions, path).max() < 1e-9
    plan = check_trajectory(trajectory, NAMES, LIMITS, path[0], 1 / 240)
    assert not isinstance(plan, TrajectoryRejection), plan.message


def test_the_arm_stops_at_every_via() -> None:
    path = random_path(11, waypoints=4)

    trajectory = time_path(path, NAMES, LIMITS)

    for via in path[1:-1]:
        k = int(np.flatnonzero(np.all(trajectory.positions == via, axis=1))[0])
        np.testing.assert_array_equal(trajectory.velocities[k], 0.0)
        np.testing.assert_array_equal(trajectory.accelerations[k], 0.0)


def test_the_trajectory_reproduces_the_ruckig_profile_exactly_between_its_waypoints() -> None:
    from ruckig import InputParameter, Ruckig, Trajectory

    start, end = LOWER * 0.5, UPPER * 0.5
    trajectory = time_path(np.stack([start, end]), NAMES, LIMITS)
    # The same motion as one 1-DOF profile of the path parameter, from Ruckig directly.
    length = float(np.linalg.norm(end - start))
    direction = (end - start) / length
    share = np.max(np.abs(direction))  # HIRO: equal limits, the joint moving most binds
    query, profile = InputParameter(1), Trajectory(1)
    query.current_position, query.target_position = [0.0], [length]
    query.max_velocity, query.max_acceleration, query.max_jerk = [VMAX[0] / share], [AMAX[0] / share], [JMAX[0] / share]
    Ruckig(1).calculate(query, profile)

    assert trajectory.duration == pytest.approx(profile.duration, abs=1e-12)
    for t in np.random.default_rng(0).uniform(0.0, trajectory.duration, 200):
        position, velocity = trajectory.sample(float(t))
        s, ds, _ = profile.at_time(float(t))
        np.testing.assert_allclose(position, start + direction * s[0], atol=1e-12)
        np.testing.assert_allclose(velocity, direction * ds[0], atol=1e-12)


def test_a_single_long_segment_takes_the_time_of_the_slowest_joint_alone() -> None:
    # Time-optimal: no joint could do its own move faster than the trajectory, and the joint with
    # the largest move (HIRO's limits are equal) has a time-optimal profile of its own.
    from ruckig import InputParameter, Ruckig, Trajectory

    start, end = np.array([-1.2, -2.0, -2.5, -2.5, -1.5, -2.5]), np.array([1.2, 0.8, -0.2, 1.5, 1.5, 2.5])
    query, profile = InputParameter(6), Trajectory(6)
    query.current_position, query.target_position = start.tolist(), end.tolist()
    query.max_velocity, query.max_acceleration, query.max_jerk = VMAX.tolist(), AMAX.tolist(), JMAX.tolist()
    Ruckig(6).calculate(query, profile)
    slowest_alone = max(profile.independent_min_durations)

    trajectory = time_path(np.stack([start, end]), NAMES, LIMITS)

    assert trajectory.duration == pytest.approx(slowest_alone, rel=1e-9)


def test_joints_with_different_limits_are_paced_by_the_tightest() -> None:
    limits = dict(LIMITS)
    slow = NAMES[2]
    limits[slow] = JointLimits(slow, LIMITS[slow].lower, LIMITS[slow].upper, velocity=0.1, acceleration=0.3, jerk=2.0)
    path = random_path(5, waypoints=3)

    trajectory = time_path(path, NAMES, limits)
    fast = time_path(path, NAMES, LIMITS)

    assert trajectory.duration > fast.duration
    _, _, velocity = dense(trajectory)
    assert np.abs(velocity[:, 2]).max() <= 0.1 * (1 + 1e-9)
    plan = check_trajectory(trajectory, NAMES, limits, path[0], 1 / 240)
    assert not isinstance(plan, TrajectoryRejection), plan.message


def test_scaling_slows_the_motion_within_the_scaled_limits() -> None:
    path = random_path(3, waypoints=3)

    full = time_path(path, NAMES, LIMITS)
    scaled = time_path(path, NAMES, LIMITS, velocity_scale=0.5, acceleration_scale=0.25)

    assert scaled.duration > full.duration
    assert_within_limits(scaled, scale_v=0.5, scale_a=0.25)


def test_duplicate_waypoints_are_merged() -> None:
    path = random_path(2, waypoints=3)
    repeated = np.stack([path[0], path[0], path[1], path[1] + 1e-12, path[2], path[2]])

    merged = time_path(repeated, NAMES, LIMITS)
    plain = time_path(path, NAMES, LIMITS)

    np.testing.assert_array_equal(merged.times, plain.times)
    np.testing.assert_allclose(merged.positions, plain.positions, atol=1e-11)


@pytest.mark.parametrize("waypoints", [1, 3])
def test_a_path_that_does_not_move_gives_a_one_sample_trajectory(waypoints: int) -> None:
    path = np.repeat(random_path(4, waypoints=1), waypoints, axis=0)

    trajectory = time_path(path, NAMES, LIMITS)

    assert trajectory.duration == 0.0
    np.testing.assert_array_equal(trajectory.times, [0.0])
    np.testing.assert_array_equal(trajectory.positions, path[:1])


@pytest.mark.parametrize(
    ("path", "kwargs", "message"),
    [
        (np.zeros((3, 5)), {}, r"path must be \(N, 6\) with N >= 1"),
        (np.zeros((0, 6)), {}, r"path must be \(N, 6\) with N >= 1"),
        (np.array([[0.0] * 6, [np.nan] + [0.0] * 5]), {}, r"path must be finite; waypoints \[1\] are not"),
        (np.zeros((2, 6)), {"velocity_scale": 0.0}, r"velocity_scale must be in \(0, 1\]"),
        (np.zeros((2, 6)), {"acceleration_scale": 1.5}, r"acceleration_scale must be in \(0, 1\]"),
    ],
)
def test_malformed_paths_and_scales_are_value_errors(path: FloatArray, kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        time_path(path, NAMES, LIMITS, **kwargs)


def test_a_joint_without_limits_is_a_value_error_naming_it() -> None:
    limits = {n: LIMITS[n] for n in NAMES[:-1]}

    with pytest.raises(ValueError, match=r"no limits for joints \['RARM_JOINT5'\]"):
        time_path(random_path(0, 2), NAMES, limits)


def test_the_benchmark_reports_a_median_in_milliseconds() -> None:
    assert benchmark_timing(runs=3) > 0.0


def test_a_reversed_trajectory_runs_the_same_path_backwards_in_the_same_time_within_the_limits() -> None:
    path = random_path(3, 4)
    forward = time_path(path, NAMES, LIMITS)
    back = reverse_trajectory(forward)
    assert back.times[0] == 0.0
    assert back.times[-1] == pytest.approx(forward.times[-1])
    np.testing.assert_array_equal(back.positions[0], forward.positions[-1])
    np.testing.assert_array_equal(back.positions[-1], forward.positions[0])
    for t in np.linspace(0.0, float(forward.times[-1]), 17):
        q_back, v_back = back.sample(float(t))[:2]
        q_fwd, v_fwd = forward.sample(float(forward.times[-1] - t))[:2]
        np.testing.assert_allclose(q_back, q_fwd, atol=1e-9)
        np.testing.assert_allclose(v_back, -v_fwd, atol=1e-9)
    assert_within_limits(back)
    plan = check_trajectory(back, NAMES, LIMITS, path[-1], 1 / 240)
    assert not isinstance(plan, TrajectoryRejection), plan.message
