"""``clutterbt bench soak``: seeded episodes of every shipped tree with random faults, counting what must never happen.

Each episode runs one shipped tree on the fault-injection wrapper (``backends/faults``) around a
stub driver playing frames recorded from the sim (``find_in_bin`` and ``find_in_bin_simple`` on the
HIRO, ``clear_then_grasp`` on the MICO2, whose fake fingers stall at the apple's width): seconds per
episode, on the benchmark executor (``--workers``, ``--executor``). Its faults:

- the *swept* fault of the tree (the vacuum not sealing for the HIRO trees, the fingers closing on
  nothing for the MICO2's) with probability r per opportunity, for each r of ``--rates``;
- background faults at realistic rates: dropped frames (5 %), protective stops (2 %), a lost seal or
  a slip (3 %), motions that never finish (0.5 %); in 5 % of the episodes a driver error at a random
  call, in 5 % a disconnect at a random time. All drawn from the episode's seed.

Counted: ``crashes`` (the run ended ERROR: a node raised, a bug; or the episode itself raised),
``hangs`` (the run hit its maximum duration instead of ending by the tree's own bounds),
``invariant_violations`` (episodes with an end-of-run check that did not hold), ``wrong_held``
(a SUCCESS holding something else than the target: needs ground truth, which the stub drivers do
not have, so it is ``null`` here and measured by the sim's benchmarks), and ``success_by_fault_rate``
(per tree and swept rate: episodes and successes). On recorded frames the HIRO can never see a
lifted block held (the frames do not change), so the HIRO trees' success rate is 0 by construction:
for them the soak measures robustness (every episode ends, cleanly, with a reason), not success.

``--out DIR`` writes ``soak.json`` (the figures and every episode), ``soak.txt`` (the table) and
``soak.png`` (success against the swept fault's rate) there.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from clutterbt.executive.bench.base import BenchResult, track
from clutterbt.executive.bench.executor import add_executor_arguments, executor_from_args, run_tasks
from rich.table import Table

if TYPE_CHECKING:
    from clutterbt.backends.faults import FaultPlan

__all__ = ["BENCHMARK", "SoakEpisode", "SoakResult", "SoakTask", "fault_plan", "run_soak_episode", "summarise"]

TREES: dict[str, tuple[str, str, dict[str, Any], dict[str, Any]]] = {
    "find_in_bin": ("hiro", "suction_never_seals", {"target": {"model": 1}, "max_lifts": 4, "max_sweeps": 3}, {}),
    "find_in_bin_simple": ("hiro", "suction_never_seals", {"target": {"model": 1}, "max_lifts": 4}, {}),
    "clear_then_grasp": ("mico2", "gripper_closes_on_nothing", {"max_relocations": 1, "max_cycles": 3}, {"grasp_width": 0.0697}),
}
"""Per tree: the robot, the swept fault class, the tree's parameters (small budgets: seconds an episode), more backend options."""

BACKGROUND: dict[str, tuple[tuple[str, float, str], ...]] = {
    "hiro": (("frame_dropped", 0.05, ""), ("protective_stop", 0.02, ""), ("seal_lost", 0.03, ""), ("action_never_finishes", 0.005, "")),
    "mico2": (("frame_dropped", 0.05, ""), ("protective_stop", 0.02, ""), ("gripper_slip", 0.03, ""), ("action_never_finishes", 0.005, "")),
}
"""Per robot: (fault class, probability per opportunity, device) of the background faults."""

DEVICES = {"hiro": ("right", "left", "suction", "head"), "mico2": ("arm", "gripper", "overhead")}
"""Where a random driver error may strike."""

RARE = 0.05
"""The fraction of episodes with a driver error, and of those with a disconnect."""


@dataclass(frozen=True)
class SoakTask:
    """One episode: the tree, the swept fault's rate, the seed, and the recorded frames' folder of its robot."""

    index: int
    tree: str
    rate: float
    seed: int
    frames: str


@dataclass(frozen=True)
class SoakEpisode:
    """How one episode ended (JSON: one item of ``episodes``)."""

    index: int
    tree: str
    rate: float
    seed: int
    outcome: str
    reason: str
    success: bool
    crash: bool
    hang: bool
    violations: list[str] = field(default_factory=list)
    injected: dict[str, int] = field(default_factory=dict)
    clock_s: float = 0.0


