"""Trajectory validation: everything a careful driver checks before a joint trajectory may move an arm.

:func:`check_trajectory` runs every check, in this order, and stops at the first that fails:

1. timing (:func:`check_timing`): the times are finite, start at 0 and increase strictly; every
   position, velocity and acceleration is finite (:func:`check_finite`);
2. joint names (:func:`check_joint_names`): the trajectory's joints are the arm's joints, each
   once, in any order (the columns are then put in the arm's order);
3. start (:func:`check_start`): the first waypoint is the measured position, each joint within
   :data:`START_TOLERANCE`;
4. waypoints (:func:`check_waypoints`): every waypoint is within the position limits (to
   :data:`POSITION_EPSILON`), and its velocity and acceleration (the trajectory's own arrays) are
   within the joint's limits plus :data:`VELOCITY_MARGIN` / :data:`ACCELERATION_MARGIN`;
5. the path (:func:`check_path`): the positions the motors will actually be given, the
   trajectory's cubic Hermite interpolation sampled at every step of the controller's period
   (:mod:`.sampling`), stay within the position limits (to :data:`INTERPOLATION_EPSILON`), and
   their finite differences stay within the velocity and acceleration limits plus the same margins
   (so a trajectory whose velocity arrays are zeros, or inconsistent with its positions, is caught).

A failed check is a :class:`TrajectoryRejection`: a fault ``code`` (``timing``, ``not_finite``,
``joint_names``, ``start_mismatch``, ``position_limit``, ``velocity_limit``,
``acceleration_limit``) and a message naming the joint, the value, the limit and where: ``waypoint
i (t=... s)``, or ``t=... s, between waypoints i and i+1``. A driver records it as a
:class:`~clutterbt.backends.types.Fault` and fails the action with the message
(:class:`.execution.TrajectoryExecutor` does both).

The margins are not extra speed: the cubic interpolation between waypoints, and finite differences
over one step, do not reproduce a jerk-limited profile exactly. :class:`Tolerances` bundles the
five numbers, for a driver whose controller is stricter or looser than these defaults.

Every function here is pure: no state, no I/O, inputs never modified.
Units: rad, rad/s, rad/s^2 (m, m/s, m/s^2 for prismatic joints); times in seconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..robot_model import JointLimits
from ..types import JointTrajectory
from .sampling import SampledTrajectory, sample_dense, step_times

__all__ = [
    "ACCELERATION_MARGIN",
    "DEFAULT_TOLERANCES",
    "INTERPOLATION_EPSILON",
    "POSITION_EPSILON",
    "START_TOLERANCE",
    "VELOCITY_MARGIN",
    "JointBounds",
    "Tolerances",
    "TrajectoryRejection",
    "check_finite",
    "check_joint_names",
    "check_path",
    "check_start",
    "check_timing",
    "check_trajectory",
    "check_waypoints",
    "describe_time",
]

FloatArray = NDArray[np.float64]

START_TOLERANCE = 0.02
"""Largest difference between a trajectory's first waypoint and the measured position, rad (m)."""

POSITION_EPSILON = 1e-6
"""How far past a position limit a waypoint may lie (rounding), rad (m)."""

INTERPOLATION_EPSILON = 1e-4
"""How far past a position limit the interpolated path between waypoints may swing, rad (m)."""

VELOCITY_MARGIN = 0.05
"""Fraction by which a velocity may exceed its limit (5 %: rounding and interpolation, not extra speed)."""

ACCELERATION_MARGIN = 0.10
"""Fraction by which an acceleration may exceed its limit (10 %: the cubic interpolation between
waypoints, and the finite differences, do not reproduce a jerk-limited profile exactly)."""

_FINITE_DIFFERENCES = " (finite differences of the sampled path)"


@dataclass(frozen=True)
class Tolerances:
    """How much a trajectory may deviate from the measured start and the limits (defaults: the module's constants).

    Attributes:
        start: :data:`START_TOLERANCE`, rad (m).
        position: :data:`POSITION_EPSILON`, rad (m).
        interpolation: :data:`INTERPOLATION_EPSILON`, rad (m).
        velocity_margin: :data:`VELOCITY_MARGIN`, a fraction of the limit.
        acceleration_margin: :data:`ACCELERATION_MARGIN`, a fraction of the limit.
    """

    start: float = START_TOLERANCE
    position: float = POSITION_EPSILON
    interpolation: float = INTERPOLATION_EPSILON
    velocity_margin: float = VELOCITY_MARGIN
    acceleration_margin: float = ACCELERATION_MARGIN


