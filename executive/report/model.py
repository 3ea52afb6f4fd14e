"""The run folder as the report reads it: summary, events, the tree's nodes, leaf histories and the clock at each tick.

:func:`load_run` reads ``summary.json``, ``events.jsonl`` and (when the tree event is missing or
cut) ``tree.txt`` into a :class:`RunModel`; missing or damaged files become notes shown on the
page, never exceptions. Contributed sections (:mod:`.contrib`) get the same model.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from clutterbt.executive.report.history import LeafHistory, leaf_histories
from clutterbt.executive.report.images import EmbeddedImage, embed_image
from clutterbt.executive.report.values import as_int, as_num

__all__ = ["RunModel", "load_run", "read_run_events", "read_summary"]


def read_run_events(path: Path) -> tuple[list[dict[str, Any]], list[str]]:
    """The events of ``events.jsonl`` and a note for every line that could not be read.

    Unlike :func:`~clutterbt.executive.runlog.read_events` (which skips a torn line silently, as
    replay must), the report says what it skipped, so a person knows the page is incomplete.
    """
    events: list[dict[str, Any]] = []
    notes: list[str] = []
    if not path.is_file():
        return events, [f"{path.name} is missing: no tree, timeline or events to show"]
    with path.open(encoding="utf-8", errors="replace") as stream:
        for number, raw in enumerate(stream, start=1):
            line = raw.strip()
            if not line:
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as error:
                notes.append(f"{path.name} line {number} skipped: not JSON ({error.msg})")
                continue
            if not isinstance(record, dict) or not isinstance(record.get("event"), str):
                notes.append(f"{path.name} line {number} skipped: not an event object")
                continue
            events.append(record)
    return events, notes


def read_summary(run_dir: Path) -> tuple[dict[str, Any], list[str]]:
    """``run_dir/summary.json`` as a mapping (empty when missing or unreadable) and a note saying why it is empty."""
    path = run_dir / "summary.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}, ["summary.json is missing: the header shows what events.jsonl says"]
    except (OSError, ValueError) as error:
        return {}, [f"summary.json could not be read ({type(error).__name__}): the header shows what events.jsonl says"]
    if not isinstance(data, dict):
        return {}, ["summary.json is not an object: ignored"]
    return data, []


@dataclass
class RunModel:
    """Everything the page is drawn from, taken from the run folder.

    Attributes:
        run_dir: the run folder.
        summary: ``summary.json`` (empty when missing).
        events: every readable event of ``events.jsonl``, in order.
        notes: what could not be read, shown in the header.
        nodes: the tree event's nodes (``path``, ``name``, ``kind``, ``type``, ``parent``), in pre-order.
        tree_name: the tree's name.
        last_tick: the last tick (or halt step) of the log.
        initial_tick: where the slider starts (for a halted run its last real tick).
        tick_times: the run's clock (s) at each tick ``0..last_tick``.
        leaves: what each leaf that ran did.
    """

    run_dir: Path
    summary: dict[str, Any]
    events: list[dict[str, Any]]
    notes: list[str]
    nodes: list[dict[str, Any]]
    tree_name: str
    last_tick: int
    initial_tick: int
    tick_times: list[float]
    leaves: list[LeafHistory]

    @property
    def end_time(self) -> float:
        """The run's last clock time (s), at least a little above zero so scales stay finite."""
        return max(self.tick_times[-1] if self.tick_times else 0.0, 1e-3)

    def events_of(self, *kinds: str) -> list[dict[str, Any]]:
        """The events of the given kinds, in order."""
        return [e for e in self.events if e["event"] in kinds]

    def image(self, relative: Any) -> EmbeddedImage | None:
        """The image an event names (a path relative to the run folder) embedded, or None (:func:`.images.embed_image`)."""
        return embed_image(self.run_dir, relative)


