"""Mocks: replacing nodes by path glob with scripted ones (``--mock 'PATH=STATUS[,STATUS...][@DELAY]'``)."""

from __future__ import annotations

import math
import textwrap
import time
from pathlib import Path

import pytest
from clutterbt.executive import LoadedTree, MockRule, RunSettings, UsageError, VirtualClock, build_tree, load_tree
from clutterbt.executive.runlog import read_events
from clutterbt.executive.testing import mock, run_tree
from py_trees.common import Status

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING

PICK = """
    tree: pick
    blackboard:
      grasps: 0
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Increment: {name: CountGrasps, value: "{grasps}", result: "{grasps}"}
          - Check: {name: FirstGrasp, value: "{grasps}", expected: 1}
          - sequence:
              name: Move
              memory: true
              children:
                - Wait: {name: Approach, duration: 5}
                - Wait: {name: Lift, duration: 5}
          - Log: {name: Done, message: picked}
"""


pytestmark = pytest.mark.usefixtures("clean_blackboard")  # every test starts and ends with an empty blackboard (conftest)


@pytest.fixture
def pick(tmp_path: Path) -> LoadedTree:
    path = tmp_path / "pick.yaml"
    path.write_text(textwrap.dedent(PICK), encoding="utf-8")
    return load_tree(path)


RETRY = """
    tree: retry
    root:
      retry:
        name: Again
        attempts: {attempts}
        child:
          Wait: {{name: Grasp, duration: 1}}
"""


def write_retry(tmp_path: Path, attempts: int) -> Path:
    """``retry.yaml``: a retry of ``attempts`` around one Wait, ``/Again/Grasp``."""
    path = tmp_path / "retry.yaml"
    path.write_text(textwrap.dedent(RETRY.format(attempts=attempts)), encoding="utf-8")
    return path


# -- MockRule.parse ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "pattern", "statuses", "delay"),
    [
        ("/Main/Grasp=FAILURE", "/Main/Grasp", (F,), 0.0),
        ("/Main/Grasp=FAILURE,SUCCESS", "/Main/Grasp", (F, S), 0.0),
        ("/Main/*=running,Success", "/Main/*", (R, S), 0.0),
        ("/Main/Grasp=SUCCESS@0.25", "/Main/Grasp", (S,), 0.25),
        ("/Main/Grasp=RUNNING,FAILURE@2", "/Main/Grasp", (R, F), 2.0),
        ("  /Main/Grasp = SUCCESS ", "/Main/Grasp", (S,), 0.0),
    ],
)
def test_parse_reads_path_glob_statuses_and_delay(text: str, pattern: str, statuses: tuple[Status, ...], delay: float) -> None:
    rule = MockRule.parse(text)
    assert (rule.pattern, rule.statuses, rule.delay, rule.outputs) == (pattern, statuses, delay, {})


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("/Main/Grasp", "expected PATH_GLOB=STATUS"),
        ("=SUCCESS", "expected PATH_GLOB=STATUS"),
        ("/Main/Grasp=", "expected PATH_GLOB=STATUS"),
        ("/Main/Grasp=DONE", "unknown status 'DONE': use SUCCESS, FAILURE or RUNNING"),
        ("/Main/Grasp=SUCCESS,,FAILURE", "unknown status ''"),
        ("/Main/Grasp=SUCCESS@soon", "could not convert"),
        ("/Main/Grasp=SUCCESS@-1", "the delay must be a number of seconds >= 0"),
    ],
)
def test_parse_rejects_malformed_rules_with_a_usage_error_quoting_the_rule(text: str, message: str) -> None:
    with pytest.raises(UsageError) as raised:
        MockRule.parse(text)
    assert str(raised.value).startswith(f"--mock '{text}': ")
    assert message in str(raised.value)


@pytest.mark.parametrize("delay", ["nan", "NaN", "inf"])
def test_parse_rejects_a_delay_that_is_not_a_finite_number(delay: str) -> None:
    with pytest.raises(UsageError) as raised:
        MockRule.parse(f"/Main/Grasp=SUCCESS@{delay}")
    assert str(raised.value) == f"--mock '/Main/Grasp=SUCCESS@{delay}': the delay must be a number of seconds >= 0"


