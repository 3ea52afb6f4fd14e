"""The execution of one arm's trajectories in time: validate, play step by step, stop on cancel, supersede.

:class:`TrajectoryExecutor` is the part of an arm's driver that knows no physics. It owns at most
one *motion*, played on a :class:`~.clock.StepClock` from the step it started at:

- ``execute(trajectory)`` records a ``command`` event and validates the trajectory against the
  measured joints (:func:`.validation.check_trajectory`). A rejected trajectory records a fault
  and a ``failed`` result, and returns a :class:`~.action.TrajectoryAction` that has already
  FAILED with the message; nothing moves. An accepted one ends a running trajectory first
  (CANCELLED, ``superseded by a new trajectory``: no stop in between, the new trajectory starts
  where the arm is) and is played from the current step.
- :meth:`~TrajectoryExecutor.command` gives the setpoint of the current step: the sample at
  ``k = steps - start`` (position, and velocity as feed-forward), and from the trajectory's end on
  its last position with zero velocity.
- The driver judges the action after each step: :meth:`~TrajectoryExecutor.poll` gives the
  running trajectory's step (and updates its progress), then :meth:`~TrajectoryExecutor.succeed`
  or :meth:`~TrajectoryExecutor.fail` end it. A kinematic driver (measured = commanded) calls
  :meth:`~TrajectoryExecutor.succeed_at_end`; the sim compares its measured joints with the
  command and the goal.
- ``cancel()`` on the handle ends it at once as CANCELLED and replaces the trajectory by a
  stopping plan (:func:`.stopping.stopping_plan`) from the measured position and the commanded
  velocity, played like a trajectory without a handle; at its end the arm holds where it stopped.
  A driver whose controller takes whole trajectories (a stub driver's transport) is handed that
  plan at once (``on_stop``), so that it can tell the robot to stop.

After a success, a failure or the end of a stop, there is no motion and
:meth:`~TrajectoryExecutor.command` returns None. A success returns the goal to hold (the last
waypoint, zero velocity), which the driver commands once; after a failure the driver holds where
the arm is; at the end of a stop the arm holds the stop's last setpoint (at rest).

No I/O besides the device log; the clock, the log and the measurement are passed in.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..robot_model import JointLimits
from ..types import ActionStatus, JointTrajectory
from .action import TrajectoryAction
from .clock import StepClock
from .devicelog import DeviceLog
from .sampling import SampledTrajectory
from .stopping import stopping_plan
from .validation import DEFAULT_TOLERANCES, Tolerances, TrajectoryRejection, check_trajectory

__all__ = ["RunningStep", "Setpoint", "TrajectoryExecutor"]

FloatArray = NDArray[np.float64]


class Setpoint(NamedTuple):
    """What the motors are given for one step: positions (J,) rad (m) and feed-forward velocities (J,) rad/s (m/s)."""

    positions: FloatArray
    velocities: FloatArray


@dataclass(frozen=True)
class RunningStep:
    """The running trajectory after a step: ``step`` k steps since it started, and its ``plan``."""

    step: int
    plan: SampledTrajectory

    @property
    def ended(self) -> bool:
        """Whether the trajectory's end has been reached (k >= K: the goal is commanded)."""
        return self.step >= self.plan.last


@dataclass
class _Motion:
    """What the motors follow: ``plan`` from ``start_step``, for ``action`` (None: a stop ramp)."""

    plan: SampledTrajectory
    start_step: int
    action: TrajectoryAction | None


