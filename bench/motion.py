"""``clutterbt bench motion``: what the motion skills cost in the bin scene (plan, time, sweep, suction).

The sim is used only to get frames: full-bin scenes of seeds ``S, S+1, ...`` (``--scenes``), one
head-camera frame each, through ``estimate_scene`` (proposed). Everything planned sees only that
:class:`~clutterbt.skills.find_in_bin.perception.types.SceneEstimate` (its cloud as obstacles, its objects as
targets) and the robot's description, as the skills do at run time.

- **plan**: one :class:`~clutterbt.skills.core.planning.scene.PlanningScene` (the bin world's workspace) per frame,
  obstacles from ``est.cloud``. For every estimated object a pre-grasp pose: the nozzle pointing
  straight down (:func:`~clutterbt.skills.find_in_bin.handling.suction.nozzle_pose` with normal +z), ``PREGRASP_M``
  above the object's top surface (the highest of its surfaces' points; x-y at their centroid). Its goal
  is :func:`~clutterbt.skills.core.planning.kinematics.solve_ik` seeded at home with the rotation about
  the nozzle free (a suction cup does not care about yaw). A goal that has no IK solution or is in
  collision is not a query; each remaining goal gives two queries, home -> goal and goal -> home,
  planned by :func:`~clutterbt.skills.core.planning.motion.plan_joint_path` (RRTConnect, 1 s, on
  ``lambda q: scene.is_valid("right", q)``). ``plan_ms`` is the median wall time of the successful
  queries; ``plan_success_rate`` = successes / queries.
- **ompl** (profile): in this scene most of those queries are answered by the straight-line fast path
  without OMPL (``straight_line_share``). So that the figure also says what a query costs when the
  straight line is blocked, the same queries are given to OMPL directly (``motion._solve_with_ompl``,
  the function :func:`plan_joint_path` calls after the straight line failed, then its dense
  re-check), twice with the same seed: without and with simplification. Same seed, same raw path, so
  the difference is the simplifier's cost. The validity function is wrapped to count and time its
  calls, so the profile splits the wall time into sampling, simplification, re-check and the share
  spent inside ``is_valid``.
- **timing**: :func:`~clutterbt.skills.core.planning.timing.benchmark_timing`: Ruckig timing of a seeded
  random 10-waypoint path of the right arm's 6 joints, median of 200 runs.
- **sweep**: :func:`~clutterbt.skills.find_in_bin.handling.sweep.choose_sweep` with ``score_both=False`` per
  criterion on every frame's estimate, ``SWEEP_REPEATS`` timed calls each after one warm-up; median.
- **suction** (informative): :func:`~clutterbt.skills.find_in_bin.handling.suction.plan_suction` from home for
  each object whose top-ranked model probability is >= ``SUCTION_MIN_PROBABILITY``. It resets the
  scene's obstacles itself, so it runs after the plan queries.

JSON keys: docs/benchmarks.md, section "motion".
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from clutterbt.executive.bench.base import BenchResult, median, progress_bar
from numpy.typing import NDArray
from rich.table import Table

if TYPE_CHECKING:
    from clutterbt.backends.robot_model import RobotModel
    from clutterbt.backends.workspace import BinGeometry, Workspace
    from clutterbt.skills.core.planning.scene import PlanningScene
    from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate

__all__ = ["BENCHMARK", "TARGETS_MS", "MotionBench", "MotionStats", "pregrasp_pose", "summarize"]

FloatArray = NDArray[np.float64]

ARM = "right"
"""HIRO's suction arm: the arm every query plans for."""
PLANNER = "RRTConnect"
PLAN_TIMEOUT_S = 1.0
PREGRASP_M = 0.06
"""Pre-grasp height above an object's top surface, m (the suction approach distance)."""
SWEEP_REPEATS = 3
"""Timed ``choose_sweep`` calls per frame and criterion (after one warm-up)."""
SUCTION_MIN_PROBABILITY = 0.5
TIMING_RUNS = 200

