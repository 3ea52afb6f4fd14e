"""The suction nozzle and the gripper behind the fault injector.

What the tree sees is what a faulty tool would report; what is forwarded to the wrapped tool is
what a faulty tool would physically do, so the simulation's object really stays in the bin (no
seal), really drops (a lost seal, a slip) or is never grasped (fingers closing on nothing).
"""

from __future__ import annotations

from ..driver.action import Action
from ..protocols import ActionHandle, Gripper, Suction
from ..types import ActionStatus
from .injector import Injector

__all__ = ["CLOSE_ON_NOTHING_S", "FaultyGripper", "FaultySuction"]

CLOSE_ON_NOTHING_S = 1.0
"""How long fingers closing on nothing take to meet, s."""


class FaultySuction:
    """A :class:`~clutterbt.backends.protocols.Suction` that may not seal, lose its seal or read a stuck pressure.

    Args:
        inner: the wrapped nozzle.
        injector: decides the faults.
    """

    def __init__(self, inner: Suction, injector: Injector) -> None:
        self.inner = inner
        self._injector = injector
        self._on: bool | None = None  # commanded by the tree; None: as the wrapped nozzle says
        self._lose_at: float | None = None
        self._stuck: float | None = None

    def set(self, on: bool) -> None:
        self._injector.guard("suction", "set")
        self._on = on
        self._lose_at = None
        if on:
            spec = self._injector.strike("suction_on", "suction")
            if spec is not None and spec.fault == "suction_never_seals":
                if self.inner.is_on:
                    self.inner.set(False)  # nothing is drawn in: the object stays where it is
                return  # the command never reaches the vacuum (a dead valve, no supply)
            if spec is not None and spec.fault == "seal_lost":
                self._lose_at = self._injector.now() + spec.params["after"]
        self.inner.set(on)

    @property
    def is_on(self) -> bool:
        self._injector.guard("suction", "is_on")
        return self.inner.is_on if self._on is None else self._on

    def pressure_kpa(self) -> float:
        self._injector.guard("suction", "pressure_kpa")
        spec = self._injector.strike("pressure", "suction")
        if spec is not None and spec.fault == "pressure_stuck":
            self._stuck = spec.params["kpa"]
        if self._stuck is not None:
            return self._stuck
        return self.inner.pressure_kpa()  # off (no seal, a lost one): the wrapped nozzle reads the air

    def update(self, now: float) -> None:
        """The clock moved to ``now``: a planned seal loss happens (the vacuum fails; the object drops)."""
        if self._lose_at is not None and now >= self._lose_at:
            self._lose_at = None
            self.inner.set(False)


class FaultyGripper:
    """A :class:`~clutterbt.backends.protocols.Gripper` whose fingers may close on nothing or let the object slip.

    Args:
        inner: the wrapped gripper.
        injector: decides the faults.
    """

    def __init__(self, inner: Gripper, injector: Injector) -> None:
        self.inner = inner
        self._injector = injector
        self._empty: Action | None = None  # closing on nothing: the fingers meet, the wrapped gripper does not move
        self._empty_until = 0.0
        self._slip_after: float | None = None
        self._closing: ActionHandle | None = None
        self._slip_at: float | None = None
        self._slipped = False

    def open(self) -> ActionHandle:
        self._injector.guard("gripper", "open")
        self._empty, self._slip_after, self._closing, self._slip_at, self._slipped = None, None, None, None, False
        return self.inner.open()

    def close(self) -> ActionHandle:
        self._injector.guard("gripper", "close")
        spec = self._injector.strike("gripper_close", "gripper")
        if spec is not None and spec.fault == "gripper_closes_on_nothing":
            self._empty = Action()
            self._empty_until = self._injector.now() + CLOSE_ON_NOTHING_S
            return self._empty
        handle = self.inner.close()
        if spec is not None and spec.fault == "gripper_slip":
            self._slip_after, self._closing = spec.params["after"], handle
        return handle

    def width(self) -> float:
        self._injector.guard("gripper", "width")
        if self._empty is not None or self._slipped:
            return 0.0
        return self.inner.width()

    def grasp_detected(self) -> bool:
        self._injector.guard("gripper", "grasp_detected")
        if self._empty is not None or self._slipped:
            return False
        return self.inner.grasp_detected()

    def update(self, now: float) -> None:
        """The clock moved to ``now``: fingers closing on nothing meet; a planned slip happens (the object drops)."""
        if self._empty is not None and self._empty.status() is ActionStatus.RUNNING and now >= self._empty_until:
            self._empty.finish(ActionStatus.SUCCEEDED)
        if self._closing is not None and self._slip_after is not None and self._closing.status().done:
            self._slip_at, self._closing = now + self._slip_after, None
        if self._slip_at is not None and now >= self._slip_at:
            self._slip_at, self._slipped = None, True
            self.inner.open()  # the object slips out of the fingers (the wrapped gripper lets it go)
