"""``clutterbt bench find-in-bin``: paper A's Tables II-IV (Sec. IV-C) in the sim, whole search-and-lift episodes.

**Uses the sim oracle.** This is a benchmark, not a skill: it imports
:mod:`clutterbt.backends.sim.oracle` (inside :func:`run_episode`, when it runs) to CHOOSE the
target (a seeded random block of the scene; with ``--hidden-target`` only among blocks the head
camera sees nothing of at the start) and to SCORE the end (the body the suction holds is a block of
the target's model and colour). The tree itself never sees the oracle: it gets the target only as
``{model, colour}``, like a user's request.

An episode: the bin scene of a seed (``create({"world": "bin", "seed": s})``), the target chosen,
then the tree ``find_in_bin`` (policy ``proposed``) or ``find_in_bin_simple`` (policy ``simple``)
run on that backend by the executive's :class:`~clutterbt.executive.running.runner.Runner` until it ends
or ``--max-sim-s`` of sim time pass. Each episode is one task of the benchmark executor
(:mod:`clutterbt.executive.bench.executor`): a spawned local worker process per episode (one
pybullet client and one EGL renderer per process), or a Ray task on a cluster (``--executor ray``);
with ``--workers 1`` episodes run in this process (the tests do that). ``--physics`` picks the
sim's physics profile (:mod:`clutterbt.backends.sim.profiles`).

Per episode the worker splits the wall time of the run by stage, from the per-node timing the
runner records in every run (``RunResult.timing``, the same figures as ``summary.json``'s
``timing``: each node's own wall time in its ticks, and the clock's ``advance``;
:mod:`clutterbt.executive.running.timing`), mapped by node type (:func:`stage_of`, :func:`stage_split`):

- ``perception``: the nodes of type ``Perceive`` and ``VerifyHeld`` (capture, render and noise
  model, ``estimate_scene``; VerifyHeld's captures, ``identify_held``, ``verify_held`` and its
  presentation planning);
- ``planning``: the nodes whose type starts with ``Plan`` (PlanSuction, PlanSweep, PlanPlaceAside,
  PlanHome) and ``SelectLiftable``, including each one's first-use planning scene;
- ``physics``: the backend's ``advance`` between ticks (``SimBackend.advance``: physics steps, in
  which trajectories execute);
- ``executive``: the rest of the run's wall time (every other node, ticking, blackboard, run log,
  set-up, and with ``--keep-runs`` the run folder and its report).

Before this split was read from the run's timing, the benchmark patched those functions' class
attributes while a run ran, and VerifyHeld was split: its presentation planning counted as
planning, its captures and identification as perception. It now counts to perception whole (in
the demo episode its presentation planning was 31 ms of its 364 ms), and a node's initialise and
terminate count with its update.

Every episode is also watched through the oracle (:mod:`clutterbt.bench.episode_observer`: the
target's visible pixels and the blocks visible at each perception, what each sweep changed, which
block each lift aimed at and held), and a failed one gets a diagnosis
(:func:`clutterbt.bench.diagnosis.diagnose`: exposure, identification, budget, manipulation,
verification), printed as a table and kept in the JSON. Observation only: it changes nothing the
robot does.

``--method project`` runs the proposed policy with the project's method (the tree's ``method``
parameter: below the threshold, lift the likeliest candidate to look at it); ``paper``, the
default, is the paper's.

JSON keys: docs/benchmarks.md, section "find-in-bin".
"""

from __future__ import annotations

import argparse
import math
import random
import time
from collections import Counter
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Literal, TypeAlias

from clutterbt.executive.bench.base import BenchResult, median, progress_bar
from clutterbt.executive.bench.executor import (
    ExecutorConfig,
    TaskResult,
    add_executor_arguments,
    cluster_cpus,
    executor_from_args,
    run_tasks,
    throughput,
)
from clutterbt.executive.errors import UsageError
from rich.table import Table

from .diagnosis import Diagnosis, diagnose, taxonomy

__all__ = [
    "BENCHMARK",
    "GOALS",
    "LOOK_THRESHOLD",
    "METHODS",
    "PAPER",
    "PHYSICS_PROFILES",
    "STAGES",
    "Collected",
    "Config",
    "EpisodeRecord",
    "EpisodeTask",
    "FindInBinBench",
    "PaperRow",
    "aggregate",
    "choose_target",
    "configs_for",
    "diagnosis_notes",
    "diagnosis_table",
    "run_episode",
    "stage_of",
    "stage_split",
    "wilson_interval",
]

Policy: TypeAlias = Literal["proposed", "simple"]
Method: TypeAlias = Literal["paper", "project"]
METHODS: tuple[Method, ...] = ("paper", "project")
"""The proposed policy's methods (``--method``): the paper's, and the project's past it (docs/benchmarks.md)."""
LOOK_THRESHOLD = 0.1
"""With the project's method, the least P(target) of the likeliest candidate to lift it when none reaches the threshold (the tree's ``look_threshold``)."""
Stage: TypeAlias = Literal["perception", "planning", "physics", "executive"]

STAGES: tuple[Stage, ...] = ("perception", "planning", "physics", "executive")
"""The wall-time stages of an episode, in table order."""
TREES: dict[str, str] = {"proposed": "find_in_bin", "simple": "find_in_bin_simple"}
"""The shipped tree each policy runs."""
TABLES: tuple[str, ...] = ("II", "III", "IV")
THRESHOLDS_III: tuple[float, ...] = (0.9, 0.5, 0.3)
SEED_BUDGET_PER_EPISODE = 50
"""With ``--hidden-target``, seeds tried per episode wanted before giving up (most scenes hide some block)."""