DEFAULT_TOLERANCES = Tolerances()
"""The module's constants as :class:`Tolerances` (the sim's, and the default of every check)."""


@dataclass(frozen=True)
class TrajectoryRejection:
    """Why a trajectory was refused: a fault ``code`` and a message naming joint, waypoint and limit."""

    code: str
    message: str


@dataclass(frozen=True, eq=False)
class JointBounds:
    """An arm's joint limits as arrays in its joint order, and each joint's unit (for messages).

    Attributes:
        names: the J joints, in the arm's order.
        lower, upper: (J,) position limits, rad (m).
        velocity: (J,) velocity limits, rad/s (m/s).
        acceleration: (J,) acceleration limits, rad/s^2 (m/s^2).
        prismatic: the joints whose units are m rather than rad.
    """

    names: tuple[str, ...]
    lower: FloatArray
    upper: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    prismatic: frozenset[str] = frozenset()

    @classmethod
    def of(cls, names: Sequence[str], limits: Mapping[str, JointLimits], prismatic: frozenset[str] = frozenset()) -> JointBounds:
        """The bounds of ``names`` (in that order) from ``limits`` by joint name."""
        return cls(
            names=tuple(names),
            lower=np.array([limits[n].lower for n in names]),
            upper=np.array([limits[n].upper for n in names]),
            velocity=np.array([limits[n].velocity for n in names]),
            acceleration=np.array([limits[n].acceleration for n in names]),
            prismatic=prismatic,
        )

    def unit(self, name: str, power: int = 0) -> str:
        """The unit of joint ``name``'s ``power``-th time derivative: ``rad``, ``rad/s``, ``rad/s^2`` (``m``...)."""
        base = "m" if name in self.prismatic else "rad"
        return base + ("" if power == 0 else "/s" if power == 1 else f"/s^{power}")


def describe_time(trajectory: JointTrajectory, t: float) -> str:
    """``waypoint i (t=... s)`` when ``t`` is a waypoint's time (to 1 ns), else ``t=... s, between waypoints i and i+1``."""
    knots = trajectory.times
    i = int(np.searchsorted(knots, t, side="right")) - 1
    i = min(max(i, 0), len(knots) - 1)
    if math.isclose(knots[i], t, abs_tol=1e-9):
        return f"waypoint {i} (t={t:.3f} s)"
    if i + 1 < len(knots) and math.isclose(knots[i + 1], t, abs_tol=1e-9):
        return f"waypoint {i + 1} (t={t:.3f} s)"
    return f"t={t:.3f} s, between waypoints {i} and {i + 1}"


# --------------------------------------------------------------------------------------------------
# The checks, one per kind of rejection


def check_timing(trajectory: JointTrajectory) -> TrajectoryRejection | None:
    """Times finite, starting at 0, strictly increasing (code ``timing``); None when they are.

    :class:`JointTrajectory` checks this when it is built, but its arrays stay writable (and may be
    the caller's own buffers), so a driver checks again what it is about to play.
    """
    times = trajectory.times
    finite = np.isfinite(times)
    if not finite.all():
        i = int(np.argmin(finite))
        return TrajectoryRejection("timing", f"waypoint {i}: its time {times[i]} s is not finite")
    if times[0] != 0.0:
        return TrajectoryRejection("timing", f"waypoint 0 is at t={times[0]:.3f} s: a trajectory's times start at 0")
    later = np.diff(times) > 0.0
    if not later.all():
        i = int(np.argmin(later)) + 1
        return TrajectoryRejection(
            "timing",
            f"waypoint {i} (t={times[i]:.3f} s) is not after waypoint {i - 1} (t={times[i - 1]:.3f} s): a trajectory's times increase strictly",
        )
    return None


def check_finite(trajectory: JointTrajectory) -> TrajectoryRejection | None:
    """Every position, velocity and acceleration finite (code ``not_finite``); None when they are."""
    for what, values in (("position", trajectory.positions), ("velocity", trajectory.velocities), ("acceleration", trajectory.accelerations)):
        bad = ~np.isfinite(values)
        if bad.any():
            k, j = (int(v) for v in np.argwhere(bad)[0])
            return TrajectoryRejection(
                "not_finite",
                f"joint {trajectory.joint_names[j]}: {describe_time(trajectory, float(trajectory.times[k]))}: {what} {values[k, j]} is not finite",
            )
    return None


