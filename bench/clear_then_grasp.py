"""``clutterbt bench clear-then-grasp``: paper B end to end in the sim, scored by the oracle, per placement policy.

**Uses the sim oracle**, to score what the tree did, never to decide it: the tree
(``trees/clear_then_grasp.yaml``) sees only the overhead camera's frames.

An episode: the table scene of a seed (:func:`scene_spec`: 0 to 4 obstacles placed to interfere
among up to 8 objects, a seeded target class), the tree run with the policy's parameters until it
ends or ``--max-sim-s`` pass, then scored:

- **completion**: at the end the gripper holds the target (the oracle's ``held()``) and it is at
  least :data:`LIFTED_M` above where it stood;
- **relocations**: ``PlanRelocation`` decisions the tree carried out (one per obstacle moved);
- **the oracle's minimum**: the fewest obstacles whose removal frees a grasp of the target, by the
  same planning-scene check the tree uses (:func:`~clutterbt.skills.clear_then_grasp.grasp.interference.find_interfering`,
  ``must_move("fewest", movable)``, counting only obstacles some grasp can pick up) run on the
  *true* geometry (every object's mesh sampled at its true pose: :func:`ground_truth`) at the
  start: a lower bound of what any policy must move. A scene is **solvable** when the target is
  graspable or such a set exists; completion is reported over all scenes and over the solvable ones;
- **unnecessary relocations**: an obstacle moved that, by the oracle at the moment it was chosen,
  did not interfere (``must_move("all")`` on the true geometry then);
- **new interferences**: a moved obstacle that, by the oracle when the target's own grasp is
  planned, interferes with it (the placement blocked the grasp);
- **disturbed objects**: objects neither moved by the robot nor the target that moved more than
  :data:`DISTURBED_M` between the start and the end (knocked by the arm or a carried object).

The oracle's checks run inside the episode (an event listener); their time is measured and taken
out of the episode's wall time. Policies, on the same seeds: ``apf`` (the paper's potential field,
the tree's default), ``random``, ``nearest`` and ``no_relocation`` (grasp without moving anything).

JSON keys: docs/benchmarks.md, section "clear-then-grasp".
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from clutterbt.bench.find_in_bin import stage_split, wilson_interval
from clutterbt.executive.bench.base import BenchResult, available_cpus, median, progress_bar
from clutterbt.executive.cli.args import assignments
from clutterbt.executive.errors import UsageError
from clutterbt.executive.loading.load import load_tree
from rich.table import Table

if TYPE_CHECKING:
    from clutterbt.backends.sim.backend import SimBackend
    from clutterbt.backends.sim.oracle import SimOracle
    from clutterbt.skills.clear_then_grasp.grasp.interference import InterferenceReport
    from clutterbt.skills.clear_then_grasp.types import TableEstimate

__all__ = [
    "BENCHMARK",
    "DISTURBED_M",
    "GOALS",
    "LIFTED_M",
    "POLICIES",
    "ClearThenGraspBench",
    "EpisodeRecord",
    "EpisodeTask",
    "SceneSpec",
    "aggregate",
    "ground_truth",
    "run_episode",
    "scene_spec",
]

POLICIES: tuple[str, ...] = ("apf", "random", "nearest", "no_relocation")
"""The policies compared on the same seeds: the tree's placement parameter, or no relocation at all."""

LIFTED_M = 0.05
"""The target counts as lifted when it is this much above where it stood, m (the tree lifts 10 cm)."""

DISTURBED_M = 0.01
"""An object not picked that moved more than this (m, its position) was disturbed."""

MAX_INTERFERING = 4
MAX_OBJECTS = 8

GOALS: dict[str, str] = {
    "completion": "completion_rate >= 0.97",
    "unnecessary": "unnecessary_relocations == 0",
    "new_interference": "new_interferences == 0",
    "minimum": "mean_relocations within 0.1 of the oracle's mean minimum",
    "realtime": "each episode >= 10x faster than its sim-clock time (realtime_median)",
}


# -- scenes (pure) ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SceneSpec:
    """The table scene of a seed: the target class, how many obstacles and how many placed to interfere."""

    seed: int
    target: str
    obstacles: int
    interfering: int


