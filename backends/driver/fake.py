"""The parts of a fake controller: what a stub driver's shipped transport plays its commands against.

No robot is attached: a stub driver's transport (``backends/hiro/transport.py``,
``backends/mico2/transport.py``) answers the robot's own calls with these models, on its own
virtual clock (:class:`~.clock.StepClock`), so that everything up to the hardware is real:

- :class:`FakeJointGroup`: one joint group of the controller, the kit's
  :class:`~.kinematic.KinematicArm` playing what the controller is told (joints exactly on their
  setpoint, a stop that decelerates within the acceleration limits). It validates what it is
  given with the kit's checks too, as a real controller's limiter would: a motion it refuses is a
  :class:`~.transport.TransportError`.
- :class:`SuctionModel`: the vacuum nozzle's pressure (absolute kPa, a first-order lag), sealing or
  not as configured.
- :class:`FingerModel`: two fingers that open and close together at their speed and stall on an
  object of a configured width.
- :class:`FakeFault` and :func:`parse_faults`: faults the controller can be told to have at a time
  (a blocked joint group, an emergency stop, a lost seal, a slipping grasp), for dry runs and the
  fault-injection tests.

A real transport replaces the whole fake: it forwards the same calls to the robot and reads the
same states back. Units: rad, rad/s (m for prismatic joints), kPa, m, s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..robot_model import JointLimits
from ..types import ActionStatus, JointTrajectory
from .action import TrajectoryAction
from .clock import StepClock
from .devicelog import DeviceLog
from .kinematic import KinematicArm
from .transport import TransportError

__all__ = [
    "ATMOSPHERIC_KPA",
    "FAULT_KINDS",
    "OPEN_NOZZLE_KPA",
    "PRESSURE_TIME_CONSTANT",
    "SEALED_KPA",
    "FakeFault",
    "FakeJointGroup",
    "FingerModel",
    "SuctionModel",
    "parse_faults",
    "postures_trajectory",
]

FloatArray = NDArray[np.float64]

ATMOSPHERIC_KPA = 101.3
"""The nozzle's pressure with the vacuum off, kPa absolute (the sim's figure, so the trees' thresholds hold)."""

OPEN_NOZZLE_KPA = 100.3
"""With the vacuum on and the nozzle open to the air, kPa."""

SEALED_KPA = 30.0
"""With the vacuum on behind a seal, kPa."""

PRESSURE_TIME_CONSTANT = 0.15
"""The pressure's first-order lag, s (the hose between nozzle and sensor; the sim's figure)."""

FAULT_KINDS: tuple[str, ...] = ("blocked", "estop", "lost_seal", "slip")
"""What a fake controller can be told to have: ``blocked`` (one joint group stops where it is, as
against an obstacle: its commands keep coming, its joints do not follow), ``estop`` (every group
stops and the servos go off: every later motion is refused), ``lost_seal`` (the suction no longer
seals), ``slip`` (the gripper's object slips out: closing fingers close on)."""


@dataclass(frozen=True)
class FakeFault:
    """A fault a fake controller has from ``at`` seconds on its clock.

    Attributes:
        kind: one of :data:`FAULT_KINDS`.
        device: what it hits: an arm's name for ``blocked``, empty for the others (the robot's one suction, gripper or every group).
        at: when, s on the controller's clock (0: from the start).
    """

    kind: str
    device: str = ""
    at: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault kind {self.kind!r} (kinds: {', '.join(FAULT_KINDS)})")
        if self.kind == "blocked" and not self.device:
            raise ValueError("a blocked fault names the arm it blocks (blocked:ARM@T)")
        if not (math.isfinite(self.at) and self.at >= 0.0):
            raise ValueError(f"a fault's time must be a finite number of seconds >= 0, got {self.at}")


