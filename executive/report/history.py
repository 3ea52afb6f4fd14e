"""What each leaf did over a run, from its ``status`` events: RUNNING spans and results, on the run's clock."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from clutterbt.executive.report.values import as_int, as_num

__all__ = ["LeafHistory", "Span", "leaf_histories"]

LEAF_KINDS = ("leaf", "mock")


@dataclass
class Span:
    """One stretch of a leaf being RUNNING, on the run's clock (seconds) and in ticks."""

    start_tick: int
    start_t: float
    end_tick: int
    end_t: float


@dataclass
class LeafHistory:
    """What one leaf did: its RUNNING spans and its results (tick, t in s, status, feedback)."""

    path: str
    name: str
    type: str
    spans: list[Span] = field(default_factory=list)
    results: list[tuple[int, float, str, str]] = field(default_factory=list)

    @property
    def running_s(self) -> float:
        """Seconds of the run's clock the leaf was RUNNING, over all its spans."""
        return sum(s.end_t - s.start_t for s in self.spans)


def leaf_histories(nodes: Sequence[Mapping[str, Any]], events: Iterable[Mapping[str, Any]]) -> list[LeafHistory]:
    """The RUNNING spans and results of every leaf (of ``nodes``, the tree event's entries) that ever left INVALID, in tree order.

    A leaf still RUNNING when the log ends (a killed run) has a span reaching the last event.
    """
    histories = {
        str(n["path"]): LeafHistory(str(n["path"]), str(n.get("name", "")), str(n.get("type", ""))) for n in nodes if n.get("kind") in LEAF_KINDS
    }
    current: dict[str, tuple[int, float] | None] = {}
    last_t = 0.0
    last_tick = 0
    for event in events:
        last_t = max(last_t, as_num(event.get("t"), last_t))
        last_tick = max(last_tick, as_int(event.get("tick")))
        history = histories.get(str(event.get("node"))) if event["event"] == "status" else None
        if history is None:
            continue
        tick, t, new = as_int(event.get("tick")), as_num(event.get("t")), str(event.get("new"))
        started = current.get(history.path)
        if new == "RUNNING" and started is None:
            current[history.path] = (tick, t)
        elif new != "RUNNING" and started is not None:
            history.spans.append(Span(started[0], started[1], tick, t))
            current[history.path] = None
        if new in ("SUCCESS", "FAILURE"):
            history.results.append((tick, t, new, str(event.get("feedback") or "")))
    for path, started in current.items():
        if started is not None:
            histories[path].spans.append(Span(started[0], started[1], last_tick, last_t))
    return [h for h in histories.values() if h.spans or h.results]