def check_joint_names(trajectory: JointTrajectory, joint_names: Sequence[str]) -> JointTrajectory | TrajectoryRejection:
    """``trajectory`` with its columns in the order of ``joint_names`` (the arm's), or why not (code ``joint_names``)."""
    names = tuple(joint_names)
    given = trajectory.joint_names
    if len(set(given)) != len(given) or set(given) != set(names):
        missing, extra = sorted(set(names) - set(given)), sorted(set(given) - set(names))
        return TrajectoryRejection(
            "joint_names", f"the trajectory's joints {list(given)} are not the arm's {list(names)} (missing {missing}, unknown {extra})"
        )
    order = [given.index(n) for n in names]
    return JointTrajectory(
        joint_names=names,
        times=trajectory.times,
        positions=trajectory.positions[:, order],
        velocities=trajectory.velocities[:, order],
        accelerations=trajectory.accelerations[:, order],
    )


def check_start(
    trajectory: JointTrajectory, measured: FloatArray, bounds: JointBounds, tolerance: float = START_TOLERANCE
) -> TrajectoryRejection | None:
    """The first waypoint within ``tolerance`` of the ``measured`` (J,) positions (code ``start_mismatch``).

    ``trajectory`` and ``measured`` are in the order of ``bounds.names``; the message names the
    joint furthest off.
    """
    offsets = trajectory.positions[0] - measured
    j = int(np.argmax(np.abs(offsets)))
    if abs(offsets[j]) <= tolerance:
        return None
    n, unit = bounds.names[j], bounds.unit(bounds.names[j])
    return TrajectoryRejection(
        "start_mismatch",
        f"joint {n}: waypoint 0 is {trajectory.positions[0, j]:.4f} {unit} but the joint is at {measured[j]:.4f} {unit} "
        f"(off by {abs(offsets[j]):.4f} {unit}, the start tolerance is {tolerance} {unit})",
    )


def check_waypoints(trajectory: JointTrajectory, bounds: JointBounds, tolerances: Tolerances = DEFAULT_TOLERANCES) -> TrajectoryRejection | None:
    """Every waypoint's position, then velocity, then acceleration (the trajectory's arrays) within the limits.

    Codes ``position_limit`` (beyond a limit by more than ``tolerances.position``),
    ``velocity_limit`` and ``acceleration_limit`` (beyond it by more than the margin); the message
    names the worst joint and waypoint. ``trajectory`` is in the order of ``bounds.names``.
    """
    return (
        _position_violation(bounds, trajectory, trajectory.positions, trajectory.times, tolerances.position)
        or _rate_violation(bounds, trajectory, trajectory.velocities, trajectory.times, 1, tolerances.velocity_margin)
        or _rate_violation(bounds, trajectory, trajectory.accelerations, trajectory.times, 2, tolerances.acceleration_margin)
    )


def check_path(
    trajectory: JointTrajectory, times: FloatArray, positions: FloatArray, bounds: JointBounds, tolerances: Tolerances = DEFAULT_TOLERANCES
) -> TrajectoryRejection | None:
    """The sampled path within the limits: its positions, then the velocities and accelerations of its finite differences.

    Args:
        trajectory: the trajectory the samples come from (for the waypoints named in messages), in
            the order of ``bounds.names``.
        times: (K + 1,) the sample times, s (:func:`.sampling.step_times`).
        positions: (K + 1, J) the samples (:func:`.sampling.sample_dense`).
        bounds: the limits.
        tolerances: ``interpolation`` for the positions, the margins for the rates.

    Returns:
        None, or a rejection (``position_limit``, ``velocity_limit``, ``acceleration_limit``); a
        rate's message says it comes from finite differences.
    """
    rejection = _position_violation(bounds, trajectory, positions, times, tolerances.interpolation)
    if rejection is not None or len(times) < 2:
        return rejection
    spans = np.diff(times)
    keep = spans > 1e-9  # the last step is shorter when the duration is not a whole number of steps, down to nothing
    if not keep.any():
        return None
    fd_times, fd_spans = times[1:][keep], spans[keep]
    fd_velocity = np.diff(positions, axis=0)[keep] / fd_spans[:, None]
    rejection = _rate_violation(bounds, trajectory, fd_velocity, fd_times, 1, tolerances.velocity_margin, _FINITE_DIFFERENCES)
    if rejection is not None or len(fd_velocity) < 2:
        return rejection
    mid = 0.5 * (fd_spans[1:] + fd_spans[:-1])
    fd_acceleration = np.diff(fd_velocity, axis=0) / mid[:, None]
    return _rate_violation(bounds, trajectory, fd_acceleration, fd_times[:-1], 2, tolerances.acceleration_margin, _FINITE_DIFFERENCES)


