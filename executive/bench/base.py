"""The one interface of every ``clutterbt bench`` benchmark.

A benchmark is registered under the entry-point group ``clutterbt.benchmarks`` as an
object with a ``name``, a one-line ``help``, ``configure(parser)`` for its own options and
``run(args) -> BenchResult``. The CLI adds ``--json PATH`` and ``--seed S`` to each,
prints the result's table and writes its figures (keys documented in docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import os
import statistics
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar, runtime_checkable

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

T = TypeVar("T")


@dataclass
class BenchResult:
    """A benchmark's figures (JSON-able), the table it prints, its notes, and more tables printed after the notes."""

    figures: dict[str, Any]
    table: Table
    notes: list[str] = field(default_factory=list)
    more_tables: list[Table] = field(default_factory=list)


@runtime_checkable
class Benchmark(Protocol):
    """What ``clutterbt.benchmarks`` entry points name."""

    name: str
    help: str

    def configure(self, parser: argparse.ArgumentParser) -> None:
        """Add the benchmark's own options."""
        ...

    def run(self, args: argparse.Namespace) -> BenchResult:
        """Measure; ``args.seed`` is set (default 0)."""
        ...


def available_cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the OS has one, else the machine's count)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def median(values: Sequence[float]) -> float:
    """The median of ``values`` (which must not be empty)."""
    return float(statistics.median(values))


@contextmanager
def progress_bar(description: str, total: int, console: Console | None = None) -> Iterator[Callable[[int], None]]:
    """A rich progress bar on stderr; yields ``advance(n)``. Quiet when stderr is not a terminal."""
    console = console or Console(stderr=True)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True, disable=not console.is_terminal) as progress:
        task = progress.add_task(description, total=total)

        def advance(n: int = 1) -> None:
            progress.advance(task, n)

        yield advance


def track(items: Iterable[T], description: str, total: int) -> Iterator[T]:
    """Iterate ``items`` with a progress bar."""
    with progress_bar(description, total) as advance:
        for item in items:
            yield item
            advance(1)