def scene_spec(seed: int) -> SceneSpec:
    """The scene of ``seed``: 0 to :data:`MAX_INTERFERING` interfering obstacles among up to :data:`MAX_OBJECTS` objects, a target class, all seeded."""
    from clutterbt.skills.clear_then_grasp.types import CLASSES  # noqa: PLC0415 - light, but keep the module's import cheap

    rng = np.random.default_rng([seed, 0xB])
    interfering = int(rng.integers(0, MAX_INTERFERING + 1))
    obstacles = int(rng.integers(max(interfering, 1), MAX_OBJECTS))
    return SceneSpec(seed, CLASSES[int(rng.integers(len(CLASSES)))], obstacles, interfering)


# -- the oracle's view (in the worker) --------------------------------------------------------


def ground_truth(oracle: SimOracle, backend: SimBackend, target_body: int) -> tuple[TableEstimate, list[int]]:
    """The true table as a :class:`TableEstimate` (every object's mesh sampled at its true pose) and the body of each object id.

    Object ``i`` of the estimate is the scene's body ``bodies[i]``; the target is ``target_body``'s.
    """
    from clutterbt.skills.clear_then_grasp.obstacles.extract import table_object  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.types import TableEstimate  # noqa: PLC0415
    from clutterbt.skills.core.perception.cloud import Plane  # noqa: PLC0415

    top = backend.workspace.table.top_z
    plane = Plane(normal=np.array([0.0, 0.0, 1.0]), offset=-top)
    bodies = [o.body_id for o in oracle.objects]
    objects = []
    for index, body in enumerate(bodies):
        obj = table_object(index, oracle.surface_points(body), plane, height_quantile=1.0)
        objects.append(dataclasses.replace(obj, label=str(oracle.identity(body).model), score=1.0))
    estimate = TableEstimate(
        detections=(), objects=tuple(objects), target=bodies.index(target_body), table_z=top, stamp=backend.now(), camera="oracle"
    )
    return estimate, bodies


@dataclass(frozen=True)
class OracleView:
    """The oracle's verdict on the true table: the check itself, which of its blockers can be picked up, and what must move.

    Attributes:
        report: the planning-scene interference check on the true geometry.
        movable: the blockers some grasp can pick up as things stand.
        minimum: the fewest movable obstacles whose removal frees a grasp (0 when it is free already).
        interfering: every interfering obstacle (``must_move("all")``), movable or not.
        solvable: the target can be grasped now, or after moving ``minimum`` movable obstacles.
    """

    report: InterferenceReport
    movable: frozenset[int]
    minimum: int
    interfering: tuple[int, ...]
    solvable: bool


def oracle_view(backend: SimBackend, estimate: TableEstimate) -> OracleView:
    """The planning-scene interference check on the true geometry, the arm at its measured joints (a scene of its own)."""
    from clutterbt.skills.clear_then_grasp.grasp.interference import find_interfering, movable_obstacles  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.grasp.motions import hand_open_positions  # noqa: PLC0415
    from clutterbt.skills.core.planning.scene import PlanningScene  # noqa: PLC0415

    model = backend.description
    arm = next(iter(backend.arms))
    joints: dict[str, float] = {}
    for a in backend.arms.values():
        joints.update(a.state().as_dict())
    q0 = np.asarray(backend.arms[arm].state().positions)
    with PlanningScene.create(model, backend.workspace) as scene:
        scene.set_joint_positions(joints)
        hand = hand_open_positions(model.home, {j for g in model.arms.values() for j in g.joints})
        report = find_interfering(scene, estimate, q0, arm=arm, hand_open=hand)
        movable = movable_obstacles(scene, estimate, report.blockers, q0, arm=arm, hand_open=hand) if not report.graspable else frozenset()
    move = report.must_move("fewest", movable)
    return OracleView(report, movable, len(move), report.must_move("all"), report.graspable or bool(move))


def _positions(oracle: SimOracle) -> dict[int, np.ndarray]:
    return {body: np.asarray(pose[:3, 3], dtype=np.float64) for body, pose in oracle.poses().items()}


