"""Time a joint-space polyline with Ruckig: jerk-limited, on the path, at rest at every via.

A planned path (N, J) is a polyline whose segments were checked for collisions; the timed motion
must not leave it. Ruckig's community edition cannot take intermediate waypoints offline (they need
its cloud API), so the segments are timed one by one and chained:

- Along each segment p_k -> p_k+1 (length L, unit direction d), the path parameter s goes from 0 to
  L, rest to rest, by a 1-DOF time-optimal Ruckig profile; joint j is q_j = p_k,j + d_j s. The
  s-limits are the tightest of every joint's limits divided by its share of the motion:
  ``v_s = min_j v_j / |d_j|`` (and likewise acceleration and jerk), so every joint stays within its
  limits and the slowest joint sets the pace.
- **The choice: the arm comes to rest at every via.** That keeps the motion exactly on the
  collision-checked polyline; a non-zero velocity through a via would blend the corner, i.e. leave
  the checked segments, and need its own collision check. The price is a stop per via — which is
  why :func:`~clutterbt.skills.core.planning.motion.plan_joint_path` simplifies its paths to few vias.

Exactness: a jerk-limited profile is piecewise cubic in time (constant jerk within each of its 7
phases), and :meth:`JointTrajectory.sample` interpolates cubic Hermite on position and velocity
between waypoints, which reproduces a cubic exactly. So the trajectory's waypoints are the profile's
phase boundaries (position, velocity and acceleration there, from Ruckig's ``Profile.p/v/a``), and
sampling it anywhere gives Ruckig's profile to rounding — no dense resampling, no interpolation
error, and a handful of waypoints per segment. Phases shorter than :data:`MIN_PHASE_S` (Ruckig
reports zero-length phases) are dropped; the error that makes is below a nanometre.

Units: rad, rad/s, rad/s^2, rad/s^3 (m... for prismatic joints); seconds.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Mapping, Sequence

import numpy as np
from clutterbt.backends.robot_model import JointLimits, RobotModel
from clutterbt.backends.types import JointTrajectory
from clutterbt.skills.core.planning.commands import ArmMotion
from numpy.typing import NDArray

__all__ = ["DUPLICATE_TOLERANCE", "MIN_PHASE_S", "benchmark_timing", "reverse_trajectory", "time_path", "timed_motion"]

FloatArray = NDArray[np.float64]

#: Consecutive waypoints closer than this (rad, every joint) are one waypoint.
DUPLICATE_TOLERANCE = 1e-9
#: Profile phases shorter than this (s) get no waypoint of their own (times must increase strictly).
MIN_PHASE_S = 1e-9


def time_path(
    path: FloatArray,
    joint_names: Sequence[str],
    limits: Mapping[str, JointLimits],
    *,
    velocity_scale: float = 1.0,
    acceleration_scale: float = 1.0,
) -> JointTrajectory:
    """Time a joint-space polyline, starting and ending at rest and stopping at every via.

    Args:
        path: (N, J) waypoints, rad (m for prismatic joints), columns in ``joint_names`` order;
            N >= 1. Consecutive duplicates (within :data:`DUPLICATE_TOLERANCE`) are merged. The
            positions are not checked against the position limits (the arm's driver does that).
        joint_names: the J joints.
        limits: limits by joint name (at least those of ``joint_names``); velocity, acceleration
            and jerk are used.
        velocity_scale: fraction (0, 1] of every joint's velocity limit to use.
        acceleration_scale: fraction (0, 1] of every joint's acceleration limit to use; the jerk
            limit is scaled by it too, so a slower profile keeps the same jerk-ramp durations.

    Returns:
        The trajectory: times from 0 s, positions/velocities/accelerations at every profile phase
        boundary of every segment, velocity and acceleration zero at the start, the vias and the end.
        A path with a single distinct waypoint gives a one-sample (zero-duration) trajectory.

    Raises:
        ValueError: ``path`` not (N, J) with N >= 1, non-finite, a joint without limits, a
            non-positive limit, or a scale outside (0, 1].
        RuntimeError: Ruckig refused a segment (should not happen for valid limits).
    """
    names = tuple(joint_names)
    points = np.asarray(path, dtype=np.float64)
    if points.ndim != 2 or points.shape[0] < 1 or points.shape[1] != len(names):
        raise ValueError(f"path must be (N, {len(names)}) with N >= 1 for joints {list(names)}, got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        rows = sorted({int(k) for k in np.argwhere(~np.isfinite(points))[:, 0]})
        raise ValueError(f"path must be finite; waypoints {rows} are not")
    for scale_name, scale in (("velocity_scale", velocity_scale), ("acceleration_scale", acceleration_scale)):
        if not 0.0 < scale <= 1.0:
            raise ValueError(f"{scale_name} must be in (0, 1], got {scale}")
    missing = [n for n in names if n not in limits]
    if missing:
        raise ValueError(f"no limits for joints {missing}")
    vmax = np.array([limits[n].velocity for n in names]) * velocity_scale
    amax = np.array([limits[n].acceleration for n in names]) * acceleration_scale
    jmax = np.array([limits[n].jerk for n in names]) * acceleration_scale
    for what, values in (("velocity", vmax), ("acceleration", amax), ("jerk", jmax)):
        if not np.all(np.isfinite(values) & (values > 0.0)):
            bad = [n for n, v in zip(names, values, strict=True) if not (np.isfinite(v) and v > 0.0)]
            raise ValueError(f"{what} limits must be finite and > 0; joints {bad} are not")

    # Merge consecutive duplicates: a zero-length segment has no direction and takes no time.
    keep = [0]
    for k in range(1, len(points)):
        if np.max(np.abs(points[k] - points[keep[-1]])) > DUPLICATE_TOLERANCE:
            keep.append(k)
    vias = points[keep]
    if len(vias) == 1:
        return JointTrajectory(joint_names=names, times=np.zeros(1), positions=vias.copy())

    from ruckig import InputParameter, Result, Ruckig, Trajectory  # noqa: PLC0415 - imported where used (DESIGN conventions)

    # Everything per segment that numpy can do at once, so the loop below only talks to Ruckig.
    deltas = np.diff(vias, axis=0)  # (K, J)
    lengths = np.linalg.norm(deltas, axis=1)  # (K,)
    directions = deltas / lengths[:, None]  # (K, J) unit vectors
    with np.errstate(divide="ignore"):
        inverse_share = 1.0 / np.abs(directions)  # inf for a joint that does not move: it bounds nothing
    # The tightest joint bounds the path parameter's rate: v_s = min_j v_j / |d_j|, etc.
    s_velocity = np.min(vmax * inverse_share, axis=1)
    s_acceleration = np.min(amax * inverse_share, axis=1)
    s_jerk = np.min(jmax * inverse_share, axis=1)

    otg, query, profile_out = Ruckig(1), InputParameter(1), Trajectory(1)
    # Rest to rest: Ruckig's current/target velocities and accelerations default to zero.
    query.current_position = [0.0]
    # One row per waypoint: (time, segment, s, ds/dt, d2s/dt2); a via is written as the end of the
    # segment that arrives there (s = L, at rest), and the start as segment 0 at s = 0.
    times, segments, s_rows, v_rows, a_rows = [0.0], [0], [0.0], [0.0], [0.0]
    t_segment = 0.0
    for k in range(len(deltas)):
        length = float(lengths[k])
        query.target_position = [length]
        query.max_velocity = [float(s_velocity[k])]
        query.max_acceleration = [float(s_acceleration[k])]
        query.max_jerk = [float(s_jerk[k])]
        result = otg.calculate(query, profile_out)
        if result not in (Result.Working, Result.Finished):
            raise RuntimeError(f"Ruckig could not time segment {k} (length {length:.6g}): {result}")
        profile = profile_out.profiles[0][0]
        phase_times, s, sv, sa = profile.t, profile.p, profile.v, profile.a
        duration = profile_out.duration
        elapsed = 0.0
        for i in range(len(phase_times) - 1):  # the last boundary is the segment's end, written below
            elapsed += phase_times[i]
            if times[-1] + MIN_PHASE_S < t_segment + elapsed < t_segment + duration - MIN_PHASE_S:
                times.append(t_segment + elapsed)
                segments.append(k)
                s_rows.append(s[i + 1])
                v_rows.append(sv[i + 1])
                a_rows.append(sa[i + 1])
        t_segment += duration
        # The via itself, exactly and at rest (Ruckig ends within rounding of L with v = a = 0).
        times.append(t_segment)
        segments.append(k)
        s_rows.append(length)
        v_rows.append(0.0)
        a_rows.append(0.0)

    index = np.array(segments)
    direction = directions[index]
    positions = vias[index] + direction * np.array(s_rows)[:, None]
    # Vias exactly (not start + d * L, which rounds): the rows that end a segment.
    ends = np.flatnonzero(np.diff(index, append=-1) != 0)
    positions[ends] = vias[index[ends] + 1]
    return JointTrajectory(
        joint_names=names,
        times=np.array(times),
        positions=positions,
        velocities=direction * np.array(v_rows)[:, None],
        accelerations=direction * np.array(a_rows)[:, None],
    )


def benchmark_timing(runs: int = 200, *, waypoints: int = 10, seed: int = 0) -> float:
    """Median wall time (ms) of :func:`time_path` on a random ``waypoints``-waypoint 6-DOF path.

    The path is drawn (seeded) within the HIRO right arm's joint limits, and timed with them.
    For benchmarks and reports; the tests do not assert on machine speed.
    """
    from clutterbt.backends.robot_model import hiro_model  # noqa: PLC0415 - only the benchmark needs a robot

    model = hiro_model()
    names = model.arms["right"].joints
    limits = model.joint_limits
    lower = np.array([limits[n].lower for n in names])
    upper = np.array([limits[n].upper for n in names])
    path = np.random.default_rng(seed).uniform(lower, upper, size=(waypoints, len(names)))
    time_path(path, names, limits)  # warm up: the first call imports ruckig
    samples = []
    for _ in range(runs):
        began = time.perf_counter()
        time_path(path, names, limits)
        samples.append((time.perf_counter() - began) * 1e3)
    return float(statistics.median(samples))


def timed_motion(model: RobotModel, arm: str, path: NDArray[np.float64], label: str = "", scale: float = 1.0) -> ArmMotion:
    """An :class:`~.commands.ArmMotion` of ``arm``: ``path`` (N, J) rad timed by :func:`time_path` with the model's limits.

    ``scale`` scales velocity and acceleration (and so jerk) together: below 1 for gentle motions.
    """
    rows = np.asarray(path, dtype=np.float64)
    trajectory = time_path(rows, model.arms[arm].joints, model.joint_limits, velocity_scale=scale, acceleration_scale=scale)
    return ArmMotion(arm=arm, trajectory=trajectory, path=rows, label=label)


def reverse_trajectory(trajectory: JointTrajectory) -> JointTrajectory:
    """The same motion played backwards: from ``trajectory``'s end to its start, in the same time.

    Under t -> T - t positions are read in reverse, velocities change sign and accelerations keep
    theirs (the second derivative of q(T - t)), so every joint stays within the limits the
    original was timed for, and the path is the one already checked for collisions.
    """
    total = float(trajectory.times[-1])
    return JointTrajectory(
        joint_names=trajectory.joint_names,
        times=(total - trajectory.times[::-1]).copy(),
        positions=trajectory.positions[::-1].copy(),
        velocities=-trajectory.velocities[::-1],
        accelerations=trajectory.accelerations[::-1].copy(),
    )
