"""An arm whose motors are a robot controller behind a transport: the arm of a stub (or real) driver.

:class:`ControlledArm` implements :class:`clutterbt.backends.protocols.Arm` on the kit's
:class:`~.execution.TrajectoryExecutor` and a :class:`JointController`, the robot side of one arm
group, which the driver writes for its robot (hrpsys' sequence player, Kinova's trajectory action):

- ``execute(trajectory)``: the kit validates it completely against the measured joints (timing,
  names, start, position, velocity and acceleration limits along the sampled path). A rejection
  is recorded (fault, result, the command log's refusal) and handled by the driver's
  :class:`~.refusal.RefusalPolicy`: the handle has already FAILED, or in ``stop`` mode
  :class:`~.refusal.CommandRefused` ends the run. An accepted trajectory is handed to the
  controller whole, as the kit sampled it at the controller's period
  (:meth:`JointController.follow`): nothing is half-sent.
- after each advance of the driver's clock, :meth:`ControlledArm.update` compares the measured
  joints with the kit's setpoint for that step (:func:`~.tracking.judge_step`): it succeeds once at
  the goal, fails when the joints lag (``path_tolerance``: blocked) or do not settle, or fails at
  once when the controller reports a fault (servos off). A failed arm is told to hold.
- ``cancel()`` on the handle: the kit ends it as CANCELLED and computes the stopping plan (all joints
  decelerating together within their acceleration limits), which the controller is told at once
  (:meth:`JointController.stop`).

Units: rad, rad/s (m, m/s for prismatic joints), seconds on the driver's clock.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ..robot_model import JointLimits
from ..types import ActionStatus, JointState, JointTrajectory
from .action import TrajectoryAction
from .clock import StepClock
from .devicelog import DeviceLog
from .execution import TrajectoryExecutor
from .refusal import RefusalPolicy
from .sampling import SampledTrajectory
from .stopping import stopping_plan
from .tracking import DEFAULT_TRACKING, TrackingTolerances, judge_step
from .transport import TransportError
from .validation import DEFAULT_TOLERANCES, Tolerances

__all__ = ["ControlledArm", "JointController"]

FloatArray = NDArray[np.float64]


class JointController(Protocol):
    """The robot side of one arm group, in the arm's joint order (a driver's adapter over its transport)."""

    def follow(self, plan: SampledTrajectory, replace: bool) -> None:
        """Send the robot ``plan``: K + 1 samples (positions, velocities) at the driver clock's period, sample 0 where the arm is.

        ``replace``: a motion (or a stop) is being played and this one supersedes it. Raises
        :class:`~.transport.TransportError` when the robot refuses.
        """
        ...

    def stop(self, plan: SampledTrajectory) -> None:
        """Tell the robot to stop along ``plan`` (the kit's stopping plan from the measured position) and hold; raises TransportError."""
        ...

    def measure(self) -> tuple[FloatArray, FloatArray]:
        """The measured positions (J,) rad (m) and velocities (J,) rad/s (m/s), as last read from the robot."""
        ...

    def fault(self) -> tuple[str, str] | None:
        """A fault the robot reports for this group now (code, message), e.g. its servos off; None when there is none."""
        ...


class ControlledArm:
    """One arm group driven through a :class:`JointController` (see the module docstring).

    Args:
        name: the arm's name (the contract's: ``right``, ``arm``...).
        joint_names: its joints, in command order (the shared robot model's names).
        tool_frame: the URDF frame of its tool.
        limits: the joints' limits, by name.
        clock: the driver's clock (its step is the controller's period: validation samples at it).
        log: the driver's device log (commands, results, faults).
        controller: the robot side.
        tool_pose: () -> 4x4 ``T_world_tool`` from the measured joints.
        policy: what a refusal does.
        prismatic: the joints whose unit is m.
        tolerances: the validation's start tolerance and margins.
        tracking: how closely the measured joints must follow.
    """

    def __init__(
        self,
        name: str,
        joint_names: Sequence[str],
        tool_frame: str,
        limits: Mapping[str, JointLimits],
        clock: StepClock,
        log: DeviceLog,
        controller: JointController,
        tool_pose: Callable[[], FloatArray],
        policy: RefusalPolicy,
        prismatic: frozenset[str] = frozenset(),
        tolerances: Tolerances = DEFAULT_TOLERANCES,
        tracking: TrackingTolerances = DEFAULT_TRACKING,
    ) -> None:
        self._name = name
        self._names = tuple(joint_names)
        self._tool_frame = tool_frame
        self._limits = MappingProxyType({n: limits[n] for n in self._names})
        self._clock = clock
        self._log = log
        self._controller = controller
        self._tool_pose = tool_pose
        self._policy = policy
        self._prismatic = prismatic
        self._tracking = tracking
        self._executor = TrajectoryExecutor(name, self._names, self._limits, clock, log, self._measured, prismatic, tolerances, self._on_stop)

    @property
    def name(self) -> str:
        """The arm's name."""
        return self._name

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Its joints, in command order."""
        return self._names

    @property
    def limits(self) -> Mapping[str, JointLimits]:
        """Position, velocity, acceleration and jerk limits by joint."""
        return self._limits

    @property
    def tool_frame(self) -> str:
        """The URDF frame of its tool."""
        return self._tool_frame

    @property
    def busy(self) -> bool:
        """Whether a trajectory (or a stop) is being played."""
        return self._executor.busy

    def state(self) -> JointState:
        """The joints as last read from the robot: positions (J,) and velocities (J,), stamped with the driver's clock."""
        positions, velocities = self._controller.measure()
        return JointState(names=self._names, positions=positions.copy(), velocities=velocities.copy(), stamp=self._clock.now())

    def tool_pose(self) -> FloatArray:
        """4x4 ``T_world_tool`` from the measured joints."""
        return self._tool_pose()

    def execute(self, trajectory: JointTrajectory) -> TrajectoryAction:
        """Validate ``trajectory`` and send it whole (see the module docstring); never blocks.

        Returns:
            RUNNING, or already FAILED with the reason (validation; the robot refusing it).

        Raises:
            CommandRefused: the trajectory breaks a check and the driver's policy is ``stop``.
        """
        self._policy.guard(self._name, "execute")
        replace = self._executor.busy
        action = self._executor.execute(trajectory)
        if action.status() is ActionStatus.FAILED:
            self._policy.refuse(self._name, "execute", action.reason)
            return action
        running = self._executor.poll()
        assert running is not None  # accepted: it is the running motion
        try:
            self._controller.follow(running.plan, replace)
        except TransportError as error:
            self._executor.fail("transport", f"the robot refused the trajectory: {error}")
        return action

    def update(self) -> None:
        """The driver's clock has moved and the robot's state was read: judge the running trajectory (see the module docstring)."""
        self._executor.command()  # the kit's setpoint now; ends a finished stop
        running = self._executor.poll()
        if running is None:
            return
        fault = self._controller.fault()
        if fault is not None:
            self._fail(*fault)
            return
        measured, _ = self._controller.measure()
        verdict = judge_step(running, measured, self._names, self._clock.dt, self._prismatic, self._tracking)
        if verdict.outcome == "succeeded":
            self._executor.succeed()
        elif verdict.outcome == "failed":
            self._fail(verdict.code, verdict.message)

    def _measured(self) -> FloatArray:
        return self._controller.measure()[0].copy()

    def _fail(self, code: str, message: str) -> None:
        """Fail the running trajectory with fault ``code`` and tell the robot to hold where it is."""
        self._executor.fail(code, message)
        hold = stopping_plan(self._names, self._measured(), np.zeros(len(self._names)), self._limits, self._clock.dt)
        self._send_stop(hold)

    def _on_stop(self, plan: SampledTrajectory) -> None:
        """The kit's cancel: tell the robot to stop along ``plan``."""
        self._send_stop(plan)

    def _send_stop(self, plan: SampledTrajectory) -> None:
        try:
            self._controller.stop(plan)
        except TransportError as error:
            self._log.fault(self._name, "transport", f"the robot did not take the stop: {error}")
