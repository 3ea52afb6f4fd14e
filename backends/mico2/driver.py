"""The Kinova MICO2's stub driver: the backend contract in kinova-ros' terms, stopping where the hardware begins.

:class:`Mico2Driver` implements :class:`clutterbt.backends.protocols.RobotBackend` for the MICO2 of
paper B (an m1n6s200 with its two-finger gripper, a Kinect V2 fixed above the table) on the shared
model (``robots/mico2.urdf``, ``limits.yaml``: the URDF the sim and the planner use). Every contract
call becomes kinova-ros' own goals, handed to a :class:`~.transport.Mico2Transport` and written to
the command log first, with kinova-ros' joint names (:data:`~.config.JOINT_NAMES`); every
trajectory and tool command is checked by the driver kit before anything is sent. The shipped
transport is the fake controller :class:`~.transport.FakeKinova`; the camera plays recorded frames.

What each contract call stands for (``/m1n6s200`` the robot's name, ``/m1n6s200_driver`` its driver node):

=====================================  ==================================================================================
contract call                          what the MICO2 is told (``commands.jsonl``) or asked
=====================================  ==================================================================================
``arms["arm"].execute(trajectory)``    the kit validates it at :data:`~.config.CONTROL_PERIOD` (10 ms) against the
                                       measured joints (its start within :data:`~.config.START_TOLERANCE`); then a ``control_msgs/FollowJointTrajectory`` goal to
                                       ``/m1n6s200/follow_joint_trajectory``: joints ``m1n6s200_joint_1..6``, one
                                       point per 10 ms, positions (rad) and velocities (rad/s, the change from the
                                       point before over 10 ms: what kinova-ros' controller integrates at 100 Hz, so
                                       the arm passes through every validated sample). A new goal cancels the running
                                       one (kinova-ros' action server does that itself)
handle ``cancel()``                    a new goal: the kit's stopping plan (all joints decelerating together within
                                       their acceleration limits), which supersedes the running goal. (Cancelling the
                                       goal instead would stop the velocity stream at once.)
a failed trajectory (blocked, a fault) a one-point goal at the measured joints, velocity 0: hold
``arms["arm"].state()``                ``/m1n6s200_driver/out/joint_state`` (rad, rad/s), read once per advance, names
                                       mapped back; continuous joints (1, 4, 5, 6) as kinova-ros reports them (a real
                                       transport unwraps them to the shared model's +-2 pi)
``arms["arm"].tool_pose()``            forward kinematics of the shared URDF at the measured joints
``gripper.open()`` / ``close()``       a ``kinova_msgs/SetFingersPosition`` goal to
                                       ``/m1n6s200_driver/fingers_action/finger_positions``: 0 / 6800 turns for both
                                       fingers, 0 for the third; a close that stalls (the goal aborted after 0.5 s
                                       without motion) has closed on something; the handle's cancel cancels the goal
``gripper.width()``                    ``/m1n6s200_driver/out/finger_position`` (turns) as the opening between the pads
                                       (linear: 0 turns 85 mm, 6800 turns 0 mm; a real transport calibrates it)
``gripper.grasp_detected()``           the last close stalled at 5 mm or wider and has not closed 3 mm further since
``cameras["overhead"].capture()``      the fixed Kinect V2 (kinect2_bridge's qhd colour and sd depth) at its calibrated
                                       pose; here: the next recorded frame, at the recording's pose (the workspace's
                                       mount is set to it)
``advance(dt)``                        the fake plays ``dt`` on its virtual clock; a real transport returns once ``dt``
                                       of real time has passed since the last advance, then the state is read
``faults()``                           the kit's refusals, tracking faults (``path_tolerance``: blocked), aborted goals
not used by the contract               ``/m1n6s200_driver/in/home_arm`` (the arm's own home, ``config.KINOVA_HOME``,
                                       the safe pose), ``in/stop`` / ``in/start``, ``joints_action/joint_angles`` (degrees):
                                       the operator's, before and after a run
=====================================  ==================================================================================

Reads (states, finger positions, frames) are not commands and are not in the command log.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..driver.action import Action
from ..driver.controlled import ControlledArm
from ..driver.recorded import RecordedCamera
from ..driver.sampling import SampledTrajectory
from ..driver.stub import StubDriver
from ..driver.transport import TransportError
from ..driver.validation import Tolerances
from ..protocols import ActionHandle, Arm, Camera, Gripper, Suction
from ..recorded_frames import FrameFolder
from ..robot_model import RobotModel, forward_kinematics
from ..types import ActionStatus
from ..workspace import Workspace
from .config import (
    CAMERA,
    CONTROL_PERIOD,
    FINGER_MAX_TURN,
    FINGER_POSITIONS_ACTION,
    FOLLOW_JOINT_TRAJECTORY,
    GRASP_MIN_WIDTH,
    JOINT_NAMES,
    ROBOT_NAMES,
    SLIP_WIDTH,
    START_TOLERANCE,
    TOOLS,
    opening_of_turns,
)
from .transport import Mico2Transport, TrajectoryPoint

__all__ = ["Mico2Driver"]

FloatArray = NDArray[np.float64]

_DECIMALS = 6
"""Values sent are rounded to 1e-6 (rad, rad/s, s): what is logged is exactly what is sent."""


class Mico2Driver(StubDriver):
    """The MICO2 stub driver (see the module docstring); made by :func:`~.factory.create`.

    Args:
        model: the shared MICO2 model.
        workspace: its cell (the overhead camera's mount at the recorded frames' pose).
        transport: the robot, or :class:`~.transport.FakeKinova`.
        frames: the overhead camera's recorded frames (checked; one pose for all).
        options: the options it was made with (for ``info()``).
        on_refusal: ``stop`` or ``fail``.
        after_last: what a capture after the last frame gives.
    """

    def __init__(
        self,
        model: RobotModel,
        workspace: Workspace,
        transport: Mico2Transport,
        frames: FrameFolder,
        options: Mapping[str, Any],
        on_refusal: Literal["stop", "fail"] = "stop",
        after_last: str = "repeat",
    ) -> None:
        super().__init__("mico2", model, workspace, transport, CONTROL_PERIOD, TOOLS, on_refusal)
        self._kinova = transport
        self._options = dict(options)
        self._frames = frames
        group = model.arms["arm"]
        self._joints = group.joints
        self._positions = np.array([model.home[n] for n in self._joints], dtype=np.float64)
        self._velocities = np.zeros(len(self._joints))
        self._goal: int | None = None
        self._arm = ControlledArm(
            "arm",
            group.joints,
            group.tool_frame,
            model.joint_limits,
            self._clock,
            self._log,
            _TrajectoryAction(self),
            self._tool_pose_fn(group.tool_frame),
            self.policy,
            tolerances=Tolerances(start=START_TOLERANCE),
        )
        self._gripper = _Gripper(self)
        self._finger_turns = 0.0
        self._finger_goal: int | None = None
        self._finger_action: Action | None = None
        self._finger_command = ""
        self._stall_width: float | None = None
        mount = workspace.camera(CAMERA)
        self._cameras: dict[str, Camera] = {CAMERA: RecordedCamera(CAMERA, frames, self._clock.now, self._log, after_last, pose=mount.pose())}

    def connect(self) -> Mico2Driver:
        """Read the robot's state (the trajectory and finger actions need no set-up); returns the driver."""
        self._read_state()
        return self

    # -- RobotBackend ------------------------------------------------------------------------------

    @property
    def arms(self) -> Mapping[str, Arm]:
        """``arm``: the six joints ``mico_joint_1..6``."""
        return MappingProxyType({"arm": self._arm})

    @property
    def suction(self) -> Suction | None:
        """None: the MICO2 has no suction."""
        return None

    @property
    def gripper(self) -> Gripper | None:
        """The KG-2 two-finger gripper."""
        return self._gripper

    @property
    def cameras(self) -> Mapping[str, Camera]:
        """``overhead``: the Kinect V2 above the table, playing recorded frames."""
        return MappingProxyType(self._cameras)

    def info(self) -> dict[str, Any]:
        """Name, robot, seed, options, the transport, the frames and the commands so far (JSON-able)."""
        info = self._base_info(self._options)
        info.update(
            {
                "transport": type(self.transport).__name__,
                "frames": str(self._frames.path),
                "frames_recorded": len(self._frames.frames),
                "frames_captured": sum(c.captures for c in self._cameras.values() if isinstance(c, RecordedCamera)),
            }
        )
        return info

    # -- the driver's side -------------------------------------------------------------------------

    def joint_positions(self) -> dict[str, float]:
        """The arm's joints as last read, rad, by the shared model's names."""
        return {name: float(q) for name, q in zip(self._joints, self._positions, strict=True)}

    def measured(self) -> tuple[FloatArray, FloatArray]:
        """The arm's positions (rad) and velocities (rad/s) as last read, in the shared model's order."""
        return self._positions.copy(), self._velocities.copy()

    def goal_fault(self) -> tuple[str, str] | None:
        """``goal_aborted`` when the robot has aborted the running trajectory goal."""
        if self._goal is None:
            return None
        state = self._kinova.trajectory_goal_state(self._goal)
        if state == "ABORTED":
            return "goal_aborted", f"{FOLLOW_JOINT_TRAJECTORY} aborted goal {self._goal} (the arm stopped: in/stop or its emergency stop?)"
        return None

    def send_trajectory(self, plan: SampledTrajectory, why: str) -> None:
        """A ``FollowJointTrajectory`` goal of ``plan``'s samples after the first, velocities by difference (see the module docstring)."""
        dt = self._clock.dt
        if plan.last > 0:
            positions = plan.positions[1:]
            velocities = np.diff(plan.positions, axis=0) / dt
        else:
            positions, velocities = plan.positions[:1], np.zeros((1, len(self._joints)))
        positions, velocities = np.round(positions, _DECIMALS), np.round(velocities, _DECIMALS)
        times = [round((k + 1) * dt, _DECIMALS) for k in range(len(positions))]
        names = [JOINT_NAMES[n] for n in self._joints]
        points = [TrajectoryPoint(tuple(p.tolist()), tuple(v.tolist()), t) for p, v, t in zip(positions, velocities, times, strict=True)]
        says = (
            f"{why}: {len(points)} points over {times[-1]:.2f} s, every {dt * 1e3:.0f} ms, "
            f"to [{', '.join(f'{q:.3f}' for q in positions[-1])}] rad, peak {float(np.max(np.abs(velocities))):.3f} rad/s"
        )
        args = {
            "action": FOLLOW_JOINT_TRAJECTORY,
            "trajectory": {
                "joint_names": names,
                "points": [{"positions": list(p.positions), "velocities": list(p.velocities), "time_from_start": p.time_from_start} for p in points],
            },
        }
        self.commands.sent("arm", "FollowJointTrajectory", args, says)
        self._goal = self._kinova.send_trajectory_goal(names, points)

    # -- the gripper -------------------------------------------------------------------------------

    def gripper_width(self) -> float:
        """The opening between the pads as last read, m."""
        return opening_of_turns(self._finger_turns)

    def grasp_detected(self) -> bool:
        """Whether the last close stalled on something (at least 5 mm wide) that has not slipped (3 mm) since."""
        if self._finger_command != "close" or self._stall_width is None or self._stall_width < GRASP_MIN_WIDTH:
            return False
        return self.gripper_width() > self._stall_width - SLIP_WIDTH

    def _tool(self, tool: str, command: str) -> ActionHandle:
        """The gripper's open/close (the only tool: :data:`~.config.TOOLS`)."""
        self._log.command(tool, command)
        if self._finger_action is not None and self._finger_action.status() is ActionStatus.RUNNING:
            self._end_fingers(ActionStatus.CANCELLED, "superseded by a new gripper command")
        turns = 0.0 if command == "open" else FINGER_MAX_TURN
        args = {"action": FINGER_POSITIONS_ACTION, "fingers": {"finger1": turns, "finger2": turns, "finger3": 0.0}}
        says = f"both fingers to {turns:g} turns ({'open' if command == 'open' else 'closed'}; {opening_of_turns(turns) * 1e3:.0f} mm)"
        self.commands.sent(tool, "SetFingersPosition", args, says)
        action = Action(self._cancel_fingers)
        self._finger_action, self._finger_command, self._stall_width = action, command, None
        try:
            self._finger_goal = self._kinova.send_finger_goal(turns, turns, 0.0)
        except TransportError as error:
            message = f"the robot refused the finger goal: {error}"
            self._log.fault(tool, "transport", message)
            self._end_fingers(ActionStatus.FAILED, message)
        return action

    def _cancel_fingers(self, action: Action) -> None:
        if self._finger_goal is not None:
            self.commands.sent(
                "gripper", "cancel_goal", {"action": FINGER_POSITIONS_ACTION, "goal": self._finger_goal}, "fingers: stop where they are"
            )
            self._kinova.cancel_finger_goal(self._finger_goal)
        self._end_fingers(ActionStatus.CANCELLED, "cancelled")

    def _end_fingers(self, status: ActionStatus, reason: str = "", note: str = "") -> None:
        action = self._finger_action
        if action is None or action.status() is not ActionStatus.RUNNING:
            return
        action.finish(status, reason)
        self._log.result("gripper", self._finger_command, status.value, reason or note)

    def _update_fingers(self) -> None:
        action, goal = self._finger_action, self._finger_goal
        if action is None or goal is None or action.status() is not ActionStatus.RUNNING:
            return
        target = 0.0 if self._finger_command == "open" else FINGER_MAX_TURN
        start = FINGER_MAX_TURN - target
        action.set_progress(abs(self._finger_turns - start) / FINGER_MAX_TURN)
        state = self._kinova.finger_goal_state(goal)
        if state == "SUCCEEDED":
            if self._finger_command == "close":
                self._stall_width = self.gripper_width()
            self._end_fingers(ActionStatus.SUCCEEDED)
        elif state == "ABORTED" and self._finger_command == "close":
            width = self.gripper_width()
            self._stall_width = width
            held = "an object is held" if width >= GRASP_MIN_WIDTH else "nothing between the fingers"
            self._end_fingers(ActionStatus.SUCCEEDED, note=f"stalled at {width * 1e3:.1f} mm: {held}")
        elif state in ("ABORTED", "PREEMPTED"):
            message = f"{FINGER_POSITIONS_ACTION}: goal {goal} {state.lower()} at {self.gripper_width() * 1e3:.1f} mm"
            self._log.fault("gripper", "gripper_" + state.lower(), message)
            self._end_fingers(ActionStatus.FAILED, message)

    # -- internals ---------------------------------------------------------------------------------

    def _tool_pose_fn(self, frame: str) -> Callable[[], FloatArray]:
        def pose() -> FloatArray:
            result: FloatArray = self._model.base_pose @ forward_kinematics(self._model, self.joint_positions(), frame)
            return result

        return pose

    def _read_state(self) -> None:
        state = self._kinova.joint_state()
        by_name = {ROBOT_NAMES[n]: (q, v) for n, q, v in zip(state.name, state.position, state.velocity, strict=True)}
        self._positions = np.array([by_name[n][0] for n in self._joints], dtype=np.float64)
        self._velocities = np.array([by_name[n][1] for n in self._joints], dtype=np.float64)
        self._finger_turns = float(np.mean(self._kinova.finger_position()[:2]))

    def _update(self) -> None:
        self._read_state()
        self._arm.update()
        self._update_fingers()


class _TrajectoryAction:
    """The arm's :class:`~clutterbt.backends.driver.controlled.JointController`: kinova-ros' trajectory action through the driver."""

    def __init__(self, driver: Mico2Driver) -> None:
        self._driver = driver

    def follow(self, plan: SampledTrajectory, replace: bool) -> None:
        self._driver.send_trajectory(plan, "a new goal, cancelling the running one" if replace else "arm")

    def stop(self, plan: SampledTrajectory) -> None:
        self._driver.send_trajectory(plan, "stop")

    def measure(self) -> tuple[FloatArray, FloatArray]:
        return self._driver.measured()

    def fault(self) -> tuple[str, str] | None:
        return self._driver.goal_fault()


class _Gripper:
    """The contract's :class:`~clutterbt.backends.protocols.Gripper`: through the driver's tool command, and the finger positions."""

    def __init__(self, driver: Mico2Driver) -> None:
        self._driver = driver

    def open(self) -> ActionHandle:
        return self._driver.tool_command("gripper", "open")

    def close(self) -> ActionHandle:
        return self._driver.tool_command("gripper", "close")

    def width(self) -> float:
        return self._driver.gripper_width()

    def grasp_detected(self) -> bool:
        return self._driver.grasp_detected()
