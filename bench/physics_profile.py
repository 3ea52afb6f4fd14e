"""``clutterbt bench physics-profile``: the same find-in-bin seeds under ``physics=reference`` and ``physics=fast``, side by side.

The validation of the sim's fast physics profile (:mod:`clutterbt.backends.sim.profiles`): both
profiles run paper A's episodes (:func:`clutterbt.bench.find_in_bin.run_episode`, Table IV's two
policies, ``proposed`` and ``simple``) on the same seeds, and the benchmark reports both outcome
distributions per policy: success with its Wilson 95 % interval, the failures by kind, mean
actions (sweeps + lifts per success) and sim time, and the speed (``realtime_median``: sim s /
wall s, median over episodes; ``realtime_cpu_median``: over the worker's CPU time).

A profile changes the contact model, and each profile generates its scenes under its own (the
backend configures the rate and iterations before it settles the pile), so seed ``s`` is a similar
scene under both, not the same one: the comparison is of distributions, not of pairs. Two policies
*agree* when each one's success interval contains the other's rate
(:func:`agree`); ``fast`` becomes an episode benchmark's default only where they agree
(docs/benchmarks.md, physics-profile).

Every (profile, policy, seed) is one task of the benchmark executor
(:mod:`clutterbt.executive.bench.executor`: local processes or a Ray cluster), so the figures do not
depend on where they ran. ``--records PATH`` appends each episode's JSON line as it finishes, so a
long run that is stopped keeps what it did.

JSON keys: docs/benchmarks.md, section "physics-profile".
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any

from clutterbt.bench.find_in_bin import (
    PHYSICS_PROFILES,
    Config,
    EpisodeRecord,
    EpisodeTask,
    _sim_options,
    aggregate,
    configs_for,
    run_episode,
)
from clutterbt.executive.bench.base import BenchResult, progress_bar
from clutterbt.executive.bench.executor import add_executor_arguments, cluster_cpus, executor_from_args, run_tasks, throughput
from clutterbt.executive.errors import UsageError
from rich.table import Table

__all__ = ["BENCHMARK", "PhysicsProfileBench", "agree", "compare"]


def agree(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    """Whether two policies' success distributions agree: each one's Wilson 95 % interval holds the other's rate."""
    ra, rb = a.get("success_rate"), b.get("success_rate")
    if ra is None or rb is None:
        return False
    (la, ha), (lb, hb) = a["success_ci95"], b["success_ci95"]
    return bool(la <= rb <= ha and lb <= ra <= hb)


def compare(by_profile: Mapping[str, Mapping[str, Mapping[str, Any]]], policies: Sequence[str]) -> dict[str, Any]:
    """Per policy: whether reference and fast agree, the speed-up of the realtime medians (wall and CPU)."""
    out: dict[str, Any] = {}
    ref, fast = by_profile.get("reference", {}), by_profile.get("fast", {})
    for name in policies:
        if name not in ref or name not in fast:
            continue
        a, b = ref[name], fast[name]
        speed = b["realtime_median"] / a["realtime_median"] if a.get("realtime_median") and b.get("realtime_median") else None
        cpu = b["realtime_cpu_median"] / a["realtime_cpu_median"] if a.get("realtime_cpu_median") and b.get("realtime_cpu_median") else None
        out[name] = {
            "agree": agree(a, b),
            "success_rate": [a["success_rate"], b["success_rate"]],
            "speedup_wall": round(speed, 3) if speed is not None else None,
            "speedup_cpu": round(cpu, 3) if cpu is not None else None,
        }
    return out


