"""``clutterbt bench physics-profile``: agreement of two distributions, the comparison, the JSON, --records and --resume (stand-in episodes)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import pytest
from clutterbt.bench.find_in_bin import EpisodeRecord, EpisodeTask, aggregate
from clutterbt.bench.physics_profile import BENCHMARK, PhysicsProfileBench, agree, compare
from clutterbt.executive.errors import UsageError


def _record(seed: int, success: bool, sim_s: float = 60.0, wall_s: float = 20.0) -> EpisodeRecord:
    stages = {"perception": 0.1 * wall_s, "planning": 0.1 * wall_s, "physics": 0.7 * wall_s, "executive": 0.1 * wall_s}
    outcome, reason = ("success", "SUCCESS: held") if success else ("failure", "FAILURE: /FindInBin/Outcome/GaveUp: gave up")
    return EpisodeRecord(seed, {"model": 1, "colour": "red"}, outcome, reason, 10 if not success else 2, 1, sim_s, wall_s, stages, cpu_s=wall_s / 2)


def fake(task: EpisodeTask) -> EpisodeRecord:
    """Fast wins on odd seeds, reference on seeds divisible by 3; fast runs 3x faster."""
    fast = dict(task.sim_options)["physics"] == "fast"
    success = task.seed % 2 == 1 if fast else task.seed % 3 == 0
    record = _record(task.seed, success, wall_s=10.0 if fast else 30.0)
    record.physics = "fast" if fast else "reference"
    return record


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=0)
    BENCHMARK.configure(parser)
    return parser.parse_args(list(argv))


def test_two_distributions_agree_when_each_interval_holds_the_other_rate() -> None:
    half = aggregate([_record(s, s % 2 == 0) for s in range(40)])
    most = aggregate([_record(s, s % 10 != 0) for s in range(40)])
    similar = aggregate([_record(s, s % 5 < 2) for s in range(40)])
    assert agree(half, similar)
    assert agree(similar, half)
    assert not agree(half, most)
    assert not agree(half, {"success_rate": None})


def test_the_comparison_has_the_verdict_and_the_speed_ups() -> None:
    ref = {"proposed": {**aggregate([_record(s, s % 2 == 0, wall_s=30.0) for s in range(10)])}}
    fast = {"proposed": {**aggregate([_record(s, s % 2 == 0, wall_s=10.0) for s in range(10)])}}
    (verdict,) = compare({"reference": ref, "fast": fast}, ["proposed"]).values()
    assert verdict["agree"] is True
    assert verdict["speedup_wall"] == pytest.approx(3.0)
    assert verdict["speedup_cpu"] == pytest.approx(3.0)


def test_a_run_reports_both_profiles_per_policy_and_streams_every_episode(tmp_path: Path) -> None:
    records = tmp_path / "records.jsonl"
    result = PhysicsProfileBench(fake).run(_args("--episodes", "6", "--workers", "1", "--records", str(records)))
    figures: dict[str, Any] = json.loads(json.dumps(result.figures))
    assert figures["profiles"] == ["reference", "fast"]
    assert figures["physics"]["reference"] == {}
    assert figures["physics"]["fast"]["physics_hz"] == 120.0
    for profile in ("reference", "fast"):
        assert set(figures["by_profile"][profile]) == {"proposed", "simple"}
        for policy in figures["by_profile"][profile].values():
            assert policy["episodes_run"] == 6
            assert [e["physics"] for e in policy["episodes"]] == [profile] * 6
    assert figures["by_profile"]["reference"]["proposed"]["successes"] == 2  # seeds 0, 3
    assert figures["by_profile"]["fast"]["proposed"]["successes"] == 3  # seeds 1, 3, 5
    assert figures["comparison"]["proposed"]["speedup_wall"] == pytest.approx(3.0)
    assert {"episodes_per_hour_per_core", "worker_peak_rss_mb", "cores", "retried", "lost", "executor"} <= set(figures)
    lines = [json.loads(line) for line in records.read_text(encoding="utf-8").splitlines()]
    assert len(lines) == 24
    assert {(line["physics"], line["policy"]) for line in lines} == {(p, c) for p in ("reference", "fast") for c in ("proposed", "simple")}
    assert all("stages_s" in line for line in lines)


def test_resume_takes_the_recorded_episodes_and_runs_the_rest(tmp_path: Path) -> None:
    records = tmp_path / "records.jsonl"
    PhysicsProfileBench(fake).run(_args("--episodes", "2", "--workers", "1", "--records", str(records), "--policy", "proposed"))
    ran: list[int] = []

    def counting(task: EpisodeTask) -> EpisodeRecord:
        ran.append(task.seed)
        return fake(task)

    result = PhysicsProfileBench(counting).run(
        _args("--episodes", "4", "--workers", "1", "--records", str(records), "--resume", "--policy", "proposed")
    )
    assert sorted(ran) == [2, 2, 3, 3], "seeds 0 and 1 came from the records, under both profiles"
    for profile in ("reference", "fast"):
        assert [e["seed"] for e in result.figures["by_profile"][profile]["proposed"]["episodes"]] == [0, 1, 2, 3]


def test_bad_options_are_usage_errors() -> None:
    for argv in (["--episodes", "0"], ["--profiles", "quick"], ["--sim-opt", "physics=fast"], ["--resume"], ["--max-sim-s", "-1"]):
        with pytest.raises(UsageError):
            PhysicsProfileBench(fake).run(_args(*argv))
