"""The simulated MICO2 two-finger gripper: close until the fingers stall, open fully, detect a grasp.

:class:`SimGripper` implements :class:`clutterbt.backends.protocols.Gripper` on the MICO2's prismatic
finger joints (:data:`~clutterbt.backends.robot_model.MICO2_FINGER_JOINTS`: each pad travels
0 to 42.5 mm from the grasp plane, so the opening between the pads is the sum of the two
positions, 0 to :data:`~clutterbt.backends.robot_model.MICO2_MAX_OPENING` = 85 mm).

- ``close()`` drives both fingers inwards at :data:`FINGER_SPEED` with at most :data:`GRIP_FORCE`
  each (velocity control: the force is what the fingers squeeze with once they touch). It
  SUCCEEDS when the fingers have *stalled*: over the last :data:`STALL_TIME` the opening between the
  pads changed by less than :data:`STALL_SPEED` x :data:`STALL_TIME` (the encoders'
  finite-difference speed is ~0; pybullet's own joint velocity is not used: a finger pushed against
  its limit or an object reports a spurious speed). Stalled on an object, or on each other / their
  limit. The opening, not each finger: an object squeezed between the pads that slides sideways
  (a banana on its curve) carries both fingers along at a constant opening, and is held all the same
  — judged per finger, such a close never stalled and timed out. The squeeze goes on after that
  (the motor keeps pushing), so a held object stays held.
- ``grasp_detected()``: the last command was a close that stalled wider than
  :data:`MIN_GRASP_WIDTH` (something is between the pads) and the opening has not shrunk by more
  than :data:`SLIP_WIDTH` since (the object has not slipped out).
- ``open()`` drives both fingers outwards at :data:`FINGER_SPEED` and SUCCEEDS when each is within
  :data:`OPEN_TOLERANCE` of fully open (then holds there).
- Either FAILS after :data:`MOTION_TIMEOUT` without finishing (fault ``gripper_timeout``);
  ``cancel()`` holds the fingers where they are, CANCELLED. A new command cancels the running one.

The finger pads get :data:`PAD_FRICTION` (rubber pads) so a squeezed cup or bottle can be lifted.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..driver.action import Action
from ..driver.clock import StepClock
from ..driver.devicelog import DeviceLog
from ..robot_model import MICO2_FINGER_JOINTS
from ..types import ActionStatus
from .robot import SimRobot

__all__ = [
    "FINGER_SPEED",
    "GRIP_FORCE",
    "MIN_GRASP_WIDTH",
    "MOTION_TIMEOUT",
    "OPEN_TOLERANCE",
    "PAD_FRICTION",
    "SLIP_WIDTH",
    "STALL_SPEED",
    "STALL_TIME",
    "GripperAction",
    "SimGripper",
]

GRIP_FORCE = 15.0
"""Force limit of each finger's motor, N: what it squeezes with (the URDF allows 20 N)."""

FINGER_SPEED = 0.04
"""Speed of each finger while closing or opening, m/s (the joints' velocity limit: 85 mm in ~1 s)."""

STALL_SPEED = 0.002
"""A finger moving slower than this is at rest, m/s."""

STALL_TIME = 0.1
"""How long the opening must be at rest for a close to have stalled, s."""

MIN_GRASP_WIDTH = 0.005
"""An opening wider than this when the fingers stall means an object is between them, m."""

SLIP_WIDTH = 0.003
"""A held object is lost when the opening shrinks by more than this after the stall, m."""

OPEN_TOLERANCE = 0.001
"""Each finger within this of fully open ends an open(), m."""

MOTION_TIMEOUT = 3.0
"""An open() or close() that has not ended after this FAILS, s."""

PAD_FRICTION = 1.0
"""Lateral friction coefficient of the finger links (pybullet combines it with the object's by product)."""


class GripperAction(Action):
    """The handle of one open() or close() (:class:`clutterbt.backends.protocols.ActionHandle`).

    Its progress is the fraction of the way from the start opening to the goal (fully open, or closed).
    """

    def __init__(self, on_cancel: Callable[[GripperAction], None], what: str, start_width: float, goal_width: float) -> None:
        super().__init__(on_cancel)
        self.what = what
        self._start = start_width
        self._goal = goal_width

    def set_width(self, width: float) -> None:
        """The opening is ``width`` m now."""
        span = self._goal - self._start
        self.set_progress(0.0 if abs(span) < 1e-9 else (width - self._start) / span)

    def __repr__(self) -> str:
        return f"GripperAction({self.what}, {self._status.value}, reason={self._reason!r})"