class TrajectoryExecutor:
    """Validates and plays one arm's trajectories on a step clock (see the module docstring).

    Args:
        device: the arm's name, in events and faults.
        joint_names: its joints, in command order.
        limits: their limits, by name (at least ``joint_names``).
        clock: the controller's clock: its step is the sample period of validation and playback.
        log: where commands, results and faults go.
        measure: () -> (J,) the measured joint positions now, in ``joint_names`` order (a
            kinematic model: its last setpoint).
        prismatic: the joints whose units are m rather than rad (for messages).
        tolerances: the validation's start tolerance and limit margins.
        on_stop: called with the stopping plan when a cancel ends the running trajectory (after the
            action is CANCELLED): a controller that is given whole trajectories is told to stop here.
    """

    def __init__(
        self,
        device: str,
        joint_names: Sequence[str],
        limits: Mapping[str, JointLimits],
        clock: StepClock,
        log: DeviceLog,
        measure: Callable[[], FloatArray],
        prismatic: frozenset[str] = frozenset(),
        tolerances: Tolerances = DEFAULT_TOLERANCES,
        on_stop: Callable[[SampledTrajectory], None] | None = None,
    ) -> None:
        self.device = device
        self._names = tuple(joint_names)
        self._limits = limits
        self._clock = clock
        self._log = log
        self._measure = measure
        self._prismatic = prismatic
        self._tolerances = tolerances
        self._zeros = np.zeros(len(self._names))
        self._zeros.setflags(write=False)  # shared: the velocities of every setpoint after a trajectory's end
        self._motion: _Motion | None = None
        self._on_stop = on_stop

    @property
    def busy(self) -> bool:
        """Whether a trajectory (or a stop after a cancel) is being played."""
        return self._motion is not None

    @property
    def running(self) -> TrajectoryAction | None:
        """The action of the trajectory being played, if any (not a stop ramp's)."""
        return self._motion.action if self._motion is not None else None

    def execute(self, trajectory: JointTrajectory) -> TrajectoryAction:
        """Validate ``trajectory`` and play it from the current step; never blocks.

        Returns:
            RUNNING, or already FAILED (with the reason, also recorded as a fault) when the
            trajectory breaks a check. A running trajectory is superseded (CANCELLED).
        """
        self._log.command(self.device, "execute", duration=trajectory.duration, waypoints=len(trajectory.times), joints=list(trajectory.joint_names))
        checked = check_trajectory(trajectory, self._names, self._limits, self._measure(), self._clock.dt, self._prismatic, self._tolerances)
        if isinstance(checked, TrajectoryRejection):
            self._log.fault(self.device, checked.code, checked.message)
            self._log.result(self.device, "execute", ActionStatus.FAILED.value, checked.message)
            return TrajectoryAction.rejected(checked.message)
        running = self.running
        if running is not None and running.status() is ActionStatus.RUNNING:
            self._end(running, ActionStatus.CANCELLED, "superseded by a new trajectory")
        action = TrajectoryAction(self._cancel, checked.trajectory.duration)
        self._motion = _Motion(checked, self._clock.steps, action)
        return action

    # -- each step -----------------------------------------------------------------------------------

    def command(self) -> Setpoint | None:
        """The setpoint of the current step, or None when nothing is played (the motors keep their last target).

        At or after the end of the plan: its last position with zero velocity; a stop ramp then
        ends (the arm holds there).
        """
        motion = self._motion
        if motion is None:
            return None
        k = self._clock.steps - motion.start_step
        plan = motion.plan
        if k >= plan.last:
            if motion.action is None:
                self._motion = None
            return Setpoint(plan.positions[-1], self._zeros)
        return Setpoint(plan.positions[k], plan.velocities[k])

    def poll(self) -> RunningStep | None:
        """After a step: the running trajectory's step and plan (its progress updated), or None (none, or a stop ramp)."""
        motion = self._motion
        if motion is None or motion.action is None:
            return None
        k = self._clock.steps - motion.start_step
        motion.action.set_elapsed(k * self._clock.dt)
        return RunningStep(k, motion.plan)

    def upcoming(self, steps: int) -> FloatArray | None:
        """(n, J) the position setpoints from the current step to ``steps`` steps ahead (clamped to the plan), or None when idle."""
        motion = self._motion
        if motion is None:
            return None
        k = self._clock.steps - motion.start_step
        last = motion.plan.last
        lo, hi = min(max(k, 0), last), min(max(k + steps, 0), last)
        return motion.plan.positions[lo : hi + 1]

    def succeed(self) -> Setpoint | None:
        """End the running trajectory as SUCCEEDED; returns the goal to hold (its last waypoint at rest), None when nothing ran.

        There are no more setpoints after it, so the driver gives its motors the returned hold once:
        a trajectory that succeeds at its last step (the usual case: the joints reach the goal's
        tolerance as the last sample is played) was last commanded the sample before the goal, with
        that sample's feed-forward velocity, and motors that kept it would hold slightly short of the
        goal, pushed by a small velocity target, until the next command.
        """
        motion = self._motion
        if motion is not None and motion.action is not None:
            self._end(motion.action, ActionStatus.SUCCEEDED)
            # Done with the action: holding the goal needs no more checks. Keeping it made every
            # later step measure the joints and report the success again (a result event per step),
            # and could even fail the succeeded action had a load pushed the holding arm off its goal.
            self._motion = None
            return Setpoint(motion.plan.positions[-1], self._zeros)
        return None

    def fail(self, code: str, message: str) -> None:
        """Record fault ``code`` and end the running trajectory as FAILED with ``message``; no more setpoints.

        The driver then holds the arm where it is (the sim commands its measured position).
        """
        motion = self._motion
        if motion is not None and motion.action is not None:
            self._log.fault(self.device, code, message)
            self._end(motion.action, ActionStatus.FAILED, message)
            self._motion = None

    def succeed_at_end(self) -> Setpoint | None:
        """Kinematic tracking (the joints are on their setpoint): update the progress; succeed once the end is reached.

        Returns the goal to hold when it succeeded (as :meth:`succeed`), else None.
        """
        running = self.poll()
        if running is not None and running.ended:
            return self.succeed()
        return None

    # -- internals -----------------------------------------------------------------------------------

    def _end(self, action: TrajectoryAction, status: ActionStatus, reason: str = "") -> None:
        action.finish(status, reason)
        self._log.result(self.device, "execute", status.value, reason)

    def _cancel(self, action: TrajectoryAction) -> None:
        """The handle's ``cancel()``: end ``action`` as CANCELLED and decelerate to a stop within the acceleration limits."""
        motion = self._motion
        self._end(action, ActionStatus.CANCELLED, "cancelled")
        if motion is None or motion.action is not action:
            return
        measured = self._measure()
        k = min(self._clock.steps - motion.start_step, motion.plan.last)
        velocity = motion.plan.velocities[k] if k < motion.plan.last else np.zeros(len(self._names))
        stop = stopping_plan(motion.plan.trajectory.joint_names, measured, velocity, self._limits, self._clock.dt)
        self._motion = _Motion(stop, self._clock.steps, None)
        if self._on_stop is not None:
            self._on_stop(stop)