def parse_faults(text: str) -> tuple[FakeFault, ...]:
    """``"blocked:right@3.5, lost_seal@10"`` -> faults (``KIND[:DEVICE][@SECONDS]``, comma-separated; no time: from the start).

    Raises:
        ValueError: a kind that is not one of :data:`FAULT_KINDS`, a blocked fault without an arm, a bad time.
    """
    faults: list[FakeFault] = []
    for item in (part.strip() for part in text.split(",")):
        if not item:
            continue
        spec, _, at = item.partition("@")
        kind, _, device = spec.partition(":")
        try:
            seconds = float(at) if at.strip() else 0.0
        except ValueError:
            raise ValueError(f"fault {item!r}: the time after @ must be seconds, got {at!r}") from None
        faults.append(FakeFault(kind.strip(), device.strip(), seconds))
    return tuple(faults)


def postures_trajectory(
    names: Sequence[str], start: FloatArray, postures: FloatArray, durations: FloatArray, start_velocity: FloatArray | None = None
) -> JointTrajectory:
    """The trajectory a controller plays for ``postures`` (K, J) reached one after another in ``durations`` (K,) s, from ``start`` (J,).

    Times ``[0, cumsum(durations)]``, positions ``[start, postures...]``; each posture's velocity is
    the one that brought the joints there (the difference from the one before over its duration),
    the start's is ``start_velocity`` (default zero). Sampled at the postures' times (what a
    controller running at that period does), it passes through every posture exactly.
    """
    times = np.concatenate([[0.0], np.cumsum(np.asarray(durations, dtype=np.float64))])
    positions = np.vstack([np.asarray(start, dtype=np.float64)[None, :], np.asarray(postures, dtype=np.float64)])
    velocities = np.zeros_like(positions)
    velocities[1:] = np.diff(positions, axis=0) / np.diff(times)[:, None]
    if start_velocity is not None:
        velocities[0] = start_velocity
    return JointTrajectory(tuple(names), times, positions, velocities)


class FakeJointGroup:
    """One joint group of a fake controller (see the module docstring).

    Args:
        name: the group's name (the robot's: ``rarm``, ``m1n6s200``).
        joint_names: its joints, in the robot's order.
        limits: their limits, by name.
        clock: the fake controller's clock.
        positions: (J,) where the joints start, rad (m).
        prismatic: the joints whose unit is m.
    """

    def __init__(
        self,
        name: str,
        joint_names: Sequence[str],
        limits: Mapping[str, JointLimits],
        clock: StepClock,
        positions: FloatArray,
        prismatic: frozenset[str] = frozenset(),
    ) -> None:
        self.name = name
        self.joint_names = tuple(joint_names)
        self._log = DeviceLog(clock.now)  # the controller's own: what it refuses becomes a TransportError
        self._arm = KinematicArm(name, self.joint_names, limits, clock, self._log, positions, prismatic)
        self._action: TrajectoryAction | None = None
        self.frozen = False
        """Whether the joints no longer follow their setpoints (a ``blocked`` or ``estop`` fault)."""

    @property
    def positions(self) -> FloatArray:
        """(J,) where the joints are, rad (m)."""
        return self._arm.state().positions

    @property
    def velocities(self) -> FloatArray:
        """(J,) their velocities, rad/s (m/s): zero while frozen."""
        return np.zeros(len(self.joint_names)) if self.frozen else self._arm.state().velocities

    @property
    def busy(self) -> bool:
        """Whether a motion (or a stop) is being played."""
        return self._arm.busy

    @property
    def status(self) -> ActionStatus | None:
        """How the last motion it was given is doing (None: none given yet)."""
        return self._action.status() if self._action is not None else None

    def play(self, trajectory: JointTrajectory) -> None:
        """Play ``trajectory`` (in this group's joint order) from now, superseding what is played.

        Raises:
            TransportError: the controller refuses it (its own validation: the message names the joint and the limit).
        """
        action = self._arm.execute(trajectory)
        if action.status() is ActionStatus.FAILED:
            raise TransportError(f"{self.name}: the controller refused the motion: {action.reason}")
        self._action = action

    def stop(self) -> None:
        """Decelerate to rest within the acceleration limits and hold (the kit's stopping plan); nothing to do at rest."""
        if self._action is not None and self._action.status() is ActionStatus.RUNNING:
            self._action.cancel()

    def update(self) -> None:
        """The clock has moved: the joints follow their setpoint, unless frozen."""
        if not self.frozen:
            self._arm.update()


