"""The HIRO's transport: the hrpsys calls the driver makes, and the fake controller that answers them.

:class:`HiroTransport` is the seam: the calls of hrpsys' ``SequencePlayerService`` and
``RobotHardwareService`` (through hironx_ros_bridge's ``HIRONX`` client, ``hrpsys_config.py``) the
driver needs, in their units (rad, s) and with hironx's group and joint names. A transport for the
real robot implements these methods on a connected ``HIRONX`` (``robot.seq_svc``, ``robot.rh_svc``,
the I/O calls) and raises :class:`~clutterbt.backends.driver.transport.TransportError` where a call
returns False or the link fails; nothing else in the driver changes.

:class:`FakeHrpsys` is the shipped transport: a fake controller on a virtual clock. Each joint group
is the kit's kinematic arm (:class:`~clutterbt.backends.driver.fake.FakeJointGroup`) playing the
postures it is sent, in time, linearly between them (what the sequence player does in LINEAR mode);
``clearOfGroup`` decelerates the group to rest within its acceleration limits; the digital outputs
drive a suction model whose pressure sensor seals or not as configured; faults can be injected
(``blocked``, ``estop``, ``lost_seal``). Where it differs from hrpsys: a pattern sent while another
plays replaces it (hrpsys queues it: the driver clears the group first, so both agree), and it
plays only LINEAR interpolation (it refuses a pattern before ``setInterpolationMode("LINEAR")``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..driver.clock import StepClock
from ..driver.fake import FakeFault, FakeJointGroup, SuctionModel, postures_trajectory
from ..driver.transport import Transport, TransportError
from ..robot_model import RobotModel
from .config import DIO_BITS, GROUPS, HIRONX_GROUPS, SUCTION_BLOW_OFF_PIN, SUCTION_DRAW_IN_PIN

__all__ = ["FakeHrpsys", "HiroState", "HiroTransport"]


@dataclass(frozen=True)
class HiroState:
    """``RobotHardwareService.getStatus()`` as the driver reads it (hrpsys' ``RobotState``).

    Attributes:
        angle: the measured joint angles, rad, the 15 joints of ``HIRONX.Groups`` in order.
        servo_on: per joint, whether its servo is on (``servoState`` bit 1).
    """

    angle: tuple[float, ...]
    servo_on: tuple[bool, ...]


class HiroTransport(Transport, Protocol):
    """The hrpsys calls of the HIRO driver (see the module docstring); each raises TransportError when the robot refuses."""

    def set_interpolation_mode(self, mode: str) -> None:
        """``seq_svc.setInterpolationMode(OpenHRP.SequencePlayerService.<mode>)``: ``LINEAR`` or ``HOFFARBIB``."""
        ...

    def play_pattern_of_group(self, gname: str, pos: Sequence[Sequence[float]], tm: Sequence[float]) -> None:
        """``seq_svc.playPatternOfGroup(gname, pos, tm)``: the postures ``pos`` (rad, the group's joints), each reached ``tm`` s after the one before."""
        ...

    def clear_of_group(self, gname: str, tm: float) -> None:
        """``seq_svc.clearOfGroup(gname, tm)``: drop the group's pattern and come to rest in ``tm`` s."""
        ...

    def get_actual_state(self) -> HiroState:
        """``rh_svc.getStatus()`` (``HIRONX.getActualState()``): the measured angles and servo states."""
        ...

    def write_digital_output_with_mask(self, dout: Sequence[int], mask: Sequence[int]) -> None:
        """``writeDigitalOutputWithMask(dout, mask)``: set the output bits flagged in ``mask`` (32 bits each) to ``dout``'s."""
        ...

    def read_vacuum_kpa(self) -> float:
        """The right hand's nozzle pressure sensor, kPa absolute (hrpsys' RobotHardware has digital I/O only: see the driver's table)."""
        ...


class FakeHrpsys:
    """The fake controller of the HIRO (see the module docstring).

    Args:
        model: the shared robot model (limits; the fake's joints start at ``start``).
        period: the controller's period, s (its clock's step; the postures' spacing).
        start: where the joints start, rad, by name (every joint of ``HIRONX_GROUPS``).
        seals: the suction model: whether the vacuum seals when it is on.
        faults: faults it will have (``blocked`` with an arm's name or a hironx group, ``estop``, ``lost_seal``).

    Raises:
        ValueError: a fault this robot cannot have (``slip``: it has no gripper), or that names no group.
    """

    def __init__(self, model: RobotModel, period: float, start: Mapping[str, float], seals: bool = True, faults: Iterable[FakeFault] = ()) -> None:
        self._clock = StepClock(period)
        self._asked = 0.0
        self._groups = {
            gname: FakeJointGroup(gname, names, model.joint_limits, self._clock, np.array([start[n] for n in names], dtype=np.float64))
            for gname, names in HIRONX_GROUPS
        }
        self._suction = SuctionModel(seals, self._clock.now())
        self._dout = [0] * DIO_BITS
        self._servo_on = True
        self.interpolation = "HOFFARBIB"
        """The sequence player's interpolation mode (hrpsys' default until the driver sets LINEAR)."""
        self._pending: list[FakeFault] = []
        for fault in faults:
            self.inject(fault)
        self.closed = False

    # -- faults ------------------------------------------------------------------------------------

    def inject(self, fault: FakeFault) -> None:
        """Have ``fault`` from its time on (now, if that has passed).

        Raises:
            ValueError: ``slip`` (the HIRO has no gripper), or a ``blocked`` fault naming no group.
        """
        if fault.kind == "slip":
            raise ValueError("fault slip: the hiro has no gripper (its faults: blocked:ARM, estop, lost_seal)")
        if fault.kind == "blocked" and GROUPS.get(fault.device, fault.device) not in self._groups:
            raise ValueError(f"fault blocked:{fault.device}: no such arm (arms: {', '.join(GROUPS)}; groups: {', '.join(self._groups)})")
        self._pending.append(fault)
        self._pending.sort(key=lambda f: f.at)
        self._apply_due()

    def _apply_due(self) -> None:
        now = self._clock.now()
        while self._pending and self._pending[0].at <= now + 1e-9:
            fault = self._pending.pop(0)
            if fault.kind == "blocked":
                self._groups[GROUPS.get(fault.device, fault.device)].frozen = True
            elif fault.kind == "estop":
                self._servo_on = False
                for group in self._groups.values():
                    group.frozen = True
            elif fault.kind == "lost_seal":
                self._suction.lose_seal(now)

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
            self._clock.skip(stop - self._clock.steps)
            for group in self._groups.values():
                group.update()
            self._apply_due()

    def close(self) -> None:
        """Nothing to release; idempotent."""
        self.closed = True

    # -- hrpsys ------------------------------------------------------------------------------------

    def set_interpolation_mode(self, mode: str) -> None:
        """Set the interpolation mode (the fake plays LINEAR only)."""
        if mode not in ("LINEAR", "HOFFARBIB"):
            raise TransportError(f"setInterpolationMode: unknown mode {mode!r} (LINEAR, HOFFARBIB)")
        self.interpolation = mode

    def play_pattern_of_group(self, gname: str, pos: Sequence[Sequence[float]], tm: Sequence[float]) -> None:
        """Play the postures from where the group is, each ``tm`` s after the previous, replacing what plays."""
        group = self._group(gname, "playPatternOfGroup")
        if not self._servo_on:
            raise TransportError(f"playPatternOfGroup({gname}): the servos are off (emergency stop?)")
        if self.interpolation != "LINEAR":
            raise TransportError(f"playPatternOfGroup({gname}): the fake controller plays LINEAR interpolation only (set: {self.interpolation})")
        postures = np.asarray(pos, dtype=np.float64)
        durations = np.asarray(tm, dtype=np.float64)
        if postures.ndim != 2 or postures.shape[1] != len(group.joint_names) or durations.shape != (len(postures),):
            raise TransportError(
                f"playPatternOfGroup({gname}): expected postures of {len(group.joint_names)} angles and one time each, "
                f"got {postures.shape} postures and {durations.shape} times"
            )
        if len(postures) == 0 or not np.all(durations > 0.0):
            raise TransportError(f"playPatternOfGroup({gname}): a pattern needs at least one posture and positive times")
        group.play(postures_trajectory(group.joint_names, group.positions, postures, durations, group.velocities))

    def clear_of_group(self, gname: str, tm: float) -> None:
        """Drop the group's pattern and decelerate to rest within its acceleration limits (``tm`` is the driver's estimate of that time)."""
        self._group(gname, "clearOfGroup").stop()

    def get_actual_state(self) -> HiroState:
        """The joints where the kinematic model has them, in ``HIRONX.Groups`` order, and the servos."""
        angle = tuple(float(q) for gname, _ in HIRONX_GROUPS for q in self._groups[gname].positions)
        return HiroState(angle, (self._servo_on,) * len(angle))

    def write_digital_output_with_mask(self, dout: Sequence[int], mask: Sequence[int]) -> None:
        """Set the flagged bits; the suction follows pins 25 (draw in) and 26 (blow-off)."""
        if len(dout) != DIO_BITS or len(mask) != DIO_BITS:
            raise TransportError(f"writeDigitalOutputWithMask: dout and mask must be {DIO_BITS} bits each, got {len(dout)} and {len(mask)}")
        for bit, (value, flagged) in enumerate(zip(dout, mask, strict=True)):
            if flagged:
                self._dout[bit] = 1 if value else 0
        draw_in, blow_off = self._dout[SUCTION_DRAW_IN_PIN - 1], self._dout[SUCTION_BLOW_OFF_PIN - 1]
        self._suction.set_vacuum(bool(draw_in) and not blow_off, self._clock.now())

    def read_vacuum_kpa(self) -> float:
        """The suction model's pressure now, kPa."""
        return self._suction.pressure(self._clock.now())

    # -- for tests ---------------------------------------------------------------------------------

    @property
    def digital_outputs(self) -> tuple[int, ...]:
        """The 32 output bits as last written."""
        return tuple(self._dout)

    def group_busy(self, gname: str) -> bool:
        """Whether the group is playing a pattern or a stop."""
        return self._group(gname, "group_busy").busy

    def _group(self, gname: str, call: str) -> FakeJointGroup:
        group = self._groups.get(gname)
        if group is None:
            raise TransportError(f"{call}: no joint group {gname!r} (groups: {', '.join(self._groups)})")
        return group
