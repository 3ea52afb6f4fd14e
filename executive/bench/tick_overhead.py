"""``clutterbt bench tick-overhead``: what loading a tree from YAML costs per tick, and to load.

For trees of 10, 50 and 200 nodes (sequences of ``Success`` and ``Check`` leaves, the
checks reading a blackboard key), the same tree is built twice: from YAML through the
whole executive (parse, resolve, check, build) and ticked by the :class:`Runner` with its
status recording and run log, and by hand with py_trees' API from the same node classes,
ticked by ``py_trees.trees.BehaviourTree.tick``. Both are timed in alternation in one
process, so machine noise hits both alike; the ratio is YAML over hand per tick.
Loading and validating the 200-node file is timed separately.
"""

from __future__ import annotations

import argparse
import random
import tempfile
import time
from pathlib import Path
from typing import Any

import py_trees
from clutterbt.executive.bench.base import BenchResult, median, track
from clutterbt.executive.loading.load import load_tree
from clutterbt.executive.nodes import Check, Success
from clutterbt.executive.registry import NodeRegistry
from clutterbt.executive.runlog import EventLog
from clutterbt.executive.running.build import build_tree
from clutterbt.executive.running.clock import VirtualClock
from clutterbt.executive.running.runner import Runner, RunSettings
from rich.table import Table

SIZES = (10, 50, 200)
GROUP = 5  #: leaves per inner sequence


def _plan(n: int, rng: random.Random) -> list[list[str]]:
    """Groups of leaf kinds (``S`` success, ``C`` check) so root + groups + leaves = ``n`` nodes."""
    groups: list[list[str]] = []
    remaining = n - 1
    while remaining > 0:
        if remaining <= GROUP:  # the rest hang from the root directly
            groups.append(["S" if rng.random() < 0.5 else "C" for _ in range(remaining)])
            groups[-1].insert(0, "-")
            break
        take = min(GROUP, remaining - 1)
        groups.append(["S" if rng.random() < 0.5 else "C" for _ in range(take)])
        remaining -= take + 1
    return groups


def tree_yaml(n: int, rng: random.Random) -> str:
    """A tree file of exactly ``n`` nodes."""
    lines = [f"tree: bench_{n}", "blackboard:", "  flag: true", "root:", "  sequence:", "    name: Root", "    memory: false", "    children:"]

    def leaf(kind: str, i: int, indent: str) -> None:
        if kind == "S":
            lines.append(f"{indent}- Success: {{name: S{i}}}")
        else:
            lines.append(f'{indent}- Check: {{name: C{i}, value: "{{flag}}", expected: true}}')

    count = 0
    for g, group in enumerate(_plan(n, rng)):
        if group and group[0] == "-":
            for kind in group[1:]:
                count += 1
                leaf(kind, count, "      ")
            continue
        lines += ["      - sequence:", f"          name: G{g}", "          memory: false", "          children:"]
        for kind in group:
            count += 1
            leaf(kind, count, "            ")
    return "\n".join(lines) + "\n"


def hand_tree(n: int, rng: random.Random) -> py_trees.trees.BehaviourTree:
    """The same tree as :func:`tree_yaml`, built with py_trees' API."""
    py_trees.blackboard.Blackboard.clear()
    py_trees.blackboard.Blackboard.set("/flag", True)
    py_trees.blackboard.Blackboard.set("/expected", True)
    count = 0

    def leaf(kind: str) -> py_trees.behaviour.Behaviour:
        nonlocal count
        count += 1
        if kind == "S":
            node: Any = Success(name=f"S{count}")
            node.setup_ports()
        else:
            node = Check(name=f"C{count}")
            node.setup_ports(port_remappings={"value": "/flag", "expected": "/expected"})
        return node  # type: ignore[no-any-return]

    children: list[py_trees.behaviour.Behaviour] = []
    for g, group in enumerate(_plan(n, rng)):
        if group and group[0] == "-":
            children.extend(leaf(kind) for kind in group[1:])
            continue
        children.append(py_trees.composites.Sequence(f"G{g}", memory=False, children=[leaf(kind) for kind in group]))
    return py_trees.trees.BehaviourTree(py_trees.composites.Sequence("Root", memory=False, children=children))


