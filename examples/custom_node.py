"""Define a node type in Python, register it next to the installed ones, and run a tree that uses it.

    .venv/bin/python examples/custom_node.py

The tree is examples/trees/countdown.yaml. It runs twice on a virtual clock: with the
default 3 ticks the countdown finishes in time; with 30 ticks the timeout halts it.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from clutterbt.executive import Node, NodeRegistry, PortInformation, load_tree, run_tree
from py_trees.common import Status

TREE = Path(__file__).resolve().parent / "trees" / "countdown.yaml"


class Countdown(Node):
    """Stays RUNNING for `ticks` ticks, then writes `value` to `result` and succeeds."""

    INPUT_PORTS = {
        "ticks": PortInformation(int, description="ticks to stay RUNNING (0: succeed at once)"),
        "value": PortInformation(str, required=False, default_value="done", description="what to write when the count reaches zero"),
    }
    OUTPUT_PORTS = {
        "result": PortInformation(str, description="`value`, written once the count reaches zero"),
    }

    def __init__(self, name: str) -> None:
        super().__init__(name)  # configuration only: no I/O, no blackboard reads
        self._left = 0

    def initialise(self) -> None:
        self._left = int(self.get_input("ticks"))  # each (re-)entry starts a new count

    def update(self) -> Status:
        if self._left > 0:
            self.feedback_message = f"{self._left} to go"
            self._left -= 1
            return Status.RUNNING
        self.set_output("result", self.get_input("value"))
        self.feedback_message = "reached zero"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self._left > 0:  # pre-empted while counting
            self.emit("log", level="warning", message=f"halted with {self._left} to go")


def main() -> int:
    registry = NodeRegistry.from_entry_points()  # Wait, Log, Check... from the installed packages
    registry.register(Countdown)
    outcomes = []
    for ticks in (3, 30):
        writes: list[dict[str, Any]] = []

        def record(event: dict[str, Any], into: list[dict[str, Any]] = writes) -> None:
            if event["event"] in ("write", "log"):
                into.append(event)

        loaded = load_tree(TREE, registry=registry, params={"ticks": ticks})
        result = run_tree(loaded, clock="virtual", on_event=record)
        print(f"ticks={ticks}: {result.outcome}: {result.reason} ({result.ticks} ticks, {result.clock_time:.2f} s)")
        for event in writes:
            what = f"wrote {event['value']!r} to {event['key']}" if event["event"] == "write" else f"logged {event['message']!r}"
            print(f"    t={event['t']:.2f} s {event['node']} {what}")
        outcomes.append(result.outcome)
    return 0 if outcomes == ["SUCCESS", "FAILURE"] else 1


if __name__ == "__main__":
    sys.exit(main())
