"""A simulated arm: validates timed joint trajectories like a careful driver, then tracks them.

:class:`SimArm` implements :class:`clutterbt.backends.protocols.Arm` over a :class:`~.robot.SimRobot`
and one :class:`~clutterbt.backends.robot_model.ArmGroup`. :meth:`SimArm.execute` checks a
trajectory completely before anything moves (:func:`check_trajectory`):

1. its joint names are the arm's joints (any order);
2. its first waypoint is the measured position, each joint within :data:`START_TOLERANCE`;
3. every waypoint is within the position limits (to :data:`POSITION_EPSILON`), and so is the path
   between them (the trajectory's own cubic Hermite interpolation, sampled at every physics step,
   to :data:`INTERPOLATION_EPSILON`);
4. every waypoint's velocity and acceleration (the trajectory's arrays) is within the joint's limits
   plus :data:`VELOCITY_MARGIN` / :data:`ACCELERATION_MARGIN`;
5. the same limits hold for the velocities and accelerations of the path the motors will actually
   be given: finite differences of its positions sampled at every physics step (so a trajectory
   whose velocity arrays are zeros or inconsistent with its positions is caught too).

A trajectory that fails a check is not started: the handle returned has already FAILED, its
reason names the joint, the waypoint (or the time between two waypoints) and the limit, and the
same message is recorded as a :class:`~clutterbt.backends.types.Fault` (codes ``joint_names``,
``start_mismatch``, ``position_limit``, ``velocity_limit``, ``acceleration_limit``).

A valid trajectory returns a :class:`TrajectoryAction`, tracked by the backend at every physics
step: the motors' targets are ``trajectory.sample(t - t_start)`` (position, and velocity as
feed-forward) at the start of each step. Then:

- while it runs, a joint further than :data:`PATH_TOLERANCE` from its command (the arm is blocked,
  e.g. by an obstacle) FAILS the action at once (``path_tolerance`` fault) and the arm holds where
  it is;
- after its end, the action SUCCEEDS as soon as every joint is within :data:`TRACKING_TOLERANCE` of
  the final waypoint, or FAILS after :data:`SETTLE_TIMEOUT` with ``did not reach the goal: joint X
  off by Y rad`` (``goal_tolerance`` fault), holding where it is; a succeeded action is final (one
  ``result`` event): the arm then holds the final waypoint and checks nothing more;
- ``cancel()`` ends it at once as CANCELLED; the arm then decelerates to a stop within its
  acceleration limits (all joints together, along the direction it was moving: at most
  ``velocity / acceleration`` = 0.5 s for HIRO and MICO2) and holds;
- a new ``execute()`` cancels the running trajectory (reason ``superseded by a new trajectory``).

Tracking: unloaded, the measured joints follow the command to ~1e-4 rad (the motors' position
gain, see :mod:`.robot`); :data:`TRACKING_TOLERANCE` bounds it with a wide margin for loads
(a lifted block, a sweep through a pile).

Units: rad, rad/s, rad/s^2 (m, m/s, m/s^2 for prismatic joints); times in seconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from ..protocols import ActionHandle
from ..robot_model import ArmGroup, JointLimits
from ..types import ActionStatus, JointState, JointTrajectory
from .robot import DeviceLog, SimClock, SimRobot

__all__ = [
    "ACCELERATION_MARGIN",
    "INTERPOLATION_EPSILON",
    "PATH_TOLERANCE",
    "POSITION_EPSILON",
    "SETTLE_TIMEOUT",
    "START_TOLERANCE",
    "TRACKING_TOLERANCE",
    "VELOCITY_MARGIN",
    "SimArm",
    "TrajectoryAction",
    "TrajectoryRejection",
    "check_trajectory",
    "sample_dense",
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

TRACKING_TOLERANCE = 0.01
"""Measured joints are within this of their command while a trajectory runs, and within it of the
final waypoint when it SUCCEEDS, rad (m). (~7 mm at HIRO's tool, 0.7 m from the shoulder.)"""

PATH_TOLERANCE = 0.1
"""A running trajectory FAILS when a joint lags its command by more than this (blocked), rad (m)."""

SETTLE_TIMEOUT = 1.0
"""Seconds after a trajectory's end for the joints to come within :data:`TRACKING_TOLERANCE`."""


# --------------------------------------------------------------------------------------------------
# Pure functions: dense sampling and checks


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


@dataclass(frozen=True)
class TrajectoryRejection:
    """Why a trajectory was refused: a fault ``code`` and a message naming joint, waypoint and limit."""

    code: str
    message: str


@dataclass(frozen=True)
class _Plan:
    """A checked trajectory, columns in the arm's joint order, sampled at every physics step.

    ``positions``/``velocities`` (K + 1, J): the motor targets at ``k * dt`` from the start
    (k = 0..K, the last at the trajectory's end).
    """

    trajectory: JointTrajectory
    positions: FloatArray
    velocities: FloatArray

    @property
    def last(self) -> int:
        return len(self.positions) - 1


def _where(trajectory: JointTrajectory, t: float) -> str:
    """``waypoint i (t=...)`` when ``t`` is a waypoint's time, else ``between waypoints i and i+1``."""
    knots = trajectory.times
    i = int(np.searchsorted(knots, t, side="right")) - 1
    i = min(max(i, 0), len(knots) - 1)
    if math.isclose(knots[i], t, abs_tol=1e-9):
        return f"waypoint {i} (t={t:.3f} s)"
    if i + 1 < len(knots) and math.isclose(knots[i + 1], t, abs_tol=1e-9):
        return f"waypoint {i + 1} (t={t:.3f} s)"
    return f"t={t:.3f} s, between waypoints {i} and {i + 1}"


def check_trajectory(
    trajectory: JointTrajectory,
    joint_names: Sequence[str],
    limits: Mapping[str, JointLimits],
    measured: FloatArray,
    dt: float,
    prismatic: frozenset[str] = frozenset(),
) -> _Plan | TrajectoryRejection:
    """Check ``trajectory`` for an arm (see the module docstring) and sample it for the motors.

    Args:
        trajectory: the command.
        joint_names: the arm's joints, in its order.
        limits: their limits.
        measured: (J,) measured positions, in ``joint_names`` order.
        dt: the physics step, seconds: the path is sampled (and its finite differences taken) at it.
        prismatic: the joints whose units are m rather than rad (for messages).

    Returns:
        The plan (positions and velocities at every step, in ``joint_names`` order), or why not.
    """
    names = tuple(joint_names)
    given = trajectory.joint_names
    if len(set(given)) != len(given) or set(given) != set(names):
        missing, extra = sorted(set(names) - set(given)), sorted(set(given) - set(names))
        return TrajectoryRejection(
            "joint_names", f"the trajectory's joints {list(given)} are not the arm's {list(names)} (missing {missing}, unknown {extra})"
        )
    order = [given.index(n) for n in names]
    ordered = JointTrajectory(
        joint_names=names,
        times=trajectory.times,
        positions=trajectory.positions[:, order],
        velocities=trajectory.velocities[:, order],
        accelerations=trajectory.accelerations[:, order],
    )

    def unit(name: str, power: int = 0) -> str:
        base = "m" if name in prismatic else "rad"
        return base + ("" if power == 0 else "/s" if power == 1 else f"/s^{power}")

    offsets = ordered.positions[0] - measured
    j = int(np.argmax(np.abs(offsets)))
    if abs(offsets[j]) > START_TOLERANCE:
        n = names[j]
        return TrajectoryRejection(
            "start_mismatch",
            f"joint {n}: waypoint 0 is {ordered.positions[0, j]:.4f} {unit(n)} but the joint is at {measured[j]:.4f} {unit(n)} "
            f"(off by {abs(offsets[j]):.4f} {unit(n)}, the start tolerance is {START_TOLERANCE} {unit(n)})",
        )
    lower = np.array([limits[n].lower for n in names])
    upper = np.array([limits[n].upper for n in names])
    vmax = np.array([limits[n].velocity for n in names])
    amax = np.array([limits[n].acceleration for n in names])

    def position_violation(positions: FloatArray, times: FloatArray, epsilon: float) -> TrajectoryRejection | None:
        excess = np.maximum(positions - upper, lower - positions)
        k, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
        if excess[k, j] <= epsilon:
            return None
        n, q = names[j], positions[k, j]
        side, bound = ("upper", upper[j]) if q > upper[j] else ("lower", lower[j])
        return TrajectoryRejection(
            "position_limit",
            f"joint {n}: {_where(ordered, float(times[k]))}: position {q:.4f} {unit(n)} is beyond the {side} limit {bound:.4f} {unit(n)}",
        )

    def rate_violation(
        values: FloatArray, times: FloatArray, limit: FloatArray, margin: float, what: str, power: int, how: str
    ) -> TrajectoryRejection | None:
        ratio = np.abs(values) / limit
        k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        if ratio[k, j] <= 1.0 + margin:
            return None
        n = names[j]
        return TrajectoryRejection(
            f"{what}_limit",
            f"joint {n}: {_where(ordered, float(times[k]))}: {what} {values[k, j]:.4f} {unit(n, power)}{how} exceeds the limit "
            f"{limit[j]:.4f} {unit(n, power)} (+{margin:.0%} margin)",
        )

    rejection = position_violation(ordered.positions, ordered.times, POSITION_EPSILON)
    rejection = rejection or rate_violation(ordered.velocities, ordered.times, vmax, VELOCITY_MARGIN, "velocity", 1, "")
    rejection = rejection or rate_violation(ordered.accelerations, ordered.times, amax, ACCELERATION_MARGIN, "acceleration", 2, "")
    if rejection is not None:
        return rejection

    steps = max(0, math.ceil(ordered.duration / dt - 1e-9))
    times = np.minimum(np.arange(steps + 1, dtype=np.float64) * dt, ordered.duration)
    positions, velocities = sample_dense(ordered, times)
    rejection = position_violation(positions, times, INTERPOLATION_EPSILON)
    if rejection is None and steps >= 1:
        spans = np.diff(times)
        keep = spans > 1e-9
        fd_times, fd_spans = times[1:][keep], spans[keep]
        fd_velocity = np.diff(positions, axis=0)[keep] / fd_spans[:, None]
        rejection = rate_violation(fd_velocity, fd_times, vmax, VELOCITY_MARGIN, "velocity", 1, " (finite differences of the sampled path)")
        if rejection is None and len(fd_velocity) >= 2:
            mid = 0.5 * (fd_spans[1:] + fd_spans[:-1])
            fd_acceleration = np.diff(fd_velocity, axis=0) / mid[:, None]
            rejection = rate_violation(
                fd_acceleration, fd_times[:-1], amax, ACCELERATION_MARGIN, "acceleration", 2, " (finite differences of the sampled path)"
            )
    if rejection is not None:
        return rejection
    return _Plan(ordered, positions, velocities)


# --------------------------------------------------------------------------------------------------
# The action handle


class TrajectoryAction:
    """The handle of one trajectory (:class:`clutterbt.backends.protocols.ActionHandle`).

    The arm advances it at every physics step; ``cancel()`` asks the arm to stop.
    """

    def __init__(self, arm: SimArm | None, duration: float, status: ActionStatus = ActionStatus.RUNNING, reason: str = "") -> None:
        self._arm = arm
        self._duration = duration
        self._status = status
        self._reason = reason
        self._elapsed = 0.0

    @classmethod
    def rejected(cls, reason: str) -> TrajectoryAction:
        """A handle that has already FAILED with ``reason``."""
        return cls(None, 0.0, ActionStatus.FAILED, reason)

    def status(self) -> ActionStatus:
        """Where the action is now."""
        return self._status

    @property
    def reason(self) -> str:
        """Why it ended (empty while running and after a success)."""
        return self._reason

    def cancel(self) -> None:
        """End it now as CANCELLED (the arm then decelerates to a stop and holds); idempotent."""
        if self._status is ActionStatus.RUNNING and self._arm is not None:
            self._arm._cancel(self, "cancelled")

    def progress(self) -> float:
        """Fraction of the trajectory's duration elapsed, 0 to 1 (1 once it SUCCEEDED)."""
        if self._status is ActionStatus.SUCCEEDED:
            return 1.0
        if self._duration <= 0.0:
            return 0.0
        return min(1.0, self._elapsed / self._duration)

    def _set_elapsed(self, elapsed: float) -> None:
        self._elapsed = elapsed

    def _finish(self, status: ActionStatus, reason: str = "") -> None:
        self._status = status
        self._reason = reason

    def __repr__(self) -> str:
        return f"TrajectoryAction({self._status.value}, progress={self.progress():.2f}, reason={self._reason!r})"


@dataclass
class _Motion:
    """What the arm's motors follow: a plan from ``start_step``, with its handle (None: a stop ramp)."""

    plan: _Plan
    start_step: int
    handle: TrajectoryAction | None
    holding: bool = False


# --------------------------------------------------------------------------------------------------
# The arm


class SimArm:
    """One arm group of a :class:`SimRobot` (the :class:`~clutterbt.backends.protocols.Arm` protocol).

    Args:
        robot: the loaded robot.
        group: the group's joints and tool frame.
        clock: the simulation's clock (physics steps).
        log: where faults and events go.
    """

    def __init__(self, robot: SimRobot, group: ArmGroup, clock: SimClock, log: DeviceLog) -> None:
        self._robot = robot
        self._group = group
        self._clock = clock
        self._log = log
        self._indices = robot.joint_indices(group.joints)
        self._forces = [robot.effort(n) for n in group.joints]
        self._zeros = np.zeros(len(self._indices))
        self._zeros.setflags(write=False)  # shared: the hold command's velocities at every step after a trajectory's end
        self._limits = MappingProxyType({n: robot.model.joint_limits[n] for n in group.joints})
        self._prismatic = frozenset(n for n in group.joints if robot.is_prismatic(n))
        self._motion: _Motion | None = None

    @property
    def name(self) -> str:
        """The arm's name (``right``, ``left``, ``waist``, ``head``, ``arm``)."""
        return self._group.name

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Its joints, in command order (base out)."""
        return self._group.joints

    @property
    def limits(self) -> Mapping[str, JointLimits]:
        """Position, velocity, acceleration and jerk limits by joint."""
        return self._limits

    @property
    def tool_frame(self) -> str:
        """The URDF frame of its tool."""
        return self._group.tool_frame

    @property
    def busy(self) -> bool:
        """Whether a trajectory (or a stop after a cancel) is being followed."""
        return self._motion is not None and not self._motion.holding

    def state(self) -> JointState:
        """Measured joint positions (rad) and velocities (rad/s) now, stamped with the sim time."""
        return self._robot.joint_state(self._group.joints)

    def tool_pose(self) -> FloatArray:
        """``T_world_tool``: 4x4 pose of the tool frame in the world, from the measured joints."""
        return self._robot.link_pose(self._group.tool_frame)

    def execute(self, trajectory: JointTrajectory) -> ActionHandle:
        """Check ``trajectory`` and start following it (see the module docstring); never blocks.

        Returns a :class:`TrajectoryAction`: RUNNING, or already FAILED (with the reason, also
        recorded as a fault) when the trajectory breaks a check. A running trajectory is cancelled.
        """
        self._log.command(self.name, "execute", duration=trajectory.duration, waypoints=len(trajectory.times), joints=list(trajectory.joint_names))
        measured, _ = self._robot.measure(self._indices)
        checked = check_trajectory(trajectory, self._group.joints, self._limits, measured, self._clock.dt, self._prismatic)
        if isinstance(checked, TrajectoryRejection):
            self._log.fault(self.name, checked.code, checked.message)
            self._log.result(self.name, "execute", ActionStatus.FAILED.value, checked.message)
            return TrajectoryAction.rejected(checked.message)
        if self._motion is not None and self._motion.handle is not None and self._motion.handle.status() is ActionStatus.RUNNING:
            self._end(self._motion.handle, ActionStatus.CANCELLED, "superseded by a new trajectory")
        handle = TrajectoryAction(self, checked.trajectory.duration)
        self._motion = _Motion(checked, self._clock.steps, handle)
        self._robot.set_busy(True)
        return handle

    # -- stepping (called by the backend) --------------------------------------------------------

    def pre_step(self) -> None:
        """Before a physics step: give the motors this step's targets."""
        motion = self._motion
        if motion is None or motion.holding:
            return
        k = self._clock.steps - motion.start_step
        plan = motion.plan
        if k >= plan.last:
            self._robot.command_indices(self._indices, self._forces, plan.positions[-1], self._zeros)
            motion.holding = motion.handle is None
            return
        self._robot.command_indices(self._indices, self._forces, plan.positions[k], plan.velocities[k])

    def post_step(self) -> None:
        """After a physics step: compare the measured joints with the command; end the action when due."""
        motion = self._motion
        if motion is None or motion.handle is None:
            return
        handle = motion.handle
        k = self._clock.steps - motion.start_step
        plan = motion.plan
        measured = self._robot.measure_positions(self._indices)
        handle._set_elapsed(k * self._clock.dt)
        if k <= plan.last:
            error = np.abs(measured - plan.positions[k])
            j = int(np.argmax(error))
            if error[j] > PATH_TOLERANCE:
                n = self._group.joints[j]
                message = (
                    f"tracking error: joint {n} off its command by {error[j]:.4f} {self._unit(n)} at t={k * self._clock.dt:.3f} s "
                    f"(path tolerance {PATH_TOLERANCE} {self._unit(n)}): blocked?"
                )
                self._fail(handle, "path_tolerance", message, measured)
                return
        if k < plan.last:
            return
        error = np.abs(measured - plan.positions[-1])
        j = int(np.argmax(error))
        if error[j] <= TRACKING_TOLERANCE:
            self._end(handle, ActionStatus.SUCCEEDED)
            # Done with the handle: holding the goal needs no more checks. Keeping the handle made every
            # later step of the tick measure the joints and report the success again (a result event per
            # physics step), and could even turn the succeeded handle into FAILED (goal_tolerance) had a
            # load pushed the holding arm off its goal more than SETTLE_TIMEOUT after the end.
            self._motion = _Motion(plan, motion.start_step, None, holding=True)
            return
        if (k - plan.last) * self._clock.dt >= SETTLE_TIMEOUT:
            n = self._group.joints[j]
            message = (
                f"did not reach the goal: joint {n} off by {error[j]:.4f} {self._unit(n)} {SETTLE_TIMEOUT:.1f} s after the trajectory's end "
                f"(tolerance {TRACKING_TOLERANCE} {self._unit(n)})"
            )
            self._fail(handle, "goal_tolerance", message, measured)

    # -- coasting (see :mod:`.coast`) -------------------------------------------------------------

    def excursion(self, steps: int) -> FloatArray:
        """(J,) each joint's largest distance from its measured position over the next ``steps`` commands, rad (m)."""
        motion = self._motion
        if motion is None or motion.holding:
            return self._zeros
        k = self._clock.steps - motion.start_step
        plan = motion.plan
        lo, hi = min(max(k, 0), plan.last), min(max(k + steps, 0), plan.last)
        measured = self._robot.measure_positions(self._indices)
        return np.asarray(np.abs(plan.positions[lo : hi + 1] - measured).max(axis=0), dtype=np.float64)

    def coast(self) -> None:
        """Put the joints where the command is now (the clock has moved on without physics), and end the action when due.

        The arm is then exactly on its command, so the tracking checks of :meth:`post_step` hold by
        construction; what is left is ending the action at (or after) the trajectory's end.
        """
        motion = self._motion
        if motion is None or motion.holding:
            return
        k = self._clock.steps - motion.start_step
        plan = motion.plan
        ended = k >= plan.last
        positions = plan.positions[min(k, plan.last)]
        velocities = self._zeros if ended else plan.velocities[k]
        self._robot.reset_joints(self._indices, positions, velocities)
        self._robot.command_indices(self._indices, self._forces, positions, velocities)
        handle = motion.handle
        if handle is None:
            motion.holding = ended
            return
        handle._set_elapsed(k * self._clock.dt)
        if ended:
            self._end(handle, ActionStatus.SUCCEEDED)
            self._motion = _Motion(plan, motion.start_step, None, holding=True)

    # -- internals -----------------------------------------------------------------------------

    def _unit(self, name: str) -> str:
        return "m" if name in self._prismatic else "rad"

    def _end(self, handle: TrajectoryAction, status: ActionStatus, reason: str = "") -> None:
        handle._finish(status, reason)
        self._log.result(self.name, "execute", status.value, reason)

    def _fail(self, handle: TrajectoryAction, code: str, message: str, measured: FloatArray) -> None:
        """Record fault ``code``, end ``handle`` as FAILED with ``message`` and hold the ``measured`` positions."""
        self._log.fault(self.name, code, message)
        self._end(handle, ActionStatus.FAILED, message)
        self._hold(measured)

    def _hold(self, positions: FloatArray) -> None:
        """Hold ``positions`` (J,) from now on."""
        self._robot.command_indices(self._indices, self._forces, positions, np.zeros(len(self._indices)))
        self._motion = None

    def _cancel(self, handle: TrajectoryAction, reason: str) -> None:
        """End ``handle`` as CANCELLED and decelerate to a stop within the acceleration limits."""
        motion = self._motion
        if motion is None or motion.handle is not handle:
            self._end(handle, ActionStatus.CANCELLED, reason)
            return
        self._end(handle, ActionStatus.CANCELLED, reason)
        measured, _ = self._robot.measure(self._indices)
        k = min(self._clock.steps - motion.start_step, motion.plan.last)
        velocity = motion.plan.velocities[k] if k < motion.plan.last else np.zeros(len(self._indices))
        self._motion = _Motion(
            _stop_plan(motion.plan.trajectory.joint_names, measured, velocity, self._limits, self._clock.dt), self._clock.steps, None
        )


def _stop_plan(names: tuple[str, ...], position: FloatArray, velocity: FloatArray, limits: Mapping[str, JointLimits], dt: float) -> _Plan:
    """Decelerate from ``velocity`` (J,) at ``position`` (J,) to rest, all joints stopping together.

    The stop takes ``T = max_j |v_j| / a_j`` (the slowest joint at its acceleration limit); each
    joint decelerates uniformly over T, so the arm keeps moving along its current direction.
    """
    amax = np.array([limits[n].acceleration for n in names])
    duration = float(np.max(np.abs(velocity) / amax)) if len(names) else 0.0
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
    return _Plan(trajectory, positions, velocities)
