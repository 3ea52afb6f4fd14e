"""``clutterbt run TREE``: load, build (with mocks), run on a backend or a clock, write the run folder."""

from __future__ import annotations

import argparse
import datetime as dt
import sys
from pathlib import Path
from typing import Any

from clutterbt.executive.api import run_tree
from clutterbt.executive.cli.args import add_set_argument, assignments, positive_float, typed_assignments
from clutterbt.executive.errors import UsageError
from clutterbt.executive.loading.load import load_tree
from clutterbt.executive.running.build import MockRule
from clutterbt.executive.running.runner import DEFAULT_TICK_PERIOD


def configure(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``clutterbt run``."""
    parser.add_argument("tree", help="a tree file, or the stem of a shipped tree (e.g. demo)")
    add_set_argument(parser)
    parser.add_argument("--backend", help="backend name, e.g. sim (see clutterbt backends); default: the tree's run.backend, else none")
    parser.add_argument("--backend-opt", action="append", metavar="KEY=VALUE", help="backend option (repeatable)")
    parser.add_argument("--seed", type=int, help="seed passed to the backend (scene generation, noise)")
    parser.add_argument("--gui", action="store_true", help="ask the backend for a window (sim: pybullet GUI)")
    parser.add_argument(
        "--physics",
        metavar="PROFILE",
        help="the backend's physics profile, passed to it as its option physics (sim: reference, the default, or fast; see docs/backends.md)",
    )
    parser.add_argument(
        "--faults",
        type=Path,
        metavar="FILE",
        help="inject the faults of FILE: the backend runs inside the 'faults' wrapper backend (see docs/faults.md)",
    )
    parser.add_argument("--clock", choices=("wall", "virtual"), default="wall", help="clock for runs without a backend (default: wall)")
    parser.add_argument("--tick-period", type=positive_float, help=f"seconds between ticks (default: the tree's, else {DEFAULT_TICK_PERIOD})")
    parser.add_argument("--max-duration", type=positive_float, help="stop after this many seconds of the run's clock")
    parser.add_argument("--out", type=Path, help="run folder (default: runs/<tree>-<timestamp>)")
    parser.add_argument(
        "--mock", action="append", metavar="PATH_GLOB=STATUS[,STATUS...][@DELAY]", help="replace matching nodes by scripted ones (repeatable)"
    )
    parser.add_argument("--no-render", action="store_true", help="skip the tree diagrams")
    parser.add_argument("--quiet", action="store_true", help="print only the outcome")


def default_out_dir(tree_name: str) -> Path:
    """``runs/<tree>-<UTC timestamp>``."""
    stamp = dt.datetime.now(dt.UTC).strftime("%Y%m%d-%H%M%S-%f")[:-3]
    return Path("runs") / f"{tree_name}-{stamp}"


def run(args: argparse.Namespace) -> int:
    """Run the tree; the exit code is the run's (0, 1 or 130)."""
    mocks = [MockRule.parse(text) for text in args.mock or []]
    loaded = load_tree(args.tree, set_text=assignments(args.set, "--set"))
    options: dict[str, Any] = typed_assignments(args.backend_opt, "--backend-opt")
    if args.seed is not None:
        options["seed"] = args.seed
    if args.gui:
        options["gui"] = True
    if args.physics is not None:
        options["physics"] = args.physics
    backend = args.backend or loaded.resolved.run.backend
    if backend is None and (args.backend_opt or args.gui or args.physics is not None):
        raise UsageError("--backend-opt/--gui/--physics need a backend: give --backend NAME")
    if backend is None and args.faults is not None:
        raise UsageError("--faults needs a backend to inject faults into: give --backend NAME")
    if args.faults is not None:
        # The executive knows no robot: it hands the file to the backend registered as 'faults', which wraps the one asked for.
        options = {**options, "backend": backend, "faults": str(args.faults)}
        backend = "faults"
    if backend is None:
        options.pop("seed", None)  # a run without a backend has nothing to seed; the summary says so
    out = args.out or default_out_dir(loaded.name)
    result = run_tree(
        loaded,
        backend=backend,
        backend_options=options,
        clock=args.clock,
        out_dir=out,
        mocks=mocks,
        tick_period=args.tick_period,
        max_duration=args.max_duration,
        render=not args.no_render,
        on_event=None if args.quiet else _print_event,
    )
    print(f"{result.outcome}: {result.reason}")
    print(f"{result.ticks} ticks, {result.clock_time:.2f} s on the run's clock, {result.wall_time:.2f} s wall")
    diagrams = "tree.txt" if args.no_render else "tree.svg/png/dot/txt"
    print(f"run folder: {out}  (events.jsonl, summary.json, {diagrams})")
    return result.exit_code


def _print_event(record: dict[str, Any]) -> None:
    kind = record.get("event")
    stamp = f"[{record.get('t', 0.0):8.2f} s]"
    if kind == "log":
        print(f"{stamp} {record.get('node')}: {record.get('message')}")
    elif kind in ("error", "fault"):
        # A driver's fault says what and why rather than a message: show that.
        message = record.get("message") or f"{record.get('what')} on {record.get('device')}: {record.get('reason')}"
        print(f"{stamp} {kind}: {message}", file=sys.stderr)
    elif kind == "halt":
        print(f"{stamp} halting: {record.get('reason')}", file=sys.stderr)
