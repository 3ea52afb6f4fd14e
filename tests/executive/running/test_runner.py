"""The runner: ticking on the run's clock, the run folder (events.jsonl, summary.json, diagrams), and how runs end.

Runs use a :class:`VirtualClock` (0.05 s per tick), except the one test about wall time.
``Action`` is a long-running node that records its cancel; ``Boom`` raises from ``update``
or ``setup``, to show what a node error leaves behind.
"""

from __future__ import annotations

import json
import shutil
import signal
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive import Node, NodeRegistry, Runner, RunResult, RunSettings, VirtualClock, WallClock, build_tree, load_tree
from clutterbt.executive.runlog import read_events
from clutterbt.executive.running import runner as runner_module
from py_trees.common import Status
from py_trees.ports import PortInformation


class Action(Node, register=False):
    """Stays RUNNING until halted and records the cancel."""

    INPUT_PORTS = {}
    OUTPUT_PORTS = {}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.journal: list[str] = []

    def initialise(self) -> None:
        self.journal.append("start")

    def update(self) -> Status:
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self.journal[-1:] == ["start"]:
            self.journal.append("cancel")


class Boom(Node, register=False):
    """Raises on its `after`-th update (or in setup when `in_setup`)."""

    INPUT_PORTS = {
        "after": PortInformation(int, required=False, default_value=1, description="the update that raises"),
        "in_setup": PortInformation(bool, required=False, default_value=False, description="raise in setup() instead"),
    }
    OUTPUT_PORTS = {}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.updates = 0

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        if self.get_input("in_setup"):
            raise ConnectionError("no driver")

    def update(self) -> Status:
        self.updates += 1
        if self.updates >= self.get_input("after"):
            raise RuntimeError("the gripper fell off")
        return Status.RUNNING


class Holder(Node, register=False):
    """Holds a resource from setup until shutdown; `fail_shutdown` makes its shutdown raise."""

    INPUT_PORTS = {
        "fail_shutdown": PortInformation(bool, required=False, default_value=False, description="raise in shutdown()"),
    }
    OUTPUT_PORTS = {}
    released: list[str] = []

    def update(self) -> Status:
        return Status.SUCCESS

    def shutdown(self) -> None:
        if self.get_input("fail_shutdown"):
            raise OSError("the driver is gone")
        Holder.released.append(self.name)


class Needy(Node, register=False):
    """Asks the run's backend for a gripper (raises SetupError when the run has none)."""

    INPUT_PORTS = {}
    OUTPUT_PORTS = {}

    def initialise(self) -> None:
        self.backend.open_gripper()

    def update(self) -> Status:
        return Status.SUCCESS


pytestmark = pytest.mark.usefixtures("clean_blackboard")  # every test starts and ends with an empty blackboard (conftest)


@pytest.fixture
def registry() -> NodeRegistry:
    r = NodeRegistry.from_entry_points()
    r.register(Action)
    r.register(Boom)
    r.register(Needy)
    r.register(Holder)
    return r


MakeRunner = Callable[..., Runner]


@pytest.fixture
def make_runner(tmp_path: Path, registry: NodeRegistry) -> MakeRunner:
    """A runner of YAML text on a virtual clock, writing its run folder to ``tmp_path/run``."""

    def _make(text: str, *, params: dict[str, Any] | None = None, **settings: Any) -> Runner:
        path = tmp_path / "tree.yaml"
        path.write_text(textwrap.dedent(text), encoding="utf-8")
        built = build_tree(load_tree(path, registry=registry, params=params))
        settings.setdefault("out_dir", tmp_path / "run")
        settings.setdefault("render", False)  # diagrams cost a graphviz call each; the tests about them ask for them
        return Runner(built, clock=VirtualClock(), settings=RunSettings(**settings))

    return _make


def events_of(result: RunResult) -> list[dict[str, Any]]:
    assert result.out_dir is not None
    return read_events(result.out_dir / "events.jsonl")


def summary_of(result: RunResult) -> dict[str, Any]:
    assert result.out_dir is not None
    summary: dict[str, Any] = json.loads((result.out_dir / "summary.json").read_text(encoding="utf-8"))
    return summary


COUNTER = """
    tree: counter
    params:
      target: {type: int, default: 2}
      greeting: hi
    blackboard:
      n: 0
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Log: {name: Hello, message: $greeting}
          - repeat:
              name: Count
              count: $target
              child:
                Increment: {name: Step, value: "{n}", result: "{n}"}
          - Set: {name: Remember, value: {done: true}, output: "{result}"}
          - Check: {name: Counted, value: "{n}", expected: $target}
"""


