"""The stopping plan: how an arm comes to rest when its trajectory is cancelled.

A cancelled arm must neither stop dead (an infinite deceleration) nor wander off its path: every
joint decelerates uniformly from the velocity it was commanded at the moment of the cancel, all
joints together, so the arm keeps moving along its current direction and stops in the time the
slowest joint needs at its acceleration limit. With the robots' limits that is at most
``velocity / acceleration`` = 0.5 s (HIRO and MICO2).

Pure function; units rad, rad/s, rad/s^2 (m... for prismatic joints), seconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from ..robot_model import JointLimits
from ..types import JointTrajectory
from .sampling import SampledTrajectory

__all__ = ["stopping_plan"]

FloatArray = NDArray[np.float64]


def stopping_plan(
    names: tuple[str, ...], position: FloatArray, velocity: FloatArray, limits: Mapping[str, JointLimits], dt: float
) -> SampledTrajectory:
    """Decelerate from ``velocity`` (J,) at ``position`` (J,) to rest, all joints stopping together, sampled every ``dt``.

    The stop takes ``T = max_j |v_j| / a_j`` (the slowest joint at its acceleration limit ``a_j``);
    each joint decelerates uniformly over T, so none exceeds its limit and the arm keeps moving
    along its current direction. Samples at ``k * dt`` for k = 0..ceil(T / dt) (at least one step),
    the last at T, where every velocity is zero; at rest already (``velocity`` zero), it holds
    ``position``. The returned ``trajectory`` is the single waypoint ``position``.
    """
    amax = np.array([limits[n].acceleration for n in names])
    duration = float(np.max(np.abs(velocity) / amax)) if len(names) else 0.0
    # not sampling.step_times: this grid has always had at least one step and no rounding allowance,
    # and changing it would move every cancelled arm by a step
    steps = max(1, math.ceil(duration / dt))
    t = np.minimum(np.arange(steps + 1, dtype=np.float64) * dt, duration)[:, None]
    if duration <= 0.0:
        positions = np.repeat(position[None, :], steps + 1, axis=0)
        velocities = np.zeros_like(positions)
    else:
        deceleration = velocity / duration
        positions = position + velocity * t - 0.5 * deceleration * t * t
        velocities = velocity - deceleration * t
    trajectory = JointTrajectory(joint_names=names, times=np.array([0.0]), positions=position[None, :])
    return SampledTrajectory(trajectory, positions, velocities)
