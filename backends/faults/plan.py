"""A fault plan: which faults to inject, each with its trigger, and the seed of their randomness.

A :class:`FaultSpec` names a fault class (:data:`~.classes.FAULT_CLASSES`) and when it strikes
among that class's opportunities (the calls of its site):

- ``probability`` p: each opportunity strikes with probability p (seeded: one random stream per
  fault, from the plan's seed and the fault's index, so adding a fault does not change another's draws);
- ``at_call`` N: the N-th opportunity (1-based) strikes;
- ``at_time`` t: the first opportunity at or after t s on the backend's clock strikes;
- ``device``: only opportunities on that arm, tool or camera count (empty: any);
- ``times``: the most times it strikes (0: no limit; default 1 with ``at_call``/``at_time``,
  no limit otherwise).

With neither ``at_call`` nor ``at_time`` the probability alone decides (default 1: every opportunity).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from .classes import FAULT_CLASSES

__all__ = ["FaultPlan", "FaultSpec"]


@dataclass(frozen=True)
class FaultSpec:
    """One fault to inject (see the module docstring); ``params`` are the class's (:class:`~.classes.Param`), defaults filled in."""

    fault: str
    probability: float = 1.0
    at_call: int | None = None
    at_time: float | None = None
    device: str = ""
    times: int | None = None
    params: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self) -> None:
        if self.fault not in FAULT_CLASSES:
            raise ValueError(f"unknown fault class {self.fault!r} (classes: {', '.join(FAULT_CLASSES)})")
        if not (0.0 <= self.probability <= 1.0):
            raise ValueError(f"probability must be between 0 and 1, got {self.probability}")
        if self.at_call is not None and self.at_call < 1:
            raise ValueError(f"at_call counts calls from 1, got {self.at_call}")
        if self.at_time is not None and not (math.isfinite(self.at_time) and self.at_time >= 0.0):
            raise ValueError(f"at_time must be a finite number of seconds >= 0, got {self.at_time}")
        if self.times is not None and self.times < 0:
            raise ValueError(f"times must be >= 0 (0: no limit), got {self.times}")
        declared = FAULT_CLASSES[self.fault].params
        unknown = set(self.params) - set(declared)
        if unknown:
            raise ValueError(f"{self.fault} has no parameter {', '.join(sorted(unknown))} (its parameters: {', '.join(declared) or 'none'})")
        for name, value in self.params.items():
            spec = declared[name]
            if not (math.isfinite(value) and spec.minimum <= value <= spec.maximum):
                raise ValueError(f"{self.fault}.{name} must be between {spec.minimum:g} and {spec.maximum:g}, got {value}")
        object.__setattr__(self, "params", MappingProxyType({name: float(self.params.get(name, p.default)) for name, p in declared.items()}))

    @property
    def site(self) -> str:
        """The call site its class strikes (:data:`~.classes.SITES`)."""
        return FAULT_CLASSES[self.fault].site

    @property
    def limit(self) -> int:
        """The most times it strikes (0: no limit)."""
        if self.times is not None:
            return self.times
        return 1 if self.at_call is not None or self.at_time is not None else 0

    def describe(self) -> str:
        """The fault and its trigger in a few words (``protective_stop on right at call 2``)."""
        parts = [self.fault]
        if self.device:
            parts.append(f"on {self.device}")
        if self.at_call is not None:
            parts.append(f"at call {self.at_call}")
        if self.at_time is not None:
            parts.append(f"at t >= {self.at_time:g} s")
        if self.probability < 1.0:
            parts.append(f"with p = {self.probability:g}")
        return " ".join(parts)


@dataclass(frozen=True)
class FaultPlan:
    """The faults to inject and the ``seed`` of their random draws.

    ``controller`` holds faults for a stub driver's fake controller instead (``backends/driver/fake.py``,
    ``"blocked:right@4, lost_seal@10"``): inside the robot rather than at the contract (a blocked joint
    group is found by the driver's own tracking check). The factory hands them to the wrapped driver's
    ``faults`` option; the wrapper itself does not inject them.
    """

    faults: tuple[FaultSpec, ...] = ()
    seed: int = 0
    controller: str = ""
