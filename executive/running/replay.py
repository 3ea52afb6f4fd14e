"""Statuses at any tick, from ``events.jsonl`` alone.

A run logs its tree's structure first and then every change of a node's status or
feedback message with its tick; replaying applies the changes up to a tick. A halt (an
interrupt, a timeout, a node error) is logged as one more step after the last tick, so
the last tick still shows what was running and the final step equals the live final
statuses.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from clutterbt.executive.errors import UsageError
from clutterbt.executive.runlog import read_events
from clutterbt.executive.treeview import ShapeNode, text_tree


@dataclass
class Replay:
    """A run's structure and its status changes, by tick."""

    shape: list[ShapeNode]
    changes: dict[int, list[dict[str, Any]]]
    last_tick: int

    @classmethod
    def from_events(cls, events: list[dict[str, Any]]) -> Replay:
        """From the events of a run (the first must be the ``tree`` event)."""
        if not events or events[0].get("event") != "tree":
            raise UsageError("not a clutterbt run log: the first event must describe the tree")
        shape = [ShapeNode.from_json(n) for n in events[0]["nodes"]]
        changes: dict[int, list[dict[str, Any]]] = {}
        last = 0
        for event in events:
            if event.get("event") == "status":
                changes.setdefault(int(event["tick"]), []).append(event)
                last = max(last, int(event["tick"]))
            elif event.get("event") == "end":
                last = max(last, int(event["tick"]))
        return cls(shape, changes, last)

    @classmethod
    def load(cls, run_dir: Path) -> Replay:
        """From ``run_dir/events.jsonl``; :class:`UsageError` naming the file when there is none, or it is not a readable run log.

        A torn last line (a killed run) is skipped; a log cut before its first line ends (the tree's
        structure), a binary file or events of the wrong shape are one error naming the file.
        """
        path = run_dir / "events.jsonl" if run_dir.is_dir() else run_dir
        if not path.is_file():
            raise UsageError(f"{run_dir}: no events.jsonl here (give a run folder written by 'clutterbt run')")
        try:
            return cls.from_events(read_events(path))
        except UsageError as error:
            raise UsageError(f"{path}: {error} (is the file truncated, or not a run log?)") from None
        except (UnicodeDecodeError, KeyError, TypeError, ValueError, AttributeError) as error:
            raise UsageError(f"{path}: not a readable clutterbt run log: {type(error).__name__}: {error}") from None

    def at(self, tick: int) -> tuple[dict[str, str], dict[str, str]]:
        """Statuses and feedback messages by path after tick ``tick``."""
        statuses = {node.path: "INVALID" for node in self.shape}
        feedback: dict[str, str] = {}
        for t in sorted(self.changes):
            if t > tick:
                break
            for change in self.changes[t]:
                statuses[change["node"]] = change["new"]
                feedback[change["node"]] = change.get("feedback") or ""
        return statuses, feedback

    def ticks(self) -> Iterator[tuple[int, dict[str, str], dict[str, str]]]:
        """Every tick from 1 to the last, with the statuses after it (one pass, no re-scan)."""
        statuses = {node.path: "INVALID" for node in self.shape}
        feedback: dict[str, str] = {}
        for tick in range(1, self.last_tick + 1):
            for change in self.changes.get(tick, []):
                statuses[change["node"]] = change["new"]
                feedback[change["node"]] = change.get("feedback") or ""
            yield tick, dict(statuses), dict(feedback)

    def render(self, tick: int) -> str:
        """The tree's text at ``tick``."""
        statuses, feedback = self.at(tick)
        return text_tree(self.shape, statuses, feedback)
