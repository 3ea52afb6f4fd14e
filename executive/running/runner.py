"""Ticking a built tree on the run's clock, with a log, halting and a summary.

One run: set every node up with the clock, backend and log; then tick, advance the
clock (``backend.advance(dt)``: physics in simulation), tick again, until the root
succeeds or fails, the maximum duration passes, or SIGINT/SIGTERM arrives. On anything
but success or failure every RUNNING node is halted (``terminate`` cancels its backend
action) and the run still writes its log, summary and diagrams. Each node's own wall time
and the clock's ``advance`` are added up as it goes (:mod:`.timing`).
"""

from __future__ import annotations

import datetime as dt
import json
import signal
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any

import py_trees
from clutterbt.executive.backend import EndChecks
from clutterbt.executive.errors import BackendFailure, UsageError
from clutterbt.executive.render import RenderError, dot_available, render_to
from clutterbt.executive.report import report_failed, write_report
from clutterbt.executive.resources import RunResources
from clutterbt.executive.runlog import EventLog, summarise, verbatim
from clutterbt.executive.running.build import BuiltTree
from clutterbt.executive.running.clock import Clock, VirtualClock, WallClock
from clutterbt.executive.running.timing import NodeTimer, RunTiming
from clutterbt.executive.treeview import ShapeNode, text_tree
from py_trees.common import Status

EXIT_SUCCESS, EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
DEFAULT_TICK_PERIOD = 0.05
LEAF_KINDS = ("leaf", "mock")


@dataclass(frozen=True)
class RunSettings:
    """How to run: tick period and maximum duration in seconds of the run's clock, output folder."""

    tick_period: float = DEFAULT_TICK_PERIOD
    max_duration: float | None = None
    out_dir: Path | None = None
    render: bool = True


@dataclass
class RunResult:
    """How a run ended: ``outcome`` SUCCESS, FAILURE, TIMEOUT, INTERRUPTED or ERROR, and why."""

    outcome: str
    reason: str
    ticks: int
    clock_time: float
    wall_time: float
    out_dir: Path | None
    statuses: dict[str, str] = field(default_factory=dict)
    actions: dict[str, int] = field(default_factory=dict)
    bad_input: bool = False
    """The run could not go on because of the user's input (e.g. a node needs a backend and there is none)."""
    timing: dict[str, Any] = field(default_factory=dict)
    """Where the wall time went: each node's own seconds, the clock's ``advance`` (:meth:`.timing.RunTiming.to_json`)."""
    invariants: list[dict[str, Any]] = field(default_factory=list)
    """The end-of-run checks (the runner's own, then the backend's ``end_checks``): ``{"name", "holds", "detail"}`` each."""

    @property
    def invariants_hold(self) -> bool:
        """Whether every end-of-run check held."""
        return all(bool(check.get("holds")) for check in self.invariants)

    @property
    def exit_code(self) -> int:
        """0 success, 1 failure (including timeout and node errors), 2 bad input, 130 interrupted."""
        if self.bad_input:
            return EXIT_USAGE
        if self.outcome == "SUCCESS":
            return EXIT_SUCCESS
        if self.outcome == "INTERRUPTED":
            return EXIT_INTERRUPTED
        return EXIT_FAILURE


def shape_of(built: BuiltTree) -> list[ShapeNode]:
    """The structure of ``built``, in pre-order, for logs, renders and replay."""
    parents: dict[int, str] = {}
    for path, behaviour in built.nodes:
        for child in getattr(behaviour, "children", []):
            parents[id(child)] = path
    shape = []
    for path, behaviour in built.nodes:
        shape.append(ShapeNode(path, behaviour.name, built.kinds[path], built.types[path], parents.get(id(behaviour))))
    return shape


def _raising_node(tb: TracebackType | None, nodes: set[int]) -> py_trees.behaviour.Behaviour | None:
    """The innermost tree node whose method is on the traceback ``tb``."""
    found = None
    while tb is not None:
        candidate = tb.tb_frame.f_locals.get("self")
        if candidate is not None and id(candidate) in nodes:
            found = candidate
        tb = tb.tb_next
    return found


