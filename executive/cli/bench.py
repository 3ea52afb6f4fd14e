"""``clutterbt bench [NAME]``: list the benchmarks, or run one, print its table, write its JSON."""

from __future__ import annotations

import argparse
import json
import platform
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

from clutterbt.executive.bench.base import Benchmark, available_cpus
from clutterbt.executive.errors import UsageError
from clutterbt.executive.loading.parse import suggest
from clutterbt.executive.registry import BENCHMARKS_GROUP, load_entry_point, plugins
from rich.console import Console


def _load(name: str, entry_point: metadata.EntryPoint) -> Benchmark:
    benchmark = load_entry_point(entry_point)
    if not isinstance(benchmark, Benchmark):
        raise UsageError(f"entry point '{name}' of {BENCHMARKS_GROUP} is not a benchmark (name, help, configure, run)")
    return benchmark


def _benchmarks() -> dict[str, Benchmark]:
    return {name: _load(name, ep) for name, ep in sorted(plugins(BENCHMARKS_GROUP).items())}


def configure(parser: argparse.ArgumentParser) -> None:
    """``NAME`` and the benchmark's own arguments (parsed once the benchmark is loaded)."""
    parser.add_argument("benchmark", nargs="?", metavar="NAME", help="the benchmark; none: list them")
    parser.add_argument("bench_args", nargs=argparse.REMAINDER, metavar="...", help="the benchmark's options (NAME --help)")


def bench_parser(benchmark: Benchmark) -> argparse.ArgumentParser:
    """The parser of one benchmark: its own options plus ``--json`` and ``--seed``."""
    parser = argparse.ArgumentParser(prog=f"clutterbt bench {benchmark.name}", description=benchmark.help)
    parser.add_argument("--json", type=Path, metavar="PATH", help="write the figures as JSON (keys: docs/benchmarks.md)")
    parser.add_argument("--seed", type=int, default=0, help="seed for everything random (default 0)")
    benchmark.configure(parser)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the chosen benchmark, or list them."""
    available = plugins(BENCHMARKS_GROUP)
    if not args.benchmark:
        print("benchmarks (clutterbt bench NAME [--json PATH] [--seed S] [options]):")
        for name, listed in _benchmarks().items():
            print(f"  {name:<20} {listed.help}")
        return 0
    if args.benchmark not in available:
        raise UsageError(
            f"unknown benchmark '{args.benchmark}'{suggest(args.benchmark, sorted(available))}; available: {', '.join(sorted(available))}"
        )
    benchmark = _load(args.benchmark, available[args.benchmark])
    parser = bench_parser(benchmark)
    try:
        bench_args = parser.parse_args(args.bench_args)
    except SystemExit as exit_:
        return 0 if not exit_.code else 2  # --help exits 0, bad options 2
    result = benchmark.run(bench_args)
    console = Console()
    console.print(result.table)
    for note in result.notes:
        console.print(note)
    for table in result.more_tables:
        console.print(table)
    figures: dict[str, Any] = {
        "benchmark": benchmark.name,
        "seed": bench_args.seed,
        "machine": {"python": platform.python_version(), "platform": platform.platform(), "cpus": available_cpus()},
        **result.figures,
    }
    if bench_args.json:
        bench_args.json.parent.mkdir(parents=True, exist_ok=True)
        bench_args.json.write_text(json.dumps(figures, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {bench_args.json}", file=sys.stderr)
    return 0
