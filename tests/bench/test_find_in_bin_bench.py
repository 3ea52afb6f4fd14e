"""``clutterbt bench find-in-bin``: the pure parts (interval, aggregation, tables, targets, stage split, scheduling) and one short sim run.

The benchmark object is run in-process (its entry point is registered in pyproject by the lead).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest
from clutterbt.bench import find_in_bin as fib
from clutterbt.bench.find_in_bin import (
    BENCHMARK,
    FAILURE_KINDS,
    STAGES,
    EpisodeRecord,
    EpisodeTask,
    aggregate,
    choose_target,
    collect,
    configs_for,
    failure_kind,
    stage_of,
    stage_split,
    wilson_interval,
)
from clutterbt.executive.errors import UsageError


def _record(seed: int, outcome: str, sweeps: int, lifts: int, sim_s: float, wall_s: float) -> EpisodeRecord:
    stages = {"perception": wall_s * 0.5, "planning": wall_s * 0.25, "physics": wall_s * 0.25, "executive": 0.0}
    return EpisodeRecord(seed, {"model": 4, "colour": "yellow"}, outcome, "SUCCESS: done", sweeps, lifts, sim_s, wall_s, stages, coasted_s=sim_s / 4)


# -- Wilson interval -------------------------------------------------------------------------


def test_wilson_interval_matches_known_values() -> None:
    low, high = wilson_interval(7, 10)
    assert low == pytest.approx(0.3968, abs=1e-4)
    assert high == pytest.approx(0.8922, abs=1e-4)


def test_wilson_interval_edges_stay_in_unit_range() -> None:
    assert wilson_interval(0, 0) == (0.0, 1.0)
    low, high = wilson_interval(0, 10)
    assert low == 0.0
    assert 0.0 < high < 0.35
    low, high = wilson_interval(10, 10)
    assert high == pytest.approx(1.0)
    assert 0.65 < low < 1.0


# -- aggregation -----------------------------------------------------------------------------


def test_aggregate_means_over_successes_and_shares_over_wall() -> None:
    records = [
        _record(0, "success", 2, 1, 40.0, 20.0),
        _record(1, "success", 4, 1, 60.0, 30.0),
        _record(2, "failure", 10, 3, 200.0, 100.0),
    ]
    figures = aggregate(records)
    assert figures["episodes_run"] == 3
    assert figures["successes"] == 2
    assert figures["success_rate"] == pytest.approx(2 / 3, abs=1e-4)
    assert figures["success_ci95"] == [round(v, 4) for v in wilson_interval(2, 3)]
    assert figures["success_within_10_sweeps"] == pytest.approx(2 / 3, abs=1e-4)
    assert figures["mean_sweeps"] == 3.0  # (2 + 4) / 2: failures are excluded, as in the paper
    assert figures["mean_actions"] == 4.0
    assert figures["mean_sim_time_s"] == 50.0
    assert figures["all_episodes"] == {"mean_sweeps": pytest.approx(16 / 3, abs=1e-3), "mean_actions": 7.0, "mean_sim_time_s": 100.0}
    assert figures["wall_s_per_episode"] == 50.0
    assert figures["realtime_factor"] == 2.0
    assert figures["stages"] == {"perception": 0.5, "planning": 0.25, "physics": 0.25, "executive": 0.0}
    assert figures["coasted_share"] == 0.25
    assert [e["seed"] for e in figures["episodes"]] == [0, 1, 2]
    assert figures["realtime_median"] == figures["realtime_factor"] == 2.0
    assert set(figures["episodes"][0]) == {
        "seed",
        "target",
        "outcome",
        "reason",
        "sweeps",
        "lifts",
        "sim_s",
        "wall_s",
        "held",
        "coasted_s",
        "physics",
        "attempts",
        "peak_rss_mb",
        "cpu_s",
        "diagnosis",
        "actions",
        "views",
    }


def test_aggregate_of_no_success_has_no_means() -> None:
    figures = aggregate([_record(0, "failure", 1, 0, 8.0, 4.0)])
    assert figures["success_rate"] == 0.0
    assert figures["mean_sweeps"] is None
    assert figures["mean_sim_time_s"] is None
    assert figures["all_episodes"]["mean_sim_time_s"] == 8.0


# -- configurations and targets --------------------------------------------------------------


def test_table_configurations() -> None:
    two = configs_for("II", threshold=0.9)
    assert [(c.name, c.criterion, c.hidden_target, c.paper) for c in two] == [
        ("criterion1", 1, True, "II/criterion1"),
        ("criterion2", 2, True, "II/criterion2"),
    ]
    three = configs_for("III")
    assert [(c.name, c.threshold, c.criterion, c.policy) for c in three] == [
        ("threshold0.9", 0.9, 2, "proposed"),
        ("threshold0.5", 0.5, 2, "proposed"),
        ("threshold0.3", 0.3, 2, "proposed"),
    ]
    four = configs_for("IV")
    assert [(c.name, c.policy, c.paper) for c in four] == [("proposed", "proposed", "IV/proposed"), ("simple", "simple", "IV/simple")]
    assert all(c.paper in fib.PAPER for c in two + three + four)
    with pytest.raises(UsageError):
        configs_for("V")


def test_single_configuration_picks_the_matching_paper_row() -> None:
    assert configs_for(None)[0].paper == "IV/proposed"
    assert configs_for(None, policy="simple")[0].paper == "IV/simple"
    assert configs_for(None, hidden_target=True, criterion=1)[0].paper == "II/criterion1"
    assert configs_for(None, threshold=0.5)[0].paper == "III/0.5"
    assert configs_for(None, threshold=0.7)[0].paper is None


def test_the_projects_method_is_chosen_per_configuration_and_keeps_the_papers_row_beside_it() -> None:
    (paper,) = configs_for(None)
    (project,) = configs_for(None, method="project")
    assert (paper.name, paper.method, paper.lift_threshold) == ("proposed", "paper", 0.9)
    assert (project.name, project.method, project.paper) == ("project", "project", "IV/proposed")
    assert project.lift_threshold == fib.LOOK_THRESHOLD < project.threshold
    four = configs_for("IV", method="project")
    assert [(c.name, c.method) for c in four] == [("proposed-project", "project"), ("simple", "paper")], "the baseline has no methods"


def test_choose_target_is_seeded_and_respects_hidden() -> None:
    blocks = [(10, 1, "red"), (11, 4, "yellow"), (12, 5, "blue")]
    assert choose_target(blocks, 3) == choose_target(blocks, 3)
    assert choose_target(blocks, 3, {10: 0.5, 11: 0.0, 12: 1.0}) == (11, 4, "yellow")
    assert choose_target(blocks, 3, {10: 0.5, 11: 0.2, 12: 1.0}) is None
    assert choose_target([], 0) is None


# -- stage split -----------------------------------------------------------------------------


def test_node_types_map_to_stages() -> None:
    assert [stage_of(t) for t in ("Perceive", "VerifyHeld", "PerceiveTable")] == ["perception"] * 3
    assert {
        stage_of(t)
        for t in ("PlanSuction", "PlanSweep", "PlanPlaceAside", "PlanHome", "SelectLiftable", "FindInterfering", "PlanGrasp", "PlanRelocation")
    } == {"planning"}
    assert {stage_of(t) for t in ("ExecuteTrajectory", "TargetFound", "sequence", "mock of Perceive")} == {"executive"}


def test_the_stage_split_is_read_from_the_run_timing() -> None:
    """The figures as summary.json's ``timing`` holds them: own seconds per node type, the clock's advance."""
    timing = {
        "by_type": {"Perceive": 0.5, "VerifyHeld": 0.25, "PlanSuction": 0.2, "SelectLiftable": 0.05, "ExecuteTrajectory": 0.1, "sequence": 0.01},
        "advance_s": 5.0,
    }
    stages = stage_split(timing, 7.0)
    assert stages == pytest.approx({"perception": 0.75, "planning": 0.25, "physics": 5.0, "executive": 1.0})
    assert sum(stages.values()) == pytest.approx(7.0)
    assert stage_split({}, 2.0) == {"perception": 0.0, "planning": 0.0, "physics": 0.0, "executive": 2.0}, "a run without timing is all executive"
    assert stage_split(timing, 1.0)["executive"] == 0.0, "never negative"


# -- scheduling ------------------------------------------------------------------------------


def test_collect_skips_seeds_without_a_target_and_keeps_seed_order() -> None:
    def fake(task: EpisodeTask) -> EpisodeRecord | None:
        if task.seed % 2 == 1:  # odd seeds: no hidden block
            return None
        return _record(task.seed, "success", task.config.criterion, 1, 10.0, 1.0)

    configs = configs_for("II")
    seen: list[tuple[int, str]] = []
    collected = collect(configs, 4, 3, 1, episode=fake, on_record=lambda r, c: seen.append((r.seed, c.name)))
    records = collected.records
    assert collected.used == [4, 6, 8]
    assert collected.skipped == [5, 7]
    assert [r.seed for r in records["criterion1"]] == [4, 6, 8]
    assert [r.sweeps for r in records["criterion2"]] == [2, 2, 2]
    assert sorted(seen) == sorted((s, c.name) for s in (4, 6, 8) for c in configs), "every record streamed as it came"
    assert collected.cores == 1
    figures = collected.throughput()
    assert figures["retried"] == []
    assert figures["lost"] == []
    assert figures["episodes_per_hour_per_core"] > 0
    assert all(r.peak_rss_mb is not None for r in records["criterion1"]), "the executor measured each worker's peak memory"


def test_bad_options_are_usage_errors() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=0)
    BENCHMARK.configure(parser)
    for argv in (
        ["--threshold", "1.5"],
        ["--episodes", "0"],
        ["--max-sim-s", "0"],
        ["--workers", "0"],
        ["--sim-opt", "physics=fast"],
        ["--policy", "simple", "--method", "project"],
    ):
        with pytest.raises(UsageError):
            BENCHMARK.run(parser.parse_args(argv))


# -- one short run in the sim ----------------------------------------------------------------


def test_smoke_run_records_the_episode(tmp_path: Path) -> None:
    """One episode of 2 s of sim time, in-process: it times out, and the record says so (about 5-10 s)."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=0)
    BENCHMARK.configure(parser)
    args = parser.parse_args(["--episodes", "1", "--workers", "1", "--max-sim-s", "2", "--keep-runs", str(tmp_path)])
    result = BENCHMARK.run(args)
    figures = json.loads(json.dumps(result.figures))  # JSON-able
    assert {"table", "episodes_wanted", "seeds_used", "policies", "paper", "goals", "wall_s"} <= set(figures)
    policy = figures["policies"]["proposed"]
    for key in (
        "success_rate",
        "success_ci95",
        "mean_sweeps",
        "mean_actions",
        "mean_sim_time_s",
        "wall_s_per_episode",
        "realtime_factor",
        "realtime_median",
        "realtime_cpu_median",
        "worker_peak_rss_mb",
        "coasted_share",
        "stages",
    ):
        assert key in policy
    assert figures["physics"] == "reference"
    assert figures["executor"] == {"kind": "local", "workers": 1, "ray_address": None, "retries": 1}
    assert figures["episodes_per_hour_per_core"] > 0
    assert figures["worker_peak_rss_mb"] > 100
    assert set(policy["stages"]) == set(STAGES)
    assert sum(policy["stages"].values()) == pytest.approx(1.0, abs=1e-3)
    (episode,) = policy["episodes"]
    assert episode["seed"] == 0
    assert episode["outcome"] == "failure"
    assert episode["reason"].startswith("TIMEOUT")
    assert episode["sim_s"] == pytest.approx(2.0, abs=0.1)
    assert episode["physics"] == "reference"
    assert episode["attempts"] == 1
    assert episode["cpu_s"] > 0
    assert set(episode["target"]) == {"model", "colour"}
    assert (tmp_path / "proposed-seed0" / "report.html").is_file()
    summary = json.loads((tmp_path / "proposed-seed0" / "summary.json").read_text(encoding="utf-8"))
    split = stage_split(summary["timing"], summary["wall_time_s"])
    assert split["physics"] == summary["timing"]["advance_s"] > 0, "2 s of sim time is physics"
    assert split["perception"] > 0, "the first Perceive ran"


