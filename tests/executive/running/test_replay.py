"""Replay: the statuses at any tick, from events.jsonl alone, equal the live statuses at that tick.

Each scenario is run with a per-tick hook (``Runner.on_tick``) recording the live statuses.
A final halt (timeout, interrupt, error) is one more step: the hook is called once more at
step ``ticks + 1``, and the log records the halt at that step, so the replay of the last
tick shows what was running when the run was halted, and the step after it is all INVALID.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive import MockRule, Node, NodeRegistry, Runner, RunResult, RunSettings, UsageError, VirtualClock, build_tree, load_tree
from clutterbt.executive.runlog import read_events
from clutterbt.executive.running.replay import Replay
from py_trees.common import Status


class Boom(Node, register=False):
    """Raises on its third update."""

    INPUT_PORTS = {}
    OUTPUT_PORTS = {}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.updates = 0

    def update(self) -> Status:
        self.updates += 1
        if self.updates == 3:
            raise RuntimeError("boom")
        return Status.RUNNING


pytestmark = pytest.mark.usefixtures("clean_blackboard")  # every test starts and ends with an empty blackboard (conftest)


MIXED = """
    tree: mixed
    blackboard: {ready: true, n: 0}
    root:
      sequence:
        name: Main
        memory: true
        children:
          - retry:
              name: Again
              attempts: 3
              child:
                Scripted: {name: Flaky, statuses: [RUNNING, FAILURE, SUCCESS]}
          - selector:
              name: Choose
              memory: false
              children:
                - Scripted: {name: Late, statuses: [FAILURE, FAILURE, FAILURE, SUCCESS]}
                - timeout:
                    name: Bounded
                    duration: 0.5
                    child:
                      guard:
                        name: WhileReady
                        condition: {Check: {name: IsReady, value: "{ready}", expected: true}}
                        child: {Wait: {name: Pause, duration: 2}}
          - parallel:
              name: Both
              policy: success_on_all
              children:
                - force_success:
                    name: Anyway
                    child:
                      timeout:
                        name: Brief
                        duration: 0.15
                        child: {Running: {name: Spin}}
                - repeat:
                    name: Count
                    count: 3
                    child: {Increment: {value: "{n}", result: "{n}"}}
          - {{last}}
