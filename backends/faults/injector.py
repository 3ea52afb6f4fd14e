"""Deciding, call by call, whether a planned fault strikes; and writing each one that does to the run log.

One :class:`Injector` per wrapped backend. The wrappers of the arms, tools and cameras ask it at
each opportunity (:meth:`Injector.strike`); it counts the opportunities of every planned fault,
draws from that fault's own seeded stream and logs what it injects as a ``fault`` event (``what``:
``injected <class>``, ``device``, ``reason``, ``injected: true``, ``call``) that the CLI prints, the
report lists and the timeline marks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import BackendDisconnected, BackendFailure
from .classes import FAULT_CLASSES
from .plan import FaultPlan, FaultSpec

if TYPE_CHECKING:
    from clutterbt.executive.backend import EventSink

__all__ = ["Injected", "Injector"]


@dataclass(frozen=True)
class Injected:
    """A fault that struck: its spec, the device, the opportunity's number (1-based) and the clock's time, s."""

    spec: FaultSpec
    device: str
    call: int
    t: float

    def to_json(self) -> dict[str, Any]:
        """For ``info()`` and the summary."""
        return {"fault": self.spec.fault, "device": self.device, "call": self.call, "t": round(self.t, 4)}


class Injector:
    """Counts opportunities and decides strikes for every fault of ``plan`` (see the module docstring).

    Args:
        plan: the faults and the seed.
        now: the backend's clock, s.
    """

    def __init__(self, plan: FaultPlan, now: Callable[[], float]) -> None:
        self.plan = plan
        self._now = now
        self._rngs = [np.random.default_rng([plan.seed, index]) for index in range(len(plan.faults))]
        self._calls = [0] * len(plan.faults)
        self._struck = [0] * len(plan.faults)
        self._sink: EventSink | None = None
        self._disconnected: str | None = None
        self._suspended = False
        self.on_disconnect: Callable[[], None] | None = None
        """Called once when a disconnect strikes (the backend stops its arms, as a controller's watchdog would)."""
        self.injected: list[Injected] = []
        """Every fault that struck, in order."""

    def attach(self, sink: EventSink) -> None:
        """Log injected faults to ``sink`` from now on."""
        self._sink = sink

    def now(self) -> float:
        """The backend's clock, s."""
        return self._now()

    @property
    def disconnected(self) -> bool:
        """Whether a ``disconnect`` fault has struck: every later call raises."""
        return self._disconnected is not None

    def guard(self, device: str, call: str) -> None:
        """Before any call ``call`` on ``device``: raise the planned ``backend_exception`` or ``disconnect``, if one strikes.

        Raises:
            BackendDisconnected: a disconnect struck now or earlier.
            BackendFailure: a backend exception struck now.
        """
        if self._suspended:
            return
        if self._disconnected is not None:
            raise BackendDisconnected(f"{device}.{call}: {self._disconnected}")
        spec = self.strike("call", device)
        if spec is None:
            return
        if spec.fault == "disconnect":
            self._disconnected = f"the robot disconnected at t = {self._now():.2f} s (injected)"
            if self.on_disconnect is not None:
                self.on_disconnect()
            raise BackendDisconnected(f"{device}.{call}: {self._disconnected}")
        raise BackendFailure(f"{device}.{call} raised a driver error (injected backend_exception)")

    @contextmanager
    def suspended(self) -> Iterator[None]:
        """No fault strikes and no call raises inside (the end-of-run checks read the robot as it is)."""
        self._suspended = True
        try:
            yield
        finally:
            self._suspended = False

    def strike(self, site: str, device: str) -> FaultSpec | None:
        """An opportunity at ``site`` on ``device``: the first planned fault of that site that strikes now, or None.

        Every fault of the site whose device matches counts the opportunity (and draws, when it
        has a probability), whether or not an earlier one struck, so the draws do not depend on
        the order of the plan.
        """
        if self._suspended:
            return None
        hit: FaultSpec | None = None
        t = self._now()
        for index, spec in enumerate(self.plan.faults):
            if spec.site != site or (spec.device and spec.device != device):
                continue
            self._calls[index] += 1
            draw = float(self._rngs[index].random()) if spec.probability < 1.0 else 0.0
            if hit is not None or (spec.limit and self._struck[index] >= spec.limit):
                continue
            if spec.at_call is not None and self._calls[index] != spec.at_call:
                continue
            if spec.at_time is not None and t < spec.at_time:
                continue
            if draw >= spec.probability and spec.probability < 1.0:
                continue
            self._struck[index] += 1
            hit = spec
            self._record(Injected(spec, device, self._calls[index], t))
        return hit

    def _record(self, injected: Injected) -> None:
        self.injected.append(injected)
        if self._sink is not None:
            summary = FAULT_CLASSES[injected.spec.fault].summary
            self._sink.emit(
                "fault",
                what=f"injected {injected.spec.fault}",
                device=injected.device,
                reason=summary,
                message=f"injected {injected.spec.fault} on {injected.device} (call {injected.call}): {summary}",
                injected=True,
                fault=injected.spec.fault,
                call=injected.call,
                params=dict(injected.spec.params),
            )