class PhysicsProfileBench:
    """The benchmark object named by the ``clutterbt.benchmarks`` entry point ``physics-profile``.

    Args:
        episode: what runs one episode (:func:`~clutterbt.bench.find_in_bin.run_episode`; the tests give a stand-in).
    """

    def __init__(self, episode: Callable[[EpisodeTask], EpisodeRecord | None] = run_episode) -> None:
        self._episode = episode

    name = "physics-profile"
    help = (
        "validation of the sim's fast physics: the same find-in-bin seeds under physics=reference and physics=fast, both distributions side by side"
    )

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--episodes", type=int, default=40, help="seeds per policy and profile (default 40)")
        parser.add_argument("--policy", choices=("both", "proposed", "simple"), default="both", help="which of Table IV's policies (default both)")
        parser.add_argument(
            "--profiles", default=",".join(PHYSICS_PROFILES), help=f"comma-separated profiles to run (default {','.join(PHYSICS_PROFILES)})"
        )
        parser.add_argument("--max-sim-s", type=float, default=None, help="sim-time budget per episode, s (default: the tree's, 1800)")
        parser.add_argument("--records", type=Path, default=None, metavar="PATH", help="append each episode's JSON line to PATH as it finishes")
        parser.add_argument(
            "--resume",
            action="store_true",
            help="with --records: take the episodes already in PATH (same profile, policy, seed) instead of running them again",
        )
        parser.add_argument(
            "--sim-opt", action="append", default=[], metavar="KEY=VALUE", help="another sim option for every episode of both profiles (repeatable)"
        )
        add_executor_arguments(parser)

    def run(self, args: argparse.Namespace) -> BenchResult:
        if args.episodes < 1:
            raise UsageError(f"--episodes {args.episodes}: expected at least 1")
        if args.max_sim_s is not None and not args.max_sim_s > 0:
            raise UsageError(f"--max-sim-s {args.max_sim_s:g}: expected a positive number of seconds")
        profiles = [p.strip() for p in str(args.profiles).split(",") if p.strip()]
        bad = [p for p in profiles if p not in PHYSICS_PROFILES]
        if bad or not profiles:
            raise UsageError(f"--profiles {args.profiles}: expected some of {', '.join(PHYSICS_PROFILES)}")
        extra = _sim_options(args.sim_opt)
        if any(k == "physics" for k, _ in extra):
            raise UsageError("--sim-opt physics: the benchmark sets it (use --profiles)")
        executor = executor_from_args(args)
        configs = [c for c in configs_for("IV") if args.policy in ("both", c.name)]
        seeds = list(range(args.seed, args.seed + args.episodes))
        # Seed-major, so a run stopped half-way has every profile and policy on its first seeds.
        tasks = [EpisodeTask(c, s, args.max_sim_s, None, (("physics", prof), *extra)) for s in seeds for prof in profiles for c in configs]
        records: dict[tuple[str, str], dict[int, EpisodeRecord]] = {(p, c.name): {} for p in profiles for c in configs}
        if args.resume:
            if args.records is None:
                raise UsageError("--resume needs --records PATH")
            for key, seed, record in _read_records(args.records):
                if key in records and seed in seeds:
                    records[key][seed] = record
            tasks = [t for t in tasks if t.seed not in records[(dict(t.sim_options)["physics"], t.config.name)]]
        lost: list[dict[str, Any]] = []
        start = time.perf_counter()
        with progress_bar(f"physics-profile: {len(profiles)} profiles x {len(configs)} policies x {len(seeds)} seeds", len(tasks)) as advance:
            for result in run_tasks(self._episode, tasks, executor):
                task = tasks[result.index]
                profile = dict(task.sim_options)["physics"]
                advance(1)
                if result.lost is not None or result.value is None:
                    lost.append({"seed": task.seed, "policy": task.config.name, "physics": profile, "reason": result.lost or "no target"})
                    continue
                record = result.value
                record.attempts, record.peak_rss_mb = result.attempts, result.peak_rss_mb
                records[(profile, task.config.name)][task.seed] = record
                if args.records is not None:
                    _append(args.records, {"physics": profile, "policy": task.config.name, **record.to_json(), "stages_s": record.stages_s})
        elapsed = time.perf_counter() - start
        cores = cluster_cpus(executor)
        by_profile = {
            p: {c.name: aggregate([records[(p, c.name)][s] for s in seeds if s in records[(p, c.name)]]) for c in configs} for p in profiles
        }
        done = [r for rs in records.values() for r in rs.values()]
        peaks = [r.peak_rss_mb for r in done if r.peak_rss_mb is not None]
        ran = sum(1 for t in tasks) - len(lost)  # this invocation's episodes (not those taken from --resume)
        rate = throughput(ran, elapsed, cores)
        comparison = compare(by_profile, [c.name for c in configs])
        figures: dict[str, Any] = {
            "seeds": seeds,
            "max_sim_s": args.max_sim_s,
            "profiles": profiles,
            "physics": {p: _profile_options(p) for p in profiles},
            "sim_options": dict(extra),
            "executor": executor.describe(),
            "cores": cores,
            "episodes_per_hour_per_core": round(rate, 2) if rate is not None else None,
            "worker_peak_rss_mb": round(max(peaks), 1) if peaks else None,
            "retried": [{"seed": r.seed, "attempts": r.attempts} for r in done if r.attempts > 1],
            "lost": lost,
            "by_profile": by_profile,
            "comparison": comparison,
            "wall_s": round(elapsed, 2),
        }
        notes = [
            f"seeds {seeds[0]}-{seeds[-1]}; {ran} episodes run in {elapsed:.0f} s on {cores} core(s)"
            + (f", {len(done) - ran} taken from {args.records}" if args.resume else "")
            + (f"; {rate:.1f} episodes/h/core" if rate is not None else ""),
            "success: the suction holds a block of the target's model and colour at the end (sim oracle); actions = sweeps + lifts per success; "
            "RT: sim s / wall s, median over episodes (RT cpu: over the worker's CPU time). Each profile generates its scenes under its own "
            "contact model: seed s is a similar scene, not the same one.",
        ]
        for name, verdict in comparison.items():
            notes.append(
                f"{name}: reference and fast {'AGREE' if verdict['agree'] else 'DISAGREE'} (success {verdict['success_rate'][0]} vs "
                f"{verdict['success_rate'][1]}); speed-up {verdict['speedup_wall']}x wall, {verdict['speedup_cpu']}x CPU"
            )
        for p in profiles:
            for c in configs:
                failures = by_profile[p][c.name].get("failures") or {}
                if failures:
                    notes.append(f"failures {p} {c.name}: " + ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in failures.items()))
        if lost:
            notes.append(f"LOST episodes (worker died twice, or no target): {lost}")
        return BenchResult(figures, _table(by_profile, configs, profiles), notes)


