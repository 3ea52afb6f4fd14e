"""Running a benchmark's tasks (episodes) on an executor: this process, local worker processes, or a Ray cluster.

Domain-free: a *task* is any picklable value and ``fn`` any importable function of one task
(``fn(task) -> result``), seeded by what the task holds, so results do not depend on the executor,
the worker count or the order in which tasks finish. :func:`run_tasks` yields each task's
:class:`TaskResult` as it finishes (the caller puts it in its progress bar and orders the results
by task for its JSON).

Executors (:class:`ExecutorConfig`):

- ``local`` with ``workers`` = 1: in this process, one after the other (the tests, a debugger);
- ``local`` with ``workers`` > 1: one spawned process per task, at most ``workers`` at a time (a
  fresh interpreter each time: nothing carried between tasks, such as a pybullet client, an EGL
  renderer or a blackboard);
- ``ray``: one Ray task per task (``num_cpus=1``; ``max_calls=1``, so a fresh worker process each
  time, as locally) on the cluster at ``ray_address`` (``auto``: the cluster this machine belongs
  to; ``HOST:PORT``: a head node's GCS address), or on a Ray instance this process already started
  (``ray.init(...)``), or else on a local one it starts. Ray is an optional extra
  (``pip install 'clutterbt[cluster]'``), imported only here and only for this executor.

A worker that dies in a task (killed, out of memory, a segfault in a native library; a lost node
on a cluster) is retried once (``retries``): the result says how many attempts it took
(:attr:`TaskResult.attempts`), and a task whose worker died on every attempt comes back *lost*
(:attr:`TaskResult.lost` says why, ``value`` is None), so a long run is not thrown away for one
machine. An exception raised by ``fn`` is not a death: it is a bug, the same on every attempt, and
:func:`run_tasks` raises :class:`TaskError` with the worker's traceback.

Per task the worker measures its wall time (s) and its peak resident memory (MiB, the process's
``ru_maxrss``: with one process per task, the task's own peak; in this process, the process's).

Units: seconds, MiB.
"""

from __future__ import annotations

import argparse
import resource
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing import get_context
from multiprocessing.connection import Connection, wait
from typing import Any, Generic, Literal, TypeVar

from clutterbt.executive.bench.base import available_cpus
from clutterbt.executive.errors import UsageError

__all__ = [
    "EXECUTORS",
    "ExecutorConfig",
    "TaskError",
    "TaskResult",
    "add_executor_arguments",
    "cluster_cpus",
    "executor_from_args",
    "peak_rss_mb",
    "run_tasks",
    "throughput",
]

T = TypeVar("T")
R = TypeVar("R")

ExecutorKind = Literal["local", "ray"]
EXECUTORS: tuple[ExecutorKind, ...] = ("local", "ray")
"""The executors :func:`run_tasks` knows."""


@dataclass(frozen=True)
class ExecutorConfig:
    """Where tasks run (module docstring).

    Attributes:
        kind: ``local`` (this process or local worker processes) or ``ray``.
        workers: local: tasks at a time (1: in this process); ray: ignored (the cluster's CPUs decide).
        ray_address: ray: ``auto``, ``HOST:PORT``, or None (a Ray this process started, else a new local one).
        retries: how many times a task whose worker died is run again.
    """

    kind: ExecutorKind = "local"
    workers: int = 1
    ray_address: str | None = None
    retries: int = 1

    def __post_init__(self) -> None:
        if self.kind not in EXECUTORS:
            raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {self.kind!r}")
        if self.workers < 1 or self.retries < 0:
            raise ValueError(f"ExecutorConfig needs workers >= 1 and retries >= 0, got {self}")

    def describe(self) -> dict[str, Any]:
        """The configuration, JSON-able (a benchmark's ``executor`` key)."""
        return {
            "kind": self.kind,
            "workers": self.workers if self.kind == "local" else None,
            "ray_address": self.ray_address,
            "retries": self.retries,
        }


@dataclass(frozen=True)
class TaskResult(Generic[R]):
    """One task's end.

    Attributes:
        index: the task's position in the sequence given to :func:`run_tasks`.
        value: what ``fn`` returned; None when the task was lost.
        attempts: how many times it ran (1; 2 after its worker died once).
        lost: why the task has no value (its worker died on every attempt), else None.
        wall_s: the wall time of the attempt that finished, s (0 when lost).
        peak_rss_mb: the peak resident memory of the process that ran it, MiB (None when lost).
    """

    index: int
    value: R | None
    attempts: int = 1
    lost: str | None = None
    wall_s: float = 0.0
    peak_rss_mb: float | None = None

    @property
    def retried(self) -> bool:
        """Whether a worker died running it before the attempt that finished (or it was lost)."""
        return self.attempts > 1 or self.lost is not None