def fault_plan(robot: str, swept: str, rate: float, seed: int) -> FaultPlan:
    """The episode's :class:`~clutterbt.backends.faults.FaultPlan`: the swept fault at ``rate``, the background, the rare ones (see the module docstring)."""
    from clutterbt.backends.faults import FaultPlan, FaultSpec  # noqa: PLC0415 - imported in the worker

    rng = np.random.default_rng([seed, 15])
    specs = [FaultSpec(swept, probability=rate)] if rate > 0.0 else []
    specs += [FaultSpec(name, probability=p, device=device) for name, p, device in BACKGROUND[robot]]
    if rng.random() < RARE:
        devices = DEVICES[robot]
        specs.append(FaultSpec("backend_exception", device=devices[int(rng.integers(len(devices)))], at_call=int(rng.integers(1, 200))))
    if rng.random() < RARE:
        specs.append(FaultSpec("disconnect", at_time=float(rng.uniform(0.0, 60.0))))
    return FaultPlan(tuple(specs), seed)


def run_soak_episode(task: SoakTask) -> SoakEpisode:
    """Run one episode (a module-level function: the executor calls it in a worker)."""
    import py_trees  # noqa: PLC0415 - heavy: imported when run
    from clutterbt.backends.faults import FaultyBackend  # noqa: PLC0415
    from clutterbt.executive.api import run_tree  # noqa: PLC0415
    from clutterbt.executive.backend import create_backend  # noqa: PLC0415

    robot, swept, params, options = TREES[task.tree]
    py_trees.blackboard.Blackboard.clear()
    inner = create_backend(robot, {"frames": task.frames, **options})
    backend = FaultyBackend(inner, fault_plan(robot, swept, task.rate, task.seed), robot)  # type: ignore[arg-type]
    try:
        try:
            result = run_tree(task.tree, params=params, backend=backend, render=False)
        except Exception as error:  # noqa: BLE001 - an episode that raises is what the soak counts as a crash
            return SoakEpisode(task.index, task.tree, task.rate, task.seed, "CRASH", f"{type(error).__name__}: {error}", False, True, False)
        injected: dict[str, int] = {}
        for item in backend.injector.injected:
            injected[item.spec.fault] = injected.get(item.spec.fault, 0) + 1
        return SoakEpisode(
            task.index,
            task.tree,
            task.rate,
            task.seed,
            result.outcome,
            result.reason,
            result.outcome == "SUCCESS",
            result.outcome == "ERROR",
            result.outcome == "TIMEOUT",
            [f"{c['name']}: {c['detail']}" for c in result.invariants if not c.get("holds")],
            injected,
            round(result.clock_time, 3),
        )
    finally:
        backend.close()
        py_trees.blackboard.Blackboard.clear()


@dataclass
class SoakResult:
    """The soak's figures (JSON keys of the issue)."""

    episodes: int
    crashes: int
    hangs: int
    invariant_violations: int
    wrong_held: int | None
    success_by_fault_rate: dict[str, dict[str, dict[str, float]]]


def summarise(episodes: Sequence[SoakEpisode]) -> SoakResult:
    """The figures of ``episodes``: counts, and per tree and swept rate the episodes, successes and success rate."""
    by_rate: dict[str, dict[str, dict[str, float]]] = {}
    for episode in episodes:
        cell = by_rate.setdefault(episode.tree, {}).setdefault(f"{episode.rate:g}", {"episodes": 0, "successes": 0, "success_rate": 0.0})
        cell["episodes"] += 1
        cell["successes"] += int(episode.success)
        cell["success_rate"] = round(cell["successes"] / cell["episodes"], 3)
    return SoakResult(
        episodes=len(episodes),
        crashes=sum(e.crash for e in episodes),
        hangs=sum(e.hang for e in episodes),
        invariant_violations=sum(bool(e.violations) for e in episodes),
        wrong_held=None,  # no ground truth on the stub drivers (see the module docstring)
        success_by_fault_rate=by_rate,
    )


def record_frames(folder: Path) -> dict[str, str]:
    """Record the bin (seed 2) and table (seed 3, apple) frames the drivers play, once; their folders by robot."""
    from clutterbt.backends.sim.snapshot import record  # noqa: PLC0415 - the sim only records, before the episodes

    bins, table = folder / "bin_frames", folder / "table_frames"
    if not (bins / "camera.json").exists():
        record("bin", 2, bins, frames=2, sim_options={})
    if not (table / "camera.json").exists():
        record("table", 3, table, frames=2, sim_options={"target": "apple"})
    return {"hiro": str(bins), "mico2": str(table)}


def _table(result: SoakResult) -> Table:
    table = Table(title=f"fault soak: {result.episodes} episodes")
    table.add_column("tree")
    table.add_column("swept fault")
    table.add_column("rate", justify="right")
    table.add_column("episodes", justify="right")
    table.add_column("success", justify="right")
    for tree, cells in result.success_by_fault_rate.items():
        for rate, cell in sorted(cells.items(), key=lambda item: float(item[0])):
            table.add_row(tree, TREES[tree][1], rate, str(int(cell["episodes"])), f"{cell['success_rate']:.0%}")
    return table