TARGETS_MS: dict[str, float] = {"plan_ms": 50.0, "timing_ms": 1.0, "sweep_ms.criterion1": 200.0, "sweep_ms.criterion2": 20.0}
"""The issue's targets (upper bounds), by figure."""


@dataclass
class MotionStats:
    """Raw samples of a run, before :func:`summarize` turns them into figures.

    Attributes:
        objects: estimated objects over all frames.
        goals_no_ik: pre-grasp poses without an IK solution.
        goals_in_collision: pre-grasp IK solutions in collision.
        plan_ms: wall ms of each successful query.
        plan_failures: reasons of the failed queries.
        straight: how many successes came from the straight-line fast path.
        ompl_solve_ms, ompl_simplify_ms, ompl_recheck_ms: per query forced through OMPL: sampling
            (solve without simplification), the simplifier's extra cost, the dense re-check.
        ompl_total_ms: per query, solve + simplify + re-check (what plan_joint_path would take).
        ompl_failures: queries OMPL did not solve within the timeout.
        ompl_check_ms, ompl_checks: per query, ms inside ``is_valid`` and its call count (solve
            with simplification, plus the re-check).
        ompl_waypoints_raw, ompl_waypoints: waypoints of the raw and the simplified paths.
        sweep_ms: criterion -> wall ms of each timed call.
        suction_ms: wall ms of each plan_suction call; suction_ok: whether it returned a plan.
        suction_ok_aligned: the same objects planned with the normal-aligned approach only
            (``SuctionParams(tilt_deg=())``, the paper's), side by side.
        timing_ms: the timing benchmark's median.
    """

    objects: int = 0
    goals_no_ik: int = 0
    goals_in_collision: int = 0
    plan_ms: list[float] = field(default_factory=list)
    plan_failures: list[str] = field(default_factory=list)
    straight: int = 0
    ompl_solve_ms: list[float] = field(default_factory=list)
    ompl_simplify_ms: list[float] = field(default_factory=list)
    ompl_recheck_ms: list[float] = field(default_factory=list)
    ompl_total_ms: list[float] = field(default_factory=list)
    ompl_failures: int = 0
    ompl_check_ms: list[float] = field(default_factory=list)
    ompl_checks: list[int] = field(default_factory=list)
    ompl_waypoints_raw: list[int] = field(default_factory=list)
    ompl_waypoints: list[int] = field(default_factory=list)
    sweep_ms: dict[int, list[float]] = field(default_factory=lambda: {1: [], 2: []})
    suction_ms: list[float] = field(default_factory=list)
    suction_ok: list[bool] = field(default_factory=list)
    suction_ok_aligned: list[bool] = field(default_factory=list)
    timing_ms: float = math.nan

    @property
    def queries(self) -> int:
        """Plan queries (two per reachable, collision-free goal)."""
        return len(self.plan_ms) + len(self.plan_failures)


class _Counted:
    """A validity function that counts and times its calls (the profile's "inside is_valid")."""

    def __init__(self, is_valid: Callable[[FloatArray], bool]) -> None:
        self.is_valid = is_valid
        self.calls = 0
        self.seconds = 0.0

    def __call__(self, q: FloatArray) -> bool:
        began = time.perf_counter()
        ok = self.is_valid(q)
        self.seconds += time.perf_counter() - began
        self.calls += 1
        return ok


def pregrasp_pose(obj: ObjectEstimate, height_m: float = PREGRASP_M) -> FloatArray | None:
    """``world_T_tool`` ``height_m`` above ``obj``'s top surface, nozzle down; None for an object without points.

    The top is the highest of the object's surface points (what the camera saw of it); x-y is
    the centroid of those points, so the nozzle is over the object's visible middle.
    """
    from clutterbt.skills.find_in_bin.handling.suction import nozzle_pose  # noqa: PLC0415 - heavy: imported when run

    parts = [np.asarray(s.surface.points, dtype=np.float64).reshape(-1, 3) for s in obj.surfaces]
    points = np.concatenate(parts) if parts else np.zeros((0, 3))
    if len(points) == 0:
        return None
    centre = np.array([*points[:, :2].mean(axis=0), points[:, 2].max() + height_m])
    return nozzle_pose(centre, np.array([0.0, 0.0, 1.0]), 0.0)


