"""The hardware abstraction: what skills may ask of a robot, whatever drives it.

A backend (the pybullet simulation, or a stub/real driver) implements
:class:`RobotBackend`. Nothing blocks: an action starts at once and progresses as the
run's clock advances (``advance(dt)``); a behaviour starts it in ``initialise()``, polls
``status()`` in ``update()`` and calls ``cancel()`` from ``terminate()`` when pre-empted.
Skills import this module and :mod:`~.types`, never a backend's implementation.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from .camera_model import CameraIntrinsics
from .types import ActionStatus, Fault, JointState, JointTrajectory, RGBDFrame

if TYPE_CHECKING:
    from clutterbt.executive.backend import EventSink

    from .robot_model import JointLimits, RobotModel
    from .workspace import Workspace


@runtime_checkable
class ActionHandle(Protocol):
    """A running backend action (a trajectory, a gripper motion)."""

    def status(self) -> ActionStatus:
        """Where the action is now."""
        ...

    @property
    def reason(self) -> str:
        """Why it ended (empty while running or after a plain success)."""
        ...

    def cancel(self) -> None:
        """Stop it as soon as possible (the arm decelerates and holds); idempotent."""
        ...

    def progress(self) -> float:
        """Fraction done, 0 to 1."""
        ...


@runtime_checkable
class Arm(Protocol):
    """One kinematic chain, commanded by timed joint trajectories."""

    @property
    def name(self) -> str:
        """The arm's name (``right``, ``left``, ``arm``...)."""
        ...

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Its joints, in command order."""
        ...

    @property
    def limits(self) -> Mapping[str, JointLimits]:
        """Position, velocity, acceleration and jerk limits by joint."""
        ...

    @property
    def tool_frame(self) -> str:
        """The URDF frame of its tool (suction tip, plate centre, grasp centre)."""
        ...

    def state(self) -> JointState:
        """Measured joint positions and velocities now."""
        ...

    def tool_pose(self) -> NDArray[np.float64]:
        """4x4 pose of the tool frame in the world, from the measured joints."""
        ...

    def execute(self, trajectory: JointTrajectory) -> ActionHandle:
        """Start following ``trajectory``; it must start at the current position and respect every limit.

        An invalid trajectory gives a handle that has already FAILED, with the reason.
        Starting a new trajectory cancels the one running.
        """
        ...


@runtime_checkable
class Suction(Protocol):
    """A vacuum nozzle with a pressure sensor."""

    def set(self, on: bool) -> None:
        """Start or stop the vacuum."""
        ...

    @property
    def is_on(self) -> bool:
        """Whether the vacuum is commanded on."""
        ...

    def pressure_kpa(self) -> float:
        """Absolute pressure in the nozzle, kPa: about 101 when open to air, far lower when sealed."""
        ...


@runtime_checkable
class Gripper(Protocol):
    """A parallel two-finger gripper."""

    def open(self) -> ActionHandle:
        """Open fully."""
        ...

    def close(self) -> ActionHandle:
        """Close until the fingers stall on an object or meet."""
        ...

    def width(self) -> float:
        """Distance between the fingertips, m."""
        ...

    def grasp_detected(self) -> bool:
        """Whether the fingers stalled on something (an object is held)."""
        ...


@runtime_checkable
class Camera(Protocol):
    """An RGB-D camera."""

    @property
    def name(self) -> str:
        """The camera's name."""
        ...

    @property
    def intrinsics(self) -> CameraIntrinsics:
        """The depth image's pinhole model."""
        ...

    def capture(self) -> RGBDFrame:
        """The latest frame, taken now."""
        ...


@runtime_checkable
class RobotBackend(Protocol):
    """Everything a skill can use, and what the executive's runner drives (clock, log)."""

    @property
    def description(self) -> RobotModel:
        """The robot's URDF, base pose, arm groups and limits."""
        ...

    @property
    def arms(self) -> Mapping[str, Arm]:
        """Arms by name."""
        ...

    @property
    def suction(self) -> Suction | None:
        """The suction tool, if the robot has one."""
        ...

    @property
    def gripper(self) -> Gripper | None:
        """The gripper, if the robot has one."""
        ...

    @property
    def cameras(self) -> Mapping[str, Camera]:
        """Cameras by name."""
        ...

    @property
    def workspace(self) -> Workspace:
        """Its fixed surroundings in the world frame (:class:`~.workspace.Workspace`).

        The table, the container if there is one, fixed obstacles and camera mounts. Perception and
        planning build from this, never from a world's name; it does not change while the backend runs.
        """
        ...

    def faults(self) -> list[Fault]:
        """Faults since the last call (commands refused, limits hit), oldest first."""
        ...

    def now(self) -> float:
        """The clock, seconds (sim time in simulation)."""
        ...

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass."""
        ...

    def attach_event_sink(self, sink: EventSink) -> None:
        """Report commands, results and faults to the run log."""
        ...

    def info(self) -> dict[str, Any]:
        """Name, seed and options, for the run summary."""
        ...

    def close(self) -> None:
        """Release everything; idempotent."""
        ...


@runtime_checkable
class PlanningFaults(Protocol):
    """A backend that can make a planning request fail (optional): the fault-injection wrapper's planner timeouts and IK failures.

    Planning runs in the skills, on their own planning scene built from the backend's description and
    workspace; a planner node asks this before it plans, so that a planner that runs out of time or
    an IK query without a solution can be rehearsed through the backend like any other fault.
    """

    def planning_fault(self, planner: str) -> str:
        """Why the plan the node type ``planner`` (``PlanSuction``...) is about to make fails now; empty: it does not."""
        ...