def _time_ticks(tick: Any, ticks: int) -> float:
    start = time.perf_counter()
    for _ in range(ticks):
        tick()
    return (time.perf_counter() - start) / ticks * 1e6


class TickOverhead:
    """The benchmark object named by the entry point."""

    name = "tick-overhead"
    help = "per-tick cost of YAML-loaded trees vs the same trees built by hand in py_trees; load+validate time"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--rounds", type=int, default=15, help="alternating timing rounds per size (default 15)")
        parser.add_argument("--ticks", type=int, default=200, help="ticks per round (default 200)")
        parser.add_argument("--loads", type=int, default=30, help="timed loads of the 200-node file (default 30)")

    def run(self, args: argparse.Namespace) -> BenchResult:
        registry = NodeRegistry.from_entry_points()
        figures: dict[str, Any] = {"sizes": {}}
        table = Table(title="tick overhead: YAML-loaded vs hand-built (median µs per tick)")
        for column in ("nodes", "yaml µs/tick", "hand µs/tick", "ratio", "target"):
            table.add_column(column, justify="right")
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(tmp)
            for n in SIZES:
                path = work / f"bench_{n}.yaml"
                path.write_text(tree_yaml(n, random.Random(args.seed + n)), encoding="utf-8")
                loaded = load_tree(path, registry=registry)
                assert len(loaded.resolved.root.walk()) == n, "the generated tree has the wrong size"
                yaml_us, hand_us = [], []
                for _ in track(range(args.rounds), f"{n} nodes", args.rounds):
                    runner = Runner(build_tree(loaded), clock=VirtualClock(), settings=RunSettings(out_dir=None), log=EventLog(work / "events.jsonl"))
                    runner.setup()
                    yaml_us.append(_time_ticks(runner.tick, args.ticks))
                    runner.log.close()
                    hand = hand_tree(n, random.Random(args.seed + n))
                    hand.setup()
                    hand_us.append(_time_ticks(hand.tick, args.ticks))
                y, h = median(yaml_us), median(hand_us)
                ratios = sorted(a / b for a, b in zip(yaml_us, hand_us, strict=True))
                ratio = median(ratios)
                figures["sizes"][str(n)] = {"yaml_us": round(y, 2), "hand_us": round(h, 2), "ratio": round(ratio, 3)}
                table.add_row(str(n), f"{y:.1f}", f"{h:.1f}", f"{ratio:.3f}", "<= 1.2")
            big = work / "bench_200.yaml"
            load_ms = []
            for _ in track(range(args.loads), "load+validate 200", args.loads):
                start = time.perf_counter()
                load_tree(big, registry=registry)
                load_ms.append((time.perf_counter() - start) * 1e3)
            start = time.perf_counter()
            NodeRegistry.from_entry_points()
            registry_ms = (time.perf_counter() - start) * 1e3
        figures["load_validate_200_ms"] = round(median(load_ms), 3)
        figures["registry_load_ms"] = round(registry_ms, 3)
        table.add_section()
        table.add_row("load+validate 200", f"{median(load_ms):.2f} ms", "", "", "<= 100 ms")
        notes = [
            "yaml: parsed, resolved, checked and built by clutterbt, ticked by its Runner (status recording + run log);",
            "hand: the same node classes wired with py_trees' API, ticked by BehaviourTree.tick. Ratio: median of per-round ratios.",
            f"Entry-point registry load (once per process, not in the load figure): {registry_ms:.1f} ms.",
        ]
        return BenchResult(figures, table, notes)


BENCHMARK = TickOverhead()
