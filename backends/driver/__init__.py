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
  backend's devices; :mod:`.clock`: :class:`~.clock.StepClock`, a count of fixed steps;
- :mod:`.tracking`: :func:`~.tracking.judge_step`, the measured joints against the setpoint: on the
  path, at the goal, or failed (the sim's arms and the stub drivers' judge the same way).

What the stub drivers (``backends/hiro``, ``backends/mico2``) stand on besides:

- :mod:`.transport`: the seam where a driver hands its robot's own calls to a transport
  (:class:`~.transport.Transport`, :class:`~.transport.TransportError`);
- :mod:`.controlled`: :class:`~.controlled.ControlledArm`, an arm whose motors are a robot
  controller behind the transport (:class:`~.controlled.JointController`);
- :mod:`.fake`: the parts of a fake controller (joint groups on the kinematic arm, a suction
  pressure model, a finger model, injectable faults);
- :mod:`.recorded`: :class:`~.recorded.RecordedCamera`, recorded RGB-D frames instead of a Kinect;
- :mod:`.commandlog`: :class:`~.commandlog.CommandLog`, every command the robot is told
  (``commands.jsonl``); :mod:`.refusal`: what a refused command does (fail it, or stop the run);
  :mod:`.tools`: the robot's tools and the check a tool command passes;
- :mod:`.stub`: :class:`~.stub.StubDriver`, the base of a stub driver (clock, logs, sink, tools);
  :mod:`.options`: reading a backend's options; :mod:`.report`: the report's "Robot commands"
  section (a ``clutterbt.report`` contributor: the only module here that imports the executive,
  and only its report plugin interface; not imported by this package).

No module here imports pybullet or any other heavy library: numpy (and OpenCV, to read and write
recorded frames, when they are read).
"""

from __future__ import annotations

from .action import Action, TrajectoryAction
from .clock import StepClock
from .commandlog import COMMANDS_FILE, CommandLog, CommandRecord, read_command_log
from .controlled import ControlledArm, JointController
from .devicelog import DeviceLog
from .execution import RunningStep, Setpoint, TrajectoryExecutor
from .fake import FAULT_KINDS, FakeFault, FakeJointGroup, FingerModel, SuctionModel, parse_faults, postures_trajectory
from .kinematic import KinematicArm
from .recorded import AFTER_LAST, FramesExhausted, RecordedCamera
from .refusal import ON_REFUSAL, CommandRefused, RefusalPolicy
from .sampling import SampledTrajectory, sample_dense, step_times
from .stopping import stopping_plan
from .stub import StubDriver
from .tools import ToolRejection, ToolWiring, check_tool_command
from .tracking import DEFAULT_TRACKING, PATH_TOLERANCE, SETTLE_TIMEOUT, TRACKING_TOLERANCE, TrackingTolerances, Verdict, judge_step
from .transport import Transport, TransportError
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
    "AFTER_LAST",
    "COMMANDS_FILE",
    "DEFAULT_TOLERANCES",
    "DEFAULT_TRACKING",
    "FAULT_KINDS",
    "INTERPOLATION_EPSILON",
    "ON_REFUSAL",
    "PATH_TOLERANCE",
    "POSITION_EPSILON",
    "SETTLE_TIMEOUT",
    "START_TOLERANCE",
    "TRACKING_TOLERANCE",
    "VELOCITY_MARGIN",
    "Action",
    "CommandLog",
    "CommandRecord",
    "CommandRefused",
    "ControlledArm",
    "DeviceLog",
    "FakeFault",
    "FakeJointGroup",
    "FingerModel",
    "FramesExhausted",
    "JointBounds",
    "JointController",
    "KinematicArm",
    "RecordedCamera",
    "RefusalPolicy",
    "RunningStep",
    "SampledTrajectory",
    "Setpoint",
    "StepClock",
    "StubDriver",
    "SuctionModel",
    "Tolerances",
    "ToolRejection",
    "ToolWiring",
    "TrackingTolerances",
    "TrajectoryAction",
    "TrajectoryExecutor",
    "TrajectoryRejection",
    "Transport",
    "TransportError",
    "Verdict",
    "check_tool_command",
    "check_trajectory",
    "judge_step",
    "parse_faults",
    "postures_trajectory",
    "read_command_log",
    "sample_dense",
    "step_times",
    "stopping_plan",
]
