"""Paper A's search end to end on the simulated HIRO: a short seeded episode ends holding the target.

Seed 2, target "a cube": perception finds one at P >= 0.9, the lift seals, the two-view verification
names it, and the tree ends SUCCESS. The oracle (not the robot) checks what the nozzle holds.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees
import pytest
from clutterbt.executive.loading.load import load_tree
from clutterbt.executive.runlog import read_events
from clutterbt.executive.running.runner import RunResult, RunSettings
from clutterbt.executive.testing import MockRule, mock, run_tree


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@dataclass(frozen=True)
class Episode:
    """How a run on the simulated bin ended: the runner's result and the model the nozzle holds (None: nothing)."""

    result: RunResult
    held_model: int | None


def _episode(tree: str, params: dict[str, Any], out_dir: Path | None = None, *, seed: int = 2, mocks: Sequence[MockRule] = ()) -> Episode:
    """Run ``tree`` with ``params`` on the bin world of ``seed`` (run folder in ``out_dir`` when given), then close the backend."""
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "bin", "seed": seed})
    try:
        settings = RunSettings(tick_period=0.05, max_duration=600, out_dir=out_dir, render=False) if out_dir is not None else None
        result, _ = run_tree(load_tree(tree, params=params), backend=backend, mocks=list(mocks), settings=settings)
        held = backend.suction_attached()
        model = next((int(o.model) for o in backend.scene.objects if o.body_id == held), None)
    finally:
        backend.close()
    return Episode(result, model)


def test_a_short_episode_ends_success_holding_the_target() -> None:
    episode = _episode("find_in_bin", {"target": {"model": 1}})
    assert episode.result.outcome == "SUCCESS", episode.result.reason
    assert episode.held_model == 1  # the nozzle holds a cube


def test_a_wrong_object_lifted_is_put_aside_and_the_search_goes_on(tmp_path: Path) -> None:
    """Seed 2, a cube is lifted; verification is mocked to say "not the target": it goes on the table, and the search perceives again.

    The mock keeps the test about the tree's recovery, whatever perception makes of the view.
    """
    episode = _episode("find_in_bin", {"target": {"model": 1}, "max_cycles": 2}, tmp_path, mocks=[mock("**/VerifyHeld", "FAILURE")])
    on_table = episode.held_model is None
    events = read_events(tmp_path / "events.jsonl")
    finished = [(e["node"].rsplit("/", 1)[-1], e["new"]) for e in events if e.get("event") == "status" and e.get("new") in ("SUCCESS", "FAILURE")]
    assert ("CheckSeal", "SUCCESS") in finished  # something was lifted
    assert ("Transfer", "SUCCESS") in finished  # and put aside on the table
    assert ("Release", "SUCCESS") in finished
    assert on_table
    assert [name for name, _ in finished].count("Perceive") >= 2  # and the search perceived again


def test_a_buried_target_needs_a_sweep_first(tmp_path: Path) -> None:
    """Seed 6: the only red square bar is wholly hidden (the oracle's visible fraction is 0): the first cycle sweeps and lifts nothing."""
    from clutterbt.backends.sim.factory import create
    from clutterbt.backends.sim.oracle import SimOracle

    backend: Any = create({"world": "bin", "seed": 6})
    try:
        with SimOracle(backend) as oracle:
            fractions = oracle.visibility("head")
            copies = [o.body_id for o in oracle.objects if o.kind == "block" and int(o.model) == 7 and o.colour == "red"]
        tree = load_tree("find_in_bin", params={"target": {"model": 7, "colour": "red"}, "max_cycles": 1})
        run_tree(tree, backend=backend, settings=RunSettings(tick_period=0.05, max_duration=600, out_dir=tmp_path, render=False))
    finally:
        backend.close()
    assert copies
    assert all(fractions[body] == 0.0 for body in copies)
    storage = py_trees.blackboard.Blackboard.storage
    assert storage.get("/sweeps") == 1
    assert storage.get("/lifts", 0) == 0
    events = read_events(tmp_path / "events.jsonl")
    swept = [e for e in events if e.get("event") == "status" and e["node"].endswith("/SweepOnce") and e.get("new") == "SUCCESS"]
    assert swept, "the sweep was planned and executed"


def test_the_simple_baseline_runs_and_ends_holding_the_target() -> None:
    episode = _episode("find_in_bin_simple", {"target": {"model": 1}})
    assert episode.result.outcome == "SUCCESS", episode.result.reason
    assert episode.held_model == 1


@pytest.mark.parametrize(("tree", "limits"), [("find_in_bin", {"max_sweeps": 0, "max_lifts": 0}), ("find_in_bin_simple", {"max_lifts": 0})])
def test_with_nothing_left_to_do_the_search_ends_at_once_saying_so(tmp_path: Path, tree: str, limits: dict[str, int]) -> None:
    """Perceiving again would see the same bin: one perception, no motion, FAILURE "gave up"."""
    result = _episode(tree, {"target": {"model": 1}, **limits}, tmp_path).result
    assert result.outcome == "FAILURE"
    assert "gave up" in result.reason
    assert result.actions.get("Perceive") == 1
    assert "ExecuteTrajectory" not in result.actions


def test_a_sweep_that_cannot_be_planned_while_sweeps_are_left_means_perceiving_again(tmp_path: Path) -> None:
    """PlanSweep mocked to fail, no lifts allowed, two sweeps: the first failure means perceiving again, the second uses the last sweep up."""
    params = {"target": {"model": 1}, "max_lifts": 0, "max_sweeps": 2}
    result = _episode("find_in_bin", params, tmp_path, mocks=[mock("**/PlanSweep", "FAILURE")]).result
    assert result.outcome == "FAILURE"
    assert "gave up" in result.reason
    assert result.actions.get("Perceive") == 2
    assert result.actions.get("mock of PlanSweep") == 2


@pytest.mark.parametrize(("method", "lifts"), [("paper", 0), ("project", 1)])
def test_below_the_threshold_only_the_projects_method_lifts_the_likeliest_candidate(tmp_path: Path, method: str, lifts: int) -> None:
    """Seed 2, target "a cube", the threshold check mocked to fail and no sweep allowed: the paper's method gives up
    without a lift; the project's lifts the likeliest cube (P >= 0.1; its plan mocked to fail, to keep the test short),
    asking its verification for P >= 0.8.
    """
    params = {"target": {"model": 1}, "method": method, "max_sweeps": 0, "max_cycles": 1}
    mocks = [mock("**/TryLift/FoundOrLikeliest/Found/TargetFound", "FAILURE"), mock("**/PlanSuction", "FAILURE")]
    result = _episode("find_in_bin", params, tmp_path, mocks=mocks).result
    assert result.outcome == "FAILURE"
    assert py_trees.blackboard.Blackboard.storage.get("/lifts") == lifts
    assert result.actions.get("mock of PlanSuction", 0) == lifts
    events = read_events(tmp_path / "events.jsonl")
    looked = [e for e in events if e.get("event") == "status" and e["node"].endswith("/LikeliestFound") and e.get("new") == "SUCCESS"]
    assert len(looked) == lifts
    if lifts:
        assert py_trees.blackboard.Blackboard.storage.get("/verify_p_min") == 0.8, "a look lift's verification asks for more"