"""

SCENARIOS: dict[str, tuple[str, dict[str, Any], str]] = {
    "success": ("Log: {name: Done, message: done}", {}, "SUCCESS"),
    "failure": ("Failure: {name: Done}", {}, "FAILURE"),
    "timeout": ("Running: {name: Done}", {"max_duration": 1.0}, "TIMEOUT"),
    "interrupted": ("Running: {name: Done}", {"stop_at": 12}, "INTERRUPTED"),
    "error": ("Boom: {name: Done}", {}, "ERROR"),
    "mocked": ("Log: {name: Done, message: done}", {"mocks": ["/Main/Choose=RUNNING,RUNNING,SUCCESS@0.1"]}, "SUCCESS"),
}
HALTED = ("TIMEOUT", "INTERRUPTED", "ERROR")


def run_recorded(tmp_path: Path, last: str, options: dict[str, Any]) -> tuple[RunResult, dict[int, dict[str, str]], list[int]]:
    """Run MIXED ending in ``last``; returns the result, the live statuses by tick and the ticks the hook saw."""
    registry = NodeRegistry.from_entry_points()
    registry.register(Boom)
    path = tmp_path / "mixed.yaml"
    path.write_text(textwrap.dedent(MIXED).replace("{{last}}", last), encoding="utf-8")
    mocks = [MockRule.parse(m) for m in options.get("mocks", [])]
    built = build_tree(load_tree(path, registry=registry), mocks=mocks)
    settings = RunSettings(out_dir=tmp_path / "run", max_duration=options.get("max_duration"), render=False)
    runner = Runner(built, clock=VirtualClock(), settings=settings)
    live: dict[int, dict[str, str]] = {}
    seen: list[int] = []

    def hook(tick: int, statuses: dict[str, str]) -> None:
        live[tick] = dict(statuses)
        seen.append(tick)
        if tick == options.get("stop_at"):
            runner.request_stop("interrupted by SIGINT")

    runner.on_tick = hook
    return runner.run(), live, seen


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_replayed_statuses_equal_the_live_statuses_at_every_tick(tmp_path: Path, scenario: str) -> None:
    last, options, outcome = SCENARIOS[scenario]
    result, live, _ = run_recorded(tmp_path, last, options)
    assert result.outcome == outcome
    replay = Replay.load(tmp_path / "run")
    last_step = result.ticks + 1 if outcome in HALTED else result.ticks
    assert replay.last_tick == last_step == max(live)
    for tick in range(1, last_step + 1):
        assert replay.at(tick)[0] == live[tick], f"tick {tick}"
    assert replay.at(last_step)[0] == result.statuses, "the final replayed statuses are the live final statuses"


@pytest.mark.parametrize("scenario", [name for name, (_, _, outcome) in SCENARIOS.items() if outcome not in HALTED])
def test_a_run_that_ends_by_itself_has_no_halt_step(tmp_path: Path, scenario: str) -> None:
    last, options, _ = SCENARIOS[scenario]
    result, _, seen = run_recorded(tmp_path, last, options)
    assert seen == list(range(1, result.ticks + 1)), "the hook saw each tick once, and nothing after the last"
    assert Replay.load(tmp_path / "run").last_tick == result.ticks


@pytest.mark.parametrize("scenario", ["timeout", "interrupted", "error"])
def test_the_final_halt_is_replayed_as_one_more_step_after_the_last_tick(tmp_path: Path, scenario: str) -> None:
    last, options, _ = SCENARIOS[scenario]
    result, live, seen = run_recorded(tmp_path, last, options)
    assert seen[-2:] == [result.ticks, result.ticks + 1], "the hook saw the last tick, then the halt as the step after it"
    assert seen == list(range(1, result.ticks + 2)), "each step once"
    assert live[result.ticks]["/Main/Done"] == "RUNNING", "the last tick shows what was running when the run was halted"
    assert set(live[result.ticks + 1].values()) == {"INVALID"}, "halting leaves nothing running"
    replay = Replay.load(tmp_path / "run")
    assert replay.at(result.ticks)[0] == live[result.ticks]
    assert set(replay.at(result.ticks + 1)[0].values()) == {"INVALID"}
    events = read_events(tmp_path / "run" / "events.jsonl")
    (halt,) = [e for e in events if e["event"] == "halt"]
    assert halt["tick"] == result.ticks + 1
    assert halt["reason"] == result.reason
    halt_changes = [e for e in events if e["event"] == "status" and e["tick"] == result.ticks + 1]
    assert halt_changes, "the halt's status changes are logged at its step"
    assert all(e["new"] == "INVALID" for e in halt_changes)
    assert (events[-1]["event"], events[-1]["tick"], events[-1]["ticks"]) == ("end", result.ticks + 1, result.ticks)


def test_replay_ticks_walks_the_same_statuses_as_at(tmp_path: Path) -> None:
    result, live, _ = run_recorded(tmp_path, *SCENARIOS["timeout"][:2])
    replay = Replay.load(tmp_path / "run")
    walked = list(replay.ticks())
    assert [tick for tick, _, _ in walked] == list(range(1, result.ticks + 2)), "every tick, then the halt's step"
    for tick, statuses, feedback in walked:
        assert statuses == live[tick]
        assert (statuses, feedback) == replay.at(tick)


def test_before_the_first_tick_every_node_is_invalid(tmp_path: Path) -> None:
    run_recorded(tmp_path, *SCENARIOS["success"][:2])
    statuses, feedback = Replay.load(tmp_path / "run").at(0)
    assert set(statuses.values()) == {"INVALID"}
    assert "/Main/Both/Count/Increment" in statuses
    assert feedback == {}


def test_replay_renders_the_tree_at_a_tick(tmp_path: Path) -> None:
    run_recorded(tmp_path, *SCENARIOS["success"][:2])
    lines = Replay.load(tmp_path / "run").render(1).splitlines()
    assert lines[0] == "[*] Main (sequence)"
    assert lines[1] == "    [*] Again (retry) -- running [status: 0 failure from 3]"
    assert lines[2] == "        [*] Flaky (Scripted) -- scripted RUNNING (1/3)"
    assert lines[3] == "    [-] Choose (selector)"


def test_the_replayed_final_tree_is_the_live_tree_txt(tmp_path: Path) -> None:
    registry = NodeRegistry.from_entry_points()
    runner = Runner(build_tree(load_tree("demo", registry=registry)), clock=VirtualClock(), settings=RunSettings(out_dir=tmp_path / "run"))
    result = runner.run()
    assert result.outcome == "SUCCESS"
    assert Replay.load(tmp_path / "run").render(result.ticks) == (tmp_path / "run" / "tree.txt").read_text(encoding="utf-8")


def test_replayed_feedback_follows_changes_without_a_status_change(tmp_path: Path) -> None:
    _, live, _ = run_recorded(tmp_path, *SCENARIOS["success"][:2])
    replay = Replay.load(tmp_path / "run")
    child, count = "/Main/Both/Count/Increment", "/Main/Both/Count"
    first = min(tick for tick in live if live[tick][child] == "SUCCESS")
    steps = range(first, first + 3)
    assert [live[tick][child] for tick in steps] == ["SUCCESS"] * 3, "the repeated child succeeds at each of its three runs"
    assert [replay.at(tick)[1][child] for tick in steps] == ["-> 1", "-> 2", "-> 3"], "a re-entered node's feedback is logged"
    assert [live[tick][count] for tick in steps] == ["RUNNING", "RUNNING", "SUCCESS"]
    assert [replay.at(tick)[1][count] for tick in steps] == [f"success [status: {n} success from 3]" for n in (1, 2, 3)], (
        "a RUNNING node's changed feedback is logged"
    )
    events = read_events(tmp_path / "run" / "events.jsonl")
    assert [(e["old"], e["new"], e["feedback"]) for e in events if e["event"] == "status" and e["node"] == child] == [
        ("INVALID", "SUCCESS", "-> 1"),
        ("SUCCESS", "SUCCESS", "-> 2"),
        ("SUCCESS", "SUCCESS", "-> 3"),
    ]


@pytest.mark.parametrize("scenario", ["timeout", "interrupted", "error"])
def test_the_tree_txt_of_a_halted_run_is_the_replayed_last_tick_under_a_header(tmp_path: Path, scenario: str) -> None:
    last, options, _ = SCENARIOS[scenario]
    result, _, _ = run_recorded(tmp_path, last, options)
    first, rest = (tmp_path / "run" / "tree.txt").read_text(encoding="utf-8").split("\n", 1)
    assert first == f"halted after tick {result.ticks} ({result.reason}); statuses as they were then:"
    assert rest == Replay.load(tmp_path / "run").render(result.ticks)


def test_a_torn_last_line_of_a_killed_run_is_skipped(tmp_path: Path) -> None:
    result, live, _ = run_recorded(tmp_path, *SCENARIOS["success"][:2])
    log = tmp_path / "run" / "events.jsonl"
    with log.open("a", encoding="utf-8") as stream:
        stream.write('{"event":"status","tick":99,"node":"/Ma')
    replay = Replay.load(tmp_path / "run")
    assert replay.at(result.ticks)[0] == live[result.ticks]


def test_loading_a_folder_without_a_run_log_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match=r"no events\.jsonl here"):
        Replay.load(tmp_path)
    (tmp_path / "events.jsonl").write_text('{"event":"start","tick":0}\n', encoding="utf-8")
    with pytest.raises(UsageError, match="the first event must describe the tree"):
        Replay.load(tmp_path)


# -- clutterbt replay -------------------------------------------------------------------------------


def clutterbt(*args: str | Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "clutterbt.executive.cli.main", *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=60, check=False
    )


@pytest.fixture
def timed_out_run(tmp_path: Path) -> tuple[Path, RunResult, dict[int, dict[str, str]]]:
    result, live, _ = run_recorded(tmp_path, *SCENARIOS["timeout"][:2])
    return tmp_path / "run", result, live


def test_cli_replay_tick_prints_the_tree_at_that_tick(timed_out_run: tuple[Path, RunResult, Any]) -> None:
    run_dir, result, _ = timed_out_run
    replay = Replay.load(run_dir)
    for tick in (3, result.ticks, result.ticks + 1):
        done = clutterbt("replay", run_dir, "--tick", str(tick), cwd=run_dir)
        assert done.returncode == 0, done.stderr
        assert done.stdout == f"tick {tick}\n" + replay.render(tick)
    halted = clutterbt("replay", run_dir / "events.jsonl", "--tick", str(result.ticks), cwd=run_dir)
    assert halted.returncode == 0, halted.stderr
    assert "    [*] Done (Running)" in halted.stdout.splitlines(), "the last tick shows what was running when halted"
    final = clutterbt("replay", run_dir / "events.jsonl", "--tick", str(result.ticks + 1), cwd=run_dir)
    assert final.returncode == 0, final.stderr
    assert all(line.lstrip().startswith("[-]") for line in final.stdout.splitlines()[1:]), "after the halt nothing runs"


def test_cli_replay_without_tick_prints_every_tick(timed_out_run: tuple[Path, RunResult, Any]) -> None:
    run_dir, result, _ = timed_out_run
    done = clutterbt("replay", run_dir, cwd=run_dir)
    assert done.returncode == 0, done.stderr
    headers = [line for line in done.stdout.splitlines() if line.startswith("tick ")]
    assert headers == [f"tick {t}" for t in range(1, result.ticks + 2)], "every tick, then the halt's step"


@pytest.mark.parametrize("where", ["after the last", "negative"])
def test_cli_replay_of_a_tick_out_of_range_exits_2(timed_out_run: tuple[Path, RunResult, Any], where: str) -> None:
    run_dir, result, _ = timed_out_run
    tick = result.ticks + 2 if where == "after the last" else -1
    done = clutterbt("replay", run_dir, "--tick", str(tick), cwd=run_dir)
    assert done.returncode == 2
    assert done.stderr.strip() == f"clutterbt: error: --tick {tick}: the run has ticks 0 to {result.ticks + 1}", "the halt's step is the last"


def test_cli_replay_of_a_folder_without_a_log_exits_2_without_a_traceback(tmp_path: Path) -> None:
    done = clutterbt("replay", tmp_path, cwd=tmp_path)
    assert done.returncode == 2
    assert "no events.jsonl here" in done.stderr
    assert "Traceback" not in done.stderr
