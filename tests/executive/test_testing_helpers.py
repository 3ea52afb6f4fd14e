"""The testing helpers skill and tree tests stand on: tick_node, NodeHarness, mock and run_tree."""

from __future__ import annotations

import textwrap
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import py_trees
import pytest
from clutterbt.executive import Node, NodeRegistry, RunSettings, TreeError, VirtualClock
from clutterbt.executive.testing import NodeHarness, mock, run_tree, tick_node
from py_trees.common import Status
from py_trees.ports import PortInformation


class Grasp(Node, register=False):
    """Closes the gripper over `ticks` ticks, writes the `width` it closed to; cancelled when halted."""

    INPUT_PORTS = {
        "ticks": PortInformation(int, required=False, default_value=2, description="ticks to close"),
        "target": PortInformation(dict, description="what to grasp (any mapping)"),
    }
    OUTPUT_PORTS = {"width": PortInformation(float, description="gripper opening after closing, m")}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.journal: list[str] = []
        self._polls = 0

    def initialise(self) -> None:
        self._polls = 0
        self.journal.append(f"start {self.get_input('target')['name']} at t={self.clock.now():g}")

    def update(self) -> Status:
        self._polls += 1
        if self._polls <= self.get_input("ticks"):
            return Status.RUNNING
        self.set_output("width", 0.04)
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self.journal and self.journal[-1].startswith("start"):
            self.journal.append("cancel")


@pytest.fixture(autouse=True)
def _clean_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


# -- tick_node on the built-in node types -------------------------------------------------------------


@pytest.mark.parametrize(("duration", "dt", "ticks"), [(0.2, 0.05, 5), (0.2, 0.1, 3), (0.0, 0.05, 1), (1.0, 0.25, 5)])
def test_tick_node_runs_wait_for_its_duration_on_a_virtual_clock(duration: float, dt: float, ticks: int) -> None:
    result = tick_node("Wait", {"duration": duration}, dt=dt)
    assert (result.status, result.ticks) == (Status.SUCCESS, ticks)
    assert result.feedback == f"waited {duration:g} s"
    assert result.outputs == {}


def test_tick_node_on_wait_uses_the_given_clock() -> None:
    clock = VirtualClock(start=100.0)
    result = tick_node("Wait", {"duration": 0.5}, clock=clock, dt=0.1)
    assert result.ticks == 6
    assert clock.now() == pytest.approx(100.5)


@pytest.mark.parametrize(("inputs", "result"), [({"value": 41}, 42), ({"value": 41, "by": -40}, 1), ({"value": 0, "by": 10}, 10)])
def test_tick_node_reports_what_increment_wrote(inputs: dict[str, int], result: int) -> None:
    done = tick_node("Increment", inputs)
    assert (done.status, done.ticks) == (Status.SUCCESS, 1)
    assert done.outputs == {"result": result}
    assert done.feedback == f"-> {result}"


@pytest.mark.parametrize(
    ("value", "op", "expected", "status"),
    [
        (3, "==", 3, Status.SUCCESS),
        (3, "!=", 3, Status.FAILURE),
        (2, "<", 3, Status.SUCCESS),
        (3, "<=", 3, Status.SUCCESS),
        (4, ">", 3, Status.SUCCESS),
        (2, ">=", 3, Status.FAILURE),
        ("cup", "in", ["apple", "cup"], Status.SUCCESS),
        ("bottle", "in", ["apple", "cup"], Status.FAILURE),
    ],
)
def test_tick_node_on_check_compares_with_each_operator(value: Any, op: str, expected: Any, status: Status) -> None:
    assert tick_node("Check", {"value": value, "op": op, "expected": expected}).status is status


def test_check_defaults_to_equality_and_takes_any_python_value() -> None:
    scene = {"objects": [("cup", 0.9)], "frame": "world"}
    assert tick_node("Check", {"value": scene, "expected": dict(scene)}).status is Status.SUCCESS
    assert tick_node("Check", {"value": scene, "expected": {}}).status is Status.FAILURE


@pytest.mark.parametrize(
    ("inputs", "feedback"),
    [
        ({"value": 1, "expected": 1, "op": "~"}, "unknown op '~': use one of == != < <= > >= in"),
        ({"value": 1, "expected": "a", "op": "<"}, "cannot compare 1 < 'a'"),
    ],
)
def test_check_fails_with_a_reason_instead_of_raising(inputs: dict[str, Any], feedback: str) -> None:
    result = tick_node("Check", inputs)
    assert result.status is Status.FAILURE
    assert result.feedback.startswith(feedback)


def test_tick_node_checks_the_inputs_like_a_tree_file() -> None:
    with pytest.raises(TreeError, match="unknown port 'duraton' of Wait \\(did you mean 'duration'\\?\\)"):
        tick_node("Wait", {"duraton": 1.0})
    with pytest.raises(TreeError, match="Wait needs input port 'duration' \\(float\\)"):
        tick_node("Wait", {})


def test_tick_node_stops_after_max_ticks() -> None:
    result = tick_node("Running", max_ticks=7)
    assert (result.status, result.ticks) == (Status.RUNNING, 7)


# -- NodeHarness ----------------------------------------------------------------------------------------