def capture_estimates(seed: int, scenes: int, advance: Callable[[int], None]) -> tuple[list[SceneEstimate], Workspace]:
    """``estimate_scene`` (proposed) of one head-camera frame of each full-bin scene ``seed, seed+1, ...``, and the bin world's workspace."""
    from clutterbt.backends.sim.factory import create  # noqa: PLC0415 - heavy: imported when run
    from clutterbt.skills.find_in_bin.perception.pipeline import estimate_scene  # noqa: PLC0415

    out: list[SceneEstimate] = []
    workspace: Workspace | None = None
    for k in range(scenes):
        backend = create({"world": "bin", "seed": seed + k})
        try:
            frame = backend.cameras["head"].capture()
            workspace = backend.workspace
        finally:
            backend.close()
        out.append(estimate_scene(frame, workspace=workspace))
        advance(1)
    assert workspace is not None
    return out, workspace


def _ompl_profile(
    stats: MotionStats, is_valid: Callable[[FloatArray], bool], start: FloatArray, goal: FloatArray, bounds: tuple[FloatArray, FloatArray], seed: int
) -> None:
    """Force one query through OMPL (module docstring, "ompl") and record its profile."""
    from clutterbt.skills.core.planning import motion  # noqa: PLC0415

    lower, upper = bounds
    resolution = 0.02  # plan_joint_path's default, which the plan queries use
    timed: dict[bool, tuple[float, FloatArray | None, FloatArray | None]] = {}
    counted = _Counted(is_valid)
    for simplify in (False, True):
        counted.calls, counted.seconds = 0, 0.0
        began = time.perf_counter()
        # The step plan_joint_path takes after the straight line failed (private: the profile needs it alone).
        raw, simplified = motion._solve_with_ompl(counted, start, goal, lower, upper, PLANNER, PLAN_TIMEOUT_S, seed, resolution, simplify)
        timed[simplify] = (time.perf_counter() - began, raw, simplified)
    solve_s, raw, _ = timed[False]
    full_s, raw_again, simplified = timed[True]
    if raw is None or raw_again is None:
        stats.ompl_failures += 1
        return
    path = simplified if simplified is not None else raw_again
    path[0], path[-1] = start, goal
    began = time.perf_counter()
    motion.first_invalid_segment(counted, path, resolution)
    recheck_s = time.perf_counter() - began
    stats.ompl_solve_ms.append(solve_s * 1e3)
    stats.ompl_simplify_ms.append(max(0.0, full_s - solve_s) * 1e3)
    stats.ompl_recheck_ms.append(recheck_s * 1e3)
    stats.ompl_total_ms.append((full_s + recheck_s) * 1e3)
    stats.ompl_check_ms.append(counted.seconds * 1e3)
    stats.ompl_checks.append(counted.calls)
    stats.ompl_waypoints_raw.append(len(raw))
    stats.ompl_waypoints.append(len(path))


def warm_up_ompl() -> None:
    """One toy query whose straight line is blocked: OMPL's import and first allocations are not timed."""
    from clutterbt.skills.core.planning.motion import plan_joint_path  # noqa: PLC0415

    def outside_disc(q: FloatArray) -> bool:
        return float(np.linalg.norm(q)) > 0.3

    lower, upper = np.full(2, -1.0), np.full(2, 1.0)
    plan_joint_path(outside_disc, np.array([-0.9, 0.0]), np.array([0.9, 0.0]), lower, upper, planner=PLANNER, timeout_s=PLAN_TIMEOUT_S)


