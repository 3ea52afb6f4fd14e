"""The run's clock: what ``now()`` means for timeouts, waits and the run log.

A backend is its own clock (sim time in simulation, the robot's time on hardware). Without
one, the runner uses :class:`WallClock` (real time passes between ticks) or
:class:`VirtualClock` (time jumps by each ``advance``, so a tree of mocks or pure logic
runs as fast as the CPU allows, deterministically).
"""

from __future__ import annotations

import time
from typing import Protocol, runtime_checkable


@runtime_checkable
class Clock(Protocol):
    """A monotonic clock in seconds that the runner advances between ticks."""

    def now(self) -> float:
        """Seconds since the clock's epoch (the start of the run for the built-in clocks)."""
        ...

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass (sleeping, stepping physics or jumping)."""
        ...


class WallClock:
    """Real time.

    ``advance(dt)`` sleeps until ``dt`` after the previous advance, so the tick period
    holds even when ticks take time (and never sleeps when they run late).
    """

    def __init__(self) -> None:
        self._start = time.monotonic()
        self._next = self._start

    def now(self) -> float:
        return time.monotonic() - self._start

    def advance(self, dt: float) -> None:
        self._next = max(self._next + dt, time.monotonic())
        delay = self._next - time.monotonic()
        if delay > 0:
            time.sleep(delay)


class VirtualClock:
    """Simulated time that only moves when advanced; starts at ``start`` seconds."""

    def __init__(self, start: float = 0.0) -> None:
        self._now = start

    def now(self) -> float:
        return self._now

    def advance(self, dt: float) -> None:
        if dt < 0:
            raise ValueError(f"cannot advance a clock by a negative duration ({dt} s)")
        self._now += dt