# -- events.jsonl -------------------------------------------------------------------------------


def test_the_first_event_describes_the_tree_in_tick_order(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER).run()
    first = events_of(result)[0]
    assert first["event"] == "tree"
    assert first["name"] == "counter"
    assert [(n["path"], n["kind"], n["type"], n["parent"]) for n in first["nodes"]] == [
        ("/Main", "composite", "sequence", None),
        ("/Main/Hello", "leaf", "Log", "/Main"),
        ("/Main/Count", "decorator", "repeat", "/Main"),
        ("/Main/Count/Step", "leaf", "Increment", "/Main/Count"),
        ("/Main/Remember", "leaf", "Set", "/Main"),
        ("/Main/Counted", "leaf", "Check", "/Main"),
    ]
    assert first["mocked"] == []


def test_status_events_record_each_change_with_tick_old_and_new(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER).run()
    status = [e for e in events_of(result) if e["event"] == "status"]
    by_node: dict[str, list[tuple[int, str, str]]] = {}
    for event in status:
        by_node.setdefault(event["node"], []).append((event["tick"], event["old"], event["new"]))
    assert by_node["/Main"] == [(1, "INVALID", "RUNNING"), (2, "RUNNING", "SUCCESS")]
    assert by_node["/Main/Count"] == [(1, "INVALID", "RUNNING"), (2, "RUNNING", "SUCCESS")]
    assert by_node["/Main/Hello"] == [(1, "INVALID", "SUCCESS")]
    assert by_node["/Main/Count/Step"] == [(1, "INVALID", "SUCCESS"), (2, "SUCCESS", "SUCCESS")], "re-entered: succeeding again is logged"
    for path, changes in by_node.items():
        olds = [old for _, old, _ in changes]
        news = ["INVALID", *[new for _, _, new in changes][:-1]]
        assert olds == news, "each change starts where the previous one ended"
        if path != "/Main/Count/Step":
            assert all(old != new for _, old, new in changes), "only a re-entered node is logged without a status change here"
    assert all("feedback" in e for e in status)
    assert [e["feedback"] for e in status if e["node"] == "/Main/Count/Step"] == ["-> 1", "-> 2"]


WAITER = """
    tree: waiter
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Scripted: {name: Slow, statuses: [RUNNING, RUNNING, SUCCESS]}
"""


def test_a_feedback_change_without_a_status_change_is_a_status_event(make_runner: MakeRunner) -> None:
    result = make_runner(WAITER).run()
    slow = [(e["tick"], e["old"], e["new"], e["feedback"]) for e in events_of(result) if e["event"] == "status" and e["node"] == "/Main/Slow"]
    assert slow == [
        (1, "INVALID", "RUNNING", "scripted RUNNING (1/3)"),
        (2, "RUNNING", "RUNNING", "scripted RUNNING (2/3)"),
        (3, "RUNNING", "SUCCESS", "scripted SUCCESS (3/3)"),
    ]
    main = [(e["tick"], e["old"], e["new"]) for e in events_of(result) if e["event"] == "status" and e["node"] == "/Main"]
    assert main == [(1, "INVALID", "RUNNING"), (3, "RUNNING", "SUCCESS")], "a node still RUNNING with the same feedback is not logged again"


def test_write_events_record_blackboard_writes(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER).run()
    writes = [(e["tick"], e["node"], e["port"], e["key"], e["value"]) for e in events_of(result) if e["event"] == "write"]
    assert writes == [
        (1, "/Main/Count/Step", "result", "/n", 1),
        (2, "/Main/Count/Step", "result", "/n", 2),
        (2, "/Main/Remember", "output", "/result", {"done": True}),
    ]


def test_the_log_starts_with_tree_and_start_ends_with_end_and_is_stamped_by_the_run_clock(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER).run()
    events = events_of(result)
    assert [e["event"] for e in events[:2]] == ["tree", "start"]
    end = events[-1]
    assert end["event"] == "end"
    assert (end["outcome"], end["ticks"]) == ("SUCCESS", 2)
    assert [e["event"] for e in events].count("end") == 1
    assert {"event": "log", "node": "/Main/Hello", "level": "info", "message": "hi"}.items() <= events[2].items()
    ticks = [e["tick"] for e in events]
    stamps = [e["t"] for e in events]
    assert ticks == sorted(ticks)
    assert stamps == sorted(stamps)
    assert all(e["t"] == pytest.approx((e["tick"] - 1) * 0.05) for e in events if e["event"] == "status")