def load_run(run_dir: Path) -> RunModel:
    """Read ``run_dir`` into a :class:`RunModel` (missing or damaged files become notes)."""
    summary, notes = read_summary(run_dir)
    events, event_notes = read_run_events(run_dir / "events.jsonl")
    notes += event_notes
    tree = next((e for e in events if e["event"] == "tree"), None)
    raw_nodes = tree.get("nodes", []) if tree is not None else []
    nodes = [n for n in raw_nodes if isinstance(n, dict) and isinstance(n.get("path"), str)] if isinstance(raw_nodes, list) else []
    if tree is None and events:
        notes.append("events.jsonl has no tree event: the tree is shown from tree.txt, without the slider")
    elif isinstance(raw_nodes, list) and len(nodes) < len(raw_nodes):
        # Older logs cut long lists; tree.txt has every node in the same (pre-)order, so it can fill in the rest.
        rebuilt = _nodes_from_tree_txt(run_dir / "tree.txt")
        if len(rebuilt) > len(nodes) and [n["path"] for n in rebuilt[: len(nodes)]] == [n["path"] for n in nodes]:
            notes.append(
                f"the tree event lists only {len(nodes)} nodes (the log cut the list): the other {len(rebuilt) - len(nodes)} are taken from tree.txt"
            )
            nodes += rebuilt[len(nodes) :]
        else:
            notes.append(f"the tree event lists only {len(nodes)} nodes (the log cut the list) and tree.txt does not match it: the rest are left out")
    last_tick = max((as_int(e.get("tick")) for e in events if e["event"] in ("status", "end", "halt")), default=0)
    ticks_run = as_int(summary.get("ticks"), last_tick)
    # A halted run's last step turns everything INVALID; the tick before it shows what was running.
    initial = ticks_run if 0 < ticks_run < last_tick else last_tick
    tree_name = str(summary.get("tree") or (tree or {}).get("name") or run_dir.name)
    return RunModel(
        run_dir, summary, events, notes, nodes, tree_name, last_tick, initial, _tick_times(events, last_tick), leaf_histories(nodes, events)
    )


_TREE_TXT_LINE = re.compile(r"^(?P<indent>(?:    )*)\[.\] (?P<name>.+?) \((?P<type>[^()]*)\)(?: -- .*)?$")
_COMPOSITE_TYPES = ("sequence", "selector", "parallel")


def _nodes_from_tree_txt(path: Path) -> list[dict[str, Any]]:
    """The tree's nodes rebuilt from ``tree.txt`` (paths, names, types, parents, kinds guessed from types), in pre-order."""
    if not path.is_file():
        return []
    nodes: list[dict[str, Any]] = []
    stack: list[str] = []  # the path of the last node at each depth
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        match = _TREE_TXT_LINE.match(line)
        if match is None:
            continue  # the header line of a halted run, or a name the pattern cannot split
        depth = len(match["indent"]) // 4
        if depth > len(stack):
            return []  # not the indentation text_tree writes
        del stack[depth:]
        parent = stack[-1] if stack else None
        node_path = f"{parent or ''}/{match['name']}"
        nodes.append({"path": node_path, "name": match["name"], "kind": "leaf", "type": match["type"], "parent": parent})
        stack.append(node_path)
    parents = {n["parent"] for n in nodes}
    for node in nodes:
        kind_type = str(node["type"])
        if kind_type == "subtree":
            node["kind"] = "subtree"
        elif kind_type.startswith("mock of "):
            node["kind"] = "mock"
        elif node["path"] in parents:
            node["kind"] = "composite" if kind_type in _COMPOSITE_TYPES else "decorator"
    return nodes


def _tick_times(events: Sequence[Mapping[str, Any]], last_tick: int) -> list[float]:
    """The run's clock at each tick 0..last_tick: logged where an event has it, interpolated between."""
    known: dict[int, float] = {}
    for event in events:
        if "t" in event:
            tick = as_int(event.get("tick"), -1)
            if 0 <= tick <= last_tick:
                known.setdefault(tick, as_num(event["t"]))
    known.setdefault(0, 0.0)
    anchors = sorted(known.items())
    times: list[float] = []
    index = 0
    for tick in range(last_tick + 1):
        while index + 1 < len(anchors) and anchors[index + 1][0] <= tick:
            index += 1
        (tick_a, t_a) = anchors[index]
        if index + 1 < len(anchors):
            tick_b, t_b = anchors[index + 1]
            times.append(t_a + (t_b - t_a) * (tick - tick_a) / (tick_b - tick_a))
        else:
            times.append(t_a)
    return times