GOAL_SUCCESS = 0.95
GOAL_ACTIONS = 3.5
GOAL_REALTIME = 10.0
GOALS: dict[str, str] = {
    "proposed": f"success >= {GOAL_SUCCESS:g} with <= {GOAL_ACTIONS:g} actions (sweeps + lifts)",
    "criterion2": f"success within 10 sweeps >= {GOAL_SUCCESS:g}",
    "realtime": f"episode >= {GOAL_REALTIME:g}x faster than sim time with --physics fast (realtime_median)",
}
"""The project's goals, printed beside the figures (not enforced)."""


@dataclass(frozen=True)
class PaperRow:
    """One row of paper A's Tables II-IV: mean sweeps or actions, mean time (s), success rate."""

    table: str
    label: str
    success: float
    time_s: float
    sweeps: float | None = None
    actions: float | None = None


PAPER: dict[str, PaperRow] = {
    "II/criterion1": PaperRow("II", "Criterion 1", 0.71, 71.28, sweeps=3.6),
    "II/criterion2": PaperRow("II", "Criterion 2", 0.76, 45.51, sweeps=3.7),
    "III/0.9": PaperRow("III", "0.9", 0.71, 66.08),
    "III/0.5": PaperRow("III", "0.5", 0.58, 59.68),
    "III/0.3": PaperRow("III", "0.3", 0.35, 43.12),
    "IV/proposed": PaperRow("IV", "Proposed", 0.67, 70.13, actions=4.2),
    "IV/simple": PaperRow("IV", "Simple", 0.59, 185.10, actions=11.8),
}
"""Paper A's figures (ten rounds each), by table and row."""


# -- configurations (pure) -------------------------------------------------------------------


@dataclass(frozen=True)
class Config:
    """One policy of a run: a tree and its parameters.

    Attributes:
        name: the key under ``policies`` in the JSON.
        policy: ``proposed`` (find_in_bin) or ``simple`` (find_in_bin_simple).
        criterion: sweep criterion, 1 or 2 (proposed only).
        threshold: least P(target) to lift the target candidate.
        hidden_target: choose the target among blocks invisible to the head camera at the start.
        paper: the key of the paper row shown beside it (:data:`PAPER`), or None.
        method: ``paper`` (sweep whenever no candidate reaches the threshold, as the paper) or
            ``project`` (then lift the likeliest candidate at P(target) >= :data:`LOOK_THRESHOLD`
            to look at it, and keep it only when verification gives it P >= 0.8, the tree's
            ``look_verify_threshold``; the tree's ``method`` parameter). Proposed policy only.
    """

    name: str
    policy: Policy
    criterion: int = 2
    threshold: float = 0.9
    hidden_target: bool = False
    paper: str | None = None
    method: Method = "paper"

    @property
    def lift_threshold(self) -> float:
        """The least P(target) at which the tree lifts a candidate: ``threshold``, or with the project's method :data:`LOOK_THRESHOLD`."""
        return LOOK_THRESHOLD if self.method == "project" else self.threshold


def configs_for(
    table: str | None,
    policy: Policy = "proposed",
    criterion: int = 2,
    threshold: float = 0.9,
    hidden_target: bool = False,
    method: Method = "paper",
) -> list[Config]:
    """The policies of one run: a paper table's comparison, or (``table`` None) the one configuration given.

    II: criterion 1 vs 2, hidden targets, proposed policy at ``threshold``. III: thresholds 0.9, 0.5,
    0.3, proposed at ``criterion``. IV: proposed vs simple at ``criterion`` and ``threshold``. II
    always hides the target (the paper's setting); III and IV hide it when ``hidden_target``.
    With ``method`` project every proposed configuration uses the project's method and its name
    ends in ``-project`` (the single proposed configuration is named ``project``).
    """
    configs = _paper_configs_for(table, policy, criterion, threshold, hidden_target)
    if method == "paper":
        return configs
    return [replace(c, name="project" if table is None else f"{c.name}-project", method="project") if c.policy == "proposed" else c for c in configs]


def _paper_configs_for(table: str | None, policy: Policy, criterion: int, threshold: float, hidden_target: bool) -> list[Config]:
    """The configurations of :func:`configs_for` with the paper's method."""
    if table == "II":
        return [Config(f"criterion{c}", "proposed", c, threshold, True, f"II/criterion{c}") for c in (1, 2)]
    if table == "III":
        return [Config(f"threshold{t:g}", "proposed", criterion, t, hidden_target, f"III/{t:g}") for t in THRESHOLDS_III]
    if table == "IV":
        return [Config(p, p, criterion, threshold, hidden_target, f"IV/{p}") for p in ("proposed", "simple")]
    if table is not None:
        raise UsageError(f"unknown table '{table}': use {', '.join(TABLES)}")
    paper: str | None = f"IV/{policy}"
    if hidden_target and policy == "proposed":
        paper = f"II/criterion{criterion}"
    elif policy == "proposed" and (criterion != 2 or threshold != 0.9):
        paper = f"III/{threshold:g}" if criterion == 2 and f"III/{threshold:g}" in PAPER else None
    return [Config(policy, policy, criterion, threshold, hidden_target, paper)]


def choose_target(blocks: Sequence[tuple[int, int, str]], seed: int, fractions: Mapping[int, float] | None = None) -> tuple[int, int, str] | None:
    """A seeded random block of ``blocks`` (body id, model id, colour); None when there is none to choose.

    With ``fractions`` (body -> visible fraction in the head camera) only blocks with fraction 0 are
    candidates (a hidden target). The same seed and blocks give the same choice in every process.
    """
    candidates = [b for b in blocks if fractions is None or fractions.get(b[0], 1.0) <= 0.0]
    if not candidates:
        return None
    return random.Random(seed).choice(candidates)