def test_a_rule_matches_paths_as_a_case_sensitive_glob() -> None:
    rule = MockRule.parse("/Main/Move/*=SUCCESS")
    assert rule.matches("/Main/Move/Approach")
    assert rule.matches("/Main/Move/Lift/Deeper"), "'*' also matches '/'"
    assert not rule.matches("/Main/Move")
    assert not rule.matches("/main/move/Approach")
    assert MockRule.parse("/Main/?ove=SUCCESS").matches("/Main/Move")


def test_the_testing_helper_builds_the_same_rule_as_parse() -> None:
    assert mock("/Main/Grasp", "FAILURE", Status.SUCCESS, delay=0.5) == MockRule.parse("/Main/Grasp=FAILURE,SUCCESS@0.5")
    with pytest.raises(ValueError, match="at least one status"):
        mock("/Main/Grasp")


# -- which nodes a rule replaces ----------------------------------------------------------------------


def test_a_glob_replaces_every_matching_node(pick: LoadedTree) -> None:
    built = build_tree(pick, mocks=[MockRule.parse("/Main/Move/*=SUCCESS")])
    assert built.mocked == ["/Main/Move/Approach", "/Main/Move/Lift"]
    assert built.kinds["/Main/Move/Approach"] == built.kinds["/Main/Move/Lift"] == "mock"
    assert built.types["/Main/Move/Lift"] == "mock of Wait"
    assert built.kinds["/Main/Move"] == "composite", "the parent itself does not match '/Main/Move/*'"


def test_replacing_a_composite_replaces_its_whole_subtree(pick: LoadedTree) -> None:
    built = build_tree(pick, mocks=[MockRule.parse("/Main/Move=SUCCESS")])
    assert [path for path, _ in built.nodes] == ["/Main", "/Main/CountGrasps", "/Main/FirstGrasp", "/Main/Move", "/Main/Done"]
    assert built.types["/Main/Move"] == "mock of sequence"
    result, _ = run_tree(pick, mocks=[MockRule.parse("/Main/Move=SUCCESS")])
    assert (result.outcome, result.ticks) == ("SUCCESS", 1), "the 10 s of waiting are gone with the subtree"


def test_the_first_matching_rule_wins(pick: LoadedTree) -> None:
    built = build_tree(pick, mocks=[MockRule.parse("/Main/Move=FAILURE"), MockRule.parse("/Main/Move*=SUCCESS")])
    assert built.mocked == ["/Main/Move"]
    move = built.node("/Main/Move")
    move.setup(clock=VirtualClock())
    move.tick_once()
    assert move.status is Status.FAILURE


def test_a_rule_for_a_node_inside_a_mocked_subtree_is_shadowed_not_an_error(pick: LoadedTree) -> None:
    built = build_tree(pick, mocks=[MockRule.parse("/Main/Move=SUCCESS"), MockRule.parse("/Main/Move/Lift=FAILURE")])
    assert built.mocked == ["/Main/Move"], "the parent's mock replaces the whole subtree, Lift with it"
    assert "/Main/Move/Lift" not in [path for path, _ in built.nodes]


def test_a_pattern_that_matches_nothing_is_a_usage_error_listing_the_paths(pick: LoadedTree) -> None:
    with pytest.raises(UsageError) as raised:
        build_tree(pick, mocks=[MockRule.parse("/Main/Grasp=SUCCESS")])
    message = str(raised.value)
    assert "'/Main/Grasp' matches no node" in message
    assert message.endswith("node paths: /Main, /Main/CountGrasps, /Main/FirstGrasp, /Main/Move, /Main/Move/Approach, /Main/Move/Lift, /Main/Done")


# -- what a mock does -----------------------------------------------------------------------------------


