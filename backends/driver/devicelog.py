"""The device log: where a backend's devices report their commands, results and faults.

Every device of a backend (an arm, the suction nozzle, the gripper) writes to one
:class:`DeviceLog`. It keeps the faults until the backend's ``faults()`` takes them, and forwards
every entry as an event to the run log's sink when one is attached
(:meth:`clutterbt.backends.protocols.RobotBackend.attach_event_sink`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ..types import Fault

if TYPE_CHECKING:
    from clutterbt.executive.backend import EventSink

__all__ = ["DeviceLog"]


class DeviceLog:
    """Collects the faults of a backend's devices and reports events to the attached sink, if any.

    Events (see :class:`clutterbt.executive.backend.EventSink`): ``command`` (a device was asked
    to do something), ``result`` (how it ended), ``fault`` (something refused or detected); every
    event has the fields ``device`` and ``what``, results and faults also ``reason``. A fault's
    ``what`` is its code.

    Args:
        clock: the time of a fault, seconds (the backend's ``now``).
    """

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self._sink: EventSink | None = None
        self._faults: list[Fault] = []

    def attach(self, sink: EventSink | None) -> None:
        """Report to ``sink`` from now on (None: stop reporting)."""
        self._sink = sink

    def command(self, device: str, what: str, **fields: Any) -> None:
        """A command was given to ``device``."""
        if self._sink is not None:
            self._sink.emit("command", device=device, what=what, **fields)

    def result(self, device: str, what: str, status: str, reason: str = "", **fields: Any) -> None:
        """A command of ``device`` ended with ``status`` (``succeeded``, ``failed``, ``cancelled``...)."""
        if self._sink is not None:
            self._sink.emit("result", device=device, what=what, status=status, reason=reason, **fields)

    def fault(self, device: str, code: str, message: str) -> Fault:
        """Record a fault of ``device`` (``code`` e.g. ``velocity_limit``) and report it; returns it."""
        fault = Fault(code=code, message=message, stamp=self._clock(), device=device)
        self._faults.append(fault)
        if self._sink is not None:
            self._sink.emit("fault", device=device, what=code, reason=message)
        return fault

    def take_faults(self) -> list[Fault]:
        """The faults since the last call, oldest first (the list is cleared)."""
        faults, self._faults = self._faults, []
        return faults
