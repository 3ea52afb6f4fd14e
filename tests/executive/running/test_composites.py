"""Composites and decorators as loaded from YAML: what each keyword of the tree format does when ticked.

Every tree here is written to a file, loaded with ``load_tree``, built with ``build_tree`` and
ticked by the :class:`Runner` on a :class:`VirtualClock` (0.05 s per tick unless said), so
"tick N" happens at clock time ``(N - 1) * 0.05`` s. ``Action`` stands in for a backend action:
it starts in ``initialise()``, polls in ``update()`` and records a cancel when it is
pre-empted (``terminate(INVALID)`` while running), as the design asks of every node.
"""

from __future__ import annotations

import textwrap
import time
from collections.abc import Callable
from pathlib import Path

import py_trees
import pytest
from clutterbt.executive import BuiltTree, Node, NodeRegistry, Runner, RunResult, RunSettings, VirtualClock, build_tree, load_tree
from py_trees.common import Status
from py_trees.ports import PortInformation

PERIOD = 0.05


class Action(Node, register=False):
    """Stands in for a backend action: RUNNING for `ticks` updates, then `result`; cancelled when halted."""

    INPUT_PORTS = {
        "ticks": PortInformation(int, required=False, default_value=-1, description="updates to stay RUNNING; -1: until halted"),
        "result": PortInformation(str, required=False, default_value="SUCCESS", description="SUCCESS or FAILURE when done"),
    }
    OUTPUT_PORTS = {}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.journal: list[str] = []  # "start", then "success"/"failure" when done or "cancel" when pre-empted
        self.terminations: list[Status] = []
        self._active = False
        self._polls = 0

    def initialise(self) -> None:
        self._active, self._polls = True, 0
        self.journal.append("start")

    def update(self) -> Status:
        self._polls += 1
        ticks = self.get_input("ticks")
        if 0 <= ticks < self._polls:
            return Status[self.get_input("result")]
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        self.terminations.append(new_status)
        if self._active:
            self._active = False
            self.journal.append("cancel" if new_status is Status.INVALID else new_status.name.lower())


pytestmark = pytest.mark.usefixtures("clean_blackboard")  # every test starts and ends with an empty blackboard (conftest)


@pytest.fixture
def registry() -> NodeRegistry:
    """The installed node types plus ``Action``."""
    r = NodeRegistry.from_entry_points()
    r.register(Action)
    return r


@pytest.fixture
def build(tmp_path: Path, registry: NodeRegistry) -> Callable[[str], BuiltTree]:
    """Write YAML text to a file, load and build it."""

    def _build(text: str) -> BuiltTree:
        path = tmp_path / "tree.yaml"
        path.write_text(textwrap.dedent(text), encoding="utf-8")
        return build_tree(load_tree(path, registry=registry))

    return _build


Run = Callable[..., tuple[RunResult, Runner]]


@pytest.fixture
def run(build: Callable[[str], BuiltTree]) -> Run:
    """Build YAML text and run it on a virtual clock; returns the result and the runner."""

    def _run(
        text: str, *, max_duration: float | None = None, tick_period: float = PERIOD, on_tick: Callable[[Runner, int], None] | None = None
    ) -> tuple[RunResult, Runner]:
        runner = Runner(build(text), clock=VirtualClock(), settings=RunSettings(tick_period=tick_period, max_duration=max_duration))
        if on_tick is not None:
            runner.on_tick = lambda tick, _statuses: on_tick(runner, tick)
        return runner.run(), runner

    return _run


class Stepper:
    """Ticks a built tree by hand on a virtual clock, one tick at a time."""

    def __init__(self, built: BuiltTree) -> None:
        self.clock = VirtualClock()
        self.runner = Runner(built, clock=self.clock, settings=RunSettings(tick_period=PERIOD))
        self.runner.setup()

    def tick(self) -> dict[str, str]:
        """Tick once and return every status; then let one period pass on the clock."""
        self.runner.tick()
        statuses = self.runner.statuses()
        self.clock.advance(PERIOD)
        return statuses


def action(runner: Runner, path: str) -> Action:
    node = runner.built.node(path)
    assert isinstance(node, Action)
    return node


def blackboard(key: str) -> object:
    return py_trees.blackboard.Blackboard.get(key)


# -- sequence -----------------------------------------------------------------------------------


SEQUENCE_WITH_COUNTER = """
    tree: t
    blackboard: {{n: 0}}
    root:
      sequence:
        name: Seq
        memory: {memory}
        children:
          - Increment: {{name: Count, value: "{{n}}", result: "{{n}}"}}
          - Action: {{name: Work, ticks: 2}}
"""