def test_a_mock_returns_its_statuses_one_per_tick_the_last_repeating(pick: LoadedTree) -> None:
    result, runner = run_tree(pick, mocks=[MockRule.parse("/Main/Move=RUNNING,RUNNING,SUCCESS")])
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert runner.actions["mock of sequence"] == 1, "one entry, held RUNNING twice"


def test_a_mock_script_carries_on_across_reentries(tmp_path: Path) -> None:
    path = write_retry(tmp_path, attempts=3)
    result, runner = run_tree(path, mocks=[MockRule.parse("/Again/Grasp=FAILURE,FAILURE,SUCCESS")])
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert runner.actions["mock of Wait"] == 3


def test_a_mock_with_outputs_writes_them_for_the_nodes_after_it(pick: LoadedTree, tmp_path: Path) -> None:
    rules = [mock("/Main/CountGrasps", "SUCCESS", outputs={"result": 1}), mock("/Main/Move", "SUCCESS")]
    result, _ = run_tree(pick, mocks=rules, settings=RunSettings(out_dir=tmp_path / "run", render=False))
    assert result.outcome == "SUCCESS", "FirstGrasp reads the 1 the mock wrote"
    writes = [e for e in read_events(tmp_path / "run" / "events.jsonl") if e["event"] == "write"]
    assert [(w["node"], w["port"], w["key"], w["value"]) for w in writes] == [("/Main/CountGrasps", "result", "/grasps", 1)]

    result, _ = run_tree(pick, mocks=[mock("/Main/CountGrasps", "SUCCESS", outputs={"result": 7})])
    assert (result.outcome, result.reason) == ("FAILURE", "/Main/FirstGrasp: 7 == 1 is False")


def test_a_mock_without_outputs_writes_nothing(pick: LoadedTree) -> None:
    result, _ = run_tree(pick, mocks=[mock("/Main/CountGrasps", "SUCCESS")])
    assert (result.outcome, result.reason) == ("FAILURE", "/Main/FirstGrasp: 0 == 1 is False")


def test_mock_outputs_must_be_output_ports_of_the_replaced_node(pick: LoadedTree) -> None:
    with pytest.raises(UsageError, match=r"mock of /Main/CountGrasps: Increment has no output port value"):
        build_tree(pick, mocks=[mock("/Main/CountGrasps", "SUCCESS", outputs={"value": 1})])


def test_the_delay_holds_each_status_back_on_the_run_clock(pick: LoadedTree) -> None:
    started = time.monotonic()
    result, _ = run_tree(pick, mocks=[MockRule.parse("/Main/Move=SUCCESS@1.5")])
    assert (result.outcome, result.ticks) == ("SUCCESS", 31), "RUNNING from t=0 until t=1.5, at 0.05 s per tick"
    assert result.clock_time == pytest.approx(1.5)
    assert time.monotonic() - started < 1.0, "a virtual clock: no wall time is spent waiting"


def test_the_delay_applies_to_every_scripted_status(tmp_path: Path) -> None:
    path = write_retry(tmp_path, attempts=2)
    clock = VirtualClock()
    result, runner = run_tree(path, mocks=[MockRule.parse("/Again/Grasp=FAILURE,SUCCESS@0.5")], clock=clock)
    assert result.outcome == "SUCCESS"
    assert result.clock_time == pytest.approx(1.05), "FAILURE at t=0.5; the retry re-enters at t=0.55; SUCCESS 0.5 s later"
    assert math.isclose(clock.now(), 1.05)
    assert runner.built.mocked == ["/Again/Grasp"]


def test_a_mocked_run_logs_which_nodes_were_mocked(pick: LoadedTree, tmp_path: Path) -> None:
    result, _ = run_tree(pick, mocks=[MockRule.parse("/Main/Move=SUCCESS")], settings=RunSettings(out_dir=tmp_path / "run", render=False))
    assert result.outcome == "SUCCESS"
    tree = read_events(tmp_path / "run" / "events.jsonl")[0]
    assert tree["mocked"] == ["/Main/Move"]
    move = next(n for n in tree["nodes"] if n["path"] == "/Main/Move")
    assert (move["kind"], move["type"]) == ("mock", "mock of sequence")