def plan_queries(
    stats: MotionStats, scene: PlanningScene, model: RobotModel, estimate: SceneEstimate, *, max_goals: int | None, seed: int, profile: bool
) -> None:
    """The plan queries of one frame (module docstring, "plan"); with ``profile`` also the forced-OMPL ones."""
    from clutterbt.skills.core.planning.kinematics import arm_chain, solve_ik  # noqa: PLC0415
    from clutterbt.skills.core.planning.motion import plan_joint_path  # noqa: PLC0415

    joints = model.arms[ARM].joints
    lower = np.array([model.joint_limits[j].lower for j in joints])
    upper = np.array([model.joint_limits[j].upper for j in joints])
    home = np.array([model.home[j] for j in joints], dtype=np.float64)
    chain = arm_chain(model, ARM)
    scene.set_obstacles(estimate.cloud)

    def is_valid(q: FloatArray) -> bool:
        return scene.is_valid(ARM, q)

    goals = 0
    for obj in estimate.objects:
        if max_goals is not None and goals >= max_goals:
            break
        stats.objects += 1
        pose = pregrasp_pose(obj)
        ik = solve_ik(model, ARM, pose, home, chain=chain, free_axis_rotation=True, seed=seed) if pose is not None else None
        if ik is None or ik.q is None:
            stats.goals_no_ik += 1
            continue
        if not is_valid(ik.q):
            stats.goals_in_collision += 1
            continue
        goals += 1
        for start, goal in ((home, ik.q), (ik.q, home)):
            result = plan_joint_path(is_valid, start, goal, lower, upper, planner=PLANNER, timeout_s=PLAN_TIMEOUT_S, seed=seed)
            if result.ok:
                stats.plan_ms.append(result.planning_time_s * 1e3)
                stats.straight += result.planner == "straight-line"
            else:
                stats.plan_failures.append(result.reason)
            if profile:
                _ompl_profile(stats, is_valid, start, goal, (lower, upper), seed)


def time_sweeps(stats: MotionStats, estimate: SceneEstimate, container: BinGeometry, repeats: int = SWEEP_REPEATS) -> None:
    """``choose_sweep(estimate, c, container=container, score_both=False)`` per criterion: one warm-up, ``repeats`` timed."""
    from clutterbt.skills.find_in_bin.handling.sweep import choose_sweep  # noqa: PLC0415

    for criterion in (1, 2):
        choose_sweep(estimate, criterion, container=container, score_both=False)  # warm-up: first-touch caches, lazy imports
        for _ in range(repeats):
            began = time.perf_counter()
            choose_sweep(estimate, criterion, container=container, score_both=False)
            stats.sweep_ms[criterion].append((time.perf_counter() - began) * 1e3)


def time_suction(stats: MotionStats, scene: PlanningScene, model: RobotModel, estimate: SceneEstimate, max_objects: int | None) -> None:
    """``plan_suction`` from home for the objects whose top-ranked probability is >= ``SUCTION_MIN_PROBABILITY``."""
    from clutterbt.skills.core.planning.commands import PlanFailure  # noqa: PLC0415
    from clutterbt.skills.find_in_bin.handling.suction import SuctionParams, plan_suction  # noqa: PLC0415

    home = np.array([model.home[j] for j in model.arms[ARM].joints], dtype=np.float64)
    confident = [o for o in estimate.objects if o.ranked() and o.ranked()[0][1] >= SUCTION_MIN_PROBABILITY]
    aligned = SuctionParams(tilt_deg=())
    for obj in confident[:max_objects]:
        began = time.perf_counter()
        result = plan_suction(scene, estimate, obj, home, arm=ARM)
        stats.suction_ms.append((time.perf_counter() - began) * 1e3)
        stats.suction_ok.append(not isinstance(result, PlanFailure))
        stats.suction_ok_aligned.append(not isinstance(plan_suction(scene, estimate, obj, home, arm=ARM, params=aligned), PlanFailure))


def _med(values: Sequence[float], digits: int = 3) -> float | None:
    return round(median(values), digits) if values else None


def _rate(successes: int, total: int) -> float | None:
    return round(successes / total, 4) if total else None


