"""Trajectory validation: what a driver refuses, and the message that says why.

Every test starts from one valid trajectory for a two-joint arm (``a``, ``b``: +-1 rad,
0.5 rad/s, 1 rad/s^2) and breaks one thing. Each rejection names the joint, the value, the limit
and where (a waypoint, or the time between two), with a fault code.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.driver import validation
from clutterbt.backends.driver.sampling import SampledTrajectory
from clutterbt.backends.driver.validation import (
    START_TOLERANCE,
    Tolerances,
    TrajectoryRejection,
    check_trajectory,
)
from clutterbt.backends.robot_model import JointLimits
from clutterbt.backends.types import JointTrajectory

from tests.backends.moves import smooth_move

Array = npt.NDArray[np.float64]
DT = 1.0 / 240.0
NAMES = ("a", "b")
LIMITS = {n: JointLimits(n, -1.0, 1.0, 0.5, 1.0, 5.0) for n in NAMES}


def _valid() -> tuple[Array, Array, Array, Array]:
    """Times, positions, velocities, accelerations of a slow valid move: 0 -> 0.1 -> 0.2 rad in 2 s."""
    return np.array([0.0, 1.0, 2.0]), np.array([[0.0, 0.0], [0.1, 0.1], [0.2, 0.2]]), np.zeros((3, 2)), np.zeros((3, 2))


def _check(
    trajectory: JointTrajectory, measured: Array | None = None, prismatic: frozenset[str] = frozenset(), tolerances: Tolerances | None = None
) -> SampledTrajectory | TrajectoryRejection:
    measured = np.zeros(2) if measured is None else measured
    return check_trajectory(trajectory, NAMES, LIMITS, measured, DT, prismatic, tolerances or Tolerances())


def _rejection(trajectory: JointTrajectory, measured: Array | None = None, prismatic: frozenset[str] = frozenset()) -> TrajectoryRejection:
    result = _check(trajectory, measured, prismatic)
    assert isinstance(result, TrajectoryRejection), "accepted"
    return result


# ----------------------------------------------------------------------------------------------
# Accepted


def test_a_valid_trajectory_is_accepted_and_sampled_at_every_step() -> None:
    plan = _check(JointTrajectory(NAMES, *_valid()))
    assert isinstance(plan, SampledTrajectory)
    assert plan.positions.shape == plan.velocities.shape == (round(2.0 / DT) + 1, 2)
    assert plan.last == round(2.0 / DT)
    np.testing.assert_allclose(plan.positions[-1], [0.2, 0.2])


def test_the_joints_may_come_in_any_order_and_are_put_in_the_arms() -> None:
    move = smooth_move(NAMES, np.zeros(2), np.array([0.3, -0.2]), LIMITS)
    plan = check_trajectory(move, ("b", "a"), LIMITS, np.zeros(2), DT)
    assert isinstance(plan, SampledTrajectory)
    assert plan.trajectory.joint_names == ("b", "a")
    assert plan.positions.shape == (math.ceil(move.duration / DT - 1e-9) + 1, 2)
    np.testing.assert_allclose(plan.positions[-1], [-0.2, 0.3])


def test_a_start_within_the_tolerance_is_accepted() -> None:
    assert isinstance(_check(JointTrajectory(NAMES, *_valid()), np.array([START_TOLERANCE * 0.9, 0.0])), SampledTrajectory)


def test_the_input_trajectory_is_not_modified() -> None:
    times, positions, velocities, accelerations = _valid()
    trajectory = JointTrajectory(("b", "a"), times, positions, velocities, accelerations)
    before = trajectory.positions.copy()
    check_trajectory(trajectory, NAMES, LIMITS, np.zeros(2), DT)
    np.testing.assert_array_equal(trajectory.positions, before)


# ----------------------------------------------------------------------------------------------
# One test per kind of rejection


def test_an_unknown_joint_is_refused() -> None:
    rejection = _rejection(JointTrajectory(("a", "c"), *_valid()))
    assert rejection == TrajectoryRejection(
        "joint_names", "the trajectory's joints ['a', 'c'] are not the arm's ['a', 'b'] (missing ['b'], unknown ['c'])"
    )


def test_a_missing_joint_is_refused() -> None:
    times, positions, velocities, accelerations = _valid()
    rejection = _rejection(JointTrajectory(("a",), times, positions[:, :1], velocities[:, :1], accelerations[:, :1]))
    assert rejection == TrajectoryRejection("joint_names", "the trajectory's joints ['a'] are not the arm's ['a', 'b'] (missing ['b'], unknown [])")


def test_a_start_away_from_the_measured_joints_is_refused() -> None:
    rejection = _rejection(JointTrajectory(NAMES, *_valid()), measured=np.array([0.05, 0.0]))
    assert rejection == TrajectoryRejection(
        "start_mismatch", "joint a: waypoint 0 is 0.0000 rad but the joint is at 0.0500 rad (off by 0.0500 rad, the start tolerance is 0.02 rad)"
    )


def test_a_waypoint_beyond_a_position_limit_is_refused() -> None:
    times, positions, velocities, accelerations = _valid()
    positions[1:, 1] = 1.2
    rejection = _rejection(JointTrajectory(NAMES, times, positions, velocities, accelerations))
    assert rejection == TrajectoryRejection(
        "position_limit", "joint b: waypoint 1 (t=1.000 s): position 1.2000 rad is beyond the upper limit 1.0000 rad"
    )


def test_a_waypoint_beyond_the_lower_limit_names_the_lower_limit() -> None:
    times, positions, velocities, accelerations = _valid()
    positions[:, 0] = [0.0, -0.5, -1.05]
    rejection = _rejection(JointTrajectory(NAMES, times, positions, velocities, accelerations))
    assert rejection.message == "joint a: waypoint 2 (t=2.000 s): position -1.0500 rad is beyond the lower limit -1.0000 rad"


def test_a_path_beyond_a_position_limit_between_waypoints_is_refused() -> None:
    # every waypoint is inside the limits, but the cubic overshoots the upper limit after waypoint 1
    positions = np.array([[0.0, 0.0], [0.99, 0.0], [0.0, 0.0]])
    velocities = np.array([[0.0, 0.0], [0.4, 0.0], [0.0, 0.0]])
    rejection = _rejection(JointTrajectory(NAMES, np.array([0.0, 2.0, 4.0]), positions, velocities))
    assert rejection == TrajectoryRejection(
        "position_limit", "joint a: t=2.192 s, between waypoints 1 and 2: position 1.0271 rad is beyond the upper limit 1.0000 rad"
    )


def test_a_waypoint_velocity_beyond_the_limit_is_refused() -> None:
    times, positions, velocities, accelerations = _valid()
    velocities[1, 0] = 0.6
    rejection = _rejection(JointTrajectory(NAMES, times, positions, velocities, accelerations))
    assert rejection == TrajectoryRejection(
        "velocity_limit", "joint a: waypoint 1 (t=1.000 s): velocity 0.6000 rad/s exceeds the limit 0.5000 rad/s (+5% margin)"
    )


def test_a_path_too_fast_is_refused_by_finite_differences_when_the_velocity_arrays_are_zeros() -> None:
    # 0.6 rad in the first half second, 1.2 rad/s on average; the velocity arrays say 0 throughout
    times, positions, velocities, accelerations = _valid()
    times = np.array([0.0, 0.5, 1.0])
    positions[:, 0] = [0.0, 0.6, 0.6]
    rejection = _rejection(JointTrajectory(NAMES, times, positions, velocities, accelerations))
    assert rejection == TrajectoryRejection(
        "velocity_limit",
        "joint a: t=0.250 s, between waypoints 0 and 1: velocity 1.7998 rad/s (finite differences of the sampled path) exceeds the limit 0.5000 rad/s (+5% margin)",
    )


def test_a_waypoint_acceleration_beyond_the_limit_is_refused() -> None:
    times, positions, velocities, accelerations = _valid()
    accelerations[0, 1] = -1.2
    rejection = _rejection(JointTrajectory(NAMES, times, positions, velocities, accelerations))
    assert rejection == TrajectoryRejection(
        "acceleration_limit", "joint b: waypoint 0 (t=0.000 s): acceleration -1.2000 rad/s^2 exceeds the limit 1.0000 rad/s^2 (+10% margin)"
    )


def test_a_path_that_starts_and_stops_at_every_waypoint_is_refused_by_finite_differences_of_acceleration() -> None:
    # dense waypoints along a steady 0.3 rad/s line but with zero velocities: the cubic between
    # every pair of waypoints starts and stops, far beyond the acceleration limit
    times = np.linspace(0.0, 1.0, 11)
    rejection = _rejection(JointTrajectory(NAMES, times, np.stack([0.3 * times, np.zeros(11)], axis=1)))
    assert rejection == TrajectoryRejection(
        "acceleration_limit",
        "joint a: t=0.996 s, between waypoints 9 and 10: acceleration -16.5000 rad/s^2 (finite differences of the sampled path) exceeds the limit 1.0000 rad/s^2 (+10% margin)",
    )


def test_times_that_do_not_increase_are_refused() -> None:
    trajectory = JointTrajectory(NAMES, *_valid())
    trajectory.times[2] = 1.0  # the arrays stay writable after construction
    assert _rejection(trajectory) == TrajectoryRejection(
        "timing", "waypoint 2 (t=1.000 s) is not after waypoint 1 (t=1.000 s): a trajectory's times increase strictly"
    )


def test_times_that_do_not_start_at_zero_are_refused() -> None:
    trajectory = JointTrajectory(NAMES, *_valid())
    trajectory.times[0] = 0.5
    assert _rejection(trajectory) == TrajectoryRejection("timing", "waypoint 0 is at t=0.500 s: a trajectory's times start at 0")


def test_a_time_that_is_not_finite_is_refused() -> None:
    trajectory = JointTrajectory(NAMES, *_valid())
    trajectory.times[1] = np.nan
    assert _rejection(trajectory) == TrajectoryRejection("timing", "waypoint 1: its time nan s is not finite")


def test_a_value_that_is_not_finite_is_refused() -> None:
    trajectory = JointTrajectory(NAMES, *_valid())
    trajectory.velocities[1, 1] = np.inf
    assert _rejection(trajectory) == TrajectoryRejection("not_finite", "joint b: waypoint 1 (t=1.000 s): velocity inf is not finite")


def test_the_sample_period_must_be_positive() -> None:
    with pytest.raises(ValueError, match="sample period must be positive"):
        check_trajectory(JointTrajectory(NAMES, *_valid()), NAMES, LIMITS, np.zeros(2), 0.0)


# ----------------------------------------------------------------------------------------------
# Units, order of the checks, tolerances


def test_a_prismatic_joint_is_named_in_metres() -> None:
    times, positions, velocities, accelerations = _valid()
    positions[1:, 1] = 1.2
    rejection = _rejection(JointTrajectory(NAMES, times, positions, velocities, accelerations), prismatic=frozenset({"b"}))
    assert rejection.message == "joint b: waypoint 1 (t=1.000 s): position 1.2000 m is beyond the upper limit 1.0000 m"


def test_the_first_failing_check_is_reported() -> None:
    # beyond the position limit and started away from the joints: the start is checked first
    times, positions, velocities, accelerations = _valid()
    positions[1:, 1] = 1.2
    rejection = _rejection(JointTrajectory(NAMES, times, positions, velocities, accelerations), measured=np.array([0.0, 0.05]))
    assert rejection.code == "start_mismatch"


def test_a_driver_may_tighten_the_tolerances() -> None:
    trajectory = JointTrajectory(NAMES, *_valid())
    assert isinstance(_check(trajectory, np.array([0.01, 0.0])), SampledTrajectory)
    strict = _check(trajectory, np.array([0.01, 0.0]), tolerances=Tolerances(start=0.005))
    assert isinstance(strict, TrajectoryRejection)
    assert "the start tolerance is 0.005 rad" in strict.message


def test_the_module_documents_its_tolerances() -> None:
    doc = validation.__doc__ or ""
    for name in ("START_TOLERANCE", "POSITION_EPSILON", "INTERPOLATION_EPSILON", "VELOCITY_MARGIN", "ACCELERATION_MARGIN"):
        assert name in doc