@dataclass
class _Watch:
    """Follows the run's events and asks the oracle at the moments that matter (see the module docstring)."""

    oracle: SimOracle
    backend: SimBackend
    target_body: int
    moved: list[int] = field(default_factory=list)
    unnecessary: int = 0
    new_interferences: int = 0
    checked_final: bool = False
    perceived_target: int | None = None
    spent_s: float = 0.0

    def interfering_now(self) -> set[int]:
        estimate, bodies = ground_truth(self.oracle, self.backend, self.target_body)
        return {bodies[i] for i in oracle_view(self.backend, estimate).interfering}

    def nearest_body(self, xy: Sequence[float]) -> int:
        positions = _positions(self.oracle)
        return min((b for b in positions if b != self.target_body), key=lambda b: float(np.linalg.norm(positions[b][:2] - np.asarray(xy))))

    def __call__(self, record: Mapping[str, Any]) -> None:
        kind = record.get("event")
        if kind not in ("table_perception", "relocation_plan", "grasp_plan"):
            return
        began = time.perf_counter()
        try:
            if kind == "table_perception":
                self.perceived_target = record.get("target")
            elif kind == "relocation_plan":
                body = self.nearest_body(list(record.get("origin") or [0.0, 0.0]))
                self.moved.append(body)
                if body not in self.interfering_now():
                    self.unnecessary += 1
            elif kind == "grasp_plan" and record.get("object") == self.perceived_target and not self.checked_final:
                self.checked_final = True
                blocking = self.interfering_now()
                self.new_interferences += sum(1 for body in set(self.moved) if body in blocking)
        finally:
            self.spent_s += time.perf_counter() - began


# -- one episode ----------------------------------------------------------------------------


@dataclass(frozen=True)
class EpisodeTask:
    """What a worker needs to run one episode (picklable)."""

    policy: str
    seed: int
    max_sim_s: float | None = None
    keep_dir: str | None = None
    sim_options: tuple[tuple[str, str], ...] = ()
    tree_settings: tuple[tuple[str, str], ...] = ()


@dataclass
class EpisodeRecord:
    """What one episode did (JSON: ``policies.<name>.episodes``).

    Attributes:
        seed: the scene's seed.
        policy: the policy.
        target: the target's class.
        objects: objects on the table (the target included).
        outcome: ``completed`` (the target lifted and held at the end) or ``failed``.
        reason: how the run ended (the runner's outcome and reason).
        relocations: obstacles the tree moved.
        oracle_minimum: the fewest obstacles to move, by the oracle at the start (movable ones only).
        oracle_interfering: obstacles interfering at the start, by the oracle.
        solvable: whether the oracle finds the target graspable at the start, or a set of
            obstacles it can pick up whose removal frees it (else no policy can complete the scene
            with this robot: its blockers are out of the gripper's reach or wedged in).
        unnecessary: relocations of obstacles that did not interfere when chosen.
        new_interferences: moved obstacles that interfere when the target's grasp is planned.
        disturbed: objects neither moved nor the target that moved more than :data:`DISTURBED_M`.
        sim_s: sim time of the run, s.
        wall_s: wall time of the run, s (the oracle's checks taken out).
        stages_s: wall seconds per stage (perception, planning, physics, executive).
    """

    seed: int
    policy: str
    target: str
    objects: int
    outcome: str
    reason: str
    relocations: int
    oracle_minimum: int
    oracle_interfering: int
    solvable: bool
    unnecessary: int
    new_interferences: int
    disturbed: int
    sim_s: float
    wall_s: float
    stages_s: dict[str, float] = field(default_factory=dict)

    @property
    def completed(self) -> bool:
        """Whether the target was lifted and held."""
        return self.outcome == "completed"

    def to_json(self) -> dict[str, Any]:
        """The record as the JSON lists it."""
        out = asdict(self)
        del out["stages_s"]
        out["sim_s"], out["wall_s"] = round(self.sim_s, 3), round(self.wall_s, 3)
        return out


def _build(spec: SceneSpec, sim_options: Mapping[str, str]) -> SimBackend:
    """The backend of ``spec``; when its obstacles cannot all be placed, fewer of the harmless ones (then fewer interfering)."""
    from clutterbt.backends.sim.factory import create  # noqa: PLC0415

    obstacles, interfering = spec.obstacles, spec.interfering
    while True:
        try:
            options = {**sim_options, "world": "table", "seed": spec.seed, "target": spec.target, "obstacles": obstacles, "interfering": interfering}
            return create(options)
        except ValueError:
            if obstacles > interfering:
                obstacles -= 1
            elif interfering > 0:
                interfering, obstacles = interfering - 1, obstacles - 1
            else:
                raise