class TaskError(RuntimeError):
    """``fn`` raised in a worker: the message holds the task's index and the worker's traceback."""


def peak_rss_mb() -> float:
    """This process's peak resident memory so far, MiB (``ru_maxrss``, KiB on Linux)."""
    return float(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) / 1024.0


def _measured(fn: Callable[[T], R], task: T) -> tuple[R, float, float]:
    """``fn(task)`` with its wall time (s) and the process's peak memory after it (MiB): what a worker sends back."""
    start = time.perf_counter()
    value = fn(task)
    return value, time.perf_counter() - start, peak_rss_mb()


def run_tasks(fn: Callable[[T], R], tasks: Sequence[T], config: ExecutorConfig = ExecutorConfig()) -> Iterator[TaskResult[R]]:
    """Run ``fn`` on every task of ``tasks`` on the executor ``config``; yield each :class:`TaskResult` as it finishes.

    Raises:
        TaskError: ``fn`` raised (the other workers are stopped first).
        UsageError: ``config.kind`` is ``ray`` and Ray is not installed, or the cluster cannot be reached.
    """
    if not tasks:
        return
    if config.kind == "ray":
        yield from _run_ray(fn, tasks, config)
    elif config.workers <= 1:
        for index, task in enumerate(tasks):
            value, wall, peak = _measured(fn, task)
            yield TaskResult(index, value, 1, None, wall, peak)
    else:
        yield from _run_local(fn, tasks, config)


# -- local worker processes ----------------------------------------------------------------------


def _child(fn: Callable[[T], R], task: T, conn: Connection) -> None:
    """A worker process: run the task, send ``("ok", value, wall, peak)`` or ``("error", traceback)``."""
    try:
        value, wall, peak = _measured(fn, task)
    except BaseException:  # noqa: BLE001 - everything goes back to the parent, which raises it
        conn.send(("error", traceback.format_exc()))
    else:
        conn.send(("ok", value, wall, peak))
    finally:
        conn.close()


@dataclass
class _Running:
    index: int
    attempt: int
    process: Any  # multiprocessing's SpawnProcess (untyped there)
    conn: Connection


def _run_local(fn: Callable[[T], R], tasks: Sequence[T], config: ExecutorConfig) -> Iterator[TaskResult[R]]:
    """One spawned process per task, ``config.workers`` at a time; a task whose process exits without an answer is run again."""
    context = get_context("spawn")
    pending: deque[tuple[int, int]] = deque((i, 1) for i in range(len(tasks)))
    running: dict[int, _Running] = {}  # by the process's sentinel
    try:
        while pending or running:
            while pending and len(running) < config.workers:
                index, attempt = pending.popleft()
                receiver, sender = context.Pipe(duplex=False)
                process = context.Process(target=_child, args=(fn, tasks[index], sender), name=f"task-{index}", daemon=True)
                process.start()
                sender.close()  # the child holds it: EOF here once the child is gone
                running[process.sentinel] = _Running(index, attempt, process, receiver)
            by_conn = {id(r.conn): s for s, r in running.items()}
            ready = wait([*running, *(r.conn for r in running.values())])
            done: set[int] = set()
            for handle in ready:
                done.add(int(handle) if isinstance(handle, int) else by_conn[id(handle)])
            for sentinel in done:
                job = running.pop(sentinel)
                message: tuple[Any, ...] | None = None
                try:
                    if job.conn.poll():
                        message = job.conn.recv()
                except (EOFError, OSError):
                    message = None
                job.conn.close()
                job.process.join()
                if message is not None and message[0] == "error":
                    raise TaskError(f"task {job.index} raised in its worker:\n{message[1]}")
                if message is not None:
                    yield TaskResult(job.index, message[1], job.attempt, None, float(message[2]), float(message[3]))
                    continue
                why = f"its worker process exited with code {job.process.exitcode} without an answer"
                if job.attempt <= config.retries:
                    pending.append((job.index, job.attempt + 1))
                else:
                    yield TaskResult(job.index, None, job.attempt, f"{why} on every attempt ({job.attempt})")
    finally:
        for job in running.values():
            if job.process.is_alive():
                job.process.kill()
            job.process.join()
            job.conn.close()


# -- Ray -----------------------------------------------------------------------------------------