def summarize(stats: MotionStats, scenes: int) -> dict[str, Any]:
    """The JSON figures of ``stats`` (keys: docs/benchmarks.md, "motion"); None where there were no samples."""
    ompl_total = sum(stats.ompl_total_ms)
    return {
        "plan_ms": _med(stats.plan_ms),
        "plan_success_rate": _rate(len(stats.plan_ms), stats.queries),
        "plan_queries": stats.queries,
        "straight_line_share": _rate(stats.straight, len(stats.plan_ms)),
        "goals": {"objects": stats.objects, "no_ik": stats.goals_no_ik, "in_collision": stats.goals_in_collision},
        "ompl": {
            "plan_ms": _med(stats.ompl_total_ms),
            "solve_ms": _med(stats.ompl_solve_ms),
            "simplify_ms": _med(stats.ompl_simplify_ms),
            "recheck_ms": _med(stats.ompl_recheck_ms),
            "simplify_share": round(sum(stats.ompl_simplify_ms) / ompl_total, 4) if ompl_total else None,
            "check_share": round(sum(stats.ompl_check_ms) / ompl_total, 4) if ompl_total else None,
            "checks": _med([float(n) for n in stats.ompl_checks], 1),
            "check_us": round(1e3 * sum(stats.ompl_check_ms) / sum(stats.ompl_checks), 2) if stats.ompl_checks else None,
            "waypoints_raw": _med([float(n) for n in stats.ompl_waypoints_raw], 1),
            "waypoints": _med([float(n) for n in stats.ompl_waypoints], 1),
            "success_rate": _rate(len(stats.ompl_total_ms), len(stats.ompl_total_ms) + stats.ompl_failures),
            "queries": len(stats.ompl_total_ms) + stats.ompl_failures,
        },
        "timing_ms": round(stats.timing_ms, 4),
        "sweep_ms": {f"criterion{c}": _med(ms) for c, ms in stats.sweep_ms.items()},
        "suction_plan_ms": _med(stats.suction_ms),
        "suction_success_rate": _rate(sum(stats.suction_ok), len(stats.suction_ok)),
        "suction_success_rate_aligned": _rate(sum(stats.suction_ok_aligned), len(stats.suction_ok_aligned)),
        "suction_objects": len(stats.suction_ok),
        "scenes": scenes,
        "targets_ms": dict(TARGETS_MS),
    }


def _fmt(value: float | None, unit: str = "") -> str:
    if value is None:
        return "-"
    return f"{value:.3g}{unit}" if abs(value) < 10 else f"{value:.1f}{unit}"


def _table(figures: dict[str, Any]) -> Table:
    ompl = figures["ompl"]
    table = Table(title=f"motion: bin, {figures['scenes']} frame(s), right arm")
    for column in ("figure", "value", "target"):
        table.add_column(column, justify="right")

    def target(key: str) -> str:
        return f"<= {TARGETS_MS[key]:g} ms" if key in TARGETS_MS else "-"

    table.add_row("plan_ms", _fmt(figures["plan_ms"]), target("plan_ms"))
    table.add_row("plan_success_rate", _fmt(figures["plan_success_rate"]), "-")
    table.add_row("plan_queries", str(figures["plan_queries"]), "-")
    table.add_row("straight_line_share", _fmt(figures["straight_line_share"]), "-")
    table.add_section()
    for key in (
        "plan_ms",
        "solve_ms",
        "simplify_ms",
        "recheck_ms",
        "simplify_share",
        "check_share",
        "check_us",
        "waypoints_raw",
        "waypoints",
        "success_rate",
    ):
        table.add_row(f"ompl.{key}", _fmt(ompl[key]), "-")
    table.add_section()
    table.add_row("timing_ms", _fmt(figures["timing_ms"]), target("timing_ms"))
    for c in (1, 2):
        key = f"sweep_ms.criterion{c}"
        table.add_row(key, _fmt(figures["sweep_ms"][f"criterion{c}"]), target(key))
    table.add_section()
    table.add_row("suction_plan_ms", _fmt(figures["suction_plan_ms"]), "-")
    table.add_row("suction_success_rate", _fmt(figures["suction_success_rate"]), "-")
    table.add_row("suction_success_rate_aligned", _fmt(figures["suction_success_rate_aligned"]), "-")
    table.add_row("suction_objects", str(figures["suction_objects"]), "-")
    return table


