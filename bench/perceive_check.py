"""Old and new perception side by side on the perceive-speed frames: same surfaces and identities, and the speed of each.

``python -m clutterbt.bench.perceive_check [--ref REF] [--scenes N] [--rounds R]`` loads paper A's
perception package (``skills/find_in_bin/perception`` and ``skills/core/perception/vec.py``) as it
was at the git revision ``REF`` (default :data:`REFERENCE`, the commit the speed work started
from) into a private module namespace, captures the perceive-speed benchmark's frames (full bins
of seeds ``seed..seed + N - 1``), and runs both pipelines on each frame:

- **equivalence** (:func:`compare_scenes`): per surface its kind, colour, pixel set, centroid,
  normal, axis, radius and boundary (within :data:`TOLERANCE_M`), its occlusion verdict, fit and
  probabilities; per object its surfaces and its ranked identities (probabilities within
  :data:`TOLERANCE_P`). Differences are listed one a line; none means identical.
- **speed** (:func:`time_side_by_side`): both pipelines interleaved (old, new, old, new...) in
  this one process, single-threaded and pinned to one CPU as the benchmark is, the wall time of
  each call and of each stage, and the CPU time of each call (less sensitive to other processes'
  load than wall time); medians.

The reference is read with ``git show REF:path`` (the module source, nothing is checked out), so
it needs the repository's history. Exit code 1 when a difference is found.
"""

from __future__ import annotations

import argparse
import importlib.abc
import importlib.machinery
import importlib.util
import os
import pickle
import re
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

__all__ = [
    "REFERENCE",
    "TOLERANCE_M",
    "TOLERANCE_P",
    "compare_scenes",
    "compare_surfaces",
    "detected_surfaces",
    "load_reference",
    "main",
    "time_side_by_side",
]

REFERENCE = "75e0edb"
"""The main-branch commit the perception speed work started from (perceive-speed 93-134 ms)."""

TOLERANCE_M = 1e-9
"""Geometry (m, or unit vectors) is equal within this: rounding of a reordered sum, no more."""
TOLERANCE_P = 1e-9
"""Probabilities are equal within this."""

_ROOT = Path(__file__).resolve().parents[1]
_PERCEPTION = "skills/find_in_bin/perception"
_VEC = "skills/core/perception/vec.py"
_NEW = "clutterbt.skills.find_in_bin.perception"


class _GitSource(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Serves ``<package>.<module>`` from the perception package's files at a git revision, imports rewritten to the package."""

    def __init__(self, package: str, ref: str, root: Path) -> None:
        self.package, self.ref, self.root = package, ref, root
        names = _git(root, "ls-tree", "--name-only", f"{ref}:{_PERCEPTION}").split()
        self.files = {Path(n).stem: f"{_PERCEPTION}/{n}" for n in names if n.endswith(".py") and n != "__init__.py"}
        self.files["vec"] = _VEC

    def find_spec(self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        if fullname == self.package:
            return importlib.machinery.ModuleSpec(fullname, self, is_package=True)
        head, _, name = fullname.rpartition(".")
        if head == self.package and name in self.files:
            return importlib.machinery.ModuleSpec(fullname, self)
        return None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return None

    def exec_module(self, module: ModuleType) -> None:
        if module.__name__ == self.package:
            module.__path__ = []
            return
        name = module.__name__.rpartition(".")[2]
        source = _git(self.root, "show", f"{self.ref}:{self.files[name]}")
        source = source.replace("clutterbt.skills.core.perception.vec", f"{self.package}.vec")
        source = re.sub(r"clutterbt\.skills\.find_in_bin\.perception\.(\w+)", rf"{self.package}.\1", source)
        exec(compile(source, f"{self.ref}:{self.files[name]}", "exec"), module.__dict__)


def _git(root: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(root), *args], check=True, capture_output=True, text=True).stdout


def load_reference(ref: str = REFERENCE, root: Path = _ROOT) -> ModuleType:
    """The reference revision's ``perception.pipeline`` module (its stages import each other, not the installed package)."""
    package = "_perception_at_" + re.sub(r"\W", "_", ref)
    if not any(isinstance(f, _GitSource) and f.package == package for f in sys.meta_path):
        sys.meta_path.insert(0, _GitSource(package, ref, root))
    return importlib.import_module(f"{package}.pipeline")


# -- equivalence -----------------------------------------------------------------------------


def _close(a: Any, b: Any, tol: float) -> bool:
    if a is None or b is None:
        return a is None and b is None
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return x.shape == y.shape and bool(np.all(np.abs(x - y) <= tol))


def _pixels(surface: Any) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in np.asarray(surface.pixels)}