def test_a_sequence_without_memory_reticks_its_finished_children_every_tick(run: Run) -> None:
    result, runner = run(SEQUENCE_WITH_COUNTER.format(memory="false"))
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert blackboard("/n") == 3, "Count succeeded on tick 1 and must be ticked again on ticks 2 and 3"
    assert action(runner, "/Seq/Work").journal == ["start", "success"], "a RUNNING child is resumed, not restarted"


def test_a_sequence_with_memory_does_not_retick_its_finished_children(run: Run) -> None:
    result, runner = run(SEQUENCE_WITH_COUNTER.format(memory="true"))
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert blackboard("/n") == 1, "with memory the sequence resumes at the RUNNING child"
    assert action(runner, "/Seq/Work").journal == ["start", "success"]


def test_a_sequence_fails_on_its_first_failing_child_and_does_not_tick_the_rest(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          sequence:
            name: Seq
            memory: true
            children:
              - Success: {name: First}
              - Failure: {name: Second}
              - Action: {name: Third}
    """)
    assert (result.outcome, result.ticks) == ("FAILURE", 1)
    assert result.statuses == {"/Seq": "FAILURE", "/Seq/First": "SUCCESS", "/Seq/Second": "FAILURE", "/Seq/Third": "INVALID"}
    assert action(runner, "/Seq/Third").journal == []


# -- selector -----------------------------------------------------------------------------------


SELECTOR = """
    tree: t
    root:
      selector:
        name: Sel
        memory: {memory}
        children:
          - Scripted: {{name: Shortcut, statuses: [FAILURE, FAILURE, SUCCESS]}}
          - Action: {{name: LongWay}}
"""


def test_a_selector_without_memory_rechecks_an_earlier_child_that_starts_succeeding(build: Callable[[str], BuiltTree]) -> None:
    stepper = Stepper(build(SELECTOR.format(memory="false")))
    first = stepper.tick()
    assert (first["/Sel"], first["/Sel/Shortcut"], first["/Sel/LongWay"]) == ("RUNNING", "FAILURE", "RUNNING")
    second = stepper.tick()
    assert (second["/Sel"], second["/Sel/Shortcut"], second["/Sel/LongWay"]) == ("RUNNING", "FAILURE", "RUNNING")
    third = stepper.tick()
    assert (third["/Sel"], third["/Sel/Shortcut"], third["/Sel/LongWay"]) == ("SUCCESS", "SUCCESS", "INVALID")
    assert action(stepper.runner, "/Sel/LongWay").journal == ["start", "cancel"], "the pre-empted lower-priority child is cancelled"


def test_a_selector_with_memory_stays_on_the_running_child(run: Run) -> None:
    result, runner = run(SELECTOR.format(memory="true"), max_duration=0.5)
    assert result.outcome == "TIMEOUT", "Shortcut would succeed on its second tick, but a selector with memory never re-checks it"
    assert runner.actions["Scripted"] == 1
    assert action(runner, "/Sel/LongWay").journal == ["start", "cancel"]


def test_a_selector_succeeds_on_its_first_succeeding_child_without_ticking_the_rest(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          selector:
            name: Sel
            memory: false
            children:
              - Failure: {name: Nope}
              - Success: {name: Yep}
              - Action: {name: Never}
    """)
    assert (result.outcome, result.ticks) == ("SUCCESS", 1)
    assert result.statuses["/Sel/Yep"] == "SUCCESS"
    assert action(runner, "/Sel/Never").journal == []


def test_a_selector_fails_when_every_child_fails(run: Run) -> None:
    result, _ = run("""
        tree: t
        root:
          selector:
            name: Sel
            memory: false
            children:
              - Failure: {name: A}
              - Action: {name: B, ticks: 1, result: FAILURE}
    """)
    assert (result.outcome, result.ticks) == ("FAILURE", 2)


# -- parallel -----------------------------------------------------------------------------------


def test_parallel_success_on_all_succeeds_when_every_child_has_succeeded(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          parallel:
            name: Par
            policy: success_on_all
            children:
              - Action: {name: Fast, ticks: 1}
              - Action: {name: Slow, ticks: 3}
    """)
    assert (result.outcome, result.ticks) == ("SUCCESS", 4)
    assert action(runner, "/Par/Fast").journal == ["start", "success"], "synchronised by default: a finished child is not re-run"
    assert action(runner, "/Par/Slow").journal == ["start", "success"]


def test_parallel_without_synchronise_reruns_children_that_already_succeeded(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          parallel:
            name: Par
            synchronise: false
            children:
              - Action: {name: Fast, ticks: 1}
              - Action: {name: Slow, ticks: 3}
    """)
    assert (result.outcome, result.ticks) == ("SUCCESS", 4)
    assert action(runner, "/Par/Fast").journal == ["start", "success", "start", "success"]