def run_episode(task: EpisodeTask) -> EpisodeRecord:
    """Build the seed's scene, run the tree with the policy, score it by the oracle."""
    from clutterbt.backends.sim.oracle import SimOracle  # noqa: PLC0415 - benchmark-only ground truth
    from clutterbt.executive.loading.load import load_tree  # noqa: PLC0415
    from clutterbt.executive.running.build import build_tree  # noqa: PLC0415
    from clutterbt.executive.running.runner import DEFAULT_TICK_PERIOD, Runner, RunSettings  # noqa: PLC0415

    spec = scene_spec(task.seed)
    backend = _build(spec, dict(task.sim_options))
    try:
        with SimOracle(backend) as oracle:
            target_body = int(backend.scene.target)
            estimate, bodies = ground_truth(oracle, backend, target_body)
            view = oracle_view(backend, estimate)
            start = _positions(oracle)
            params: dict[str, Any] = {"target": spec.target}
            if task.policy == "no_relocation":
                params["relocate"] = False
            else:
                params["placement"] = task.policy
            loaded = load_tree("clear_then_grasp", params=params, set_text=dict(task.tree_settings))
            run_config = loaded.resolved.run
            out_dir = Path(task.keep_dir) / f"{task.policy}-seed{task.seed}" if task.keep_dir is not None else None
            settings = RunSettings(
                tick_period=run_config.tick_period or DEFAULT_TICK_PERIOD,
                max_duration=task.max_sim_s if task.max_sim_s is not None else run_config.max_duration,
                out_dir=out_dir,
                render=out_dir is not None,
            )
            runner = Runner(build_tree(loaded), backend=backend, settings=settings)
            watch = _Watch(oracle, backend, target_body)
            runner.log.listeners.append(watch)
            start_wall = time.perf_counter()
            result = runner.run()
            wall = time.perf_counter() - start_wall - watch.spent_s
            end = _positions(oracle)
            lifted = float(end[target_body][2] - start[target_body][2])
            completed = oracle.held() == target_body and lifted >= LIFTED_M
            moved = set(watch.moved)
            disturbed = sum(1 for b in bodies if b != target_body and b not in moved and float(np.linalg.norm(end[b] - start[b])) > DISTURBED_M)
            stages = stage_split(result.timing, wall)
            return EpisodeRecord(
                seed=task.seed,
                policy=task.policy,
                target=spec.target,
                objects=len(bodies),
                outcome="completed" if completed else "failed",
                reason=f"{result.outcome}: {result.reason}",
                relocations=len(watch.moved),
                oracle_minimum=view.minimum,
                oracle_interfering=len(view.interfering),
                solvable=view.solvable,
                unnecessary=watch.unnecessary,
                new_interferences=watch.new_interferences,
                disturbed=disturbed,
                sim_s=float(result.clock_time),  # the run's own: the end-of-run checks may let the arm settle after it
                wall_s=float(wall),
                stages_s={str(k): float(v) for k, v in stages.items()},
            )
    finally:
        backend.close()


# -- figures (pure) -------------------------------------------------------------------------


def failure_kind(reason: str) -> str:
    """A failed episode's reason without the node's path and the run's particulars, so like failures count together.

    ``FAILURE: /A/B/PerceiveTable: target not detected: no bottle ... (detected: cup 0.88, ...)``
    -> ``target not detected: no bottle ...``: what was seen, the objects' ids and the first failure's
    details stay in the episode's record.
    """
    text = reason.split(":", 2)[-1].strip() if reason.startswith("FAILURE: /") else reason.removeprefix("FAILURE:").strip()
    for detail in (" (detected:", " (FindInterfering", " (see the first"):
        text = text.split(detail)[0]
    return text[:120]


def aggregate(records: Sequence[EpisodeRecord]) -> dict[str, Any]:
    """One policy's figures (JSON ``policies.<name>``, docs/benchmarks.md)."""
    n = len(records)
    done = sum(r.completed for r in records)
    low, high = wilson_interval(done, n) if n else (0.0, 0.0)
    solvable = [r for r in records if r.solvable]
    done_solvable = sum(r.completed for r in solvable)
    low_s, high_s = wilson_interval(done_solvable, len(solvable)) if solvable else (0.0, 0.0)
    realtime = [r.sim_s / r.wall_s for r in records if r.wall_s > 0]
    total_wall = sum(r.wall_s for r in records)
    stages = {
        s: round(sum(r.stages_s.get(s, 0.0) for r in records) / total_wall, 4) if total_wall > 0 else None
        for s in ("perception", "planning", "physics", "executive")
    }
    failures: dict[str, int] = {}
    for r in records:
        if not r.completed:
            key = failure_kind(r.reason)
            failures[key] = failures.get(key, 0) + 1
    return {
        "episodes_run": n,
        "completion_rate": round(done / n, 4) if n else None,
        "completion_ci95": [round(low, 4), round(high, 4)],
        "solvable_scenes": len(solvable),
        "completion_rate_solvable": round(done_solvable / len(solvable), 4) if solvable else None,
        "completion_solvable_ci95": [round(low_s, 4), round(high_s, 4)],
        "mean_relocations": round(sum(r.relocations for r in records) / n, 4) if n else None,
        "oracle_mean_minimum": round(sum(r.oracle_minimum for r in records) / n, 4) if n else None,
        "unnecessary_relocations": sum(r.unnecessary for r in records),
        "new_interferences": sum(r.new_interferences for r in records),
        "disturbed_objects": sum(r.disturbed for r in records),
        "mean_sim_time_s": round(sum(r.sim_s for r in records) / n, 3) if n else None,
        "wall_s_per_episode": round(total_wall / n, 3) if n else None,
        "realtime_median": round(median(realtime), 3) if realtime else None,
        "stages": stages,
        "failures": dict(sorted(failures.items(), key=lambda kv: -kv[1])),
        "episodes": [r.to_json() for r in records],
    }


