"""Per-node timing: the runner adds up each node's own wall time in its ticks and the clock's advance, and writes them to the run folder.

``Busy`` spins for a known wall time in ``update``; ``SlowClock`` takes a known wall time to
advance. The figures must add up: nodes within ticks, ticks and advances within the run.
"""

from __future__ import annotations

import json
import textwrap
import time
from pathlib import Path
from typing import Any

import py_trees
import pytest
from clutterbt.executive import Node, NodeRegistry, Runner, RunSettings, VirtualClock, build_tree, load_tree
from clutterbt.executive.runlog import read_events
from clutterbt.executive.running.timing import SLOWEST_TICKS, NodeTimer, RunTiming
from py_trees.common import Status
from py_trees.ports import PortInformation

pytestmark = pytest.mark.usefixtures("clean_blackboard")

BUSY_S = 0.01
ADVANCE_S = 0.004


def spin(seconds: float) -> None:
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


class Busy(Node, register=False):
    """Spins `seconds` of wall time in each update; RUNNING for `ticks` ticks, then SUCCESS."""

    INPUT_PORTS = {
        "seconds": PortInformation(float, description="wall time per update, s"),
        "ticks": PortInformation(int, required=False, default_value=1, description="updates until SUCCESS"),
    }
    OUTPUT_PORTS = {}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.updates = 0

    def initialise(self) -> None:
        self.updates = 0

    def update(self) -> Status:
        spin(float(self.get_input("seconds")))
        self.updates += 1
        return Status.SUCCESS if self.updates >= int(self.get_input("ticks")) else Status.RUNNING


class SlowClock(VirtualClock):
    """A virtual clock whose advance costs ADVANCE_S of wall time (as physics would)."""

    def advance(self, dt: float) -> None:
        spin(ADVANCE_S)
        super().advance(dt)


TREE = """
    tree: timed
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Busy: {name: Long, seconds: 0.01, ticks: 4}
          - Busy: {name: Short, seconds: 0.0}
          - Busy: {name: Other, seconds: 0.01}
"""


@pytest.fixture
def run_folder(tmp_path: Path) -> tuple[Path, Any]:
    registry = NodeRegistry.from_entry_points()
    registry.register(Busy)
    path = tmp_path / "tree.yaml"
    path.write_text(textwrap.dedent(TREE), encoding="utf-8")
    built = build_tree(load_tree(path, registry=registry))
    result = Runner(built, clock=SlowClock(), settings=RunSettings(out_dir=tmp_path / "run", render=False)).run()
    return tmp_path / "run", result


def test_each_node_own_time_is_in_the_summary_and_the_end_event(run_folder: tuple[Path, Any]) -> None:
    run, result = run_folder
    summary = json.loads((run / "summary.json").read_text(encoding="utf-8"))
    timing = summary["timing"]
    end = read_events(run / "events.jsonl")[-1]
    assert end["event"] == "end"
    assert end["timing"] == timing == result.timing, "one set of figures, in the summary, the end event and the result"
    long, other, short = timing["nodes"]["/Main/Long"], timing["nodes"]["/Main/Other"], timing["nodes"]["/Main/Short"]
    assert (long["type"], long["ticks"]) == ("Busy", 4)
    assert long["s"] >= 4 * BUSY_S
    assert other["s"] >= BUSY_S
    assert short["s"] < long["s"], "Short spins for nothing"
    assert long["s"] < 4 * BUSY_S + 0.5, "the node's own time, not the whole run's"
    assert next(iter(timing["nodes"])) == "/Main/Long", "slowest first"
    assert timing["by_type"]["Busy"] == pytest.approx(long["s"] + other["s"] + short["s"], abs=3e-6)


def test_the_figures_add_up(run_folder: tuple[Path, Any]) -> None:
    _, result = run_folder
    timing = result.timing
    assert result.ticks == 4, "Long runs 4 ticks; Short and Other finish in the 4th"
    assert timing["advance_calls"] == result.ticks - 1, "the clock advances between ticks"
    assert timing["advance_s"] >= (result.ticks - 1) * ADVANCE_S
    assert sum(timing["by_type"].values()) == pytest.approx(timing["nodes_s"], abs=1e-5)
    assert timing["nodes_s"] <= timing["tick_s"] + 1e-6, "the nodes' own time is within the ticks"
    assert timing["tick_s"] + timing["record_s"] + timing["advance_s"] <= result.wall_time, "all within the run"
    assert 0 < len(timing["slowest_ticks"]) <= SLOWEST_TICKS
    seconds = [t["s"] for t in timing["slowest_ticks"]]
    assert seconds == sorted(seconds, reverse=True)
    assert timing["slowest_ticks"][0]["node"] in ("/Main/Long", "/Main/Other")


def test_the_visitor_charges_each_interval_to_the_node_yielded_at_its_end() -> None:
    """py_trees yields each node once it has been ticked: a leaf after its update, a composite after its children."""
    a, b = py_trees.behaviours.Success(name="A"), py_trees.behaviours.Success(name="B")
    root = py_trees.composites.Sequence(name="Root", memory=False, children=[a, b])
    stamps = iter([10.0, 11.0, 13.0, 13.5])  # tick start, A yielded, B yielded, Root yielded
    timer = NodeTimer({id(root): 0, id(a): 1, id(b): 2}, now=lambda: next(stamps))
    tree = py_trees.trees.BehaviourTree(root)
    tree.add_visitor(timer)
    tree.tick()
    assert timer.own == [(1, 1.0), (2, 2.0), (0, 0.5)]
    assert [n.name for n in timer.ticked] == ["A", "B", "Root"]


def test_the_slowest_ticks_are_kept_however_many_ticks_run() -> None:
    timing = RunTiming.for_nodes(2)
    for tick in range(1, 101):
        timing.add_tick(tick, tick / 1000, [(0, tick / 2000), (1, tick / 4000)], ["/A", "/B"])
    out = timing.to_json(["/A", "/B"], ["T", "U"])
    assert [t["tick"] for t in out["slowest_ticks"]] == [100, 99, 98, 97, 96]
    assert out["slowest_ticks"][0] == {"tick": 100, "s": 0.1, "node": "/A", "node_s": 0.05}
    assert out["nodes"]["/A"] == {"type": "T", "s": pytest.approx(sum(t / 2000 for t in range(1, 101))), "ticks": 100}
    assert list(out["by_type"]) == ["T", "U"]