# -- aggregation (pure) ----------------------------------------------------------------------


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval (low, high) of a success rate (``z`` 1.96: 95 %); (0, 1) for n = 0."""
    if n <= 0:
        return (0.0, 1.0)
    rate = successes / n
    denominator = 1.0 + z * z / n
    centre = (rate + z * z / (2 * n)) / denominator
    half = z * math.sqrt(rate * (1.0 - rate) / n + z * z / (4 * n * n)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass
class EpisodeRecord:
    """What one episode did (JSON: ``policies.<name>.episodes``; ``stages_s`` only feeds ``stages``).

    Attributes:
        seed: the scene's seed.
        target: ``{"model": id, "colour": name}``.
        outcome: ``success`` (the suction holds a block of the target's model and colour at the end) or ``failure``.
        reason: how the run ended (the runner's outcome and reason, e.g. ``SUCCESS: ...``, ``TIMEOUT: ...``).
        sweeps: sweeps the tree counted (its ``/sweeps`` counter; 0 for the simple policy).
        lifts: lift attempts the tree counted (``/lifts``).
        sim_s: sim time of the run, s.
        wall_s: wall time of the run, s (scene building and scoring not included).
        stages_s: wall seconds per stage (:data:`STAGES`), summing to ``wall_s``.
        held: what the suction holds at the end, by the oracle: ``{"model": id, "colour": name}``
            for a block, None for nothing (tells a wrong verification from a search that gave up).
        coasted_s: sim time the robot moved through free space without physics steps, s
            (:mod:`clutterbt.backends.sim.coast`).
        physics: the sim's physics profile (``reference`` or ``fast``, :mod:`clutterbt.backends.sim.profiles`).
        attempts: how many times the episode ran (2: its worker died once and it ran again).
        peak_rss_mb: the peak resident memory of the worker process that ran it, MiB (set by the scheduler).
        cpu_s: the CPU time the worker process spent in the run, s (all its threads; on a shared
            machine the wall time also holds the time other processes had the cores).
        diagnosis: why a failed episode failed, by the oracle (:func:`~clutterbt.bench.diagnosis.diagnose`:
            ``{"kind", "detail", "text"}``); None for a success.
        actions: every sweep and lift attempt in order, by the oracle (``SweepRecord.to_json``,
            ``LiftRecord.to_json`` of :mod:`clutterbt.bench.diagnosis`).
        views: every perception, by the oracle (``View.to_json``).
    """

    seed: int
    target: dict[str, Any]
    outcome: str
    reason: str
    sweeps: int
    lifts: int
    sim_s: float
    wall_s: float
    stages_s: dict[str, float] = field(default_factory=dict)
    held: dict[str, Any] | None = None
    coasted_s: float = 0.0
    physics: str = "reference"
    attempts: int = 1
    peak_rss_mb: float | None = None
    cpu_s: float = 0.0
    diagnosis: dict[str, Any] | None = None
    actions: list[dict[str, Any]] = field(default_factory=list)
    views: list[dict[str, Any]] = field(default_factory=list)

    @property
    def success(self) -> bool:
        """Whether the right block was held at the end."""
        return self.outcome == "success"

    def to_json(self) -> dict[str, Any]:
        """The record as the JSON lists it (no stage split)."""
        out = asdict(self)
        del out["stages_s"]
        out["sim_s"], out["wall_s"], out["coasted_s"] = round(self.sim_s, 3), round(self.wall_s, 3), round(self.coasted_s, 3)
        out["peak_rss_mb"] = round(self.peak_rss_mb, 1) if self.peak_rss_mb is not None else None
        out["cpu_s"] = round(self.cpu_s, 3)
        return out


FAILURE_KINDS: dict[str, str] = {
    "wrong_block": "the tree ended SUCCESS holding another block (verification accepted it)",
    "sweeps_used_up": "gave up after max_sweeps sweeps (no candidate reached the threshold)",
    "lifts_used_up": "gave up after max_lifts lift attempts",
    "gave_up": "gave up otherwise (nothing left to lift or sweep)",
    "timeout": "the run's sim-time budget ran out",
    "other": "any other ending (an error, an interrupt)",
}
"""Why a failed episode failed, by key (JSON ``policies.<name>.failures``)."""

MAX_SWEEPS, MAX_LIFTS = 10, 20
"""The trees' default limits (``max_sweeps``, ``max_lifts``), which the benchmark does not change."""


def failure_kind(record: EpisodeRecord) -> str | None:
    """The :data:`FAILURE_KINDS` key of a failed episode; None for a success."""
    if record.success:
        return None
    if record.reason.startswith("SUCCESS"):
        return "wrong_block"
    if record.reason.startswith("TIMEOUT"):
        return "timeout"
    if "gave up" in record.reason:
        if record.sweeps >= MAX_SWEEPS:
            return "sweeps_used_up"
        if record.lifts >= MAX_LIFTS:
            return "lifts_used_up"
        return "gave_up"
    return "other"


def _mean(values: Sequence[float]) -> float | None:
    return round(sum(values) / len(values), 3) if values else None


def aggregate(records: Sequence[EpisodeRecord]) -> dict[str, Any]:
    """A policy's figures from its episodes (JSON ``policies.<name>``).

    ``mean_sweeps``, ``mean_actions`` and ``mean_sim_time_s`` are over the successful episodes (as
    the paper's averages exclude failed rounds); ``all_episodes`` has the same means over every
    episode. ``diagnosis`` is the failure taxonomy of the episodes (:func:`~clutterbt.bench.diagnosis.taxonomy`).
    ``stages`` is each stage's share of the summed wall time. ``realtime_median`` is the
    median of sim time / wall time per episode (``realtime_factor``: the same, its older name),
    ``realtime_cpu_median`` the same over the worker's CPU time (what a core of its own would give);
    ``worker_peak_rss_mb`` the largest peak memory of a worker; ``coasted_share`` the share of the summed sim time
    the robot coasted (free-space motion without physics steps); ``failures`` counts the failed
    episodes by :func:`failure_kind`.
    """
    n = len(records)
    wins = [r for r in records if r.success]
    low, high = wilson_interval(len(wins), n)
    total_sim = sum(r.sim_s for r in records)
    # over the records that carry a split (a record read back from a file written before it was kept may not)
    staged = [r for r in records if r.stages_s]
    staged_wall = sum(r.wall_s for r in staged)
    stages = {s: round(sum(r.stages_s.get(s, 0.0) for r in staged) / staged_wall, 4) if staged_wall > 0 else None for s in STAGES}
    factors = [r.sim_s / r.wall_s for r in records if r.wall_s > 0]
    peaks = [r.peak_rss_mb for r in records if r.peak_rss_mb is not None]
    realtime = round(median(factors), 4) if factors else None
    cpu_factors = [r.sim_s / r.cpu_s for r in records if r.cpu_s > 0]
    return {
        "episodes_run": n,
        "successes": len(wins),
        "success_rate": round(len(wins) / n, 4) if n else None,
        "success_ci95": [round(low, 4), round(high, 4)],
        "success_within_10_sweeps": round(sum(r.sweeps <= 10 for r in wins) / n, 4) if n else None,
        "mean_sweeps": _mean([r.sweeps for r in wins]),
        "mean_actions": _mean([r.sweeps + r.lifts for r in wins]),
        "mean_sim_time_s": _mean([r.sim_s for r in wins]),
        "all_episodes": {
            "mean_sweeps": _mean([r.sweeps for r in records]),
            "mean_actions": _mean([r.sweeps + r.lifts for r in records]),
            "mean_sim_time_s": _mean([r.sim_s for r in records]),
        },
        "wall_s_per_episode": _mean([r.wall_s for r in records]),
        "realtime_median": realtime,
        "realtime_factor": realtime,
        "realtime_cpu_median": round(median(cpu_factors), 4) if cpu_factors else None,
        "worker_peak_rss_mb": round(max(peaks), 1) if peaks else None,
        "retried": [r.seed for r in records if r.attempts > 1],
        "coasted_share": round(sum(r.coasted_s for r in records) / total_sim, 4) if total_sim > 0 else None,
        "failures": dict(Counter(kind for r in records if (kind := failure_kind(r)) is not None).most_common()),
        "diagnosis": taxonomy([r.to_json() for r in records]),
        "stages": stages,
        "episodes": [r.to_json() for r in records],
    }


def goal_notes(configs: Sequence[Config], policies: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """One line per goal that applies to a policy of the run: the goal, our figure, met or not."""
    notes: list[str] = []
    for config in configs:
        figures = policies[config.name]
        rate, actions, factor = figures["success_rate"], figures["mean_actions"], figures["realtime_median"]
        if config.policy == "proposed":
            met = rate is not None and actions is not None and rate >= GOAL_SUCCESS and actions <= GOAL_ACTIONS
            notes.append(f"goal {config.name}: {GOALS['proposed']}: {rate} with {actions} -> {'met' if met else 'not met'}")
            if config.criterion == 2:
                within = figures["success_within_10_sweeps"]
                met = within is not None and within >= GOAL_SUCCESS
                notes.append(f"goal {config.name}: {GOALS['criterion2']}: {within} -> {'met' if met else 'not met'}")
        met = factor is not None and factor >= GOAL_REALTIME
        cpu = figures.get("realtime_cpu_median")
        notes.append(f"goal {config.name}: {GOALS['realtime']}: {factor}x (CPU time: {cpu}x) -> {'met' if met else 'not met'}")
    return notes


# -- timing stages (pure) -------------------------------------------------------------------

PERCEPTION_TYPES = frozenset({"Perceive", "VerifyHeld", "PerceiveTable"})
"""Node types whose own time is perception (paper A's and paper B's)."""
PLANNING_TYPES = frozenset({"SelectLiftable", "FindInterfering"})
"""Node types whose own time is planning, besides those named ``Plan*`` (FindInterfering checks
the target's grasp candidates in the planning scene)."""


def stage_of(node_type: str) -> Stage:
    """The stage a node type's own time counts to: ``perception``, ``planning`` or ``executive`` (see the module docstring).

    A mock (``mock of Perceive``) does no perception: it is the executive's.
    """
    if node_type in PERCEPTION_TYPES:
        return "perception"
    if node_type.startswith("Plan") or node_type in PLANNING_TYPES:
        return "planning"
    return "executive"


def stage_split(timing: Mapping[str, Any], wall_s: float) -> dict[Stage, float]:
    """Wall seconds per stage of a run of ``wall_s`` seconds, from its ``timing`` (``RunResult.timing`` or ``summary.json``'s).

    ``perception`` and ``planning`` sum the own time of their node types (``timing["by_type"]``),
    ``physics`` is the clock's advance (``advance_s``) and ``executive`` the rest of ``wall_s`` (at
    least 0), so the stages sum to ``wall_s``.
    """
    seconds: dict[Stage, float] = dict.fromkeys(STAGES, 0.0)
    for node_type, spent in dict(timing.get("by_type") or {}).items():
        stage = stage_of(str(node_type))
        if stage != "executive":
            seconds[stage] += float(spent)
    seconds["physics"] = float(timing.get("advance_s") or 0.0)
    seconds["executive"] = max(wall_s - seconds["perception"] - seconds["planning"] - seconds["physics"], 0.0)
    return seconds


# -- one episode (in the worker) -------------------------------------------------------------


@dataclass(frozen=True)
class EpisodeTask:
    """What a worker needs to run one episode (picklable for spawned workers).

    Attributes:
        config: the policy.
        seed: the scene's seed (it also seeds the target's choice).
        max_sim_s: the run's sim-time budget, s; None: the tree's ``run.max_duration``.
        keep_dir: when set, the run folder (events, summary, report.html) goes here.
        sim_options: more options of the sim backend (``--sim-opt``), as (name, value) pairs.
    """

    config: Config
    seed: int
    max_sim_s: float | None = None
    keep_dir: str | None = None
    sim_options: tuple[tuple[str, str], ...] = ()


def run_episode(task: EpisodeTask) -> EpisodeRecord | None:
    """Build the scene, choose the target, run the policy's tree, score it; None when the seed has no target to choose."""
    import py_trees  # noqa: PLC0415 - heavy: imported when run
    from clutterbt.backends.sim.factory import create  # noqa: PLC0415
    from clutterbt.backends.sim.oracle import SimOracle  # noqa: PLC0415 - benchmark-only ground truth
    from clutterbt.bench.episode_observer import EpisodeObserver  # noqa: PLC0415 - reads the oracle: only in the worker
    from clutterbt.executive.loading.load import load_tree  # noqa: PLC0415
    from clutterbt.executive.running.build import build_tree  # noqa: PLC0415
    from clutterbt.executive.running.runner import DEFAULT_TICK_PERIOD, Runner, RunSettings  # noqa: PLC0415

    config = task.config
    backend = create({**dict(task.sim_options), "world": "bin", "seed": task.seed})
    try:
        with SimOracle(backend) as oracle:
            blocks = [(o.body_id, int(o.model), o.colour) for o in oracle.objects if o.kind == "block"]
            # Only render the visibility when it matters: it is a segmentation render plus one per block.
            fractions = oracle.visibility("head") if config.hidden_target else None
            chosen = choose_target(blocks, task.seed, fractions)
            if chosen is None:
                return None
            target = {"model": chosen[1], "colour": chosen[2]}
            params: dict[str, Any] = {"target": target, "threshold": config.threshold}
            if config.policy == "proposed":
                params["criterion"] = config.criterion
                if config.method == "project":  # the paper's runs leave the tree's defaults alone
                    params.update(method="project", look_threshold=LOOK_THRESHOLD)
            loaded = load_tree(TREES[config.policy], params=params)
            run_config = loaded.resolved.run
            out_dir = Path(task.keep_dir) / f"{config.name}-seed{task.seed}" if task.keep_dir is not None else None
            settings = RunSettings(
                tick_period=run_config.tick_period or DEFAULT_TICK_PERIOD,
                max_duration=task.max_sim_s if task.max_sim_s is not None else run_config.max_duration,
                out_dir=out_dir,
                render=out_dir is not None,
            )
            built = build_tree(loaded)
            runner = Runner(built, backend=backend, settings=settings)
            observer = EpisodeObserver(oracle, target, {id(b): built.types[path] for path, b in built.nodes}, backend.now)
            built.tree.add_visitor(observer)
            runner.on_tick = observer.on_tick
            start_wall = time.perf_counter()
            start_cpu = time.process_time()
            result = runner.run()
            cpu_s = time.process_time() - start_cpu
            observer.finish()
            stages = stage_split(result.timing, time.perf_counter() - start_wall)
            storage = py_trees.blackboard.Blackboard.storage
            held_body = backend.suction_attached()
            held_object = next((o for o in oracle.objects if o.body_id == held_body), None)
            success = (
                held_object is not None
                and held_object.kind == "block"
                and int(held_object.model) == target["model"]
                and held_object.colour == target["colour"]
            )
            outcome = "success" if success else "failure"
            reason = f"{result.outcome}: {result.reason}"
            diagnosis = diagnose(success=success, reason=reason, views=observer.views, lifts=observer.lifts, threshold=config.lift_threshold)
            if observer.error is not None:
                diagnosis = Diagnosis("other", "observer_error", f"the observer failed ({observer.error}): no diagnosis") if not success else None
            return EpisodeRecord(
                seed=task.seed,
                target=target,
                outcome=outcome,
                reason=reason,
                sweeps=int(storage.get("/sweeps", 0)),
                lifts=int(storage.get("/lifts", 0)),
                sim_s=float(result.clock_time),  # the run's own: the end-of-run checks may let the arm settle after it
                wall_s=float(sum(stages.values())),
                stages_s={str(s): float(v) for s, v in stages.items()},
                held={"model": int(held_object.model), "colour": held_object.colour}
                if held_object is not None and held_object.kind == "block"
                else None,
                coasted_s=float(backend.info().get("coasted_s", 0.0)),
                physics=str(backend.info().get("physics", "reference")),
                cpu_s=float(cpu_s),
                diagnosis=diagnosis.to_json() if diagnosis is not None else None,
                actions=[a.to_json() for a in observer.actions],
                views=[v.to_json() for v in observer.views],
            )
    finally:
        backend.close()


# -- scheduling ------------------------------------------------------------------------------


@dataclass
class Collected:
    """What :func:`collect` gathered.

    Attributes:
        records: the episodes by policy name, in seed order.
        used: the seeds every policy ran.
        skipped: the seeds without a target to choose (``--hidden-target``).
        lost: episodes whose worker died on every attempt: ``{"seed", "policy", "reason"}`` (not in ``records``).
        elapsed_s: the wall time of the whole collection, s.
        cores: the cores the episodes ran on at once (local workers, or the Ray cluster's CPUs).
    """

    records: dict[str, list[EpisodeRecord]]
    used: list[int]
    skipped: list[int]
    lost: list[dict[str, Any]] = field(default_factory=list)
    elapsed_s: float = 0.0
    cores: int = 1

    def throughput(self) -> dict[str, Any]:
        """``episodes_per_hour_per_core`` (episodes finished / wall hours / cores) and ``worker_peak_rss_mb`` (the largest of any episode)."""
        done = [r for rs in self.records.values() for r in rs]
        peaks = [r.peak_rss_mb for r in done if r.peak_rss_mb is not None]
        rate = throughput(len(done), self.elapsed_s, self.cores)
        return {
            "episodes_per_hour_per_core": round(rate, 2) if rate is not None else None,
            "worker_peak_rss_mb": round(max(peaks), 1) if peaks else None,
            "cores": self.cores,
            "retried": [{"seed": r.seed, "policy": name, "attempts": r.attempts} for name, rs in self.records.items() for r in rs if r.attempts > 1],
            "lost": self.lost,
        }


def collect(
    configs: Sequence[Config],
    seed: int,
    episodes: int,
    executor: ExecutorConfig | int = 1,
    max_sim_s: float | None = None,
    keep_dir: str | None = None,
    episode: Callable[[EpisodeTask], EpisodeRecord | None] = run_episode,
    sim_options: tuple[tuple[str, str], ...] = (),
    on_record: Callable[[EpisodeRecord, Config], None] | None = None,
) -> Collected:
    """Run every policy on the first ``episodes`` usable seeds from ``seed`` on ``executor`` (an int: that many local workers).

    Every policy runs on the same seeds (so the same targets). A seed is skipped when it has no
    target to choose (``--hidden-target`` and no hidden block); skipped seeds are replaced by the
    next ones, round by round, until enough are used or the seed budget is spent. Records are in
    seed order whatever the workers' finishing order, so a run is reproducible. Each finished
    episode is passed to ``on_record`` as it comes (with its policy). An episode whose worker died
    is run again once (:mod:`clutterbt.executive.bench.executor`); one lost twice is listed in
    :attr:`Collected.lost`.
    """
    config = executor if isinstance(executor, ExecutorConfig) else ExecutorConfig(workers=max(1, executor))
    hidden = any(c.hidden_target for c in configs)
    budget = episodes * (SEED_BUDGET_PER_EPISODE if hidden else 1)
    by_seed: dict[int, dict[str, EpisodeRecord | None]] = {}
    lost: list[dict[str, Any]] = []
    used: list[int] = []
    skipped: list[int] = []
    next_seed = seed
    start = time.perf_counter()
    with progress_bar(
        f"find-in-bin: {len(configs)} polic{'y' if len(configs) == 1 else 'ies'} x {episodes} episodes", episodes * len(configs)
    ) as advance:
        while len(used) < episodes and next_seed < seed + budget:
            wanted = min(episodes - len(used), seed + budget - next_seed)
            seeds = list(range(next_seed, next_seed + wanted))
            next_seed += wanted
            tasks = [EpisodeTask(c, s, max_sim_s, keep_dir, sim_options) for s in seeds for c in configs]
            for task, record in _run_tasks(tasks, config, episode, lost):
                by_seed.setdefault(task.seed, {})[task.config.name] = record
                if record is not None:
                    advance(1)
                    if on_record is not None:
                        on_record(record, task.config)
            lost_seeds = {entry["seed"] for entry in lost}
            for s in seeds:
                # The target depends on the seed and the hidden flag only: all policies agree. A lost
                # episode keeps its seed used (the other policies ran it); its policy has one record less.
                results = by_seed.get(s, {})
                (used if s in lost_seeds or all(r is not None for r in results.values()) else skipped).append(s)
    cores = cluster_cpus(config)
    records = {c.name: [r for s in used if (r := by_seed.get(s, {}).get(c.name)) is not None] for c in configs}
    return Collected(records, used, skipped, lost, time.perf_counter() - start, cores)


def _run_tasks(
    tasks: Sequence[EpisodeTask],
    executor: ExecutorConfig,
    episode: Callable[[EpisodeTask], EpisodeRecord | None],
    lost: list[dict[str, Any]],
) -> Iterator[tuple[EpisodeTask, EpisodeRecord | None]]:
    """Each task's record as it finishes, with its worker's peak memory and attempts; a lost task is appended to ``lost``."""
    for result in run_tasks(episode, tasks, executor):
        task = tasks[result.index]
        if result.lost is not None:
            lost.append({"seed": task.seed, "policy": task.config.name, "reason": result.lost})
            continue
        yield task, _with_run(result)


def _with_run(result: TaskResult[EpisodeRecord | None]) -> EpisodeRecord | None:
    """The record of a finished task, with the attempts and the worker's peak memory the executor measured."""
    record = result.value
    if record is None:
        return None
    record.attempts = result.attempts
    record.peak_rss_mb = result.peak_rss_mb
    return record


# -- the benchmark ---------------------------------------------------------------------------


def _fmt(value: float | None, digits: int = 2, unit: str = "") -> str:
    return "-" if value is None else f"{value:.{digits}f}{unit}"


def _table(configs: Sequence[Config], policies: Mapping[str, Mapping[str, Any]], title: str) -> Table:
    """Ours per policy, the paper's row (dimmed) under it; the stage split goes in the notes (the table must fit 80 columns)."""
    table = Table(title=title)
    for column in ("policy", "n", "success [95% CI]", "sweeps", "actions", "sim s", "wall s", "RT"):
        table.add_column(column, justify="right")
    for config in configs:
        f = policies[config.name]
        low, high = f["success_ci95"]
        table.add_row(
            config.name,
            str(f["episodes_run"]),
            f"{_fmt(f['success_rate'])} [{low:.2f}, {high:.2f}]",
            _fmt(f["mean_sweeps"], 1),
            _fmt(f["mean_actions"], 1),
            _fmt(f["mean_sim_time_s"], 1),
            _fmt(f["wall_s_per_episode"], 1),
            _fmt(f["realtime_median"], 2, "x"),
        )
        paper = PAPER.get(config.paper) if config.paper is not None else None
        if paper is not None:
            table.add_row(
                f"paper {paper.table} {paper.label}",
                "10",
                f"{paper.success:.2f}",
                _fmt(paper.sweeps, 1),
                _fmt(paper.actions, 1),
                f"{paper.time_s:.2f}",
                "",
                "",
                style="dim",
            )
    return table


def stage_notes(configs: Sequence[Config], policies: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """One line per policy: each stage's share of the run's wall time."""
    lines = []
    for config in configs:
        shares = policies[config.name]["stages"]
        parts = [f"{s} {shares[s] * 100:.0f} %" if shares[s] is not None else f"{s} -" for s in STAGES]
        coasted = policies[config.name].get("coasted_share")
        tail = f"; coasted {coasted * 100:.0f} % of the sim time" if coasted is not None else ""
        lines.append(f"wall split {config.name}: " + ", ".join(parts) + tail)
        failures = policies[config.name].get("failures") or {}
        if failures:
            lines.append(f"failures {config.name}: " + ", ".join(f"{n} {kind.replace('_', ' ')}" for kind, n in failures.items()))
    return lines


def diagnosis_table(configs: Sequence[Config], policies: Mapping[str, Mapping[str, Any]]) -> Table:
    """Why the failed episodes failed, per policy: one row per diagnosis and detail (:mod:`clutterbt.bench.diagnosis`)."""
    table = Table(title="find-in-bin: why episodes failed (sim oracle; docs/benchmarks.md, find-in-bin diagnosis)")
    for column, justify in (("policy", "left"), ("diagnosis", "left"), ("detail", "left"), ("n", "right"), ("share", "right"), ("seeds", "left")):
        table.add_column(column, justify=justify)  # type: ignore[arg-type]  # rich's JustifyMethod literal
    for config in configs:
        figures = policies[config.name]
        found = figures.get("diagnosis") or {}
        failed = int(found.get("failed") or 0)
        if not failed:
            table.add_row(config.name, "-", "no failure", "0", "-", "")
            continue
        for row in found["rows"]:
            seeds = ", ".join(str(s) for s in row["seeds"])
            table.add_row(config.name, row["kind"], row["detail"].replace("_", " "), str(row["n"]), f"{row['n'] / failed:.2f}", seeds)
        table.add_section()
    return table


def diagnosis_notes(configs: Sequence[Config], policies: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """Per policy: the lifts by outcome, the share that got a plan, and what the sweeps changed in the camera's picture."""
    lines: list[str] = []
    for config in configs:
        found = policies[config.name].get("diagnosis") or {}
        lifts = found.get("lifts") or {}
        if lifts:
            outcomes = ", ".join(f"{n} {kind.replace('_', ' ')}" for kind, n in lifts.items())
            lines.append(f"lifts {config.name}: {outcomes}; planned {found['lifts_planned_share'] * 100:.0f} %")
        sweeps = found.get("sweeps") or {}
        if sweeps.get("n"):
            changed, delta = sweeps["mean_view_changed"], sweeps["mean_blocks_visible_change"]
            lines.append(
                f"sweeps {config.name}: {sweeps['n']}; block pixels changed {_fmt(changed * 100 if changed is not None else None, 0, ' %')} on average, "
                f"blocks visible {_fmt(delta, 1)} per sweep, target uncovered by {sweeps['target_uncovered']}"
            )
    return lines


class FindInBinBench:
    """The benchmark object named by the ``clutterbt.benchmarks`` entry point ``find-in-bin``."""

    name = "find-in-bin"
    help = "paper A Tables II-IV in the sim: whole find-the-target episodes (success, sweeps, actions, time), proposed vs simple"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--policy", choices=tuple(TREES), default="proposed", help="proposed (find_in_bin) or simple (find_in_bin_simple)")
        parser.add_argument("--criterion", type=int, choices=(1, 2), default=2, help="sweep criterion of the proposed policy (default 2)")
        parser.add_argument("--threshold", type=float, default=0.9, help="least P(target) to lift it (default 0.9)")
        parser.add_argument(
            "--method",
            choices=METHODS,
            default="paper",
            help=f"proposed policy: paper (default), or project (below the threshold, lift the likeliest candidate at P >= {LOOK_THRESHOLD:g} to look at it)",
        )
        parser.add_argument("--episodes", type=int, default=10, help="episodes per policy (default 10; each takes 1-3 min of wall time)")
        add_executor_arguments(parser)
        add_physics_argument(parser)
        parser.add_argument(
            "--hidden-target", action="store_true", help="choose the target among blocks the head camera sees nothing of at the start"
        )
        parser.add_argument(
            "--table", choices=TABLES, default=None, help="run a whole comparison of paper A: II criteria, III thresholds, IV strategies"
        )
        parser.add_argument("--keep-runs", type=Path, default=None, metavar="DIR", help="keep each episode's run folder (report.html) under DIR")
        parser.add_argument("--max-sim-s", type=float, default=None, help="sim-time budget per episode, s (default: the tree's, 1800)")
        parser.add_argument(
            "--sim-opt",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="an option of the sim backend for every episode, e.g. freeze_far=true (repeatable; world and seed are the benchmark's)",
        )

    def run(self, args: argparse.Namespace) -> BenchResult:
        if not 0.0 <= args.threshold <= 1.0:
            raise UsageError(f"--threshold {args.threshold:g}: expected a probability in [0, 1]")
        if args.episodes < 1:
            raise UsageError(f"--episodes {args.episodes}: expected at least 1")
        if args.max_sim_s is not None and not args.max_sim_s > 0:
            raise UsageError(f"--max-sim-s {args.max_sim_s:g}: expected a positive number of seconds")
        executor = executor_from_args(args)
        if args.method == "project" and args.policy != "proposed" and args.table is None:
            raise UsageError("--method project: only the proposed policy has methods")
        configs = configs_for(args.table, args.policy, args.criterion, args.threshold, args.hidden_target, args.method)
        keep = str(args.keep_runs) if args.keep_runs is not None else None
        sim_options = physics_options(args.physics, _sim_options(args.sim_opt))
        collected = collect(configs, args.seed, args.episodes, executor, args.max_sim_s, keep, sim_options=sim_options)
        used, skipped, elapsed = collected.used, collected.skipped, collected.elapsed_s
        policies = {c.name: {**aggregate(collected.records[c.name]), "config": _config_json(c)} for c in configs}
        figures: dict[str, Any] = {
            "table": args.table,
            "episodes_wanted": args.episodes,
            "seeds_used": used,
            "seeds_skipped": skipped,
            "max_sim_s": args.max_sim_s,
            "physics": args.physics,
            "sim_options": dict(sim_options),
            "workers": executor.workers if executor.kind == "local" else None,
            "executor": executor.describe(),
            **collected.throughput(),
            "policies": policies,
            "paper": {c.name: asdict(PAPER[c.paper]) for c in configs if c.paper is not None},
            "goals": GOALS,
            "wall_s": round(elapsed, 2),
        }
        what = f"Table {args.table}" if args.table else f"policy {configs[0].name}"
        title = f"find-in-bin: {what}, {len(used)} episode(s) per policy (paper's figures dimmed below ours)"
        notes = [
            f"seeds {', '.join(map(str, used)) or 'none'}"
            + (f"; skipped (no hidden block): {len(skipped)}" if skipped else "")
            + f"; {_where(executor, collected.cores)}, {elapsed:.0f} s, physics {args.physics}.",
            run_notes(collected),
            "success: the suction holds a block of the target's model and colour at the end (sim oracle). "
            "sweeps, actions, sim time: means over successful episodes (the paper excludes failed rounds); "
            "sim time = the paper's execution time. stages: shares of the run's wall time.",
            *stage_notes(configs, policies),
            *goal_notes(configs, policies),
            *diagnosis_notes(configs, policies),
        ]
        if len(used) < args.episodes:
            notes.append(f"only {len(used)} of {args.episodes} episodes: the seed budget ran out (too few scenes with a hidden block)")
        return BenchResult(figures, _table(configs, policies, title), notes, [diagnosis_table(configs, policies)])


PHYSICS_PROFILES: tuple[str, ...] = ("reference", "fast")
"""The sim's physics profiles (:mod:`clutterbt.backends.sim.profiles`; a test checks they agree)."""
DEFAULT_PHYSICS = "reference"
"""The episode benchmarks' default profile (``--physics``): see docs/benchmarks.md, physics-profile."""


def add_physics_argument(parser: argparse.ArgumentParser) -> None:
    """``--physics reference|fast``: the sim's physics profile for every episode (sim option ``physics``)."""
    parser.add_argument(
        "--physics",
        choices=PHYSICS_PROFILES,
        default=DEFAULT_PHYSICS,
        help=f"the sim's physics profile for every episode (default {DEFAULT_PHYSICS}; docs/backends.md, physics profiles)",
    )


def physics_options(profile: str, sim_options: tuple[tuple[str, str], ...]) -> tuple[tuple[str, str], ...]:
    """``sim_options`` with the sim option ``physics`` set to ``profile`` first (a ``--sim-opt`` given beside it overrides the profile's)."""
    if any(key == "physics" for key, _ in sim_options):
        raise UsageError("--sim-opt physics: use --physics")
    return (("physics", profile), *sim_options)


def _where(executor: ExecutorConfig, cores: int) -> str:
    if executor.kind == "ray":
        return f"Ray cluster at {executor.ray_address or 'a local instance'} ({cores} CPUs)"
    return f"{executor.workers} worker(s)"


def run_notes(collected: Collected) -> str:
    """One line: throughput, the largest worker's memory, retried and lost episodes."""
    figures = collected.throughput()
    rate, peak = figures["episodes_per_hour_per_core"], figures["worker_peak_rss_mb"]
    line = f"throughput {rate if rate is not None else '-'} episodes/h/core on {figures['cores']} core(s); worker peak memory {peak or '-'} MiB"
    if figures["retried"]:
        line += "; retried after a worker died: " + ", ".join(f"{r['policy']} seed {r['seed']}" for r in figures["retried"])
    if figures["lost"]:
        line += "; LOST (worker died twice): " + ", ".join(f"{r['policy']} seed {r['seed']}" for r in figures["lost"])
    return line


def _sim_options(items: Sequence[str]) -> tuple[tuple[str, str], ...]:
    """``--sim-opt KEY=VALUE`` items, checked by the sim backend's own option parser (a bad one is a usage error)."""
    if not items:
        return ()
    from clutterbt.backends.sim.factory import parse_options  # noqa: PLC0415 - loads pybullet: only when options are given

    pairs: list[tuple[str, str]] = []
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--sim-opt {item!r}: expected KEY=VALUE")
        if key.strip() in ("world", "seed"):
            raise UsageError(f"--sim-opt {key.strip()}: the benchmark sets it (use --seed)")
        pairs.append((key.strip(), value.strip()))
    try:
        parse_options(dict(pairs))
    except ValueError as error:
        raise UsageError(f"--sim-opt: {error}") from error
    return tuple(pairs)


def _config_json(config: Config) -> dict[str, Any]:
    out = asdict(config)
    out["tree"] = TREES[config.policy]
    return out


BENCHMARK = FindInBinBench()
"""The object the ``clutterbt.benchmarks`` entry point ``find-in-bin`` names."""