class SuctionModel:
    """The vacuum nozzle as its pressure sensor reads it (see the module docstring).

    The pressure follows a first-order lag (:data:`PRESSURE_TIME_CONSTANT`) towards
    :data:`ATMOSPHERIC_KPA` with the vacuum off, :data:`SEALED_KPA` with it on when the nozzle
    seals, :data:`OPEN_NOZZLE_KPA` when it does not.

    Args:
        seals: whether the vacuum seals when it is on (the sensor model: ``seal=always`` or ``never``).
        now: the clock's time, s.
    """

    def __init__(self, seals: bool, now: float = 0.0) -> None:
        self.seals = seals
        self.vacuum = False
        self._from_kpa = ATMOSPHERIC_KPA
        self._since = now

    def target(self) -> float:
        """The pressure it is heading for, kPa."""
        if not self.vacuum:
            return ATMOSPHERIC_KPA
        return SEALED_KPA if self.seals else OPEN_NOZZLE_KPA

    def pressure(self, now: float) -> float:
        """The pressure at ``now``, kPa absolute."""
        target = self.target()
        return target + (self._from_kpa - target) * math.exp(-max(0.0, now - self._since) / PRESSURE_TIME_CONSTANT)

    def set_vacuum(self, on: bool, now: float) -> None:
        """Open (True) or close the vacuum at ``now``."""
        self._restart(now)
        self.vacuum = on

    def lose_seal(self, now: float) -> None:
        """From ``now`` on the nozzle no longer seals (a ``lost_seal`` fault)."""
        self._restart(now)
        self.seals = False

    def _restart(self, now: float) -> None:
        self._from_kpa = self.pressure(now)
        self._since = now


class FingerModel:
    """Two fingers opening and closing together (see the module docstring).

    The opening (m between the pads) moves at ``speed`` towards the commanded one. Closing from wider
    than ``object_width``, the fingers stop on the object at that width and stay there (stalled)
    until they are opened or the object slips out; from narrower (nothing between them) they close on.

    Args:
        max_opening: the widest opening, m.
        speed: how fast the opening changes, m/s (both fingers together).
        object_width: the width of the object the fingers close on, m; 0: nothing (they meet).
        opening: where they start, m.
    """

    def __init__(self, max_opening: float, speed: float, object_width: float, opening: float) -> None:
        self.max_opening = max_opening
        self.speed = speed
        self.object_width = object_width
        self.opening = opening
        self.target = opening
        self._caught = False

    @property
    def moving(self) -> bool:
        """Whether the fingers are still on their way (neither there nor stalled)."""
        return not math.isclose(self.opening, self._limit(), abs_tol=1e-9)

    @property
    def stalled(self) -> bool:
        """Whether closing stopped on the object, short of the commanded opening."""
        return self._caught

    def command(self, opening: float) -> None:
        """Head for ``opening`` m (clamped to 0..max_opening); opening wider lets go of the object."""
        self.target = min(max(opening, 0.0), self.max_opening)
        if self.target > self.opening:
            self._caught = False

    def advance(self, dt: float) -> None:
        """``dt`` s have passed: move towards the target, stopping on the object when closing onto it."""
        limit = self._limit()
        step = self.speed * dt
        self.opening = min(self.opening + step, limit) if limit > self.opening else max(self.opening - step, limit)
        if self.object_width > 0.0 and self.target < self.object_width and math.isclose(self.opening, self.object_width, abs_tol=1e-12):
            self._caught = True

    def slip(self) -> None:
        """The object slips out: closing fingers close on (a ``slip`` fault)."""
        self.object_width = 0.0
        self._caught = False

    def _limit(self) -> float:
        """Where the fingers will stop: the target, or the object when closing onto it from wider."""
        if self.target >= self.opening:
            return self.target
        if self._caught:
            return self.opening
        if self.object_width > 0.0 and self.opening > self.object_width:
            return max(self.target, self.object_width)
        return self.target
