"""A simulated arm: the driver kit's validation and playback, on pybullet's motors, checked against the measured joints.

:class:`SimArm` implements :class:`clutterbt.backends.protocols.Arm` over a :class:`~.robot.SimRobot`
and one :class:`~clutterbt.backends.robot_model.ArmGroup`. Everything that is not physics comes
from the driver kit (:mod:`clutterbt.backends.driver`): :meth:`SimArm.execute` validates a
trajectory completely before anything moves (:mod:`clutterbt.backends.driver.validation`: joint
names, the start within ``START_TOLERANCE`` of the measured joints, position limits at the waypoints
and along the path sampled at every physics step, velocity and acceleration limits plus
``VELOCITY_MARGIN`` / ``ACCELERATION_MARGIN`` at the waypoints and by finite differences), and a
:class:`~clutterbt.backends.driver.execution.TrajectoryExecutor` plays it: a rejected trajectory
returns a handle that has already FAILED and records the fault; ``cancel()`` ends the action at
once as CANCELLED and decelerates to a stop within the acceleration limits; a new ``execute()``
supersedes the running trajectory.

What this module adds is physical. At the start of each physics step the motors' targets are the
executor's setpoint (``trajectory.sample(t - t_start)``: position, and velocity as feed-forward).
After the step the measured joints are compared with the command:

- while it runs, a joint further than :data:`PATH_TOLERANCE` from its command (the arm is blocked,
  e.g. by an obstacle) FAILS the action at once (``path_tolerance`` fault) and the arm holds where
  it is;
- after its end, the action SUCCEEDS as soon as every joint is within :data:`TRACKING_TOLERANCE` of
  the final waypoint, or FAILS after :data:`SETTLE_TIMEOUT` with ``did not reach the goal: joint X
  off by Y rad`` (``goal_tolerance`` fault), holding where it is; a succeeded action is final (one
  ``result`` event): the motors are then given the final waypoint at rest (zero velocity) and the
  arm holds it, checking nothing more. (Until this was fixed, a trajectory that succeeded at its
  last step, the usual case, left the motors on the sample before the goal with its small
  feed-forward velocity.)

The rule and its tolerances are the driver kit's (:mod:`clutterbt.backends.driver.tracking`, shared
with the stub drivers), re-exported here. Tracking: unloaded, the measured joints follow the command to ~1e-4 rad (the motors' position
gain, see :mod:`.robot`); :data:`TRACKING_TOLERANCE` bounds it with a wide margin for loads
(a lifted block, a sweep through a pile). Coasting (:mod:`.coast`) puts the joints on their
setpoints without physics, as the kit's kinematic arm does.

Units: rad, rad/s, rad/s^2 (m, m/s, m/s^2 for prismatic joints); times in seconds.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from ..driver.action import TrajectoryAction
from ..driver.clock import StepClock
from ..driver.devicelog import DeviceLog
from ..driver.execution import Setpoint, TrajectoryExecutor
from ..driver.tracking import PATH_TOLERANCE, SETTLE_TIMEOUT, TRACKING_TOLERANCE, judge_step
from ..robot_model import ArmGroup, JointLimits
from ..types import ActionStatus, JointState, JointTrajectory
from .robot import SimRobot

__all__ = ["PATH_TOLERANCE", "SETTLE_TIMEOUT", "TRACKING_TOLERANCE", "SimArm"]

FloatArray = NDArray[np.float64]


class SimArm:
    """One arm group of a :class:`SimRobot` (the :class:`~clutterbt.backends.protocols.Arm` protocol).

    Args:
        robot: the loaded robot.
        group: the group's joints and tool frame.
        clock: the simulation's clock (physics steps).
        log: where faults and events go.
    """

    def __init__(self, robot: SimRobot, group: ArmGroup, clock: StepClock, log: DeviceLog) -> None:
        self._robot = robot
        self._group = group
        self._clock = clock
        self._indices = robot.joint_indices(group.joints)
        self._forces = [robot.effort(n) for n in group.joints]
        self._zeros = np.zeros(len(self._indices))
        self._zeros.setflags(write=False)  # shared: what a joint's excursion is while nothing is played
        self._limits = MappingProxyType({n: robot.model.joint_limits[n] for n in group.joints})
        self._prismatic = frozenset(n for n in group.joints if robot.is_prismatic(n))
        self._executor = TrajectoryExecutor(group.name, group.joints, self._limits, clock, log, self._measured, self._prismatic)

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
        return self._executor.busy

    def state(self) -> JointState:
        """Measured joint positions (rad) and velocities (rad/s) now, stamped with the sim time."""
        return self._robot.joint_state(self._group.joints)

    def tool_pose(self) -> FloatArray:
        """``T_world_tool``: 4x4 pose of the tool frame in the world, from the measured joints."""
        return self._robot.link_pose(self._group.tool_frame)

    def execute(self, trajectory: JointTrajectory) -> TrajectoryAction:
        """Check ``trajectory`` and start following it (see the module docstring); never blocks.

        Returns a :class:`~clutterbt.backends.driver.action.TrajectoryAction`: RUNNING, or already
        FAILED (with the reason, also recorded as a fault) when the trajectory breaks a check. A
        running trajectory is cancelled.
        """
        action = self._executor.execute(trajectory)
        if action.status() is ActionStatus.RUNNING:
            self._robot.set_busy(True)
        return action

    # -- stepping (called by the backend) --------------------------------------------------------

    def pre_step(self) -> None:
        """Before a physics step: give the motors this step's targets."""
        setpoint = self._executor.command()
        if setpoint is not None:
            self._robot.command_indices(self._indices, self._forces, setpoint.positions, setpoint.velocities)

    def post_step(self) -> None:
        """After a physics step: compare the measured joints with the command (the kit's :func:`~clutterbt.backends.driver.tracking.judge_step`); end the action when due."""
        running = self._executor.poll()
        if running is None:
            return
        measured = self._robot.measure_positions(self._indices)
        verdict = judge_step(running, measured, self._group.joints, self._clock.dt, self._prismatic)
        if verdict.outcome == "succeeded":
            self._hold(self._executor.succeed())
        elif verdict.outcome == "failed":
            self._fail(verdict.code, verdict.message, measured)

    # -- coasting (see :mod:`.coast`) -------------------------------------------------------------

    def excursion(self, steps: int) -> FloatArray:
        """(J,) each joint's largest distance from its measured position over the next ``steps`` commands, rad (m)."""
        upcoming = self._executor.upcoming(steps)
        if upcoming is None:
            return self._zeros
        measured = self._robot.measure_positions(self._indices)
        return np.asarray(np.abs(upcoming - measured).max(axis=0), dtype=np.float64)

    def coast(self) -> None:
        """Put the joints where the command is now (the clock has moved on without physics), and end the action when due.

        The arm is then exactly on its command, so the tracking checks of :meth:`post_step` hold by
        construction: what is left is the kinematic rule, ending the action at (or after) the
        trajectory's end.
        """
        setpoint = self._executor.command()
        if setpoint is None:
            return
        self._robot.reset_joints(self._indices, setpoint.positions, setpoint.velocities)
        self._robot.command_indices(self._indices, self._forces, setpoint.positions, setpoint.velocities)
        self._hold(self._executor.succeed_at_end())

    # -- internals -----------------------------------------------------------------------------

    def _measured(self) -> FloatArray:
        """(J,) the measured joint positions (the executor's start check and stop ramp)."""
        positions, _ = self._robot.measure(self._indices)
        return positions

    def _hold(self, goal: Setpoint | None) -> None:
        """After a success: give the motors the goal at rest (``goal``: the last waypoint, zero velocity), since no more setpoints follow."""
        if goal is not None:
            self._robot.command_indices(self._indices, self._forces, goal.positions, goal.velocities)

    def _fail(self, code: str, message: str, measured: FloatArray) -> None:
        """Record fault ``code``, end the action as FAILED with ``message`` and hold the ``measured`` positions (J,)."""
        self._executor.fail(code, message)
        self._robot.command_indices(self._indices, self._forces, measured, np.zeros(len(self._indices)))