def detected_surfaces(pipeline: ModuleType, frame: Any, workspace: Any) -> list[Any]:
    """Every surface a pipeline module's stages detect in ``frame`` (before identification drops any), with its defaults."""
    package = pipeline.__name__.rpartition(".")[0]
    colour, surfaces = importlib.import_module(f"{package}.colour"), importlib.import_module(f"{package}.surfaces")
    mask = colour.container_mask(frame, workspace.container, workspace.table)
    clusters = colour.colour_clusters(frame, mask, pipeline.default_db().colours)
    found: list[Any] = surfaces.detect_all_surfaces(frame, clusters, pipeline.PerceptionParams().surfaces)
    return found


def compare_surfaces(label: str, old: Sequence[Any], new: Sequence[Any]) -> list[str]:
    """Every difference between two frames' detected surfaces (old, new), one line each; empty when identical."""
    out: list[str] = []
    if len(old) != len(new):
        out.append(f"{label}: {len(old)} surfaces detected, now {len(new)}")
    for sa, sb in zip(old, new, strict=False):
        out.extend(_surface_differences(f"{label} surface {sa.id}", sa, sb))
    return out


def _surface_differences(where: str, sa: Any, sb: Any) -> list[str]:
    out: list[str] = []
    for name in ("id", "colour", "kind"):
        if getattr(sa, name) != getattr(sb, name):
            out.append(f"{where}: {name} {getattr(sa, name)!r} -> {getattr(sb, name)!r}")
    if _pixels(sa) != _pixels(sb):
        out.append(f"{where}: pixels differ ({len(sa.pixels)} -> {len(sb.pixels)}, {len(_pixels(sa) ^ _pixels(sb))} not shared)")
        return out
    for name in ("points", "centroid", "normal", "axis", "radius", "boundary"):
        if not _close(getattr(sa, name), getattr(sb, name), TOLERANCE_M):
            out.append(f"{where}: {name} differs beyond {TOLERANCE_M:g}")
    return out


def compare_scenes(label: str, old: Any, new: Any) -> list[str]:
    """Every difference between two ``SceneEstimate`` s of one frame (old, new), one line each; empty when identical."""
    out: list[str] = []
    old_ids = [i for o in old.objects for i in o.surfaces]
    new_ids = [i for o in new.objects for i in o.surfaces]
    if len(old_ids) != len(new_ids):
        out.append(f"{label}: {len(old_ids)} identified surfaces in objects, now {len(new_ids)}")
    for a, b in zip(old_ids, new_ids, strict=False):
        where = f"{label} surface {a.surface.id}"
        out.extend(_surface_differences(where, a.surface, b.surface))
        if a.occluded != b.occluded:
            out.append(f"{where}: occluded {a.occluded} -> {b.occluded}")
        fa = None if a.fit is None else (a.fit.shape, *a.fit.size_mm, a.fit.area_ratio)
        fb = None if b.fit is None else (b.fit.shape, *b.fit.size_mm, b.fit.area_ratio)
        if (fa is None) != (fb is None) or (fa is not None and fb is not None and (fa[0] != fb[0] or not _close(fa[1:], fb[1:], 1e-6))):
            out.append(f"{where}: fit {fa} -> {fb}")
        if a.probabilities.keys() != b.probabilities.keys() or not all(
            abs(a.probabilities[k] - b.probabilities[k]) <= TOLERANCE_P for k in a.probabilities
        ):
            out.append(f"{where}: surface probabilities {a.probabilities} -> {b.probabilities}")
    if len(old.objects) != len(new.objects):
        out.append(f"{label}: {len(old.objects)} objects, now {len(new.objects)}")
    for oa, ob in zip(old.objects, new.objects, strict=False):
        where = f"{label} object {oa.id}"
        if [s.surface.id for s in oa.surfaces] != [s.surface.id for s in ob.surfaces]:
            out.append(f"{where}: surfaces {[s.surface.id for s in oa.surfaces]} -> {[s.surface.id for s in ob.surfaces]}")
        ra, rb = oa.ranked(), ob.ranked()
        if [m for m, _ in ra] != [m for m, _ in rb] or not _close([p for _, p in ra], [p for _, p in rb], TOLERANCE_P):
            out.append(f"{where}: ranked {ra} -> {rb}")
        if not _close(oa.pose, ob.pose, TOLERANCE_M) or not _close(oa.extent, ob.extent, TOLERANCE_M):
            out.append(f"{where}: pose or extent differs beyond {TOLERANCE_M:g}")
    if not _close(old.cloud, new.cloud, 0.0):
        out.append(f"{label}: cloud differs")
    return out


