"""Where a run's wall time goes: each node's own time in its ticks, and the backend's ``advance``.

The runner measures with :func:`time.perf_counter` and adds up; nothing is patched. A node's own
time is measured between py_trees' yields of one tick: a :class:`NodeTimer` visitor is called
each time a node has been ticked, and the time since the previous call (or the start of the
tick) is that node's. For a leaf this is its ``initialise``, ``update`` and ``terminate`` (a
``Perceive``'s perception, a planner's planning); for a composite or decorator its own
bookkeeping between children (microseconds). A node pre-empted by its parent is terminated
before the next yield, so the cancelling is charged to the node ticked next. ``advance`` is the
runner's call of the clock's ``advance(dt)`` between ticks: physics on a simulator, waiting on
hardware or on a wall clock, nothing on a virtual clock.

The figures go to ``summary.json`` and the ``end`` event as ``timing`` (:meth:`RunTiming.to_json`,
docs/runs.md); benchmarks split a run's wall time from them.
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import py_trees

__all__ = ["SLOWEST_TICKS", "NodeTimer", "RunTiming", "SlowTick"]

SLOWEST_TICKS = 5
"""How many of the run's slowest ticks :meth:`RunTiming.to_json` lists."""


@dataclass(order=True, frozen=True)
class SlowTick:
    """One tick's wall time (s) and its slowest node (path and own seconds); ordered by ``seconds``."""

    seconds: float
    tick: int = field(compare=False)
    node: str = field(compare=False)
    node_seconds: float = field(compare=False)


@dataclass
class RunTiming:
    """Wall seconds of one run, added up by the runner.

    Attributes:
        node_seconds: each node's own seconds (see the module docstring), by index in the tree's pre-order.
        node_ticks: how many ticks each node was ticked in, by the same index.
        tick_seconds: seconds inside ``tree.tick()`` (the nodes' own time plus py_trees' dispatch).
        record_seconds: seconds recording what each tick changed (status events, the run log).
        advance_seconds: seconds in the clock's ``advance`` between ticks; ``advance_calls`` how many.
        slowest: the :data:`SLOWEST_TICKS` slowest ticks so far (a min-heap on seconds).
    """

    node_seconds: list[float]
    node_ticks: list[int]
    tick_seconds: float = 0.0
    record_seconds: float = 0.0
    advance_seconds: float = 0.0
    advance_calls: int = 0
    slowest: list[SlowTick] = field(default_factory=list)

    @classmethod
    def for_nodes(cls, count: int) -> RunTiming:
        """Zeroed figures for a tree of ``count`` nodes."""
        return cls([0.0] * count, [0] * count)

    def add_tick(self, tick: int, seconds: float, own: Sequence[tuple[int, float]], paths: Sequence[str]) -> None:
        """Count one tick of ``seconds`` whose nodes (index, own seconds) are ``own``; keep it if among the slowest."""
        self.tick_seconds += seconds
        slowest_index, slowest_seconds = -1, -1.0
        for index, spent in own:
            self.node_seconds[index] += spent
            self.node_ticks[index] += 1
            if spent > slowest_seconds:
                slowest_index, slowest_seconds = index, spent
        if len(self.slowest) < SLOWEST_TICKS or seconds > self.slowest[0].seconds:
            entry = SlowTick(seconds, tick, paths[slowest_index] if slowest_index >= 0 else "", max(slowest_seconds, 0.0))
            if len(self.slowest) < SLOWEST_TICKS:
                heapq.heappush(self.slowest, entry)
            else:
                heapq.heapreplace(self.slowest, entry)

    def add_advance(self, seconds: float) -> None:
        """Count one call of the clock's ``advance`` that took ``seconds``."""
        self.advance_seconds += seconds
        self.advance_calls += 1

    def seconds_by_type(self, types: Sequence[str]) -> dict[str, float]:
        """Own seconds summed per node type (``types[i]`` is node ``i``'s), largest first; types never ticked left out."""
        totals: dict[str, float] = {}
        for node_type, seconds, ticks in zip(types, self.node_seconds, self.node_ticks, strict=True):
            if ticks:
                totals[node_type] = totals.get(node_type, 0.0) + seconds
        return dict(sorted(totals.items(), key=lambda item: -item[1]))

    def to_json(self, paths: Sequence[str], types: Sequence[str]) -> dict[str, Any]:
        """The figures as ``summary.json`` and the ``end`` event hold them (seconds rounded to µs; docs/runs.md)."""
        nodes = {
            path: {"type": node_type, "s": round(seconds, 6), "ticks": ticks}
            for path, node_type, seconds, ticks in sorted(
                zip(paths, types, self.node_seconds, self.node_ticks, strict=True), key=lambda item: -item[2]
            )
            if ticks
        }
        return {
            "tick_s": round(self.tick_seconds, 6),
            "nodes_s": round(sum(self.node_seconds), 6),
            "record_s": round(self.record_seconds, 6),
            "advance_s": round(self.advance_seconds, 6),
            "advance_calls": self.advance_calls,
            "by_type": {name: round(seconds, 6) for name, seconds in self.seconds_by_type(types).items()},
            "nodes": nodes,
            "slowest_ticks": [
                {"tick": s.tick, "s": round(s.seconds, 6), "node": s.node, "node_s": round(s.node_seconds, 6)}
                for s in sorted(self.slowest, reverse=True)
            ],
        }


class NodeTimer(py_trees.visitors.VisitorBase):
    """A py_trees visitor that times each node's own share of a tick and remembers which nodes were ticked.

    ``index`` maps ``id(behaviour)`` to the node's index (nodes not in it, if any, are timed but not kept).
    After a tick, :attr:`ticked` lists the behaviours in the order py_trees yielded them and :attr:`own`
    their (index, own seconds).
    """

    def __init__(self, index: dict[int, int], now: Callable[[], float] = time.perf_counter) -> None:
        super().__init__(full=False)
        self._index = index
        self._now = now
        self._mark = 0.0
        self.ticked: list[py_trees.behaviour.Behaviour] = []
        self.own: list[tuple[int, float]] = []

    def initialise(self) -> None:
        self.ticked.clear()
        self.own.clear()
        self._mark = self._now()

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        now = self._now()
        self.ticked.append(behaviour)
        index = self._index.get(id(behaviour))
        if index is not None:
            self.own.append((index, now - self._mark))
        self._mark = now