def test_parallel_success_on_one_succeeds_with_the_first_success_and_cancels_the_others(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          parallel:
            name: Par
            policy: success_on_one
            children:
              - Action: {name: Slow}
              - Action: {name: Fast, ticks: 1}
    """)
    assert (result.outcome, result.ticks) == ("SUCCESS", 2)
    assert action(runner, "/Par/Slow").journal == ["start", "cancel"]


def test_parallel_success_on_selected_waits_only_for_the_selected_children(build: Callable[[str], BuiltTree]) -> None:
    stepper = Stepper(
        build("""
        tree: t
        root:
          parallel:
            name: Par
            policy: success_on_selected
            selected: [Slow]
            children:
              - Action: {name: Fast, ticks: 1}
              - Action: {name: Slow, ticks: 3}
              - Action: {name: Forever}
    """)
    )
    statuses = [stepper.tick()["/Par"] for _ in range(4)]
    assert statuses == ["RUNNING", "RUNNING", "RUNNING", "SUCCESS"], "Fast's success on tick 2 is not enough; Slow's on tick 4 is"
    assert action(stepper.runner, "/Par/Forever").journal == ["start", "cancel"], "an unselected child still running is cancelled"


def test_parallel_fails_when_any_child_fails_and_cancels_the_running_ones(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          parallel:
            name: Par
            policy: success_on_one
            children:
              - Action: {name: Busy}
              - Action: {name: Broken, ticks: 1, result: FAILURE}
    """)
    assert (result.outcome, result.ticks) == ("FAILURE", 2)
    assert action(runner, "/Par/Busy").journal == ["start", "cancel"]


# -- retry and repeat ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("attempts", "outcome", "ticks"),
    [(3, "SUCCESS", 3), (2, "FAILURE", 2), (1, "FAILURE", 1)],
)
def test_retry_reruns_a_failing_child_up_to_attempts_failures(run: Run, attempts: int, outcome: str, ticks: int) -> None:
    result, runner = run(f"""
        tree: t
        root:
          retry:
            name: Again
            attempts: {attempts}
            child:
              Scripted: {{name: Flaky, statuses: [FAILURE, FAILURE, SUCCESS]}}
    """)
    assert (result.outcome, result.ticks) == (outcome, ticks)
    assert runner.actions["Scripted"] == ticks, "one fresh attempt per tick"