# -- speed -----------------------------------------------------------------------------------


@dataclass
class Timing:
    """Per pipeline: wall ms per call, CPU ms per call, and ms per stage per call (wall, or CPU with ``cpu_stages``)."""

    wall: list[float]
    cpu: list[float]
    stages: dict[str, list[float]]


class _ThreadClock:
    """Stands in for a pipeline module's ``time``: its stage clock (``perf_counter``) reads the thread's CPU time."""

    perf_counter = staticmethod(time.thread_time)


def time_side_by_side(
    pipelines: dict[str, ModuleType], frames: Sequence[Any], workspace: Any, rounds: int, *, cpu_stages: bool = False
) -> dict[str, Timing]:
    """Each pipeline module's ``estimate_scene`` on every frame ``rounds`` times, interleaved (frame by frame, in turn); one warm-up call each.

    ``cpu_stages``: the per-stage figures are CPU time (the module's clock swapped for the
    thread's CPU clock while timing): another process's load stretches wall time, much less CPU time.
    """
    out = {name: Timing([], [], {}) for name in pipelines}
    for pipeline in pipelines.values():
        pipeline.estimate_scene(frames[0], workspace=workspace, method="proposed")
    clocks = {name: vars(pipeline)["time"] for name, pipeline in pipelines.items()}
    try:
        for pipeline in pipelines.values():
            if cpu_stages:
                vars(pipeline)["time"] = _ThreadClock
        for _ in range(rounds):
            for frame in frames:
                for name, pipeline in pipelines.items():
                    timings: dict[str, float] = {}
                    cpu, wall = time.thread_time(), time.perf_counter()
                    pipeline.estimate_scene(frame, workspace=workspace, method="proposed", timings=timings)
                    out[name].wall.append((time.perf_counter() - wall) * 1e3)
                    out[name].cpu.append((time.thread_time() - cpu) * 1e3)
                    for stage, ms in timings.items():
                        out[name].stages.setdefault(stage, []).append(ms)
    finally:
        for name, pipeline in pipelines.items():
            vars(pipeline)["time"] = clocks[name]
    return out


def _median(values: Sequence[float]) -> float:
    return float(np.median(values)) if len(values) else float("nan")


def _floor(values: Sequence[float], frames: int) -> float:
    """Mean over the frames of each frame's least value (``values`` round by round, ``frames`` a round)."""
    by_frame = np.asarray(values, dtype=np.float64).reshape(-1, frames)
    return float(by_frame.min(axis=0).mean())


