"""The run folder's event log: one JSON object per line, in the order things happened.

Each line has ``event`` (its kind), ``tick`` and ``t`` (the run's clock, seconds) and the
kind's own fields. Kinds written by the runner: ``tree`` (the structure, first line),
``start``, ``status`` (a node's status or feedback message changed: ``node``, ``old``,
``new``, ``feedback``),
``write`` (a blackboard write), ``log``, ``error``, ``halt`` and ``end``. Backends add
``command``, ``result`` and ``fault``. Large values are summarised (:func:`summarise`).
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import sys
from contextlib import nullcontext
from pathlib import Path
from typing import IO, Any

MAX_TEXT = 300
MAX_ITEMS = 32

REPR_ARRAY_THRESHOLD = 64
"""Arrays with more elements than this are printed summarised (numpy's ``...``) inside a cut ``repr``.

A cut repr keeps only :data:`MAX_TEXT` characters, but numpy prints every element of an array up to
its default threshold of 1000 elements first: a perception result's dataclasses hold dozens of
point arrays, and printing them cost ~0.4 s per Perceive (more than the perception itself)."""


def summarise(value: Any, depth: int = 0) -> Any:
    """A JSON-able, bounded summary of ``value``.

    Scalars stay as they are (non-finite floats become strings); long text is cut;
    arrays (anything with ``shape`` and ``dtype``) become their shape, dtype and, when
    small, values; containers keep up to :data:`MAX_ITEMS` items; dataclasses become their
    class name and summarised fields; everything else its cut ``repr``.
    """
    if value is None or isinstance(value, (bool, int)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, str):
        return value if len(value) <= MAX_TEXT else value[: MAX_TEXT - 3] + "..."
    if isinstance(value, enum.Enum):
        return str(value.value) if isinstance(value.value, (str, int)) else value.name
    if depth >= 4:
        return _cut_repr(value)
    shape = getattr(value, "shape", None)
    if shape is not None and hasattr(value, "dtype"):
        size = int(getattr(value, "size", 0))
        summary: dict[str, Any] = {"array": list(shape), "dtype": str(value.dtype)}
        if 0 < size <= 16:
            summary["values"] = summarise(value.tolist(), depth + 1)
        return summary
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {f.name: summarise(getattr(value, f.name), depth + 1) for f in dataclasses.fields(value)[:MAX_ITEMS]}
        return {"type": type(value).__name__, **fields}
    if isinstance(value, dict):
        items = list(value.items())
        out = {str(k): summarise(v, depth + 1) for k, v in items[:MAX_ITEMS]}
        if len(items) > MAX_ITEMS:
            out["..."] = f"{len(items) - MAX_ITEMS} more"
        return out
    if isinstance(value, (list, tuple, set, frozenset)):
        items_list = list(value)
        out_list = [summarise(v, depth + 1) for v in items_list[:MAX_ITEMS]]
        if len(items_list) > MAX_ITEMS:
            out_list.append(f"... {len(items_list) - MAX_ITEMS} more")
        return out_list
    return _cut_repr(value)


def _cut_repr(value: Any) -> str:
    """``repr(value)`` cut to :data:`MAX_TEXT` characters, large arrays in it summarised (see :data:`REPR_ARRAY_THRESHOLD`)."""
    # Only when numpy is loaded (no numpy, no arrays): the executive itself does not import it.
    numpy = sys.modules.get("numpy")
    with numpy.printoptions(threshold=REPR_ARRAY_THRESHOLD) if numpy is not None else nullcontext():
        text = repr(value)
    return text if len(text) <= MAX_TEXT else text[: MAX_TEXT - 3] + "..."


class EventLog:
    """Writes ``events.jsonl``; also an :class:`~.backend.EventSink` for nodes and backends.

    ``tick`` and ``t`` are stamped from :attr:`tick` and the clock function, which the
    runner keeps current. Lines are flushed at every tick end and on close.
    """

    def __init__(self, path: Path | None, clock: Any = None) -> None:
        self.path = path
        self.tick = 0
        self._clock = clock
        self._file: IO[str] | None = None
        self.counts: dict[str, int] = {}
        self.listeners: list[Any] = []

    def open(self) -> None:
        """Create the file (and its folder)."""
        if self.path is not None and self._file is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = self.path.open("w", encoding="utf-8")

    def set_clock(self, clock: Any) -> None:
        """Stamp events with ``clock.now()`` from now on."""
        self._clock = clock

    VERBATIM_EVENTS = frozenset({"tree", "perception", "sweep_plan", "verification_view"})
    """Events whose fields are JSON-ready and written whole, not summarised: a tree's structure must be
    complete for replay and the report (a 59-node tree was cut at 32), and so must a sweep's path."""

    def emit(self, event: str, **fields: Any) -> None:
        """Record one event (fields are summarised, except for :attr:`VERBATIM_EVENTS`)."""
        self.counts[event] = self.counts.get(event, 0) + 1
        record: dict[str, Any] = {"event": event, "tick": self.tick}
        if self._clock is not None:
            record["t"] = round(float(self._clock.now()), 6)
        verbatim = event in self.VERBATIM_EVENTS
        for key, value in fields.items():
            record[key] = value if verbatim else summarise(value)
        for listener in self.listeners:
            listener(record)
        if self._file is not None:
            self._file.write(json.dumps(record, separators=(",", ":")) + "\n")

    def flush(self) -> None:
        """Flush buffered lines to disk."""
        if self._file is not None:
            self._file.flush()

    def close(self) -> None:
        """Flush and close; idempotent."""
        if self._file is not None:
            self._file.close()
            self._file = None


def read_events(path: Path) -> list[dict[str, Any]]:
    """Every event of an ``events.jsonl`` file; a torn last line (a killed run) is skipped."""
    events: list[dict[str, Any]] = []
    with path.open(encoding="utf-8") as stream:
        for raw in stream:
            line = raw.strip()
            if not line:
                continue
            try:
                events.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return events