RAY_DEATHS: tuple[str, ...] = ("WorkerCrashedError", "NodeDiedError", "LocalRayletDiedError", "OutOfMemoryError")
"""The ``ray.exceptions`` that mean the task's worker (or its node) died, as opposed to ``fn`` raising."""


def _ray() -> Any:
    """The ``ray`` module, or a usage error saying how to install it."""
    try:
        import ray  # noqa: PLC0415 - an optional extra, only for this executor
    except ImportError:
        raise UsageError("--executor ray needs Ray: pip install 'clutterbt[cluster]'") from None
    return ray


def _ray_task(fn: Callable[[T], R], task: T) -> tuple[R, float, float]:
    """What a Ray worker runs: :func:`_measured` (module level, so workers import it by name)."""
    return _measured(fn, task)


def _connect(ray: Any, config: ExecutorConfig) -> None:
    """Join the cluster at ``config.ray_address``, or keep the Ray this process started, or start a local one."""
    if ray.is_initialized():
        return
    try:
        if config.ray_address is not None:
            ray.init(address=config.ray_address, log_to_driver=False)
        else:
            ray.init(log_to_driver=False, include_dashboard=False)
    except ConnectionError as error:
        raise UsageError(f"--ray-address {config.ray_address}: cannot reach a Ray cluster ({error})") from None


def _run_ray(fn: Callable[[T], R], tasks: Sequence[T], config: ExecutorConfig) -> Iterator[TaskResult[R]]:
    """One Ray task per task (fresh worker each: ``max_calls=1``); a task whose worker died is submitted again."""
    ray = _ray()
    _connect(ray, config)
    # Ray's own retries are off: this loop retries, so that it can say which tasks needed it.
    remote = ray.remote(num_cpus=1, max_calls=1, max_retries=0)(_ray_task)
    deaths = tuple(getattr(ray.exceptions, name) for name in RAY_DEATHS if hasattr(ray.exceptions, name))
    fn_ref = ray.put(fn)
    refs: dict[Any, tuple[int, int]] = {}
    for index, task in enumerate(tasks):
        refs[remote.remote(fn_ref, task)] = (index, 1)
    try:
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                index, attempt = refs.pop(ref)
                try:
                    value, wall, peak = ray.get(ref)
                except deaths as error:
                    if attempt <= config.retries:
                        refs[remote.remote(fn_ref, tasks[index])] = (index, attempt + 1)
                    else:
                        yield TaskResult(index, None, attempt, f"its Ray worker died on every attempt ({attempt}): {type(error).__name__}")
                    continue
                except ray.exceptions.RayTaskError as error:
                    raise TaskError(f"task {index} raised in its Ray worker:\n{error}") from None
                yield TaskResult(index, value, attempt, None, float(wall), float(peak))
    finally:
        for ref in refs:
            ray.cancel(ref, force=True)


def cluster_cpus(config: ExecutorConfig) -> int:
    """The cores tasks run on at once: local workers (1 in this process), or the Ray cluster's CPUs (Ray must be connected)."""
    if config.kind == "local":
        return config.workers
    ray = _ray()
    return max(1, int(ray.cluster_resources().get("CPU", 1)))


def throughput(episodes: int, elapsed_s: float, cores: int) -> float | None:
    """Episodes per hour per core: ``episodes`` finished in ``elapsed_s`` of wall time on ``cores`` cores; None without time."""
    if elapsed_s <= 0 or cores <= 0:
        return None
    return episodes / (elapsed_s / 3600.0) / cores


# -- command-line options ------------------------------------------------------------------------


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers N``, ``--executor local|ray``, ``--ray-address ADDR``: for any benchmark that runs tasks."""
    parser.add_argument("--workers", type=int, default=None, help="local worker processes, one task each (default: the CPUs; 1: in this process)")
    parser.add_argument("--executor", choices=EXECUTORS, default="local", help="where tasks run: local processes (default) or a Ray cluster")
    parser.add_argument(
        "--ray-address",
        default=None,
        metavar="auto|HOST:PORT",
        help="with --executor ray: the cluster to join (auto: the one this machine is part of); default: start a local Ray",
    )


def executor_from_args(args: argparse.Namespace) -> ExecutorConfig:
    """The :class:`ExecutorConfig` of :func:`add_executor_arguments`' options (a bad one is a usage error)."""
    workers = args.workers if args.workers is not None else available_cpus()
    if workers < 1:
        raise UsageError(f"--workers {workers}: expected at least 1")
    if args.ray_address is not None and args.executor != "ray":
        raise UsageError("--ray-address needs --executor ray")
    return ExecutorConfig(kind=args.executor, workers=workers, ray_address=args.ray_address)
