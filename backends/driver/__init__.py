"""The driver kit: what every backend shares that is not the simulator.

A backend's arm has two halves. The physical half is the backend's own: motors, encoders, and
whatever it measures against (the sim's tracking and goal tolerances). The other half is the
same for every backend, and lives here:

- :mod:`.validation`: the pure checks a trajectory must pass before anything moves (timing,
  joint names, start, position/velocity/acceleration limits at the waypoints and along the
  densely sampled path), and the :class:`~.validation.TrajectoryRejection` that names the joint,
  the value, the limit and where;
- :mod:`.sampling`: the trajectory sampled at every step of the controller's period;
- :mod:`.execution`: :class:`~.execution.TrajectoryExecutor`, one arm's trajectories in time:
  setpoint per step, progress, cancel with a stopping plan (:mod:`.stopping`), superseding;
- :mod:`.action`: the :class:`~clutterbt.backends.protocols.ActionHandle` implementations;
- :mod:`.kinematic`: :class:`~.kinematic.KinematicArm`, an arm whose joints follow their setpoint
  exactly: a stub driver's fake controller;
- :mod:`.devicelog`: :class:`~.devicelog.DeviceLog`, the commands, results and faults of a
  backend's devices; :mod:`.clock`: :class:`~.clock.StepClock`, a count of fixed steps.

No module here imports pybullet or any other heavy library: numpy only.
"""

from __future__ import annotations

from .action import Action, TrajectoryAction
from .clock import StepClock
from .devicelog import DeviceLog
from .execution import RunningStep, Setpoint, TrajectoryExecutor
from .kinematic import KinematicArm
from .sampling import SampledTrajectory, sample_dense, step_times
from .stopping import stopping_plan
from .validation import (
    ACCELERATION_MARGIN,
    DEFAULT_TOLERANCES,
    INTERPOLATION_EPSILON,
    POSITION_EPSILON,
    START_TOLERANCE,
    VELOCITY_MARGIN,
    JointBounds,
    Tolerances,
    TrajectoryRejection,
    check_trajectory,
)

__all__ = [
    "ACCELERATION_MARGIN",
    "DEFAULT_TOLERANCES",
    "INTERPOLATION_EPSILON",
    "POSITION_EPSILON",
    "START_TOLERANCE",
    "VELOCITY_MARGIN",
    "Action",
    "DeviceLog",
    "JointBounds",
    "KinematicArm",
    "RunningStep",
    "SampledTrajectory",
    "Setpoint",
    "StepClock",
    "Tolerances",
    "TrajectoryAction",
    "TrajectoryExecutor",
    "TrajectoryRejection",
    "check_trajectory",
    "sample_dense",
    "step_times",
    "stopping_plan",
]
