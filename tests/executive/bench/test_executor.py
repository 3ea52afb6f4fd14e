"""The benchmark executor: in this process and in local worker processes; results streamed, deaths retried once, errors raised.

Domain-free: the tasks are plain functions of numbers (``tasks.py``). The Ray executor is tested
with episodes in ``tests/bench/test_cluster.py``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest
from clutterbt.executive.bench.executor import (
    ExecutorConfig,
    TaskError,
    add_executor_arguments,
    executor_from_args,
    peak_rss_mb,
    run_tasks,
    throughput,
)
from clutterbt.executive.errors import UsageError

from tests.executive.bench.tasks import always_die, die_once, fail_on_three, square

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(autouse=True)
def importable_tests(monkeypatch: pytest.MonkeyPatch) -> None:
    """Spawned workers import the task functions by name (``tests.executive.bench.tasks``): they need the repository on their path."""
    monkeypatch.syspath_prepend(str(REPO))


def test_in_this_process_the_results_come_in_order_with_their_measurements() -> None:
    results = list(run_tasks(square, [1, 2, 3]))
    assert [(r.index, r.value, r.attempts, r.lost) for r in results] == [(0, 1, 1, None), (1, 4, 1, None), (2, 9, 1, None)]
    assert all(r.wall_s >= 0.0 and r.peak_rss_mb is not None and r.peak_rss_mb > 0 for r in results)
    assert peak_rss_mb() > 10.0


def test_local_workers_give_the_same_results_as_this_process() -> None:
    tasks = list(range(6))
    here = {r.index: r.value for r in run_tasks(square, tasks)}
    there = list(run_tasks(square, tasks, ExecutorConfig(workers=2)))
    assert {r.index: r.value for r in there} == here
    assert sorted(r.index for r in there) == tasks
    assert all(r.attempts == 1 and not r.retried for r in there)
    assert all(r.peak_rss_mb is not None and r.peak_rss_mb > 1.0 for r in there), "each worker reports its own peak memory"


def test_an_exception_in_a_worker_is_raised_with_its_traceback() -> None:
    with pytest.raises(TaskError, match=r"(?s)task 3 raised in its worker.*ValueError: three is not allowed"):
        list(run_tasks(fail_on_three, list(range(5)), ExecutorConfig(workers=2)))


def test_a_worker_that_dies_is_retried_once(tmp_path: Path) -> None:
    tasks = [(n, str(tmp_path / f"died-{n}")) for n in range(3)]
    results = sorted(run_tasks(die_once, tasks, ExecutorConfig(workers=2)), key=lambda r: r.index)
    assert [r.value for r in results] == [0, 10, 20]
    assert [r.attempts for r in results] == [2, 2, 2]
    assert all(r.retried and r.lost is None for r in results)


def test_a_task_whose_worker_dies_every_time_is_lost_not_fatal() -> None:
    results = list(run_tasks(always_die, [7], ExecutorConfig(workers=2)))
    (lost,) = results
    assert lost.value is None
    assert lost.attempts == 2
    assert lost.lost is not None
    assert "exited with code -9" in lost.lost
    assert "every attempt (2)" in lost.lost
    (once,) = run_tasks(always_die, [7], ExecutorConfig(workers=2, retries=0))
    assert once.attempts == 1
    assert once.lost is not None


def test_configuration_and_options() -> None:
    with pytest.raises(ValueError, match="executor must be one of"):
        ExecutorConfig(kind="spark")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="workers >= 1"):
        ExecutorConfig(workers=0)
    parser = argparse.ArgumentParser()
    add_executor_arguments(parser)
    assert executor_from_args(parser.parse_args(["--workers", "3"])) == ExecutorConfig(workers=3)
    ray = executor_from_args(parser.parse_args(["--executor", "ray", "--ray-address", "auto"]))
    assert (ray.kind, ray.ray_address) == ("ray", "auto")
    with pytest.raises(UsageError, match="--ray-address needs --executor ray"):
        executor_from_args(parser.parse_args(["--ray-address", "auto"]))
    with pytest.raises(UsageError, match="--workers 0"):
        executor_from_args(parser.parse_args(["--workers", "0"]))
    assert ExecutorConfig(workers=2).describe() == {"kind": "local", "workers": 2, "ray_address": None, "retries": 1}


def test_throughput_is_episodes_per_hour_per_core() -> None:
    assert throughput(10, 1800.0, 2) == pytest.approx(10.0)
    assert throughput(10, 0.0, 2) is None