# -- summary.json and diagrams ---------------------------------------------------------------------


def test_summary_json_reports_how_the_run_went(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER, params={"target": 3}).run()
    summary = summary_of(result)
    assert summary["tree"] == "counter"
    assert summary["outcome"] == "SUCCESS"
    assert summary["exit_code"] == 0
    assert summary["reason"] == "/Main/Counted: 3 == 3 is True"
    assert summary["ticks"] == 3
    assert summary["clock_time_s"] == pytest.approx(0.1)
    assert 0 <= summary["wall_time_s"] < 10
    assert summary["tick_period_s"] == 0.05
    assert summary["actions_by_type"] == {"Check": 1, "Increment": 3, "Log": 1, "Set": 1}
    assert summary["params"] == {"target": 3, "greeting": "hi"}
    assert summary["backend"] == {"name": None, "clock": "VirtualClock"}
    assert summary["mocked"] == []
    assert summary["events"]["tree"] == summary["events"]["end"] == 1
    assert summary["events"]["write"] == 4


def test_tree_txt_and_tree_dot_show_the_final_statuses(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER, render=True).run()
    assert result.out_dir is not None
    text = (result.out_dir / "tree.txt").read_text(encoding="utf-8")
    assert text.splitlines()[0] == "[✔] Main (sequence)"
    assert "    [✔] Hello (Log) -- hi" in text
    assert "        [✔] Step (Increment) -- -> 2" in text
    dot = (result.out_dir / "tree.dot").read_text(encoding="utf-8")
    assert dot.startswith('digraph "counter" {')
    assert dot.count("->") == 5, "one edge per parent-child pair"
    assert dot.count('fillcolor="#9be59b"') == 6, "every node drawn green: it succeeded"


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' is not installed")
def test_tree_svg_and_png_are_rendered_when_graphviz_is_installed(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER, render=True).run()
    assert result.out_dir is not None
    assert (result.out_dir / "tree.svg").read_text(encoding="utf-8").lstrip().startswith("<?xml")
    assert (result.out_dir / "tree.png").read_bytes().startswith(b"\x89PNG")
    assert summary_of(result)["warnings"] == []


