"""``clutterbt bench clear-then-grasp``: the seeded scenes, the figures of a policy, and one real episode scored by the oracle."""

from __future__ import annotations

import argparse
from collections.abc import Iterator

import py_trees
import pytest
from clutterbt.bench.clear_then_grasp import (
    MAX_INTERFERING,
    MAX_OBJECTS,
    ClearThenGraspBench,
    EpisodeRecord,
    EpisodeTask,
    aggregate,
    failure_kind,
    run_episode,
    scene_spec,
)
from clutterbt.executive.errors import TreeError, UsageError
from clutterbt.skills.clear_then_grasp.types import CLASSES


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def _record(
    seed: int, outcome: str, *, relocations: int = 0, minimum: int = 0, solvable: bool = True, reason: str = "SUCCESS: held"
) -> EpisodeRecord:
    return EpisodeRecord(
        seed=seed,
        policy="apf",
        target="cup",
        objects=4,
        outcome=outcome,
        reason=reason,
        relocations=relocations,
        oracle_minimum=minimum,
        oracle_interfering=minimum,
        solvable=solvable,
        unnecessary=0,
        new_interferences=0,
        disturbed=0,
        sim_s=20.0,
        wall_s=4.0,
        stages_s={"perception": 1.0, "planning": 2.0, "physics": 0.5, "executive": 0.5},
    )


def test_a_seed_always_gives_the_same_scene_within_the_benchmark_s_bounds() -> None:
    specs = [scene_spec(seed) for seed in range(200)]
    assert specs == [scene_spec(seed) for seed in range(200)]
    assert all(0 <= s.interfering <= MAX_INTERFERING and s.interfering <= s.obstacles < MAX_OBJECTS for s in specs)
    assert {s.target for s in specs} == set(CLASSES)
    assert {s.interfering for s in specs} == set(range(MAX_INTERFERING + 1))


def test_a_policy_s_figures_count_completions_over_all_and_over_the_solvable_scenes() -> None:
    records = [
        _record(0, "completed", relocations=1, minimum=1),
        _record(1, "completed"),
        _record(2, "failed", solvable=False, reason="FAILURE: /ClearThenGrasp/EnsureClear/NotCleared: gave up: blocked"),
        _record(3, "failed", reason="FAILURE: /ClearThenGrasp/UntilClear/Cycle/PerceiveTable: target not detected: no cup on the table"),
    ]
    figures = aggregate(records)
    assert figures["episodes_run"] == 4
    assert figures["completion_rate"] == 0.5
    assert figures["solvable_scenes"] == 3
    assert figures["completion_rate_solvable"] == pytest.approx(2 / 3, abs=1e-4)
    low, high = figures["completion_ci95"]
    assert low < 0.5 < high
    assert figures["mean_relocations"] == 0.25
    assert figures["oracle_mean_minimum"] == 0.25
    assert figures["realtime_median"] == 5.0
    assert sum(figures["stages"].values()) == pytest.approx(1.0, abs=1e-3)
    assert figures["failures"] == {"gave up: blocked": 1, "target not detected: no cup on the table": 1}
    assert [e["seed"] for e in figures["episodes"]] == [0, 1, 2, 3]


def test_failures_count_together_without_the_node_path_and_the_run_s_particulars() -> None:
    seen = "FAILURE: /ClearThenGrasp/UntilClear/Cycle/PerceiveInTime/PerceiveTable: target not detected: no bottle on the table (detected: cup 0.88)"
    assert failure_kind(seen) == "target not detected: no bottle on the table"
    blocked = "FAILURE: gave up: the grasp is blocked by obstacles that cannot be picked up (FindInterfering names them)"
    assert failure_kind(blocked) == "gave up: the grasp is blocked by obstacles that cannot be picked up"
    assert failure_kind("FAILURE: could not hold the banana: 2 grasp attempts failed (see the first failure in the log)") == (
        "could not hold the banana: 2 grasp attempts failed"
    )
    assert failure_kind("SUCCESS: holding the cup after 0 relocations") == "SUCCESS: holding the cup after 0 relocations", "a wrong object held"


def test_an_episode_runs_the_tree_on_the_detector_and_ends_with_the_target_lifted_and_held() -> None:
    """Seed 0: an apple beside obstacles that leave a grasp free; the SSD finds it, the MICO2 lifts it (~10 s of sim time)."""
    record = run_episode(EpisodeTask("apf", 0, max_sim_s=60.0))
    assert record.target == "apple"
    assert record.solvable
    assert record.completed, record.reason
    assert record.reason.startswith("SUCCESS")
    assert record.relocations == record.oracle_minimum == 0
    assert record.unnecessary == record.new_interferences == record.disturbed == 0
    assert 0.0 < record.sim_s <= 60.0


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=0)
    ClearThenGraspBench().configure(parser)
    return parser.parse_args(list(argv))


def test_set_may_not_take_what_the_benchmark_sets_itself() -> None:
    with pytest.raises(UsageError, match=r"--set target=\.\.\.: the benchmark sets target itself"):
        ClearThenGraspBench().run(_args("--episodes", "1", "--set", "target=cup"))


def test_set_names_a_parameter_the_tree_does_not_have_before_any_episode_runs() -> None:
    with pytest.raises(TreeError, match="--set: tree 'clear_then_grasp' has no parameter 'nonsense'"):
        ClearThenGraspBench().run(_args("--episodes", "1", "--workers", "1", "--set", "nonsense=1"))
