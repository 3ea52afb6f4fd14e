"""The run folder's event log: one JSON object per line, in the order things happened.

Each line has ``event`` (its kind), ``tick`` and ``t`` (the run's clock, seconds) and the
kind's own fields. Kinds written by the runner: ``tree`` (the structure, first line),
``start``, ``status`` (a node's status or feedback message changed: ``node``, ``old``,
``new``, ``feedback``),
``write`` (a blackboard write), ``log``, ``error``, ``halt`` and ``end``. Backends add
``command``, ``result`` and ``fault``; nodes add their own kinds.

Large values are summarised (:func:`summarise`) so a line stays small, unless the emitter wraps a
field's value in :func:`verbatim`: then it is written whole (:func:`whole`), however long. The
emitter chooses, field by field; the log knows no event kinds (the runner's tree structure is
one such field, so replay and the report see every node).
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import sys
from contextlib import nullcontext
from dataclasses import dataclass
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


@dataclass(frozen=True)
class Verbatim:
    """A field value the run log writes whole (:func:`whole`), not summarised: make one with :func:`verbatim`."""

    value: Any


def verbatim(value: Any) -> Verbatim:
    """Mark ``value`` to be logged whole: ``self.emit("sweep_plan", path=verbatim(path))``.

    For what a reader needs complete (a tree's structure for replay, a sweep's waypoints for the
    report). Keep it to data of bounded size: every item is written.
    """
    return Verbatim(value)


def whole(value: Any) -> Any:
    """``value`` as JSON-able data, nothing cut: what :class:`Verbatim` fields are written as.

    Arrays (``shape`` and ``dtype``) become nested lists (``tolist()``), tuples and sets lists,
    mapping keys strings, dataclasses mappings of their fields, enums their value, non-finite
    floats strings; anything else its full ``repr``.
    """
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, enum.Enum):
        return whole(value.value) if isinstance(value.value, (str, int, float)) else value.name
    if hasattr(value, "shape") and hasattr(value, "dtype") and hasattr(value, "tolist"):
        return whole(value.tolist())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: whole(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): whole(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set, frozenset)):
        return [whole(v) for v in value]
    return repr(value)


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

    @property
    def run_folder(self) -> Path | None:
        """The folder ``events.jsonl`` is written in (where plugins may write their own files), or None without a file (:class:`~.backend.RunFolderSink`)."""
        return self.path.parent if self.path is not None else None

    def open(self) -> None:
        """Create the file (and its folder)."""
        if self.path is not None and self._file is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = self.path.open("w", encoding="utf-8")

    def set_clock(self, clock: Any) -> None:
        """Stamp events with ``clock.now()`` from now on."""
        self._clock = clock

    def emit(self, event: str, **fields: Any) -> None:
        """Record one event: each field summarised (:func:`summarise`), or written whole when wrapped in :func:`verbatim`."""
        self.counts[event] = self.counts.get(event, 0) + 1
        record: dict[str, Any] = {"event": event, "tick": self.tick}
        if self._clock is not None:
            record["t"] = round(float(self._clock.now()), 6)
        for key, value in fields.items():
            record[key] = whole(value.value) if isinstance(value, Verbatim) else summarise(value)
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
