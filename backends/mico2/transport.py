"""The MICO2's transport: the kinova-ros actions and topics the driver uses, and the fake controller that answers them.

:class:`Mico2Transport` is the seam, in kinova-ros' terms (joint names ``m1n6s200_joint_*``, rad,
rad/s, finger positions in turns): a ``control_msgs/FollowJointTrajectory`` goal, a
``kinova_msgs/SetFingersPosition`` goal, their actionlib states, and the ``out/joint_state`` and
``out/finger_position`` topics. A transport for the real arm implements these with a ROS node
(two action clients, two subscribers) and raises
:class:`~clutterbt.backends.driver.transport.TransportError` when a goal is rejected or the link
fails; nothing else in the driver changes.

:class:`FakeKinova` is the shipped transport: a fake controller on a virtual clock. The arm is the
kit's kinematic arm (:class:`~clutterbt.backends.driver.fake.FakeJointGroup`) playing what kinova-ros'
trajectory controller does with a goal: each point's velocities for that point's duration, from
where the arm is (it integrates the velocities; the positions only say where it should end up);
a new goal cancels the active one, as kinova-ros' action server does. The fingers are a
:class:`~clutterbt.backends.driver.fake.FingerModel` that stalls on an object of the configured
width; a finger goal succeeds when reached and is aborted when the fingers stall for 0.5 s (as
kinova-ros' finger action does). Faults can be injected (``blocked``, ``estop``, ``slip``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..driver.clock import StepClock
from ..driver.fake import FakeFault, FakeJointGroup, FingerModel, postures_trajectory
from ..driver.transport import Transport, TransportError
from ..robot_model import MICO2_FINGER_JOINTS, MICO2_MAX_OPENING, RobotModel
from ..types import ActionStatus
from .config import FINGER_STALL_S, JOINT_NAMES, ROBOT_TYPE, opening_of_turns, turns_of_opening

__all__ = ["GOAL_STATES", "FakeKinova", "KinovaJointState", "Mico2Transport", "TrajectoryPoint"]

GOAL_STATES: tuple[str, ...] = ("ACTIVE", "SUCCEEDED", "PREEMPTED", "ABORTED")
"""The actionlib goal states a transport reports (``actionlib_msgs/GoalStatus``)."""

_FINGER_TOLERANCE_TURNS = 10.0
"""How close (turns) the fingers must come to their goal for it to succeed (kinova-ros' finger tolerance)."""


@dataclass(frozen=True)
class TrajectoryPoint:
    """One ``trajectory_msgs/JointTrajectoryPoint``: positions (rad), velocities (rad/s), time_from_start (s), in the goal's joint order."""

    positions: tuple[float, ...]
    velocities: tuple[float, ...]
    time_from_start: float


@dataclass(frozen=True)
class KinovaJointState:
    """``out/joint_state`` (``sensor_msgs/JointState``) for the arm's joints: names (kinova-ros'), positions rad, velocities rad/s."""

    name: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...]


class Mico2Transport(Transport, Protocol):
    """The kinova-ros interfaces of the MICO2 driver (see the module docstring); each raises TransportError when refused."""

    def send_trajectory_goal(self, joint_names: Sequence[str], points: Sequence[TrajectoryPoint]) -> int:
        """Send a ``FollowJointTrajectory`` goal to ``/m1n6s200/follow_joint_trajectory``; returns its id. It cancels the active goal."""
        ...

    def trajectory_goal_state(self, goal: int) -> str:
        """That goal's actionlib state (:data:`GOAL_STATES`)."""
        ...

    def joint_state(self) -> KinovaJointState:
        """The latest ``/m1n6s200_driver/out/joint_state`` of the six arm joints."""
        ...

    def send_finger_goal(self, finger1: float, finger2: float, finger3: float) -> int:
        """Send a ``SetFingersPosition`` goal (turns; ``finger3`` 0 on a two-finger hand) to ``fingers_action/finger_positions``; returns its id."""
        ...

    def cancel_finger_goal(self, goal: int) -> None:
        """Cancel that finger goal (the fingers stop where they are)."""
        ...

    def finger_goal_state(self, goal: int) -> str:
        """That finger goal's actionlib state (:data:`GOAL_STATES`)."""
        ...

    def finger_position(self) -> tuple[float, float, float]:
        """The latest ``/m1n6s200_driver/out/finger_position``, turns."""
        ...


