"""``clutterbt bench identify`` and ``clutterbt bench perceive-speed``: paper A's Table I and the pipeline's cost.

**Uses the sim oracle.** This is a benchmark, not a skill: it imports
:mod:`clutterbt.backends.sim.oracle` (inside :func:`_scene_cases`, when it runs) to SCORE what
perception says against the simulation's ground truth. Nothing else in ``skills.perception``
imports the oracle, and nothing in here is used by a skill.

identify (Sec. III-D, Table I): full-bin scenes of seeds ``S, S+1, ...`` (the default bin scene:
4 copies of each of the 7 block models), one head-camera frame each, run through
``estimate_scene`` with ``method="proposed"`` and ``method="no_occlusion_aware"`` on the same frame,
both with every object model a candidate (``colour_prior=False``: the paper's scenes were one
colour), and once more proposed with the colour prior, as the executive runs it (row ``proposed_colour``).
For every block the oracle gives its visible fraction (pixels visible / pixels rendered alone): an
**occluded** case when 0.20 <= f <= 0.80, an **un-occluded** case when f >= 0.95, else not counted
(:func:`classify_case`). Cases are collected per model until each has ``--cases`` of both kinds or
``--max-scenes`` scenes are used. A case is correct at top-k when the estimated object whose pixels
overlap the block's segmentation mask most has the block's model within its first k ranks; no
overlapping estimate = wrong (:func:`score_case`).

perceive-speed: the whole pipeline (``estimate_scene``, proposed) on 512 x 424 head-camera frames
of full bins of several seeds, single-threaded: OMP / MKL / OpenBLAS / numexpr thread variables set
to 1 before the pipeline is imported, ``cv2.setNumThreads(1)``, ``torch.set_num_threads(1)`` when
torch is loaded, and open3d (which reads ``OMP_NUM_THREADS`` when first imported) not imported before
the variables are set (numpy's BLAS, when already loaded by the CLI, keeps its pool; the pipeline does
no large matrix products). One warm-up call, then the median over ``--frames`` (>= 20 for the
documented figure) calls of the wall time and of each per-stage timing the pipeline reports.

JSON keys: docs/benchmarks.md, sections "identify" and "perceive-speed".
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import time
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any, Literal, Protocol, TypeAlias

import numpy as np
from clutterbt.executive.bench.base import BenchResult, median, progress_bar, track
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from numpy.typing import NDArray
from rich.table import Table

__all__ = [
    "BENCHMARK",
    "METHODS",
    "PAPER_TABLE_I",
    "SPEED_BENCHMARK",
    "Case",
    "IdentifyBench",
    "PerceiveSpeedBench",
    "classify_case",
    "match_estimate",
    "score_case",
    "tally",
]

CaseKind: TypeAlias = Literal["occluded", "unoccluded"]

METHODS: tuple[str, ...] = ("proposed", "no_occlusion_aware", "proposed_colour")
"""The rows per sub-table: Table I's two methods as the paper ran them (every object model a
candidate, the paper's scenes being one colour), then the proposed method as the executive runs it,
with the colour prior (only the models made in the object's colour)."""
METHOD_LABELS: dict[str, str] = {"proposed": "Proposed", "no_occlusion_aware": "No occlusion-aware", "proposed_colour": "Proposed + colour prior"}
VARIANTS: dict[str, tuple[str, bool]] = {
    "proposed": ("proposed", False),
    "no_occlusion_aware": ("no_occlusion_aware", False),
    "proposed_colour": ("proposed", True),
}
"""Row -> (``estimate_scene`` method, ``PerceptionParams.colour_prior``)."""
KINDS: tuple[CaseKind, ...] = ("unoccluded", "occluded")

OCCLUDED_RANGE = (0.20, 0.80)
"""Visible fractions (inclusive) of an occluded case."""
UNOCCLUDED_MIN = 0.95
"""Least visible fraction of an un-occluded case."""

MODEL_IDS: tuple[int, ...] = (1, 2, 3, 4, 5, 6, 7)
"""The block models of Table I's columns."""

PAPER_TABLE_I: dict[str, dict[str, tuple[int, ...]]] = {
    "a": {"proposed": (21, 7, 10, 23, 22, 12, 17), "no_occlusion_aware": (21, 7, 14, 23, 22, 10, 16)},
    "b": {"proposed": (9, 4, 10, 22, 27, 4, 13), "no_occlusion_aware": (6, 0, 8, 4, 15, 7, 5)},
    "c": {"proposed": (27, 24, 23, 23, 23, 12, 17), "no_occlusion_aware": (28, 22, 23, 23, 22, 10, 16)},
    "d": {"proposed": (9, 18, 17, 26, 27, 10, 13), "no_occlusion_aware": (12, 4, 20, 14, 15, 10, 5)},
}
"""Paper A's Table I: correct cases out of 30 per object model 1-7, per sub-table and method."""

SUB_TABLES: tuple[tuple[str, str, CaseKind, int], ...] = (
    ("a", "top-1, un-occluded", "unoccluded", 1),
    ("b", "top-1, occluded", "occluded", 1),
    ("c", "top-3, un-occluded", "unoccluded", 3),
    ("d", "top-3, occluded", "occluded", 3),
)

SPEED_SEEDS = 4
"""Full-bin scenes (consecutive seeds) whose frames perceive-speed cycles through."""
SPEED_TARGET_MS = 100.0
SPEED_AIM_MS = 33.0
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS")


class _Estimate(Protocol):
    def __call__(
        self, frame: Any, *, workspace: Any, method: str = ..., params: Any = ..., timings: dict[str, float] | None = ...
    ) -> SceneEstimate: ...


# -- scoring (pure) ------------------------------------------------------------------------------


def classify_case(visible_fraction: float) -> CaseKind | None:
    """``occluded`` for 20-80 % visible (inclusive), ``unoccluded`` for >= 95 %, None (not counted) otherwise."""
    if visible_fraction >= UNOCCLUDED_MIN:
        return "unoccluded"
    if OCCLUDED_RANGE[0] <= visible_fraction <= OCCLUDED_RANGE[1]:
        return "occluded"
    return None


def match_estimate(objects: Sequence[ObjectEstimate], truth_mask: NDArray[np.bool_]) -> ObjectEstimate | None:
    """The estimated object whose pixels overlap ``truth_mask`` (H, W) most; None when none overlaps.

    Ties go to the earlier object. Pixels outside the image are ignored; a pixel listed twice in an
    object counts once.
    """
    height, width = truth_mask.shape
    best: ObjectEstimate | None = None
    best_overlap = 0
    for obj in objects:
        pixels = np.asarray(obj.pixels, dtype=np.int64).reshape(-1, 2)
        inside = (pixels[:, 0] >= 0) & (pixels[:, 0] < height) & (pixels[:, 1] >= 0) & (pixels[:, 1] < width)
        pixels = pixels[inside]
        if len(pixels) == 0:
            continue
        flat = np.unique(pixels[:, 0] * width + pixels[:, 1])
        overlap = int(truth_mask.reshape(-1)[flat].sum())
        if overlap > best_overlap:
            best, best_overlap = obj, overlap
    return best


def score_case(objects: Sequence[ObjectEstimate], truth_mask: NDArray[np.bool_], model: int, ks: Iterable[int] = (1, 3)) -> dict[int, bool]:
    """Whether the best-overlapping estimate has ``model`` within its first k ranks, per k (undetected: all False)."""
    match = match_estimate(objects, truth_mask)
    ranks = [m for m, _ in match.ranked()] if match is not None else []
    return {k: model in ranks[:k] for k in ks}


@dataclass(frozen=True)
class Case:
    """One counted block in one frame.

    Attributes:
        seed: the scene's seed.
        body_id: the block's body.
        model: its object model id.
        kind: ``occluded`` or ``unoccluded``.
        visible_fraction: the oracle's figure.
        correct: method -> {k: correct at top-k}.
    """

    seed: int
    body_id: int
    model: int
    kind: CaseKind
    visible_fraction: float
    correct: dict[str, dict[int, bool]]


def score_scene(
    seed: int,
    estimates: Mapping[str, SceneEstimate],
    segmentation: NDArray[np.integer[Any]],
    blocks: Iterable[tuple[int, int, float]],
) -> list[Case]:
    """The counted cases of one frame: ``blocks`` are (body id, model id, visible fraction)."""
    cases: list[Case] = []
    for body, model, fraction in blocks:
        kind = classify_case(fraction)
        if kind is None:
            continue
        mask = np.asarray(segmentation == body)
        correct = {method: score_case(estimate.objects, mask, model) for method, estimate in estimates.items()}
        cases.append(Case(seed, body, model, kind, fraction, correct))
    return cases


@dataclass
class Tally:
    """Cases kept per (model, kind), at most ``quota`` each."""

    quota: int
    cases: dict[tuple[int, CaseKind], list[Case]]

    def add(self, new: Iterable[Case]) -> None:
        """Keep each case whose (model, kind) still has room."""
        for case in new:
            kept = self.cases.setdefault((case.model, case.kind), [])
            if len(kept) < self.quota:
                kept.append(case)

    def full(self, models: Iterable[int]) -> bool:
        """Whether every model has ``quota`` cases of both kinds."""
        return all(len(self.cases.get((m, kind), [])) >= self.quota for m in models for kind in KINDS)

    def count(self, model: int, kind: CaseKind, method: str | None = None, k: int | None = None) -> int:
        """Cases of (model, kind); with ``method`` and ``k``, those correct at top-k."""
        kept = self.cases.get((model, kind), [])
        if method is None or k is None:
            return len(kept)
        return sum(case.correct[method][k] for case in kept)


def tally(quota: int, cases: Iterable[Case]) -> Tally:
    """A :class:`Tally` of ``cases`` (in order, at most ``quota`` per model and kind)."""
    out = Tally(quota, {})
    out.add(cases)
    return out


def identify_figures(result: Tally, models: Sequence[int]) -> dict[str, Any]:
    """``methods`` (fractions over all models' cases) and ``per_object`` (counts) of the JSON."""
    methods: dict[str, Any] = {}
    per_object: dict[str, Any] = {str(m): {} for m in models}
    for method in METHODS:
        methods[method] = {}
        for kind in KINDS:
            total = sum(result.count(m, kind) for m in models)
            methods[method][kind] = {
                f"top{k}": (round(sum(result.count(m, kind, method, k) for m in models) / total, 4) if total else None) for k in (1, 3)
            }
            methods[method][kind]["cases"] = total
            for m in models:
                per_object[str(m)].setdefault(method, {})[kind] = {
                    "top1": result.count(m, kind, method, 1),
                    "top3": result.count(m, kind, method, 3),
                    "cases": result.count(m, kind),
                }
    return {"methods": methods, "per_object": per_object}


# -- running ---------------------------------------------------------------------------------


def _pipeline() -> _Estimate:
    """``estimate_scene`` of :mod:`clutterbt.skills.find_in_bin.perception.pipeline` (imported when run)."""
    module = importlib.import_module("clutterbt.skills.find_in_bin.perception.pipeline")
    estimate: _Estimate = module.estimate_scene
    return estimate


def _scene_cases(seed: int, estimator: _Estimate | None = None) -> list[Case]:
    """Build the bin scene of ``seed``, capture the head camera, run every row's method (:data:`VARIANTS`), score every block."""
    from clutterbt.backends.sim.factory import create  # noqa: PLC0415 - heavy: imported when run
    from clutterbt.backends.sim.oracle import SimOracle  # noqa: PLC0415 - benchmark-only ground truth
    from clutterbt.skills.find_in_bin.perception.pipeline import PerceptionParams  # noqa: PLC0415 - heavy: imported when run

    estimate = estimator or _pipeline()
    backend = create({"world": "bin", "seed": seed})
    try:
        frame = backend.cameras["head"].capture()
        estimates = {
            row: estimate(frame, workspace=backend.workspace, method=method, params=PerceptionParams(colour_prior=prior))
            for row, (method, prior) in VARIANTS.items()
        }
        with SimOracle(backend) as oracle:
            seg = oracle.segmentation("head")
            fractions = oracle.visibility("head")
            blocks = [(o.body_id, int(o.model), fractions[o.body_id]) for o in oracle.objects if o.kind == "block"]
        return score_scene(seed, estimates, seg, blocks)
    finally:
        backend.close()


def collect(seed: int, quota: int, max_scenes: int, workers: int, models: Sequence[int] = MODEL_IDS) -> tuple[Tally, int]:
    """Scenes ``seed, seed+1, ...`` until every model has ``quota`` cases of both kinds; (tally, scenes used).

    With ``workers`` > 1 scenes run in a spawned process pool (each with its own renderer); results
    are taken in seed order, so the tally is the same as with one worker.
    """
    result = tally(quota, [])
    used = 0
    with progress_bar("identify: scenes", max_scenes) as advance:
        if workers <= 1:
            estimator = _pipeline()
            for k in range(max_scenes):
                result.add(_scene_cases(seed + k, estimator))
                used += 1
                advance(1)
                if result.full(models):
                    break
            return result, used
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            pending: list[Future[list[Case]]] = []
            next_k = 0
            while used < max_scenes and not result.full(models):
                while len(pending) < workers and next_k < max_scenes:
                    pending.append(pool.submit(_scene_cases, seed + next_k))
                    next_k += 1
                result.add(pending.pop(0).result())
                used += 1
                advance(1)
            for future in pending:
                future.cancel()
    return result, used


def _cell(ours: int, cases: int, paper: int | None) -> str:
    return f"{ours}/{cases}" + (f" ({paper})" if paper is not None else "")


class IdentifyBench:
    """The benchmark object named by the ``clutterbt.benchmarks`` entry point ``identify``."""

    name = "identify"
    help = "paper A Table I in the sim: top-1/top-3 identification of occluded and un-occluded blocks, proposed vs no occlusion-aware"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--cases", type=int, default=30, help="occluded and un-occluded cases wanted per object model (default 30, as the paper)")
        parser.add_argument("--max-scenes", type=int, default=400, help="scene budget (default 400)")
        parser.add_argument("--workers", type=int, default=1, help="scene worker processes, each with its own renderer (default 1)")

    def run(self, args: argparse.Namespace) -> BenchResult:
        quota, max_scenes, workers = max(1, args.cases), max(1, args.max_scenes), max(1, args.workers)
        start = time.perf_counter()
        result, used = collect(args.seed, quota, max_scenes, workers)
        elapsed = time.perf_counter() - start
        figures: dict[str, Any] = {
            "cases_wanted": quota,
            "scenes_used": used,
            "max_scenes": max_scenes,
            "complete": result.full(MODEL_IDS),
            **identify_figures(result, MODEL_IDS),
            "paper": {sub: {m: list(v) for m, v in rows.items()} for sub, rows in PAPER_TABLE_I.items()},
            "wall_s": round(elapsed, 2),
        }
        table = Table(title=f"identify: Table I in the sim, correct/cases per object model (paper's of 30 in brackets), {used} scene(s)")
        table.add_column("table / method")
        for m in MODEL_IDS:
            table.add_column(str(m), justify="right")
        table.add_column("all", justify="right")
        for sub, title, kind, k in SUB_TABLES:
            table.add_row(f"({sub}) {title}", *[""] * (len(MODEL_IDS) + 1), style="bold")
            for method in METHODS:
                row = PAPER_TABLE_I[sub].get(method)
                cells = [
                    _cell(result.count(m, kind, method, k), result.count(m, kind), row[i] if row is not None else None)
                    for i, m in enumerate(MODEL_IDS)
                ]
                total = sum(result.count(m, kind) for m in MODEL_IDS)
                ours = sum(result.count(m, kind, method, k) for m in MODEL_IDS)
                cells.append(f"{ours}/{total}" + (f" ({sum(row)}/{30 * len(MODEL_IDS)})" if row is not None else ""))
                table.add_row(f"  {METHOD_LABELS[method]}", *cells)
            table.add_section()
        short = [f"{m}:{kind[:2]} {result.count(m, kind)}" for m in MODEL_IDS for kind in KINDS if result.count(m, kind) < quota]
        notes = [
            f"occluded: 20-80 % of the block's pixels visible; un-occluded: >= 95 % (oracle visible fraction); {used} scene(s) of seeds {args.seed}..{args.seed + used - 1}, {elapsed:.0f} s.",
            "correct at top-k: the estimate overlapping the block's segmentation most ranks its model within k; no overlapping estimate = wrong.",
        ]
        if short:
            notes.append(f"scene budget ran out before {quota} cases of every model and kind; short (model:kind count): {', '.join(short)}")
        return BenchResult(figures, table, notes)


# -- perceive-speed --------------------------------------------------------------------------


def single_threaded() -> dict[str, str]:
    """Set the thread variables, cv2 and (when loaded) torch to one thread; what was set, for the notes."""
    for variable in THREAD_VARIABLES:
        os.environ[variable] = "1"
    import cv2  # noqa: PLC0415 - heavy: imported when run

    cv2.setNumThreads(1)
    out = {variable: "1" for variable in THREAD_VARIABLES}
    out["cv2"] = str(cv2.getNumThreads())
    torch = importlib.import_module("torch") if importlib.util.find_spec("torch") is not None else None
    if torch is not None:
        torch.set_num_threads(1)
        out["torch"] = str(torch.get_num_threads())
    return out


def capture_frames(seed: int, scenes: int) -> tuple[list[Any], Any]:
    """One head-camera frame of the full bin of each of ``scenes`` consecutive seeds, and the bin world's workspace."""
    from clutterbt.backends.sim.factory import create  # noqa: PLC0415 - heavy: imported when run

    frames: list[Any] = []
    workspace: Any = None
    for k in track(range(scenes), "perceive-speed: capturing frames", scenes):
        backend = create({"world": "bin", "seed": seed + k})
        try:
            frames.append(backend.cameras["head"].capture())
            workspace = backend.workspace
        finally:
            backend.close()
    return frames, workspace


def time_pipeline(estimate: _Estimate, frames: Sequence[Any], workspace: Any, runs: int) -> tuple[list[float], dict[str, list[float]]]:
    """Wall ms per call and per-stage ms lists over ``runs`` calls cycling through ``frames`` in ``workspace`` (after one warm-up)."""
    estimate(frames[0], workspace=workspace, method="proposed")
    walls: list[float] = []
    stages: dict[str, list[float]] = {}
    for k in track(range(runs), "perceive-speed: estimate_scene", runs):
        timings: dict[str, float] = {}
        start = time.perf_counter()
        estimate(frames[k % len(frames)], workspace=workspace, method="proposed", timings=timings)
        walls.append((time.perf_counter() - start) * 1e3)
        for stage, ms in timings.items():
            stages.setdefault(stage, []).append(float(ms))
    return walls, stages


def _one_core_run(seed: int, scenes: int, runs: int) -> tuple[list[float], dict[str, list[float]], tuple[int, int]]:
    """The perceive-speed measurement, run in a spawned worker: pinned to one CPU, one thread everywhere."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    single_threaded()
    frames, workspace = capture_frames(seed, scenes)
    walls, stages = time_pipeline(_pipeline(), frames, workspace, runs)
    height, width = frames[0].depth.shape
    return walls, stages, (int(height), int(width))


class PerceiveSpeedBench:
    """The benchmark object named by the ``clutterbt.benchmarks`` entry point ``perceive-speed``."""

    name = "perceive-speed"
    help = "wall time of the whole perception pipeline on 512x424 full-bin frames, single-threaded, with per-stage medians"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--frames", type=int, default=30, help="timed pipeline runs (default 30; at least 20 for the documented figure)")
        parser.add_argument(
            "--scenes", type=int, default=SPEED_SEEDS, help=f"full-bin scenes (consecutive seeds) the frames cycle through (default {SPEED_SEEDS})"
        )

    def run(self, args: argparse.Namespace) -> BenchResult:
        threads = single_threaded()
        runs, scenes = max(1, args.frames), max(1, args.scenes)
        # A fresh spawned process, pinned to one CPU: its numpy starts with the one-thread variables
        # set above (this process loaded numpy before they were, so its BLAS pool has two threads).
        with ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn")) as pool:
            walls, stages, shape = pool.submit(_one_core_run, args.seed, scenes, runs).result()
        threads["cpu_affinity"] = "1 cpu" if hasattr(os, "sched_setaffinity") else "not pinned"
        figures: dict[str, Any] = {
            "median_ms": round(median(walls), 3),
            "max_ms": round(max(walls), 3),
            "stages": {f"{stage}_ms": round(median(ms), 3) for stage, ms in stages.items()},
            "runs": runs,
            "scenes": scenes,
            "frame_size": [int(shape[1]), int(shape[0])],
            "threads": threads,
            "target_ms": SPEED_TARGET_MS,
            "aim_ms": SPEED_AIM_MS,
        }
        table = Table(title=f"perceive-speed: estimate_scene (proposed), {shape[1]}x{shape[0]}, single-threaded, medians over {runs} runs")
        for column in ("figure", "ms", "target"):
            table.add_column(column, justify="right")
        table.add_row("median_ms", f"{median(walls):.1f}", f"<= {SPEED_TARGET_MS:g} (aim {SPEED_AIM_MS:g})")
        table.add_section()
        for stage, ms in stages.items():
            table.add_row(f"stages.{stage}_ms", f"{median(ms):.1f}", "-")
        notes = [
            f"{scenes} full-bin scene(s) of seeds {args.seed}..{args.seed + scenes - 1}, frames cycled; one warm-up call not timed; slowest run {max(walls):.1f} ms.",
            "single-threaded: " + ", ".join(f"{k}={v}" for k, v in threads.items()),
        ]
        return BenchResult(figures, table, notes)


BENCHMARK = IdentifyBench()
"""The object the ``clutterbt.benchmarks`` entry point ``identify`` names."""
SPEED_BENCHMARK = PerceiveSpeedBench()
"""The object the ``clutterbt.benchmarks`` entry point ``perceive-speed`` names."""