def test_a_harness_ticks_by_hand_and_advances_the_clock_only_while_running() -> None:
    harness = NodeHarness("Wait", {"duration": 0.1})
    assert harness.tick() is Status.RUNNING
    assert harness.tick() is Status.RUNNING
    assert harness.clock.now() == pytest.approx(0.1)
    assert harness.tick() is Status.SUCCESS
    assert harness.clock.now() == pytest.approx(0.1), "no time passes after the node finished"
    assert harness.ticks == 3


def test_halting_a_harness_node_preempts_it_and_the_next_tick_starts_over() -> None:
    harness = NodeHarness("Wait", {"duration": 0.2})
    harness.tick(0.1)
    harness.tick(0.1)
    harness.halt()
    assert harness.node.status is Status.INVALID
    assert [harness.tick(0.1) for _ in range(3)] == [Status.RUNNING, Status.RUNNING, Status.SUCCESS], "the full 0.2 s again"


def test_halting_a_running_custom_node_cancels_its_work() -> None:
    harness = NodeHarness(Grasp, {"target": {"name": "cup"}, "ticks": 5})
    harness.tick()
    harness.tick()
    harness.halt()
    node = harness.node
    assert isinstance(node, Grasp)
    assert node.journal == ["start cup at t=0", "cancel"]
    assert harness.outputs() == {}


def test_a_harness_reads_what_the_node_wrote() -> None:
    harness = NodeHarness("Set", {"value": [1, 2, 3]})
    assert harness.tick() is Status.SUCCESS
    assert harness.outputs() == {"output": [1, 2, 3]}


# -- tick_node on a custom class ------------------------------------------------------------------------


def test_tick_node_on_a_custom_class_registers_it_on_the_fly() -> None:
    result = tick_node(Grasp, {"target": {"name": "cup"}})
    assert (result.status, result.ticks) == (Status.SUCCESS, 3)
    assert result.outputs == {"width": 0.04}
    harness = NodeHarness(Grasp, {"target": {"name": "apple"}})
    assert "Grasp" in harness.registry
    assert harness.registry.get("Grasp").cls is Grasp


def test_tick_node_adds_a_custom_class_to_a_given_registry() -> None:
    registry = NodeRegistry.from_entry_points()
    assert "Grasp" not in registry
    result = tick_node(Grasp, {"target": {"name": "cup"}, "ticks": 0}, registry=registry)
    assert result.status is Status.SUCCESS
    assert "Grasp" in registry
    assert "Wait" in registry, "the registry keeps what it had"


def test_tick_node_on_a_custom_class_checks_its_required_inputs() -> None:
    with pytest.raises(TreeError, match="Grasp needs input port 'target'"):
        tick_node(Grasp)


# -- mock and run_tree -----------------------------------------------------------------------------------


TREE = """
    tree: fetch
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Wait: {name: Drive, duration: 30}
          - Log: {name: Say, message: arrived}
"""


@pytest.fixture
def fetch(tmp_path: Path) -> Path:
    path = tmp_path / "fetch.yaml"
    path.write_text(textwrap.dedent(TREE), encoding="utf-8")
    return path


def test_run_tree_runs_on_a_virtual_clock_by_default(fetch: Path) -> None:
    result, runner = run_tree(fetch)
    assert result.outcome == "SUCCESS"
    assert result.clock_time == pytest.approx(30.0)
    assert result.wall_time < 5.0
    assert isinstance(runner.clock, VirtualClock)


def test_run_tree_replaces_nodes_by_mocks(fetch: Path) -> None:
    result, runner = run_tree(fetch, mocks=[mock("/Main/Drive", "RUNNING", "SUCCESS")])
    assert (result.outcome, result.ticks) == ("SUCCESS", 2)
    assert runner.built.mocked == ["/Main/Drive"]


def test_run_tree_takes_settings(fetch: Path, tmp_path: Path) -> None:
    result, _ = run_tree(fetch, settings=RunSettings(tick_period=1.0, out_dir=tmp_path / "run", render=False))
    assert result.ticks == 31
    assert (tmp_path / "run" / "summary.json").is_file()


def test_run_tree_applies_the_run_section_of_the_tree(tmp_path: Path) -> None:
    path = tmp_path / "forever.yaml"
    path.write_text(
        textwrap.dedent("""
        tree: forever
        run: {tick_period: 0.5, max_duration: 2}
        root:
          Running: {name: Spin}
        """),
        encoding="utf-8",
    )

    class Bounded(VirtualClock):
        """Ends a run that would never end, by failing after 100 advances."""

        advances = 0

        def advance(self, dt: float) -> None:
            self.advances += 1
            if self.advances > 100:
                raise RuntimeError("the run did not stop by itself")
            super().advance(dt)

    result, runner = run_tree(path, clock=Bounded())
    assert (result.outcome, result.ticks) == ("TIMEOUT", 5)
    assert result.clock_time == pytest.approx(2.0)
    assert runner.settings.tick_period == 0.5
    assert result.out_dir is None, "no run folder is written without settings"


def test_the_testing_run_tree_is_the_api_run_tree_with_test_defaults() -> None:
    from clutterbt.executive import run_tree as api_run_tree

    ours, runner = run_tree("demo")
    theirs = api_run_tree("demo", clock="virtual")
    assert (ours.outcome, ours.reason, ours.ticks, ours.clock_time, ours.statuses) == (
        theirs.outcome,
        theirs.reason,
        theirs.ticks,
        theirs.clock_time,
        theirs.statuses,
    )
    assert ours.actions == theirs.actions
    assert set(runner.timing_json()["nodes"]) == set(ours.timing["nodes"])