class FakeKinova:
    """The fake controller of the MICO2 (see the module docstring).

    Args:
        model: the shared robot model (limits, the finger speed).
        period: the controller's period, s.
        start: where the six arm joints start, rad, by the shared model's names.
        object_width: the finger model: the width of what a close stalls on, m (0: nothing).
        faults: faults it will have (``blocked`` [arm], ``estop``, ``slip``).

    Raises:
        ValueError: a fault this robot cannot have (``lost_seal``: it has no suction).
    """

    def __init__(
        self, model: RobotModel, period: float, start: Mapping[str, float], object_width: float = 0.05, faults: Iterable[FakeFault] = ()
    ) -> None:
        self._clock = StepClock(period)
        self._asked = 0.0
        shared = model.arms["arm"].joints
        self._names = tuple(JOINT_NAMES[n] for n in shared)
        limits = {JOINT_NAMES[n]: model.joint_limits[n] for n in shared}
        self._arm = FakeJointGroup(ROBOT_TYPE, self._names, limits, self._clock, np.array([start[n] for n in shared], dtype=np.float64))
        speed = 2.0 * model.joint_limits[MICO2_FINGER_JOINTS[0]].velocity  # both fingers close together
        self._fingers = FingerModel(MICO2_MAX_OPENING, speed, object_width, MICO2_MAX_OPENING)
        self._goals: dict[int, str] = {}
        self._trajectory_goal: int | None = None
        self._finger_goal: int | None = None
        self._finger_target_turns = 0.0
        self._still_since: float | None = None
        self._stopped = False
        self._pending: list[FakeFault] = []
        for fault in faults:
            self.inject(fault)
        self.closed = False

    # -- faults ------------------------------------------------------------------------------------

    def inject(self, fault: FakeFault) -> None:
        """Have ``fault`` from its time on (now, if that has passed).

        Raises:
            ValueError: ``lost_seal`` (the MICO2 has no suction), or a ``blocked`` fault naming another arm.
        """
        if fault.kind == "lost_seal":
            raise ValueError("fault lost_seal: the mico2 has no suction (its faults: blocked:arm, estop, slip)")
        if fault.kind == "blocked" and fault.device not in ("arm", ROBOT_TYPE):
            raise ValueError(f"fault blocked:{fault.device}: no such arm (the mico2's arm is 'arm')")
        self._pending.append(fault)
        self._pending.sort(key=lambda f: f.at)
        self._apply_due()

    def _apply_due(self) -> None:
        while self._pending and self._pending[0].at <= self._clock.now() + 1e-9:
            fault = self._pending.pop(0)
            if fault.kind == "blocked":
                self._arm.frozen = True
            elif fault.kind == "estop":
                self._stopped = True
                self._arm.frozen = True
                for goal, state in self._goals.items():
                    if state == "ACTIVE":
                        self._goals[goal] = "ABORTED"
            elif fault.kind == "slip":
                self._fingers.slip()

    # -- Transport ---------------------------------------------------------------------------------

    def now(self) -> float:
        """The fake controller's clock, s."""
        return self._clock.now()

    def advance(self, dt: float) -> None:
        """Play ``dt`` s of virtual time (whole periods), applying each fault when its time comes."""
        self._asked += dt
        target = round(self._asked / self._clock.dt)
        while self._clock.steps < target:
            next_fault = round(self._pending[0].at / self._clock.dt) if self._pending else target
            stop = min(target, max(next_fault, self._clock.steps + 1))
            elapsed = (stop - self._clock.steps) * self._clock.dt
            self._clock.skip(stop - self._clock.steps)
            self._arm.update()
            if not self._stopped:
                self._fingers.advance(elapsed)
            self._update_goals()
            self._apply_due()

    def close(self) -> None:
        """Nothing to release; idempotent."""
        self.closed = True

    # -- kinova-ros --------------------------------------------------------------------------------

    def send_trajectory_goal(self, joint_names: Sequence[str], points: Sequence[TrajectoryPoint]) -> int:
        """Play the points' velocities from where the arm is, each for its duration; the active goal is cancelled."""
        if set(joint_names) != set(self._names) or len(joint_names) != len(self._names):
            raise TransportError(
                f"{ROBOT_TYPE}/follow_joint_trajectory: goal rejected: joints on incoming goal don't match our joints {list(self._names)}"
            )
        if self._stopped:
            raise TransportError(f"{ROBOT_TYPE}/follow_joint_trajectory: goal rejected: the arm is stopped (in/stop, or its emergency stop)")
        if not points:
            raise TransportError(f"{ROBOT_TYPE}/follow_joint_trajectory: goal rejected: no points")
        order = [list(joint_names).index(n) for n in self._names]
        velocities = np.array([[p.velocities[i] for i in order] for p in points], dtype=np.float64)
        times = np.array([p.time_from_start for p in points], dtype=np.float64)
        durations = np.diff(np.concatenate([[0.0], times]))
        if velocities.shape != (len(points), len(self._names)) or not np.all(durations > 0.0):
            raise TransportError(f"{ROBOT_TYPE}/follow_joint_trajectory: goal rejected: each point needs a velocity per joint and a later time")
        start = self._arm.positions
        postures = start + np.cumsum(velocities * durations[:, None], axis=0)
        self._arm.play(postures_trajectory(self._names, start, postures, durations, self._arm.velocities))
        if self._trajectory_goal is not None and self._goals[self._trajectory_goal] == "ACTIVE":
            self._goals[self._trajectory_goal] = "PREEMPTED"
        goal = len(self._goals) + 1
        self._goals[goal] = "ACTIVE"
        self._trajectory_goal = goal
        return goal

    def trajectory_goal_state(self, goal: int) -> str:
        """The goal's state: ACTIVE until the arm has played it, then SUCCEEDED (or PREEMPTED, ABORTED)."""
        return self._state(goal)

    def joint_state(self) -> KinovaJointState:
        """The arm's joints where the kinematic model has them."""
        return KinovaJointState(self._names, tuple(float(q) for q in self._arm.positions), tuple(float(v) for v in self._arm.velocities))

    def send_finger_goal(self, finger1: float, finger2: float, finger3: float) -> int:
        """Move both fingers to ``finger1``/``finger2`` turns (their mean); a running finger goal is preempted."""
        if finger3 != 0.0:
            raise TransportError(
                f"{ROBOT_TYPE}_driver/fingers_action/finger_positions: the {ROBOT_TYPE} has two fingers: finger3 must be 0, got {finger3}"
            )
        if self._stopped:
            raise TransportError(f"{ROBOT_TYPE}_driver/fingers_action/finger_positions: aborted: the arm is stopped")
        if self._finger_goal is not None and self._goals[self._finger_goal] == "ACTIVE":
            self._goals[self._finger_goal] = "PREEMPTED"
        self._finger_target_turns = (finger1 + finger2) / 2.0
        self._fingers.command(opening_of_turns(self._finger_target_turns))
        self._still_since = None
        goal = len(self._goals) + 1
        self._goals[goal] = "ACTIVE"
        self._finger_goal = goal
        return goal

    def cancel_finger_goal(self, goal: int) -> None:
        """Preempt the finger goal: the fingers hold where they are."""
        if self._goals.get(goal) == "ACTIVE":
            self._goals[goal] = "PREEMPTED"
            self._fingers.command(self._fingers.opening)

    def finger_goal_state(self, goal: int) -> str:
        """ACTIVE while the fingers move; SUCCEEDED on their goal; ABORTED after stalling short of it for 0.5 s."""
        return self._state(goal)

    def finger_position(self) -> tuple[float, float, float]:
        """Both fingers at the model's opening, turns (the third 0)."""
        turns = turns_of_opening(self._fingers.opening)
        return (turns, turns, 0.0)

    # -- internals ---------------------------------------------------------------------------------

    def _state(self, goal: int) -> str:
        state = self._goals.get(goal)
        if state is None:
            raise TransportError(f"no goal {goal}")
        return state

    def _update_goals(self) -> None:
        goal = self._trajectory_goal
        if goal is not None and self._goals[goal] == "ACTIVE" and self._arm.status is ActionStatus.SUCCEEDED:
            self._goals[goal] = "SUCCEEDED"
        goal = self._finger_goal
        if goal is None or self._goals[goal] != "ACTIVE":
            return
        if abs(turns_of_opening(self._fingers.opening) - self._finger_target_turns) <= _FINGER_TOLERANCE_TURNS:
            self._goals[goal] = "SUCCEEDED"
            return
        if self._fingers.moving:
            self._still_since = None
            return
        now = self._clock.now()
        if self._still_since is None:
            self._still_since = now
        elif now - self._still_since >= FINGER_STALL_S - 1e-9:
            self._goals[goal] = "ABORTED"