def test_retry_passes_a_running_child_through_and_counts_only_failures(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          retry:
            name: Again
            attempts: 2
            child:
              Action: {name: Slow, ticks: 3, result: FAILURE}
    """)
    assert (result.outcome, result.ticks) == ("FAILURE", 8), "two attempts of four ticks each"
    assert action(runner, "/Again/Slow").journal == ["start", "failure", "start", "failure"]


def test_repeat_reruns_a_succeeding_child_count_times(run: Run) -> None:
    result, _ = run("""
        tree: t
        blackboard: {n: 0}
        root:
          repeat:
            name: Thrice
            count: 3
            child:
              Increment: {value: "{n}", result: "{n}"}
    """)
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert blackboard("/n") == 3


def test_repeat_fails_as_soon_as_its_child_fails(run: Run) -> None:
    result, _ = run("""
        tree: t
        root:
          repeat:
            name: Often
            count: 5
            child:
              Scripted: {name: Flaky, statuses: [SUCCESS, FAILURE, SUCCESS]}
    """)
    assert (result.outcome, result.ticks) == ("FAILURE", 2)


def test_repeat_with_count_minus_one_repeats_until_halted(run: Run) -> None:
    result, _ = run(
        """
        tree: t
        blackboard: {n: 0}
        root:
          repeat:
            name: Forever
            count: -1
            child:
              Increment: {value: "{n}", result: "{n}"}
        """,
        max_duration=1.0,
    )
    assert result.outcome == "TIMEOUT"
    assert blackboard("/n") == result.ticks == 21


# -- timeout ------------------------------------------------------------------------------------


TIMEOUT = """
    tree: t
    root:
      timeout:
        name: Bounded
        duration: {duration}
        child:
          Action: {{name: Work{ticks}}}
"""


@pytest.mark.parametrize(("tick_period", "ticks"), [(0.5, 5), (0.1, 21), (0.05, 41)])
def test_timeout_fails_after_duration_seconds_of_the_run_clock(run: Run, tick_period: float, ticks: int) -> None:
    result, runner = run(TIMEOUT.format(duration=2.0, ticks=""), tick_period=tick_period)
    assert (result.outcome, result.ticks) == ("FAILURE", ticks), "the first tick is at t=0, the failing one at t=2.0"
    assert result.clock_time == pytest.approx(2.0)
    assert result.reason == "/Bounded: timed out after 2 s"
    assert action(runner, "/Bounded/Work").journal == ["start", "cancel"]


def test_timeout_of_a_long_duration_costs_no_wall_time_on_a_virtual_clock(run: Run) -> None:
    started = time.monotonic()
    result, _ = run(TIMEOUT.format(duration=60.0, ticks=""), tick_period=0.5)
    assert (result.outcome, result.ticks) == ("FAILURE", 121)
    assert time.monotonic() - started < 5.0


def test_timeout_ignores_wall_time_that_passes_while_the_run_clock_stands_still(build: Callable[[str], BuiltTree]) -> None:
    stepper = Stepper(build(TIMEOUT.format(duration=0.1, ticks="")))
    assert stepper.tick()["/Bounded"] == "RUNNING"  # t = 0 on the run's clock
    time.sleep(0.15)  # more wall time than the whole duration
    assert stepper.tick()["/Bounded"] == "RUNNING"  # t = 0.05
    assert stepper.tick()["/Bounded"] == "FAILURE"  # t = 0.1


@pytest.mark.parametrize(("child_result", "outcome"), [("SUCCESS", "SUCCESS"), ("FAILURE", "FAILURE")])
def test_timeout_passes_through_the_status_of_a_child_that_finishes_in_time(run: Run, child_result: str, outcome: str) -> None:
    result, runner = run(TIMEOUT.format(duration=1.0, ticks=f", ticks: 3, result: {child_result}"))
    assert (result.outcome, result.ticks) == (outcome, 4)
    assert runner.built.node("/Bounded").feedback_message == "child finished in time"
    assert action(runner, "/Bounded/Work").journal == ["start", child_result.lower()]


def test_timeout_measures_each_entry_of_its_child_from_that_entry(run: Run) -> None:
    result, _ = run("""
        tree: t
        root:
          repeat:
            name: Twice
            count: 2
            child:
              timeout:
                name: Bounded
                duration: 0.3
                child:
                  Action: {name: Work, ticks: 4}
    """)
    assert result.outcome == "SUCCESS", "each entry takes 0.2 s (< 0.3 s) though both together take 0.45 s"
    assert result.clock_time == pytest.approx(0.45)


# -- inverter, force_success, force_failure ------------------------------------------------------


@pytest.mark.parametrize(
    ("decorator", "child", "outcome"),
    [
        ("inverter", "Success", "FAILURE"),
        ("inverter", "Failure", "SUCCESS"),
        ("force_success", "Failure", "SUCCESS"),
        ("force_success", "Success", "SUCCESS"),
        ("force_failure", "Success", "FAILURE"),
        ("force_failure", "Failure", "FAILURE"),
    ],
)
def test_status_decorators_map_the_child_result(run: Run, decorator: str, child: str, outcome: str) -> None:
    result, _ = run(f"""
        tree: t
        root:
          {decorator}:
            name: Deco
            child:
              {child}: {{name: Leaf}}
    """)
    assert (result.outcome, result.ticks) == (outcome, 1)
    assert result.statuses["/Deco/Leaf"] == child.upper()


@pytest.mark.parametrize(("decorator", "outcome"), [("inverter", "FAILURE"), ("force_success", "SUCCESS"), ("force_failure", "FAILURE")])
def test_status_decorators_pass_running_through_then_map_the_result(build: Callable[[str], BuiltTree], decorator: str, outcome: str) -> None:
    stepper = Stepper(
        build(f"""
        tree: t
        root:
          {decorator}:
            name: Deco
            child:
              Action: {{name: Work, ticks: 1}}
    """)
    )
    assert stepper.tick()["/Deco"] == "RUNNING"
    assert stepper.tick()["/Deco"] == outcome


# -- one_shot -----------------------------------------------------------------------------------


ONE_SHOT = """
    tree: t
    root:
      repeat:
        name: Thrice
        count: 3
        child:
          force_success:
            name: Anyway
            child:
              one_shot:
                name: Once
                {policy}
                child:
                  Scripted: {{name: Flaky, statuses: [FAILURE, SUCCESS]}}
"""


@pytest.mark.parametrize("policy", ["", "policy: on_completion"])
def test_one_shot_on_completion_runs_its_child_once_and_keeps_its_first_result(run: Run, policy: str) -> None:
    result, runner = run(ONE_SHOT.format(policy=policy))
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert runner.actions["Scripted"] == 1, "the child is not ticked again once it has completed, even by failing"
    assert result.statuses["/Thrice/Anyway/Once"] == "FAILURE"


def test_one_shot_on_success_reruns_a_failing_child_until_it_succeeds_then_keeps_success(run: Run) -> None:
    result, runner = run(ONE_SHOT.format(policy="policy: on_success"))
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert runner.actions["Scripted"] == 2, "failed once, succeeded once, then never ticked again"
    assert result.statuses["/Thrice/Anyway/Once"] == "SUCCESS"


# -- guard --------------------------------------------------------------------------------------


def test_guard_ticks_its_condition_every_tick_and_halts_the_child_when_it_fails(run: Run) -> None:
    result, runner = run("""
        tree: t
        blackboard: {ready: true}
        root:
          parallel:
            name: Both
            children:
              - guard:
                  name: WhileReady
                  condition:
                    Check: {name: IsReady, value: "{ready}", expected: true}
                  child:
                    Action: {name: Work}
              - sequence:
                  name: Later
                  memory: true
                  children:
                    - Wait: {name: Pause, duration: 0.2}
                    - Set: {name: NotReady, value: false, output: "{ready}"}
                    - Running: {name: Idle}
    """)
    assert (result.outcome, result.ticks) == ("FAILURE", 6), "{ready} turns false on tick 5; the guard sees it on tick 6"
    assert result.reason.startswith("/Both/WhileReady/IsReady:")
    assert runner.actions["Check"] == 6, "the condition is ticked on every tick, also while the child runs"
    assert action(runner, "/Both/WhileReady/Work").journal == ["start", "cancel"], "started once, cancelled when the condition failed"


def test_guard_returns_the_child_status_while_the_condition_holds(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          guard:
            name: Guarded
            condition: {Success: {name: Ok}}
            child: {Action: {name: Work, ticks: 2}}
    """)
    assert (result.outcome, result.ticks) == ("SUCCESS", 3)
    assert action(runner, "/Guarded/Work").journal == ["start", "success"]


