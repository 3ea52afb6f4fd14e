"""Dense sampling: the samples the motors are given are the trajectory's own interpolation, one per step."""

from __future__ import annotations

import numpy as np
from clutterbt.backends.driver.sampling import sample_dense, step_times
from clutterbt.backends.robot_model import hiro_model
from clutterbt.backends.types import JointTrajectory

from tests.backends.moves import smooth_move


def test_sample_dense_matches_trajectory_sample() -> None:
    model = hiro_model()
    names = model.arms["right"].joints
    q0 = np.array([model.home[n] for n in names])
    traj = smooth_move(names, q0, q0 + 0.2, model.joint_limits, rate=7.0)
    times = np.linspace(-0.1, traj.duration + 0.1, 333)
    positions, velocities = sample_dense(traj, times)
    for t, q, v in zip(times, positions, velocities, strict=True):
        q_ref, v_ref = traj.sample(float(t))
        np.testing.assert_allclose(q, q_ref, atol=1e-12)
        np.testing.assert_allclose(v, v_ref, atol=1e-12)


def test_a_single_waypoint_is_sampled_as_itself() -> None:
    traj = JointTrajectory(("a",), np.array([0.0]), np.array([[0.3]]))
    positions, velocities = sample_dense(traj, np.array([0.0, 1.0]))
    np.testing.assert_array_equal(positions, [[0.3], [0.3]])
    np.testing.assert_array_equal(velocities, [[0.0], [0.0]])


def test_step_times_are_whole_steps_and_end_at_the_duration() -> None:
    np.testing.assert_allclose(step_times(1.0, 0.25), [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(step_times(0.9, 0.25), [0.0, 0.25, 0.5, 0.75, 0.9])  # the last step is short
    np.testing.assert_allclose(step_times(0.0, 0.25), [0.0])
    assert len(step_times(1.0 + 1e-12, 0.25)) == 5  # rounding does not add a step