def goal_notes(name: str, figures: Mapping[str, Any]) -> list[str]:
    """One line per goal of the issue, met or not, for a policy's figures."""
    notes = []
    rate, solvable = figures["completion_rate"], figures["completion_rate_solvable"]
    notes.append(f"goal {name}: {GOALS['completion']}: {rate} -> {'met' if rate is not None and rate >= 0.97 else 'not met'}")
    notes.append(
        f"goal {name}: {GOALS['completion']} on the {figures['solvable_scenes']} scenes the oracle can solve: {solvable} -> "
        + ("met" if solvable is not None and solvable >= 0.97 else "not met")
    )
    if name != "no_relocation":
        notes.append(
            f"goal {name}: {GOALS['unnecessary']}: {figures['unnecessary_relocations']} -> {'met' if figures['unnecessary_relocations'] == 0 else 'not met'}"
        )
        notes.append(
            f"goal {name}: {GOALS['new_interference']}: {figures['new_interferences']} -> {'met' if figures['new_interferences'] == 0 else 'not met'}"
        )
        gap = None if figures["mean_relocations"] is None else abs(figures["mean_relocations"] - figures["oracle_mean_minimum"])
        notes.append(
            f"goal {name}: {GOALS['minimum']}: |{figures['mean_relocations']} - {figures['oracle_mean_minimum']}| -> {'met' if gap is not None and gap <= 0.1 + 1e-9 else 'not met'}"
        )
    factor = figures["realtime_median"]
    notes.append(f"goal {name}: {GOALS['realtime']}: {factor}x -> {'met' if factor is not None and factor >= 10 else 'not met'}")
    return notes


# -- scheduling -----------------------------------------------------------------------------


def collect(
    policies: Sequence[str],
    seed: int,
    episodes: int,
    workers: int,
    *,
    max_sim_s: float | None = None,
    keep_dir: str | None = None,
    sim_options: tuple[tuple[str, str], ...] = (),
    tree_settings: tuple[tuple[str, str], ...] = (),
    episode: Callable[[EpisodeTask], EpisodeRecord] = run_episode,
) -> dict[str, list[EpisodeRecord]]:
    """Every policy on seeds ``seed .. seed + episodes - 1``; records in seed order whatever the workers' finishing order.

    ``tree_settings``: ``--set`` texts (name, value) for the tree's parameters, in every episode.
    """
    tasks = [EpisodeTask(policy, s, max_sim_s, keep_dir, sim_options, tree_settings) for s in range(seed, seed + episodes) for policy in policies]
    results: dict[tuple[str, int], EpisodeRecord] = {}
    with progress_bar("clear-then-grasp episodes", len(tasks)) as advance:
        if workers <= 1:
            for task in tasks:
                results[(task.policy, task.seed)] = episode(task)
                advance(1)
        else:
            with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"), max_tasks_per_child=1) as pool:
                futures: dict[Future[EpisodeRecord], EpisodeTask] = {pool.submit(episode, task): task for task in tasks}
                for future in as_completed(futures):
                    task = futures[future]
                    results[(task.policy, task.seed)] = future.result()
                    advance(1)
    return {policy: [results[(policy, s)] for s in range(seed, seed + episodes)] for policy in policies}