def _plot(result: SoakResult, path: Path) -> None:
    import matplotlib as mpl  # noqa: PLC0415 - heavy: imported when run

    mpl.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    figure, axis = plt.subplots(figsize=(6, 4))
    for tree, cells in result.success_by_fault_rate.items():
        rates = sorted(cells, key=float)
        axis.plot([100 * float(r) for r in rates], [100 * cells[r]["success_rate"] for r in rates], marker="o", label=f"{tree} ({TREES[tree][1]})")
    axis.set_xlabel("swept fault's rate per opportunity (%)")
    axis.set_ylabel("success (%)")
    axis.set_ylim(-5, 105)
    axis.legend(fontsize=7)
    axis.set_title(
        f"fault soak: {result.episodes} episodes, {result.crashes} crashes, {result.hangs} hangs, {result.invariant_violations} violations"
    )
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


class SoakBench:
    """Seeded episodes of the shipped trees under random faults (see the module docstring)."""

    name = "soak"
    help = "episodes of every shipped tree under random faults on the stub drivers: crashes, hangs, invariant violations, success by fault rate"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--episodes", type=int, default=4, help="episodes per tree and rate (default 4; 17 gives 204 in all)")
        parser.add_argument("--rates", default="0,0.1,0.2,0.4", help="the swept fault's rates, comma-separated (default 0,0.1,0.2,0.4)")
        parser.add_argument("--trees", default=",".join(TREES), help=f"trees, comma-separated (default {','.join(TREES)})")
        parser.add_argument("--out", type=Path, help="folder for soak.json, soak.txt and soak.png (default: none written)")
        add_executor_arguments(parser)

    def run(self, args: argparse.Namespace) -> BenchResult:
        from clutterbt.executive.errors import UsageError  # noqa: PLC0415

        trees = [t.strip() for t in str(args.trees).split(",") if t.strip()]
        unknown = [t for t in trees if t not in TREES]
        if unknown or args.episodes < 1:
            raise UsageError(f"--trees: unknown {', '.join(unknown)} (known: {', '.join(TREES)})" if unknown else "--episodes must be >= 1")
        try:
            rates = [float(r) for r in str(args.rates).split(",")]
        except ValueError:
            raise UsageError(f"--rates must be numbers between 0 and 1, comma-separated, got {args.rates!r}") from None
        if any(not 0.0 <= r <= 1.0 for r in rates):
            raise UsageError(f"--rates must be between 0 and 1, got {args.rates!r}")
        out: Path | None = args.out
        with tempfile.TemporaryDirectory() as scratch:
            frames = record_frames(out / "frames" if out is not None else Path(scratch))
            tasks = [
                SoakTask(i, tree, rate, int(args.seed) + k, frames[TREES[tree][0]])
                for i, (tree, rate, k) in enumerate((t, r, k) for t in trees for r in rates for k in range(args.episodes))
            ]
            results = list(track(run_tasks(run_soak_episode, tasks, executor_from_args(args)), "soak", len(tasks)))
        episodes = sorted((r.value for r in results if r.value is not None), key=lambda e: e.index)
        lost = len(tasks) - len(episodes)
        result = summarise(episodes)
        result.crashes += lost  # a worker that died on every attempt is a crash too
        figures = asdict(result)
        notes = [
            f"{result.crashes} crashes, {result.hangs} hangs, {result.invariant_violations} episodes with an invariant violated (goal: 0 each)",
            "wrong_held: not measured on the stub drivers (no ground truth); the HIRO trees cannot succeed on recorded frames",
        ]
        for episode in episodes:
            if episode.crash or episode.hang or episode.violations:
                notes.append(f"  {episode.tree} rate {episode.rate:g} seed {episode.seed}: {episode.outcome}: {episode.reason} {episode.violations}")
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            (out / "soak.json").write_text(json.dumps({**figures, "episodes_run": [asdict(e) for e in episodes]}, indent=2) + "\n", encoding="utf-8")
            from rich.console import Console  # noqa: PLC0415

            with (out / "soak.txt").open("w", encoding="utf-8") as stream:
                Console(file=stream, width=120).print(_table(result))
            _plot(result, out / "soak.png")
            notes.append(f"wrote {out}/soak.json, soak.txt, soak.png")
        return BenchResult(figures, _table(result), notes)


BENCHMARK = SoakBench()
