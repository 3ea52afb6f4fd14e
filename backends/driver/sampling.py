"""Dense sampling of a joint trajectory at a controller's period: what the motors are given, step by step.

A driver gives its motors one setpoint per step of its period ``dt``: the trajectory's cubic
Hermite interpolation (:meth:`clutterbt.backends.types.JointTrajectory.sample`) at ``k * dt``,
k = 0..K, the last sample at the trajectory's end. Validation (:mod:`.validation`) checks these
samples, not only the waypoints, because they are what the joints will actually follow.

Units: rad, rad/s (m, m/s for prismatic joints); times in seconds from the trajectory's start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..types import JointTrajectory

__all__ = ["SampledTrajectory", "sample_dense", "step_times"]

FloatArray = NDArray[np.float64]


def sample_dense(trajectory: JointTrajectory, times: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Positions and velocities (K, J) of ``trajectory`` at ``times`` (K,) seconds.

    The same cubic Hermite interpolation as :meth:`JointTrajectory.sample` (times clamped to the
    trajectory), vectorised.
    """
    t = np.asarray(times, dtype=np.float64)
    knots = trajectory.times
    n = len(knots)
    if n == 1:
        k = len(t)
        return np.repeat(trajectory.positions[:1], k, axis=0), np.repeat(trajectory.velocities[:1], k, axis=0)
    t = np.clip(t, 0.0, trajectory.duration)
    i = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, n - 2)
    t0, t1 = knots[i], knots[i + 1]
    h = (t1 - t0)[:, None]
    s = ((t - t0) / (t1 - t0))[:, None]
    p0, p1 = trajectory.positions[i], trajectory.positions[i + 1]
    m0, m1 = trajectory.velocities[i] * h, trajectory.velocities[i + 1] * h
    s2, s3 = s * s, s * s * s
    position = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1
    velocity = ((6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * m1) / h
    return position, velocity


def step_times(duration: float, dt: float) -> FloatArray:
    """(K + 1,) the step times ``k * dt`` for k = 0..K, K = ceil(duration / dt), the last clamped to ``duration``, s.

    A duration within 1e-9 steps of a whole number of steps takes that number (no extra step for
    rounding); a duration of 0 gives the one time 0.
    """
    steps = max(0, math.ceil(duration / dt - 1e-9))
    return np.minimum(np.arange(steps + 1, dtype=np.float64) * dt, duration)


@dataclass(frozen=True)
class SampledTrajectory:
    """A trajectory in an arm's joint order, sampled at every step of its controller.

    Attributes:
        trajectory: the trajectory, columns in the arm's joint order.
        positions: (K + 1, J) the setpoints at ``k * dt`` from the start (k = 0..K, the last at the
            trajectory's end), rad (m).
        velocities: (K + 1, J) their velocities (the motors' feed-forward), rad/s (m/s).
    """

    trajectory: JointTrajectory
    positions: FloatArray
    velocities: FloatArray

    @property
    def last(self) -> int:
        """K: the index of the last sample (the step at which the trajectory ends)."""
        return len(self.positions) - 1