def main(argv: Sequence[str] | None = None) -> int:
    """The command line (module docstring); 0 when identical, 1 when a difference was found."""
    parser = argparse.ArgumentParser(prog="python -m clutterbt.bench.perceive_check", description=__doc__.splitlines()[0])
    parser.add_argument("--ref", default=REFERENCE, help=f"git revision of the reference perception (default {REFERENCE})")
    parser.add_argument("--seed", type=int, default=0, help="first scene seed (default 0, as perceive-speed)")
    parser.add_argument("--scenes", type=int, default=4, help="full-bin scenes (default 4, as perceive-speed)")
    parser.add_argument("--rounds", type=int, default=0, help="timed rounds over the frames, old and new interleaved (default 0: no timing)")
    parser.add_argument(
        "--cache", type=Path, help="a pickle of the captured frames: read when it exists, else written (saves the ~5 s a scene of capturing)"
    )
    parser.add_argument("--cpu-stages", action="store_true", help="per-stage figures in CPU time instead of wall time")
    parser.add_argument("--no-check", action="store_true", help="skip the equivalence check (timing only)")
    parser.add_argument("--methods", default="proposed,no_occlusion_aware", help="methods compared (comma-separated)")
    args = parser.parse_args(argv)

    from clutterbt.bench.identify import capture_frames, single_threaded  # noqa: PLC0415 - heavy: imported when run

    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    single_threaded()
    reference = load_reference(args.ref)
    current = importlib.import_module(f"{_NEW}.pipeline")
    if args.cache is not None and args.cache.exists():
        frames, workspace = pickle.loads(args.cache.read_bytes())
    else:
        frames, workspace = capture_frames(args.seed, max(1, args.scenes))
        if args.cache is not None:
            args.cache.write_bytes(pickle.dumps((frames, workspace)))
    differences: list[str] = []
    counts = [0, 0, 0]
    for k, frame in enumerate([] if args.no_check else frames):
        old_surfaces, new_surfaces = detected_surfaces(reference, frame, workspace), detected_surfaces(current, frame, workspace)
        counts[2] += len(old_surfaces)
        differences.extend(compare_surfaces(f"seed {args.seed + k}", old_surfaces, new_surfaces))
        for method in args.methods.split(","):
            for prior in (True, False):
                label = f"seed {args.seed + k} {method}{' colour' if prior else ''}"
                old = reference.estimate_scene(frame, workspace=workspace, method=method, params=reference.PerceptionParams(colour_prior=prior))
                new = current.estimate_scene(frame, workspace=workspace, method=method, params=current.PerceptionParams(colour_prior=prior))
                counts[0] += sum(len(o.surfaces) for o in old.objects)
                counts[1] += len(old.objects)
                differences.extend(compare_scenes(label, old, new))
    if not args.no_check:
        print(
            f"equivalence: {len(frames)} frames, {counts[2]} surfaces detected; over the methods, {counts[0]} surfaces in {counts[1]} objects (reference {args.ref}):",
            "identical" if not differences else f"{len(differences)} differences",
        )
        for line in differences:
            print("  " + line)
    if args.rounds > 0:
        result = time_side_by_side({"old": reference, "new": current}, frames, workspace, args.rounds, cpu_stages=args.cpu_stages)
        calls = len(result["old"].wall)
        clock = "CPU" if args.cpu_stages else "wall"
        print(f"speed: medians over {calls} calls each, interleaved, one CPU, single-threaded (ms; stages in {clock} time)")
        stages = list(result["old"].stages)
        print(f"{'':>6} {'wall':>7} {'cpu':>7} " + " ".join(f"{s:>9}" for s in stages))
        for name, t in result.items():
            print(f"{name:>6} {_median(t.wall):7.1f} {_median(t.cpu):7.1f} " + " ".join(f"{_median(t.stages.get(s, [])):9.2f}" for s in stages))
        # Per frame the least over the rounds, averaged over the frames: the cost with the least interference.
        print(f"floor: per frame the least of the {args.rounds} rounds, mean over the {len(frames)} frames (ms)")
        for name, t in result.items():
            print(
                f"{name:>6} {_floor(t.wall, len(frames)):7.1f} {_floor(t.cpu, len(frames)):7.1f} "
                + " ".join(f"{_floor(t.stages.get(s, []), len(frames)):9.2f}" for s in stages)
            )
    return 1 if differences else 0


if __name__ == "__main__":
    sys.exit(main())