def test_sim_options_are_checked_by_the_sim_backend() -> None:
    from clutterbt.bench.find_in_bin import _sim_options
    from clutterbt.executive.errors import UsageError

    assert _sim_options([]) == ()
    assert _sim_options(["freeze_far=true", " early_sleep = no "]) == (("freeze_far", "true"), ("early_sleep", "no"))
    with pytest.raises(UsageError, match="expected KEY=VALUE"):
        _sim_options(["freeze_far"])
    with pytest.raises(UsageError, match="the benchmark sets it"):
        _sim_options(["seed=3"])
    with pytest.raises(UsageError, match="unknown option warp"):
        _sim_options(["warp=9"])


def test_failures_are_told_apart_by_how_the_tree_ended() -> None:
    def failed(reason: str, sweeps: int = 0, lifts: int = 1) -> EpisodeRecord:
        return EpisodeRecord(0, {"model": 4, "colour": "yellow"}, "failure", reason, sweeps, lifts, 10.0, 1.0)

    assert failure_kind(_record(0, "success", 1, 1, 10.0, 1.0)) is None
    assert failure_kind(failed("SUCCESS: /FindInBin/Outcome/Held: True")) == "wrong_block"
    assert failure_kind(failed("FAILURE: /FindInBin/Outcome/GaveUp: gave up: ...", sweeps=10)) == "sweeps_used_up"
    assert failure_kind(failed("FAILURE: /FindInBin/Outcome/GaveUp: gave up: max_lifts lifts made", lifts=20)) == "lifts_used_up"
    assert failure_kind(failed("FAILURE: /FindInBin/Outcome/GaveUp: gave up: ...", sweeps=3)) == "gave_up"
    assert failure_kind(failed("TIMEOUT: 1800 s")) == "timeout"
    assert failure_kind(failed("ERROR: boom")) == "other"
    assert set(FAILURE_KINDS) == {"wrong_block", "sweeps_used_up", "lifts_used_up", "gave_up", "timeout", "other"}
    figures = aggregate([failed("TIMEOUT: x"), failed("TIMEOUT: y"), failed("SUCCESS: z")])
    assert figures["failures"] == {"timeout": 2, "wrong_block": 1}


def test_the_physics_profiles_are_the_sims() -> None:
    from clutterbt.backends.sim.profiles import PROFILES

    assert tuple(PROFILES) == fib.PHYSICS_PROFILES
    assert fib.physics_options("fast", (("freeze_far", "false"),)) == (("physics", "fast"), ("freeze_far", "false"))
    with pytest.raises(UsageError, match="use --physics"):
        fib.physics_options("fast", (("physics", "reference"),))