def test_guard_does_not_start_the_child_when_the_condition_fails(run: Run) -> None:
    result, runner = run("""
        tree: t
        root:
          guard:
            name: Guarded
            condition: {Failure: {name: Nope}}
            child: {Action: {name: Work}}
    """)
    assert (result.outcome, result.ticks) == ("FAILURE", 1)
    assert action(runner, "/Guarded/Work").journal == []


# -- halting a RUNNING child cancels its work -----------------------------------------------------


def _stop_at_tick_3(runner: Runner, tick: int) -> None:
    if tick == 3:
        runner.request_stop("stop requested by the test")


FIRST_THEN_WORK = """
    root:
      sequence:
        name: Halter
        memory: true
        children:
          - Success: {name: First}
          - Action: {name: Work}
"""

HALTS = {
    "timeout": (
        """
        root:
          timeout:
            name: Halter
            duration: 0.5
            child: {Action: {name: Work}}
        """,
        {},
        "FAILURE",
    ),
    "guard": (
        """
        root:
          guard:
            name: Halter
            condition: {Scripted: {name: Cond, statuses: [SUCCESS, SUCCESS, SUCCESS, FAILURE]}}
            child: {Action: {name: Work}}
        """,
        {},
        "FAILURE",
    ),
    "selector without memory": (
        """
        root:
          selector:
            name: Halter
            memory: false
            children:
              - Scripted: {name: Cond, statuses: [FAILURE, FAILURE, SUCCESS]}
              - Action: {name: Work}
        """,
        {},
        "SUCCESS",
    ),
    "parallel success_on_one": (
        """
        root:
          parallel:
            name: Halter
            policy: success_on_one
            children:
              - Action: {name: Work}
              - Action: {name: Quick, ticks: 2}
        """,
        {},
        "SUCCESS",
    ),
    "interrupted run": (
        FIRST_THEN_WORK,
        {"on_tick": _stop_at_tick_3},
        "INTERRUPTED",
    ),
    "maximum run duration": (
        FIRST_THEN_WORK,
        {"max_duration": 0.2},
        "TIMEOUT",
    ),
}


@pytest.mark.parametrize("case", list(HALTS))
def test_halting_a_running_child_cancels_its_action_with_invalid(run: Run, case: str) -> None:
    root, options, outcome = HALTS[case]
    result, runner = run("tree: t\n" + textwrap.dedent(root), **options)
    work = action(runner, "/Halter/Work")
    assert result.outcome == outcome
    assert work.journal == ["start", "cancel"], "started once, cancelled exactly once"
    assert Status.INVALID in work.terminations
    assert result.statuses["/Halter/Work"] == "INVALID"