def _profile_options(profile: str) -> dict[str, Any]:
    """The sim options a profile expands to (empty for ``reference``: the backend's defaults)."""
    from clutterbt.backends.sim.profiles import PROFILES  # noqa: PLC0415 - the sim's own table

    return dict(PROFILES[profile])


def _read_records(path: Path) -> list[tuple[tuple[str, str], int, EpisodeRecord]]:
    """The episodes of a ``--records`` file: ((profile, policy), seed, record); a missing file has none."""
    if not path.is_file():
        return []
    out: list[tuple[tuple[str, str], int, EpisodeRecord]] = []
    known = {f.name for f in fields(EpisodeRecord)}
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.strip():
            continue
        data = json.loads(line)
        record = EpisodeRecord(**{k: v for k, v in data.items() if k in known})
        out.append(((str(data["physics"]), str(data["policy"])), record.seed, record))
    return out


def _append(path: Path, line: Mapping[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a", encoding="utf-8") as out:
        out.write(json.dumps(line) + "\n")


def _fmt(value: float | None, digits: int = 2, unit: str = "") -> str:
    return "-" if value is None else f"{value:.{digits}f}{unit}"


def _table(by_profile: Mapping[str, Mapping[str, Mapping[str, Any]]], configs: Sequence[Config], profiles: Sequence[str]) -> Table:
    table = Table(title="physics-profile: find-in-bin under each physics profile, same seeds")
    for column in ("policy", "physics", "n", "success [95% CI]", "actions", "sim s", "RT", "RT cpu"):
        table.add_column(column, justify="right")
    for c in configs:
        for p in profiles:
            f = by_profile[p][c.name]
            low, high = f["success_ci95"]
            table.add_row(
                c.name,
                p,
                str(f["episodes_run"]),
                f"{_fmt(f['success_rate'])} [{low:.2f}, {high:.2f}]",
                _fmt(f["mean_actions"], 1),
                _fmt(f["mean_sim_time_s"], 1),
                _fmt(f["realtime_median"], 2, "x"),
                _fmt(f["realtime_cpu_median"], 2, "x"),
            )
    return table


BENCHMARK = PhysicsProfileBench()
"""The object the ``clutterbt.benchmarks`` entry point ``physics-profile`` names."""