def check_trajectory(
    trajectory: JointTrajectory,
    joint_names: Sequence[str],
    limits: Mapping[str, JointLimits],
    measured: FloatArray,
    dt: float,
    prismatic: frozenset[str] = frozenset(),
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> SampledTrajectory | TrajectoryRejection:
    """Run every check (see the module docstring) and sample ``trajectory`` for the motors.

    Args:
        trajectory: the command.
        joint_names: the arm's joints, in its order.
        limits: their limits, by name.
        measured: (J,) measured positions, in ``joint_names`` order.
        dt: the controller's period, seconds: the path is sampled (and its finite differences
            taken) at it.
        prismatic: the joints whose units are m rather than rad (for messages).
        tolerances: how far the start and the limits may be exceeded.

    Returns:
        The trajectory sampled at every step (positions and velocities, in ``joint_names``
        order), or the first check that failed.

    Raises:
        ValueError: ``dt`` is not positive (the driver's mistake, not the trajectory's).
    """
    if not dt > 0.0:
        raise ValueError(f"the sample period must be positive, got {dt}")
    rejection = check_timing(trajectory) or check_finite(trajectory)
    if rejection is not None:
        return rejection
    ordered = check_joint_names(trajectory, joint_names)
    if isinstance(ordered, TrajectoryRejection):
        return ordered
    bounds = JointBounds.of(ordered.joint_names, limits, prismatic)
    rejection = check_start(ordered, measured, bounds, tolerances.start) or check_waypoints(ordered, bounds, tolerances)
    if rejection is not None:
        return rejection
    times = step_times(ordered.duration, dt)
    positions, velocities = sample_dense(ordered, times)
    rejection = check_path(ordered, times, positions, bounds, tolerances)
    if rejection is not None:
        return rejection
    return SampledTrajectory(ordered, positions, velocities)


# --------------------------------------------------------------------------------------------------
# Internals


def _position_violation(
    bounds: JointBounds, trajectory: JointTrajectory, positions: FloatArray, times: FloatArray, epsilon: float
) -> TrajectoryRejection | None:
    """The worst of ``positions`` (K, J) at ``times`` (K,) beyond a limit by more than ``epsilon``, or None."""
    lower, upper = bounds.lower, bounds.upper
    excess = np.maximum(positions - upper, lower - positions)
    k, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
    if excess[k, j] <= epsilon:
        return None
    n, q = bounds.names[j], positions[k, j]
    side, bound = ("upper", upper[j]) if q > upper[j] else ("lower", lower[j])
    return TrajectoryRejection(
        "position_limit",
        f"joint {n}: {describe_time(trajectory, float(times[k]))}: position {q:.4f} {bounds.unit(n)} is beyond the {side} limit {bound:.4f} {bounds.unit(n)}",
    )


def _rate_violation(
    bounds: JointBounds, trajectory: JointTrajectory, values: FloatArray, times: FloatArray, power: int, margin: float, how: str = ""
) -> TrajectoryRejection | None:
    """The worst of ``values`` (K, J) at ``times`` (K,), velocities (``power`` 1) or accelerations (2), beyond limit x (1 + margin)."""
    what, limit = ("velocity", bounds.velocity) if power == 1 else ("acceleration", bounds.acceleration)
    ratio = np.abs(values) / limit
    k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    if ratio[k, j] <= 1.0 + margin:
        return None
    n = bounds.names[j]
    return TrajectoryRejection(
        f"{what}_limit",
        f"joint {n}: {describe_time(trajectory, float(times[k]))}: {what} {values[k, j]:.4f} {bounds.unit(n, power)}{how} exceeds the limit "
        f"{limit[j]:.4f} {bounds.unit(n, power)} (+{margin:.0%} margin)",
    )