class SimGripper:
    """The MICO2 gripper (the :class:`~clutterbt.backends.protocols.Gripper` protocol).

    Args:
        robot: the loaded MICO2.
        clock: the simulation's clock.
        log: where commands, results and faults go.
        device: the device name in events and faults.
    """

    def __init__(self, robot: SimRobot, clock: StepClock, log: DeviceLog, device: str = "gripper") -> None:
        self._robot = robot
        self._client = robot.client_id
        self._clock = clock
        self._log = log
        self._device = device
        self._indices = robot.joint_indices(MICO2_FINGER_JOINTS)
        self._links = list(self._indices)  # a joint's child link has the joint's index
        self._upper = [robot.model.joint_limits[n].upper for n in MICO2_FINGER_JOINTS]
        self._action: GripperAction | None = None
        self._start_step = 0
        self._window = max(2, round(STALL_TIME / clock.dt) + 1)
        self._history = np.zeros((self._window, 2))
        self._closed = False
        self._stall_width: float | None = None
        for link in self._links:
            p.changeDynamics(robot.body_id, link, lateralFriction=PAD_FRICTION, physicsClientId=self._client)

    # -- the protocol ------------------------------------------------------------------------------

    def open(self) -> GripperAction:
        """Open fully (see the module docstring); returns the running action."""
        return self._start("open", +FINGER_SPEED, float(sum(self._upper)))

    def close(self) -> GripperAction:
        """Close until the fingers stall on an object or on each other."""
        return self._start("close", -FINGER_SPEED, 0.0)

    def width(self) -> float:
        """Opening between the finger pads, m (the sum of the two finger positions)."""
        q, _ = self._robot.measure(self._indices)
        return float(q.sum())

    def grasp_detected(self) -> bool:
        """Whether the fingers closed and stalled on something wider than :data:`MIN_GRASP_WIDTH`."""
        if not self._closed or self._stall_width is None or self._stall_width <= MIN_GRASP_WIDTH:
            return False
        return self.width() > self._stall_width - SLIP_WIDTH

    # -- for the oracle and tests ------------------------------------------------------------------

    def held_body(self) -> int | None:
        """The body touched by both fingers (the lowest id if several), or None."""
        touching: list[set[int]] = []
        for link in self._links:
            contacts = p.getContactPoints(bodyA=self._robot.body_id, linkIndexA=link, physicsClientId=self._client)
            touching.append({int(c[2]) for c in contacts if int(c[2]) != self._robot.body_id})
        common = touching[0] & touching[1]
        return min(common) if common else None

    @property
    def busy(self) -> bool:
        """Whether an open() or close() is running."""
        return self._action is not None

    # -- stepping ----------------------------------------------------------------------------------

    def post_step(self) -> None:
        """After a physics step: follow the running action's fingers; end it when due."""
        action = self._action
        if action is None:
            return
        q, _ = self._robot.measure(self._indices)
        action.set_width(float(q.sum()))
        steps = self._clock.steps - self._start_step
        self._history[steps % self._window] = q
        elapsed = steps * self._clock.dt
        if action.what == "open":
            if np.all(q >= np.array(self._upper) - OPEN_TOLERANCE):
                self._hold(np.array(self._upper))
                self._end(action, ActionStatus.SUCCEEDED)
                return
        else:
            moved = float(np.max(np.abs(self._history.sum(axis=1) - q.sum()))) if steps >= self._window else math.inf
            if moved < STALL_SPEED * STALL_TIME:
                width = float(q.sum())
                self._stall_width = width
                note = f"stalled at {width * 1e3:.1f} mm: " + ("an object is held" if width > MIN_GRASP_WIDTH else "nothing between the fingers")
                self._end(action, ActionStatus.SUCCEEDED, "", note=note)
                return
        if elapsed >= MOTION_TIMEOUT:
            message = f"the gripper did not finish {action.what}() within {MOTION_TIMEOUT:.1f} s (opening {float(q.sum()) * 1e3:.1f} mm)"
            self._log.fault(self._device, "gripper_timeout", message)
            self._hold(q)
            self._end(action, ActionStatus.FAILED, message)

    # -- internals ---------------------------------------------------------------------------------

    def _start(self, what: str, speed: float, goal: float) -> GripperAction:
        self._log.command(self._device, what)
        if self._action is not None:
            self._end(self._action, ActionStatus.CANCELLED, "superseded by a new gripper command")
        action = GripperAction(self._cancel, what, self.width(), goal)
        self._action = action
        self._start_step = self._clock.steps
        self._closed = what == "close"
        self._stall_width = None
        p.setJointMotorControlArray(
            self._robot.body_id,
            self._indices,
            p.VELOCITY_CONTROL,
            targetVelocities=[speed, speed],
            forces=[GRIP_FORCE, GRIP_FORCE],
            physicsClientId=self._client,
        )
        self._robot.set_busy(True)
        return action

    def _hold(self, positions: NDArray[np.float64]) -> None:
        self._robot.command_indices(self._indices, [GRIP_FORCE, GRIP_FORCE], np.asarray(positions, dtype=np.float64), np.zeros(2))

    def _end(self, action: GripperAction, status: ActionStatus, reason: str = "", **fields: str) -> None:
        action.finish(status, reason)
        if self._action is action:
            self._action = None
        self._log.result(self._device, action.what, status.value, reason or fields.get("note", ""))

    def _cancel(self, action: GripperAction) -> None:
        if self._action is action:
            q, _ = self._robot.measure(self._indices)
            self._hold(q)
            self._closed = False
        self._end(action, ActionStatus.CANCELLED, "cancelled")