class Runner:
    """Runs one built tree. ``backend`` (optional) is also the clock; else ``clock`` or a wall clock."""

    def __init__(
        self, built: BuiltTree, *, backend: Any = None, clock: Clock | None = None, settings: RunSettings | None = None, log: EventLog | None = None
    ) -> None:
        self.built = built
        self.backend = backend
        self.clock: Clock = backend if backend is not None else (clock or WallClock())
        self.settings = settings or RunSettings()
        out = self.settings.out_dir
        self.log = log or EventLog(out / "events.jsonl" if out is not None else None)
        self.log.set_clock(self.clock)
        self.shape = shape_of(built)
        self._paths = [path for path, _ in built.nodes]
        self._behaviours = [behaviour for _, behaviour in built.nodes]
        self._leaf = [built.kinds[path] in LEAF_KINDS for path in self._paths]
        self._last: list[Status] = [Status.INVALID] * len(self._paths)
        self._last_feedback: list[str] = [""] * len(self._paths)
        self._halted: tuple[dict[str, str], dict[str, str], str] | None = None
        self._index = {id(b): i for i, b in enumerate(self._behaviours)}
        self._types = [built.types[path] for path in self._paths]
        self._collector = NodeTimer(self._index)
        self.built.tree.add_visitor(self._collector)
        self.timing = RunTiming.for_nodes(len(self._paths))
        self.ticks = 0
        self.actions: dict[str, int] = {}
        self._stop_reason: str | None = None
        self._is_setup = False
        self.resources = RunResources()
        self.on_tick: Callable[[int, dict[str, str]], None] | None = None

    # -- lifecycle ---------------------------------------------------------------------

    def setup(self) -> None:
        """Open the log, write the tree's structure and set every node up (idempotent)."""
        if self._is_setup:
            return
        self.log.open()
        # The structure is written whole, however large the tree: replay and the report need every node.
        self.log.emit("tree", name=self.built.resolved.name, nodes=verbatim([n.to_json() for n in self.shape]), mocked=self.built.mocked)
        if self.backend is not None:
            self.backend.attach_event_sink(self.log)
        artifacts = self.settings.out_dir / "artifacts" if self.settings.out_dir is not None else None
        self.built.tree.setup(clock=self.clock, backend=self.backend, sink=self.log, artifacts=artifacts, resources=self.resources)
        self._is_setup = True

    def request_stop(self, reason: str) -> None:
        """Ask the run to halt at the end of the current tick (signal handlers call this)."""
        self._stop_reason = reason

    def tick(self) -> Status:
        """Tick once and record what changed (and each node's own wall time); returns the root's status."""
        self.ticks += 1
        self.log.tick = self.ticks
        started = time.perf_counter()
        try:
            self.built.tree.tick()
        finally:  # a tick that raised still counts, up to the node that raised
            ticked = time.perf_counter()
            self.timing.add_tick(self.ticks, ticked - started, self._collector.own, self._paths)
        self._record(self._collector.ticked)
        self.timing.record_seconds += time.perf_counter() - ticked
        return self.built.root.status

    def _record(self, ticked: list[py_trees.behaviour.Behaviour]) -> None:
        """Log every node whose status or feedback message changed; count the leaves (re-)entered.

        A leaf ticked while not RUNNING was (re-)entered: one action of its type. A node that
        runs again to the same status and message is not logged again (a memory-less
        condition would otherwise write a line per tick); the statuses and messages a replay
        shows are still exact.
        """
        last, last_feedback, leaf, index = self._last, self._last_feedback, self._leaf, self._index
        for behaviour in ticked:
            i = index.get(id(behaviour))
            if i is not None and leaf[i] and last[i] is not Status.RUNNING:
                node_type = self.built.types[self._paths[i]]
                self.actions[node_type] = self.actions.get(node_type, 0) + 1
        for i, behaviour in enumerate(self._behaviours):
            status, feedback = behaviour.status, behaviour.feedback_message
            if status is not last[i] or feedback != last_feedback[i]:
                self.log.emit("status", node=self._paths[i], old=last[i].name, new=status.name, feedback=feedback)
                last[i], last_feedback[i] = status, feedback
        if self.on_tick is not None:
            self.on_tick(self.log.tick, self.statuses())

    def statuses(self) -> dict[str, str]:
        """Every node's current status by path."""
        return {path: behaviour.status.name for path, behaviour in self.built.nodes}

    def halt(self, reason: str) -> None:
        """Stop every RUNNING node (cancelling its work) and record it as one more step.

        The halt is logged at step ``ticks + 1``, so a replay of the last tick still shows
        what was running; the run folder's diagrams show the statuses just before the halt.
        """
        self._halted = (self.statuses(), {p: b.feedback_message for p, b in self.built.nodes}, reason)
        self.log.tick = self.ticks + 1
        self.log.emit("halt", reason=reason)
        self.built.root.stop(Status.INVALID)
        self._record([])

    # -- the loop ----------------------------------------------------------------------

    def run(self) -> RunResult:
        """Tick until the tree ends, time runs out or a signal arrives; write log and summary."""
        started_wall = time.monotonic()
        started_at = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
        outcome, reason = "ERROR", "the run did not start"
        start_clock = 0.0
        bad_input = False
        with self._signals():
            try:
                self.setup()
                start_clock = self.clock.now()
                self.log.emit("start", tick_period=self.settings.tick_period, max_duration=self.settings.max_duration)
                outcome, reason = self._loop(start_clock)
            except BackendFailure as error:
                # The robot's side failed (a device raised, the link dropped): a FAILURE of the run, not a bug.
                outcome, reason = "FAILURE", self._describe_backend_failure(error)
                self.log.emit("error", message=reason, traceback=_last_frames(error))
                self._safe_record()
                self._safe_halt(reason)
            except Exception as error:  # noqa: BLE001 - any node failure must still leave a log and summary
                outcome, reason = "ERROR", self._describe_error(error)
                bad_input = isinstance(error, UsageError)
                self.log.emit("error", message=reason, traceback=_last_frames(error))
                self._safe_record()
                self._safe_halt(reason)
            finally:
                wall = time.monotonic() - started_wall
                clock_time = self._safe_now() - start_clock
                timing = self.timing_json()
                invariants = self._end_invariants(outcome, reason)
                result = RunResult(
                    outcome,
                    reason,
                    self.ticks,
                    clock_time,
                    wall,
                    self.settings.out_dir,
                    self.statuses(),
                    dict(self.actions),
                    bad_input,
                    timing,
                    invariants,
                )
                self._shutdown_nodes()
                self.log.emit("end", outcome=outcome, reason=reason, ticks=self.ticks, clock_time=clock_time, wall_time=wall, timing=verbatim(timing))
                self.log.close()
                self._write_outputs(result, started_at)
        return result

    def timing_json(self) -> dict[str, Any]:
        """The run's timing so far as JSON (:meth:`.timing.RunTiming.to_json`): per node path and per node type."""
        return self.timing.to_json(self._paths, self._types)

    def _shutdown_nodes(self) -> None:
        """Let every node release what it holds (py_trees' ``shutdown``), then close the run's shared resources.

        A node or resource failing to shut down is logged as a ``warning`` event; the others still shut down.
        """
        if not self._is_setup:
            return
        for path, behaviour in self.built.nodes:
            try:
                behaviour.shutdown()
            except Exception as error:  # noqa: BLE001 - one node's failure must not keep the others' resources or lose the log
                self.log.emit("warning", node=path, message=f"shutdown failed: {type(error).__name__}: {error}")
        for problem in self.resources.close():
            self.log.emit("warning", message=problem)

    def _loop(self, start_clock: float) -> tuple[str, str]:
        period = self.settings.tick_period
        while True:
            status = self.tick()
            if status is Status.SUCCESS:
                return "SUCCESS", self._reason(Status.SUCCESS)
            if status is Status.FAILURE:
                return "FAILURE", self._reason(Status.FAILURE)
            if self._stop_reason is not None:
                self.halt(self._stop_reason)
                return "INTERRUPTED", self._stop_reason
            elapsed = self.clock.now() - start_clock
            limit = self.settings.max_duration
            if limit is not None and elapsed >= limit - 1e-9:
                reason = f"maximum duration of {limit:g} s reached"
                self.halt(reason)
                return "TIMEOUT", reason
            started = time.perf_counter()
            self.clock.advance(period)
            self.timing.add_advance(time.perf_counter() - started)
            self.log.flush()

    def _reason(self, status: Status) -> str:
        """The deepest node that ended with the root's status, and its feedback message."""
        culprit = None
        for path, behaviour in self.built.nodes:
            if behaviour.status is status:
                culprit = (path, behaviour.feedback_message)
        if culprit is None:
            return status.name.lower()
        path, message = culprit
        if message and self.built.types.get(path) == "Conclude":
            return message  # the tree states its outcome in the task's words: that is the whole reason
        return f"{path}: {message}" if message else f"{status.name.lower()} at {path}"

    def _end_invariants(self, outcome: str, reason: str) -> list[dict[str, Any]]:
        """The end-of-run checks: no node RUNNING, an outcome with a reason, then the backend's own (:class:`EndChecks`).

        Each failed check is also logged as a ``warning`` event. A backend whose checks raise (a
        disconnected robot) gives one failed check saying so, never an exception.
        """
        running = [path for path, status in self.statuses().items() if status == "RUNNING"]
        checks: list[dict[str, Any]] = [
            {"name": "no_node_running", "holds": not running, "detail": ", ".join(running) or "every node stopped"},
            {"name": "outcome_with_reason", "holds": bool(outcome) and bool(reason.strip()), "detail": f"{outcome}: {reason}"},
        ]
        if isinstance(self.backend, EndChecks):
            try:
                checks.extend(self.backend.end_checks(outcome == "SUCCESS"))
            except Exception as error:  # noqa: BLE001 - a dead backend must not hide the summary
                checks.append(
                    {"name": "backend_checked", "holds": False, "detail": f"the backend could not be checked: {type(error).__name__}: {error}"}
                )
        for check in checks:
            if not check.get("holds"):
                self.log.emit("warning", message=f"end-of-run check {check.get('name')} failed: {check.get('detail')}")
        return checks

    def _describe_backend_failure(self, error: BackendFailure) -> str:
        node = _raising_node(error.__traceback__, set(self._index))
        where = self._paths[self._index[id(node)]] if node is not None else "the backend"
        return f"{where}: the robot failed: {error}"

    def _describe_error(self, error: BaseException) -> str:
        node = _raising_node(error.__traceback__, set(self._index))
        where = self._paths[self._index[id(node)]] if node is not None else "the executive"
        return f"{where} raised {type(error).__name__}: {error}"

    def _safe_record(self) -> None:
        """Log what the tick that raised had changed so far (best effort)."""
        try:
            if self._is_setup:
                self._record(self._collector.ticked)
        except Exception as error:  # noqa: BLE001
            self.log.emit("error", message=f"recording the failed tick failed too: {type(error).__name__}: {error}")

    def _safe_halt(self, reason: str) -> None:
        try:
            if self._is_setup:
                self.halt(reason)
        except Exception as error:  # noqa: BLE001
            self.log.emit("error", message=f"halting after an error failed too: {type(error).__name__}: {error}")

    def _safe_now(self) -> float:
        try:
            return float(self.clock.now())
        except Exception:  # noqa: BLE001 - a dead backend must not hide the summary
            return 0.0

    @contextmanager
    def _signals(self) -> Iterator[None]:
        if threading.current_thread() is not threading.main_thread():
            yield
            return

        def handler(signum: int, frame: FrameType | None) -> None:
            self.request_stop(f"interrupted by {signal.Signals(signum).name}")

        previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for sig, old in previous.items():
                signal.signal(sig, old)

    # -- outputs -----------------------------------------------------------------------

    def _write_outputs(self, result: RunResult, started_at: str) -> None:
        out = self.settings.out_dir
        if out is None:
            return
        out.mkdir(parents=True, exist_ok=True)
        statuses = result.statuses
        feedback = {path: b.feedback_message for path, b in self.built.nodes}
        header = ""
        if self._halted is not None:
            # Halting turns everything INVALID; what was running when it stopped is what a person wants to see.
            statuses, feedback, why = self._halted
            header = f"halted after tick {result.ticks} ({why}); statuses as they were then:\n"
        (out / "tree.txt").write_text(header + text_tree(self.shape, statuses, feedback), encoding="utf-8")
        warnings: list[str] = []
        if self.settings.render:
            render_to(self.shape, "dot", out / "tree.dot", statuses, self.built.resolved.name)
            if dot_available():
                for fmt in ("svg", "png"):
                    try:
                        render_to(self.shape, fmt, out / f"tree.{fmt}", statuses, self.built.resolved.name)
                    except RenderError as error:
                        warnings.append(str(error))
            else:
                warnings.append("graphviz 'dot' not installed: wrote tree.dot only")
        backend_info = self.backend.info() if self.backend is not None else {"name": None, "clock": type(self.clock).__name__}
        summary = {
            "tree": self.built.resolved.name,
            "file": str(self.built.resolved.file),
            "outcome": result.outcome,
            "reason": result.reason,
            "exit_code": result.exit_code,
            "ticks": result.ticks,
            "clock_time_s": round(result.clock_time, 6),
            "wall_time_s": round(result.wall_time, 6),
            "tick_period_s": self.settings.tick_period,
            "started_at": started_at,
            "actions_by_type": dict(sorted(result.actions.items())),
            "params": summarise(self.built.resolved.params),
            "backend": summarise(backend_info),
            "seed": backend_info.get("seed"),
            "mocked": self.built.mocked,
            "events": dict(sorted(self.log.counts.items())),
            "timing": result.timing,
            "warnings": warnings,
            "invariants": result.invariants,
            "invariants_hold": result.invariants_hold,
        }
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        try:
            write_report(out)
        except Exception as error:  # noqa: BLE001 - the report is only a view of the run folder: it must never fail the run
            warnings.append(report_failed(error))  # the same list as summary["warnings"]
            (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")


def _last_frames(error: BaseException, frames: int = 12) -> list[str]:
    """The exception's last ``frames`` traceback entries and its message, one string each."""
    lines = traceback.format_exception(error)
    return [line.rstrip() for line in lines[-frames:]]


def default_clock(kind: str) -> Clock:
    """``wall`` or ``virtual`` clock for runs without a backend."""
    if kind == "virtual":
        return VirtualClock()
    if kind == "wall":
        return WallClock()
    raise ValueError(f"unknown clock '{kind}': use wall or virtual")