class ClearThenGraspBench:
    """The ``clear-then-grasp`` benchmark (see the module docstring)."""

    name = "clear-then-grasp"
    help = "paper B in the sim: completion, relocations against the oracle's minimum, disturbance and speed, per placement policy"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        """``--episodes``, ``--policy``, ``--workers``, ``--max-sim-s``, ``--keep-runs``, ``--sim-opt``, ``--set``."""
        parser.add_argument("--episodes", type=int, default=10, help="seeds (episodes per policy; default 10)")
        parser.add_argument("--policy", choices=POLICIES, action="append", help="run only this policy (repeatable; default: all four)")
        parser.add_argument(
            "--workers", type=int, default=None, help="worker processes, one episode per task (default: the CPUs; 1: in this process)"
        )
        parser.add_argument("--max-sim-s", type=float, default=None, help="sim-time budget per episode, s (default: the tree's)")
        parser.add_argument("--keep-runs", default=None, metavar="DIR", help="keep each episode's run folder (report.html) under DIR")
        parser.add_argument(
            "--sim-opt", action="append", default=[], metavar="KEY=VALUE", help="an option of the sim backend for every episode (repeatable)"
        )
        parser.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="NAME=VALUE",
            help="a parameter of clear_then_grasp.yaml for every episode, e.g. size_check=false (repeatable; the policy's own are set by --policy)",
        )

    def run(self, args: argparse.Namespace) -> BenchResult:
        """Run the episodes and gather the figures."""
        if args.episodes < 1:
            raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
        options: list[tuple[str, str]] = []
        for text in args.sim_opt:
            key, sep, value = str(text).partition("=")
            if not sep or not key:
                raise UsageError(f"--sim-opt needs KEY=VALUE, got {text!r}")
            options.append((key, value))
        settings = assignments(args.set, "--set")
        for name in ("target", "placement", "relocate"):
            if name in settings:
                raise UsageError(f"--set {name}=...: the benchmark sets {name} itself (the scene's target class, --policy)")
        policies = tuple(args.policy or POLICIES)
        workers = max(1, args.workers if args.workers is not None else available_cpus())
        if settings:  # a bad name or value is a usage error here, not in every worker
            load_tree("clear_then_grasp", set_text=settings)
        began = time.perf_counter()
        records = collect(
            policies,
            int(args.seed),
            int(args.episodes),
            workers,
            max_sim_s=args.max_sim_s,
            keep_dir=args.keep_runs,
            sim_options=tuple(options),
            tree_settings=tuple(settings.items()),
        )
        figures = {policy: aggregate(recs) for policy, recs in records.items()}
        notes = [line for policy in policies for line in goal_notes(policy, figures[policy])]
        table = Table(title=f"clear-then-grasp: {args.episodes} seed(s) from {args.seed}, {workers} worker(s)")
        for column in (
            "policy",
            "n",
            "completion [95% CI]",
            "solvable: completion",
            "relocations (oracle min)",
            "unnecessary",
            "new interf.",
            "disturbed",
            "sim s",
            "wall s",
            "RT",
        ):
            table.add_column(column, justify="right")
        for policy in policies:
            f = figures[policy]
            low, high = f["completion_ci95"]
            table.add_row(
                policy,
                str(f["episodes_run"]),
                f"{f['completion_rate']:.2f} [{low:.2f}, {high:.2f}]",
                f"{f['solvable_scenes']}: {f['completion_rate_solvable']:.2f}" if f["completion_rate_solvable"] is not None else "0: -",
                f"{f['mean_relocations']:.2f} ({f['oracle_mean_minimum']:.2f})",
                str(f["unnecessary_relocations"]),
                str(f["new_interferences"]),
                str(f["disturbed_objects"]),
                f"{f['mean_sim_time_s']:.1f}",
                f"{f['wall_s_per_episode']:.1f}",
                f"{f['realtime_median']:.1f}x" if f["realtime_median"] is not None else "-",
            )
        for policy in policies:
            for reason, count in figures[policy]["failures"].items():
                notes.append(f"failures {policy}: {count} x {reason}")
        data = {
            "benchmark": self.name,
            "seed": int(args.seed),
            "episodes_wanted": int(args.episodes),
            "workers": workers,
            "max_sim_s": args.max_sim_s,
            "sim_options": dict(options),
            "tree_settings": settings,
            "policies": figures,
            "paper": {"experiment": "Fig. 7: an apple, two interfering cups moved in sequence, then the grasp; no figures reported"},
            "goals": GOALS,
            "wall_s": round(time.perf_counter() - began, 3),
        }
        return BenchResult(data, table, notes)


BENCHMARK = ClearThenGraspBench()
"""The object the ``clutterbt.benchmarks`` entry point ``clear-then-grasp`` names."""
