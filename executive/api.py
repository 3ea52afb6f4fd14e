"""The public Python API: load, validate, build and run trees; register node types.

Everything here is re-exported by ``clutterbt.executive``::

    from clutterbt.executive import load_tree, run_tree

    result = run_tree("demo", params={"pause": 0.1}, clock="virtual", out_dir="runs/demo")
    print(result.outcome, result.reason)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from clutterbt.executive.backend import Backend, create_backend
from clutterbt.executive.errors import UsageError
from clutterbt.executive.loading.load import LoadedTree, load_tree
from clutterbt.executive.registry import NodeRegistry
from clutterbt.executive.running.build import BuiltTree, MockRule, build_tree
from clutterbt.executive.running.clock import Clock
from clutterbt.executive.running.runner import DEFAULT_TICK_PERIOD, Runner, RunResult, RunSettings, default_clock


def run_tree(
    tree: str | Path | LoadedTree,
    *,
    params: Mapping[str, Any] | None = None,
    set_text: Mapping[str, str] | None = None,
    backend: str | Backend | None = None,
    backend_options: Mapping[str, Any] | None = None,
    clock: str | Clock = "wall",
    out_dir: str | Path | None = None,
    mocks: Sequence[MockRule] = (),
    tick_period: float | None = None,
    max_duration: float | None = None,
    render: bool = True,
    registry: NodeRegistry | None = None,
    on_event: Callable[[dict[str, Any]], None] | None = None,
) -> RunResult:
    """Load (unless ``tree`` is loaded), build and run a tree; returns how the run ended.

    Args:
        tree: a path, a stem of a shipped tree, or a :class:`LoadedTree`.
        params: parameter values as Python values.
        set_text: parameter values as command-line text (``--set name=value``).
        backend: a backend object, or the name of an installed one (then created and
            closed after the run); default: the tree's ``run.backend``, else none.
        backend_options: options for a backend created by name, merged over the tree's
            ``run.backend_options``.
        clock: without a backend, ``"wall"``, ``"virtual"`` or a :class:`Clock`.
        out_dir: the run folder (events.jsonl, summary.json, diagrams); ``None``: no files.
        mocks: nodes to replace by scripted ones.
        tick_period: seconds between ticks; default: the tree's ``run`` section, else 0.05.
        max_duration: seconds of the run's clock before the run is halted; default: the tree's.
        render: write tree.svg/png/dot.
        registry: node types to load against; default: the installed entry points.
        on_event: called with each run-log record as it is written (the CLI prints logs).

    Raises:
        TreeError: for an invalid tree or parameter; UsageError/RegistryError for a bad
            backend, option or mock, or a root subtree file run without its required inputs.
    """
    loaded = tree if isinstance(tree, LoadedTree) else load_tree(tree, registry=registry, params=params, set_text=set_text)
    config = loaded.resolved.run
    settings = RunSettings(
        tick_period=tick_period or config.tick_period or DEFAULT_TICK_PERIOD,
        max_duration=max_duration or config.max_duration,
        out_dir=Path(out_dir) if out_dir is not None else None,
        render=render,
    )
    result, _ = run_loaded(
        loaded,
        settings,
        backend=config.backend if backend is None else backend,
        backend_options=backend_options,
        clock=clock,
        mocks=mocks,
        on_event=on_event,
    )
    return result


def settings_of(loaded: LoadedTree, out_dir: Path | None = None, render: bool = True) -> RunSettings:
    """The settings of the tree's ``run:`` section (tick period, default 0.05 s, and maximum duration), as ``clutterbt run`` uses them."""
    config = loaded.resolved.run
    return RunSettings(tick_period=config.tick_period or DEFAULT_TICK_PERIOD, max_duration=config.max_duration, out_dir=out_dir, render=render)


def run_loaded(
    loaded: LoadedTree,
    settings: RunSettings,
    *,
    backend: str | Backend | None = None,
    backend_options: Mapping[str, Any] | None = None,
    clock: str | Clock = "wall",
    mocks: Sequence[MockRule] = (),
    on_event: Callable[[dict[str, Any]], None] | None = None,
) -> tuple[RunResult, Runner]:
    """Build a loaded tree with ``mocks`` and run it with ``settings``: the one implementation of every ``run_tree``.

    ``backend`` is a backend object, the name of an installed one (created with the tree's
    ``run.backend_options`` and ``backend_options`` over them, and closed after the run), or None
    for none (the tree's ``run.backend`` is not looked at here). Without a backend the run's clock
    is ``clock``. Returns how the run ended and the runner (its ticks, actions and timing).
    """
    built: BuiltTree = build_tree(loaded, mocks=mocks)
    owned: Backend | None = None
    if isinstance(backend, str):
        owned = create_backend(backend, {**loaded.resolved.run.backend_options, **(backend_options or {})})
    elif backend_options:
        raise UsageError("backend options were given, but no backend")
    active = owned if owned is not None else backend if not isinstance(backend, str) else None
    the_clock = None if active is not None else (default_clock(clock) if isinstance(clock, str) else clock)
    try:
        runner = Runner(built, backend=active, clock=the_clock, settings=settings)
        if on_event is not None:
            runner.log.listeners.append(on_event)
        return runner.run(), runner
    finally:
        if owned is not None:
            owned.close()