def test_without_graphviz_the_run_writes_tree_dot_and_says_so(make_runner: MakeRunner, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(runner_module, "dot_available", lambda: False)
    result = make_runner(COUNTER, render=True).run()
    assert result.out_dir is not None
    assert (result.out_dir / "tree.dot").is_file()
    assert not (result.out_dir / "tree.svg").exists()
    assert summary_of(result)["warnings"] == ["graphviz 'dot' not installed: wrote tree.dot only"]


def test_render_false_skips_the_diagrams_but_not_the_log_and_summary(make_runner: MakeRunner) -> None:
    result = make_runner(COUNTER, render=False).run()
    assert result.out_dir is not None
    assert sorted(p.name for p in result.out_dir.iterdir()) == ["events.jsonl", "report.html", "summary.json", "tree.txt"]


def test_without_an_out_dir_nothing_is_written(make_runner: MakeRunner, tmp_path: Path) -> None:
    result = make_runner(COUNTER, out_dir=None).run()
    assert result.outcome == "SUCCESS"
    assert result.out_dir is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tree.yaml"]


# -- clocks ---------------------------------------------------------------------------------------


WAIT = """
    tree: wait
    root:
      Wait: {name: Pause, duration: 0.3}
"""


def test_a_virtual_clock_jumps_between_ticks(make_runner: MakeRunner) -> None:
    result = make_runner(WAIT, out_dir=None, tick_period=0.1).run()
    assert (result.outcome, result.ticks) == ("SUCCESS", 4)
    assert result.clock_time == pytest.approx(0.3)
    assert result.wall_time < 0.25


def test_a_wall_clock_lets_real_time_pass_between_ticks(tmp_path: Path, registry: NodeRegistry) -> None:
    path = tmp_path / "wait.yaml"
    path.write_text(textwrap.dedent(WAIT), encoding="utf-8")
    runner = Runner(build_tree(load_tree(path, registry=registry)), clock=WallClock(), settings=RunSettings(tick_period=0.05))
    result = runner.run()
    assert result.outcome == "SUCCESS"
    assert result.wall_time >= 0.3
    assert result.clock_time >= 0.3


# -- how runs end ---------------------------------------------------------------------------------


LONG = """
    tree: long
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Success: {name: Ready}
          - Action: {name: Work}
"""


@pytest.mark.parametrize(("outcome", "code"), [("SUCCESS", 0), ("FAILURE", 1), ("TIMEOUT", 1), ("ERROR", 1), ("INTERRUPTED", 130)])
def test_exit_codes_by_outcome(outcome: str, code: int) -> None:
    assert RunResult(outcome, "", 0, 0.0, 0.0, None).exit_code == code


def test_a_run_ended_by_bad_input_exits_2() -> None:
    assert RunResult("ERROR", "", 0, 0.0, 0.0, None, bad_input=True).exit_code == 2


def test_a_failing_tree_ends_in_failure_naming_the_deepest_failing_node(make_runner: MakeRunner) -> None:
    result = make_runner(
        """
        tree: fails
        root:
          sequence:
            name: Main
            memory: true
            children:
              - Check: {name: IsBig, value: 1, expected: 2, op: ">"}
        """,
        out_dir=None,
    ).run()
    assert (result.outcome, result.exit_code) == ("FAILURE", 1)
    assert result.reason == "/Main/IsBig: 1 > 2 is False"


def test_the_maximum_duration_ends_the_run_in_timeout_and_halts_running_nodes(make_runner: MakeRunner) -> None:
    runner = make_runner(LONG, max_duration=1.0)
    result = runner.run()
    assert (result.outcome, result.exit_code) == ("TIMEOUT", 1)
    assert result.reason == "maximum duration of 1 s reached"
    assert result.ticks == 21
    assert result.clock_time == pytest.approx(1.0)
    work = runner.built.node("/Main/Work")
    assert isinstance(work, Action)
    assert work.journal == ["start", "cancel"]
    assert set(result.statuses.values()) == {"INVALID"}
    events = events_of(result)
    halts = [e for e in events if e["event"] == "halt"]
    assert [(h["tick"], h["reason"]) for h in halts] == [(22, "maximum duration of 1 s reached")], "the halt is one more step"
    halted = [(e["tick"], e["node"], e["old"], e["new"]) for e in events if e["event"] == "status" and e["new"] == "INVALID"]
    assert halted == [(22, "/Main", "RUNNING", "INVALID"), (22, "/Main/Ready", "SUCCESS", "INVALID"), (22, "/Main/Work", "RUNNING", "INVALID")]
    assert (events[-1]["event"], events[-1]["tick"], events[-1]["ticks"]) == ("end", 22, 21)
    assert summary_of(result)["outcome"] == "TIMEOUT"
    assert summary_of(result)["exit_code"] == 1
    assert summary_of(result)["ticks"] == 21, "the real ticks, without the halt's step"


def test_the_tree_txt_of_a_halted_run_shows_the_statuses_before_the_halt(make_runner: MakeRunner) -> None:
    result = make_runner(LONG, max_duration=1.0, render=True).run()
    assert result.out_dir is not None
    assert set(result.statuses.values()) == {"INVALID"}, "the result keeps the final statuses"
    assert (result.out_dir / "tree.txt").read_text(encoding="utf-8").splitlines() == [
        "halted after tick 21 (maximum duration of 1 s reached); statuses as they were then:",
        "[*] Main (sequence)",
        "    [✔] Ready (Success)",
        "    [*] Work (Action)",
    ]
    dot = (result.out_dir / "tree.dot").read_text(encoding="utf-8")
    assert dot.count('fillcolor="#fbd38d"') == 2, "Main and Work drawn RUNNING"
    assert dot.count('fillcolor="#9be59b"') == 1, "Ready drawn SUCCESS"
    assert 'fillcolor="#eeeeee"' not in dot, "nothing drawn INVALID"


def test_the_tree_txt_of_a_run_that_ends_by_itself_has_no_header(make_runner: MakeRunner) -> None:
    result = make_runner(LONG.replace("Action: {name: Work}", "Failure: {name: Work}")).run()
    assert result.out_dir is not None
    assert (result.out_dir / "tree.txt").read_text(encoding="utf-8").splitlines() == [
        "[✕] Main (sequence)",
        "    [✔] Ready (Success)",
        "    [✕] Work (Failure)",
    ]


def test_request_stop_ends_the_run_interrupted_with_log_and_summary_written(make_runner: MakeRunner) -> None:
    runner = make_runner(LONG)
    seen: list[int] = []

    def hook(tick: int, _statuses: dict[str, str]) -> None:
        seen.append(tick)
        if tick == 4:
            runner.request_stop("interrupted by SIGINT")

    runner.on_tick = hook
    result = runner.run()
    assert (result.outcome, result.exit_code, result.ticks) == ("INTERRUPTED", 130, 4)
    assert seen == [1, 2, 3, 4, 5], "on_tick is called once more, with step 5, for the halt"
    assert result.reason == "interrupted by SIGINT"
    work = runner.built.node("/Main/Work")
    assert isinstance(work, Action)
    assert work.journal == ["start", "cancel"]
    events = events_of(result)
    assert [e["event"] for e in events[-5:]] == ["halt", "status", "status", "status", "end"]
    assert {e["tick"] for e in events[-5:]} == {5}
    assert events[-1]["outcome"] == "INTERRUPTED"
    summary = summary_of(result)
    assert (summary["outcome"], summary["exit_code"], summary["ticks"]) == ("INTERRUPTED", 130, 4)


def test_sigint_during_a_run_interrupts_it_and_the_previous_handler_comes_back(make_runner: MakeRunner) -> None:
    before = signal.getsignal(signal.SIGINT)
    runner = make_runner(LONG)
    runner.on_tick = lambda tick, _statuses: signal.raise_signal(signal.SIGINT) if tick == 3 else None
    result = runner.run()
    assert result.outcome == "INTERRUPTED"
    assert result.reason == "interrupted by SIGINT"
    assert result.ticks in (3, 4), "halted at the end of the tick the signal arrived in"
    assert summary_of(result)["outcome"] == "INTERRUPTED"
    assert signal.getsignal(signal.SIGINT) is before


def test_a_node_raising_ends_the_run_in_error_naming_the_node_and_halts_the_rest(make_runner: MakeRunner) -> None:
    runner = make_runner("""
        tree: broken
        root:
          parallel:
            name: Both
            children:
              - Action: {name: Work}
              - sequence:
                  name: Arm
                  memory: true
                  children:
                    - Boom: {name: Gripper, after: 3}
    """)
    result = runner.run()
    assert (result.outcome, result.exit_code, result.ticks) == ("ERROR", 1, 3)
    assert result.reason == "/Both/Arm/Gripper raised RuntimeError: the gripper fell off"
    work = runner.built.node("/Both/Work")
    assert isinstance(work, Action)
    assert work.journal == ["start", "cancel"], "nodes still running when another raised are halted"
    events = events_of(result)
    errors = [e for e in events if e["event"] == "error"]
    assert len(errors) == 1
    assert errors[0]["message"] == result.reason
    assert (events[-1]["event"], events[-1]["outcome"]) == ("end", "ERROR")
    summary = summary_of(result)
    assert (summary["outcome"], summary["reason"], summary["exit_code"]) == ("ERROR", result.reason, 1)


def test_the_error_event_traceback_reaches_the_raising_node(make_runner: MakeRunner) -> None:
    result = make_runner("""
        tree: broken
        root:
          Boom: {name: Gripper}
    """).run()
    (error,) = [e for e in events_of(result) if e["event"] == "error"]
    frames = error["traceback"]
    assert isinstance(frames, list)
    assert all(isinstance(frame, str) for frame in frames)
    assert 1 < len(frames) <= 12, "the last 12 entries of the formatted exception"
    assert frames[-1] == "RuntimeError: the gripper fell off"
    node_frame = frames[-2]
    assert "test_runner.py" in node_frame
    assert ", in update\n" in node_frame
    assert 'raise RuntimeError("the gripper fell off")' in node_frame


def test_a_node_error_records_the_changes_of_the_failing_tick_before_the_halt(make_runner: MakeRunner) -> None:
    result = make_runner("""
        tree: broken
        root:
          parallel:
            name: Both
            children:
              - Wait: {name: Short, duration: 0.1}
              - Boom: {name: Gripper, after: 3}
    """).run()
    assert (result.outcome, result.ticks) == ("ERROR", 3)
    events = events_of(result)
    short = [(e["tick"], e["old"], e["new"], e["feedback"]) for e in events if e["event"] == "status" and e["node"] == "/Both/Short"]
    assert short == [
        (1, "INVALID", "RUNNING", "0.100 s left"),
        (2, "RUNNING", "RUNNING", "0.050 s left"),
        (3, "RUNNING", "SUCCESS", "waited 0.1 s"),
        (4, "SUCCESS", "INVALID", "waited 0.1 s"),
    ], "Short succeeded in the tick Gripper raised in: that change is logged at tick 3, the halt at 4"
    kinds = [(e["event"], e["tick"]) for e in events if e["event"] in ("error", "halt")]
    assert kinds == [("error", 3), ("halt", 4)]
    assert events.index(next(e for e in events if e["event"] == "status" and e["tick"] == 3)) > events.index(
        next(e for e in events if e["event"] == "error")
    ), "the failing tick's changes are recorded after the error, before the halt"


def test_a_node_raising_in_setup_ends_the_run_in_error_before_the_first_tick(make_runner: MakeRunner) -> None:
    result = make_runner("""
        tree: broken
        root:
          sequence:
            name: Main
            memory: true
            children:
              - Boom: {name: Driver, in_setup: true}
    """).run()
    assert (result.outcome, result.ticks) == ("ERROR", 0)
    assert result.reason == "/Main/Driver raised ConnectionError: no driver"
    assert summary_of(result)["outcome"] == "ERROR"
    assert events_of(result)[-1]["event"] == "end"


def test_a_node_needing_a_backend_in_a_run_without_one_is_bad_input_exiting_2(make_runner: MakeRunner) -> None:
    result = make_runner("""
        tree: needy
        root:
          sequence:
            name: Main
            memory: true
            children:
              - Success: {name: Ready}
              - Needy: {name: Grip}
    """).run()
    assert (result.outcome, result.bad_input, result.exit_code, result.ticks) == ("ERROR", True, 2, 1)
    assert result.reason == "/Main/Grip raised SetupError: /Main/Grip: this node needs a backend (run with --backend NAME)"
    summary = summary_of(result)
    assert (summary["outcome"], summary["exit_code"], summary["reason"]) == ("ERROR", 2, result.reason)
    (error,) = [e for e in events_of(result) if e["event"] == "error"]
    assert error["message"] == result.reason


def test_a_node_error_is_not_bad_input(make_runner: MakeRunner) -> None:
    result = make_runner("tree: broken\nroot:\n  Boom: {name: Gripper}\n").run()
    assert (result.outcome, result.bad_input, result.exit_code) == ("ERROR", False, 1)


def test_run_result_statuses_and_actions_match_the_summary(make_runner: MakeRunner) -> None:
    runner = make_runner(COUNTER)
    result = runner.run()
    assert result.statuses == runner.statuses()
    assert result.actions == summary_of(result)["actions_by_type"]


def test_a_deep_value_with_large_arrays_is_cut_without_printing_them_whole() -> None:
    # Perception results hold dozens of point arrays below numpy's summarising threshold of 1000
    # elements: their cut repr must not print every element (that cost more than the perception).
    import dataclasses

    import numpy as np
    from clutterbt.executive.runlog import MAX_TEXT, summarise

    @dataclasses.dataclass
    class Surface:
        points: Any

    deep = [[[[Surface(np.arange(900.0).reshape(300, 3))]]]]  # the surface is below the depth limit: a cut repr
    text = summarise(deep)[0][0][0][0]
    assert isinstance(text, str)
    assert len(text) <= MAX_TEXT
    assert "Surface(points=array([[  0.,   1.,   2.]," in text
    assert "[897., 898., 899.]]" in text  # summarised: numpy's "..." for the middle rows, the last rows shown
    assert np.get_printoptions()["threshold"] == 1000  # numpy's options are left as they were


# -- shutdown -----------------------------------------------------------------------------------

HOLDERS = """
    tree: holders
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Holder: {name: First, fail_shutdown: true}
          - Holder: {name: Second}
"""


def test_every_node_is_shut_down_when_the_run_ends_and_a_failing_shutdown_is_a_warning(make_runner: MakeRunner) -> None:
    Holder.released.clear()
    result = make_runner(HOLDERS).run()
    assert result.outcome == "SUCCESS"
    assert Holder.released == ["Second"]  # the first one's failure did not keep the second from releasing
    warnings = [e for e in events_of(result) if e["event"] == "warning"]
    assert [w["node"] for w in warnings] == ["/Main/First"]
    assert "the driver is gone" in warnings[0]["message"]
    assert events_of(result)[-1]["event"] == "end"
