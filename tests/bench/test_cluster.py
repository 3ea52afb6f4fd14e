"""Episodes on the benchmark executors: a local Ray instance (two CPUs) gives the same per-episode results as this process,
and an episode whose worker is killed mid-way is run again, locally and on Ray.

Short episodes: 10 blocks, 2 s of sim time. The Ray tests need the ``cluster`` extra (``ray``,
installed with ``dev``); without it they are skipped.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from clutterbt.bench.find_in_bin import Config, EpisodeRecord, EpisodeTask, collect, run_episode
from clutterbt.executive.bench.executor import ExecutorConfig, run_tasks

from tests.bench.cluster_tasks import DoomedTask, killed_once

REPO = Path(__file__).resolve().parents[2]
SHORT = (("n_blocks", "10"),)
PROPOSED = Config("proposed", "proposed")


def _outcome(record: EpisodeRecord) -> dict[str, Any]:
    """What must not depend on the executor: everything but the wall-clock and memory figures."""
    out = record.to_json()
    for key in ("wall_s", "cpu_s", "peak_rss_mb", "attempts"):
        out.pop(key)
    return out


@pytest.fixture(autouse=True)
def importable_tests(monkeypatch: pytest.MonkeyPatch) -> None:
    """Spawned local workers import ``tests.bench.cluster_tasks`` by name."""
    monkeypatch.syspath_prepend(str(REPO))


@pytest.fixture(scope="module")
def ray_cluster() -> Iterator[Any]:
    ray = pytest.importorskip("ray", reason="the cluster extra (ray) is not installed")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    # The test module's task (killed_once) travels by value: Ray's workers need not import the tests.
    import tests.bench.cluster_tasks as module

    ray.cloudpickle.register_pickle_by_value(module)
    try:
        yield ray
    finally:
        ray.cloudpickle.unregister_pickle_by_value(module)
        ray.shutdown()


def test_four_episodes_on_ray_give_the_same_results_as_this_process(ray_cluster: Any) -> None:
    here = collect([PROPOSED], 0, 4, 1, max_sim_s=2.0, sim_options=SHORT)
    there = collect([PROPOSED], 0, 4, ExecutorConfig(kind="ray"), max_sim_s=2.0, sim_options=SHORT)
    assert there.used == here.used == [0, 1, 2, 3]
    assert [_outcome(r) for r in there.records["proposed"]] == [_outcome(r) for r in here.records["proposed"]]
    assert there.cores == 2
    figures = there.throughput()
    assert figures["episodes_per_hour_per_core"] > 0
    assert figures["worker_peak_rss_mb"] > 100, "a worker with pybullet and a scene"
    assert figures["retried"] == []
    assert figures["lost"] == []


def test_an_episode_whose_ray_worker_is_killed_is_run_again(ray_cluster: Any, tmp_path: Path) -> None:
    episode = EpisodeTask(PROPOSED, 5, 2.0, None, SHORT)
    expected = run_episode(episode)
    assert expected is not None
    (result,) = run_tasks(killed_once, [DoomedTask(episode, str(tmp_path / "marker"))], ExecutorConfig(kind="ray"))
    assert (tmp_path / "marker").exists(), "the first attempt was killed"
    assert result.attempts == 2
    assert result.lost is None
    assert result.value is not None
    assert _outcome(result.value) == _outcome(expected)


def test_an_episode_whose_local_worker_is_killed_is_run_again(tmp_path: Path) -> None:
    episode = EpisodeTask(PROPOSED, 5, 2.0, None, SHORT)
    tasks = [DoomedTask(episode, str(tmp_path / "marker")), DoomedTask(EpisodeTask(PROPOSED, 6, 2.0, None, SHORT), str(tmp_path / "m2"))]
    (tmp_path / "m2").write_text("never killed", encoding="utf-8")
    results = sorted(run_tasks(killed_once, tasks, ExecutorConfig(workers=2)), key=lambda r: r.index)
    assert [r.attempts for r in results] == [2, 1]
    expected = run_episode(episode)
    assert expected is not None
    assert results[0].value is not None
    assert _outcome(results[0].value) == _outcome(expected)


def test_the_documented_cluster_config_installs_the_cluster_extra_and_starts_ray() -> None:
    import yaml

    config = yaml.safe_load((REPO / "docs" / "ray-cluster.yaml").read_text(encoding="utf-8"))
    assert {"cluster_name", "provider", "auth", "setup_commands", "head_start_ray_commands", "worker_start_ray_commands"} <= set(config)
    assert any(".[cluster]" in command and "make venv" in command for command in config["setup_commands"])
    assert any("ray start --head" in command for command in config["head_start_ray_commands"])
    assert all("--address=$RAY_HEAD_IP:6379" in c for c in config["worker_start_ray_commands"] if "ray start" in c)