class MotionBench:
    """The benchmark object named by the ``clutterbt.benchmarks`` entry point ``motion``."""

    name = "motion"
    help = "motion skills in the bin scene: joint plan (RRTConnect) from home to pre-grasps, Ruckig timing, sweep choice, suction planning"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--scenes", type=int, default=5, help="full-bin scenes (consecutive seeds from --seed) (default 5)")
        parser.add_argument("--max-goals", type=int, default=None, help="pre-grasp goals planned per scene (default: every reachable object)")
        parser.add_argument("--max-suction", type=int, default=None, help="objects suction-planned per scene (default: every confident object)")
        parser.add_argument("--no-profile", action="store_true", help="skip the forced-OMPL profile (the ompl.* keys are then null)")

    def run(self, args: argparse.Namespace) -> BenchResult:
        from clutterbt.backends.robot_model import hiro_model  # noqa: PLC0415 - heavy: imported when run
        from clutterbt.skills.core.planning.scene import PlanningScene  # noqa: PLC0415
        from clutterbt.skills.core.planning.timing import benchmark_timing  # noqa: PLC0415

        scenes = max(1, int(args.scenes))
        seed = int(args.seed)
        max_goals = getattr(args, "max_goals", None)
        max_suction = getattr(args, "max_suction", None)
        profile = not getattr(args, "no_profile", False)
        began = time.perf_counter()
        stats = MotionStats()
        model = hiro_model()
        # Frames, then per frame: plan queries, sweeps, suction; then the timing benchmark.
        with progress_bar("motion", 2 * scenes + 1) as advance:
            estimates, workspace = capture_estimates(seed, scenes, advance)
            assert workspace.container is not None
            scene = PlanningScene.create(model, workspace)
            warm_up_ompl()
            try:
                for estimate in estimates:
                    plan_queries(stats, scene, model, estimate, max_goals=max_goals, seed=seed, profile=profile)
                    time_sweeps(stats, estimate, workspace.container)
                    time_suction(stats, scene, model, estimate, max_suction)
                    advance(1)
            finally:
                scene.close()
            stats.timing_ms = benchmark_timing(TIMING_RUNS, waypoints=10, seed=seed)
            advance(1)
        elapsed = time.perf_counter() - began
        figures = summarize(stats, scenes)
        figures["wall_s"] = round(elapsed, 2)
        missed = [key for key, bound in TARGETS_MS.items() if (value := _lookup(figures, key)) is None or value > bound]
        notes = [
            f"{scenes} full-bin scene(s) of seeds {seed}..{seed + scenes - 1}, {elapsed:.0f} s; plan queries home <-> pre-grasp ({PREGRASP_M * 100:g} cm above each "
            f"object, nozzle down), {PLANNER}, {PLAN_TIMEOUT_S:g} s timeout; goals: {stats.objects} objects, {stats.goals_no_ik} without IK, "
            f"{stats.goals_in_collision} in collision.",
            "ompl.*: the same queries forced through OMPL (past the straight-line fast path): solve = sampling, simplify = the simplifier's extra cost, "
            "check_share = time inside is_valid.",
            "targets missed: " + (", ".join(missed) if missed else "none"),
        ]
        if stats.plan_failures:
            notes.append(f"plan failures ({len(stats.plan_failures)}): {stats.plan_failures[0]}")
        return BenchResult(figures, _table(figures), notes)


def _lookup(figures: dict[str, Any], dotted: str) -> float | None:
    value: Any = figures
    for part in dotted.split("."):
        value = value.get(part) if isinstance(value, dict) else None
    return float(value) if isinstance(value, int | float) else None


BENCHMARK = MotionBench()
"""The object the ``clutterbt.benchmarks`` entry point ``motion`` names."""
