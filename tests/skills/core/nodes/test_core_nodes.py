"""The shared robot nodes on the simulated HIRO: moving an arm and being pre-empted, going home, suction and its seal check.

Each node runs alone through :class:`clutterbt.executive.testing.NodeHarness` on a real sim backend
(the backend is the clock: a tick lets 50 ms of physics pass).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import py_trees
import pytest
from clutterbt.backends.types import ActionStatus, JointTrajectory
from clutterbt.executive.node import SetupError
from clutterbt.executive.resources import RunResources
from clutterbt.executive.testing import NodeHarness, tick_node
from clutterbt.skills.core.nodes.base import PlannerNode
from py_trees.common import Status

from tests.backends import simtools


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="module")
def hiro() -> Iterator[Any]:
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "bin", "seed": 3, "n_blocks": 6})
    yield backend
    backend.close()


@pytest.fixture(scope="module")
def mico() -> Iterator[Any]:
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "table", "seed": 0})
    yield backend
    backend.close()


def _reach_out(backend: Any, arm: str = "left", dx: tuple[float, float, float] = (0.0, 0.0, 0.12)) -> JointTrajectory:
    return simtools.tool_offset_move(backend.arms[arm], backend.description, dx)


def _settle(backend: Any, seconds: float = 0.6) -> None:
    backend.advance(seconds)


def test_execute_trajectory_runs_to_the_end_reporting_progress(hiro: Any) -> None:
    move = _reach_out(hiro)
    with NodeHarness("ExecuteTrajectory", {"arm": "left", "trajectory": move}, backend=hiro) as harness:
        assert harness.tick() is Status.RUNNING
        feedback = {harness.node.feedback_message}
        while (status := harness.tick()) is Status.RUNNING:
            feedback.add(harness.node.feedback_message)
        assert status is Status.SUCCESS
    assert any(message.endswith(" %") and message != "0 %" for message in feedback)
    np.testing.assert_allclose(hiro.arms["left"].state().positions, move.positions[-1], atol=0.01)
    back = simtools.smooth_move(move.joint_names, hiro.arms["left"].state().positions, move.positions[0], hiro.arms["left"].limits)
    assert tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": back}, backend=hiro).status is Status.SUCCESS


def test_execute_trajectory_pre_empted_cancels_the_motion_and_the_arm_stops_short(hiro: Any) -> None:
    move = _reach_out(hiro, dx=(0.0, 0.0, 0.15))
    start = hiro.arms["left"].state().positions.copy()
    with NodeHarness("ExecuteTrajectory", {"arm": "left", "trajectory": move}, backend=hiro) as harness:
        for _ in range(4):
            assert harness.tick() is Status.RUNNING
        handle = harness.node.running_action
        assert handle is not None
        harness.halt()
        assert handle.status() is ActionStatus.CANCELLED
        assert harness.node.running_action is None
    _settle(hiro)
    state = hiro.arms["left"].state()
    assert np.max(np.abs(state.velocities)) < 1e-3  # it decelerated and holds
    travelled = np.linalg.norm(state.positions - start)
    assert 0.0 < travelled < 0.8 * np.linalg.norm(move.positions[-1] - start)  # stopped short of the goal
    home = simtools.smooth_move(move.joint_names, state.positions, start, hiro.arms["left"].limits)
    assert tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": home}, backend=hiro).status is Status.SUCCESS


def test_execute_trajectory_fails_with_the_drivers_reason_for_a_refused_command(hiro: Any) -> None:
    wrong_start = _reach_out(hiro)
    shifted = JointTrajectory(
        wrong_start.joint_names, wrong_start.times, wrong_start.positions + 0.2, wrong_start.velocities, wrong_start.accelerations
    )
    result = tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": shifted}, backend=hiro)
    assert result.status is Status.FAILURE
    assert result.ticks == 1
    assert result.feedback.startswith("arm left: failed: joint ")
    assert "start tolerance" in result.feedback


def test_execute_trajectory_of_one_sample_succeeds_at_once_and_an_unknown_arm_fails(hiro: Any) -> None:
    here = hiro.arms["left"].state()
    still = JointTrajectory(here.names, np.zeros(1), here.positions[None, :])
    assert tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": still}, backend=hiro).ticks == 1
    result = tick_node("ExecuteTrajectory", {"arm": "tail", "trajectory": still}, backend=hiro)
    assert result.status is Status.FAILURE
    assert result.feedback == "unknown arm 'tail': the backend has head, left, right, waist"


def test_plan_home_returns_an_arm_to_its_home_pose(hiro: Any) -> None:
    assert tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": _reach_out(hiro)}, backend=hiro).status is Status.SUCCESS
    planned = tick_node("PlanHome", {"arm": "left"}, backend=hiro)
    assert planned.status is Status.SUCCESS, planned.feedback
    trajectory = planned.outputs["trajectory"]
    home = np.array([hiro.description.home[j] for j in trajectory.joint_names])
    np.testing.assert_allclose(trajectory.positions[-1], home, atol=1e-6)
    assert tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": trajectory}, backend=hiro).status is Status.SUCCESS
    at_home = tick_node("PlanHome", {"arm": "left"}, backend=hiro)
    assert len(at_home.outputs["trajectory"].times) == 1  # already there: nothing to move


@pytest.fixture
def own_hiro() -> Iterator[Any]:
    """A HIRO of its own: the module's shared one keeps its clock, and CheckSeal's tick counts depend on where it stands."""
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "bin", "seed": 3, "n_blocks": 6})
    yield backend
    backend.close()


def test_plan_retrace_takes_an_arm_back_the_way_it_came_and_only_from_where_it_ended(own_hiro: Any) -> None:
    hiro = own_hiro
    start = hiro.arms["left"].state().positions.copy()
    out = _reach_out(hiro)
    early = tick_node("PlanRetrace", {"arm": "left", "trajectory": out}, backend=hiro)
    assert early.status is Status.FAILURE
    assert "is not where the trajectory ended" in early.feedback
    assert tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": out}, backend=hiro).status is Status.SUCCESS
    retrace = tick_node("PlanRetrace", {"arm": "left", "trajectory": out}, backend=hiro)
    assert retrace.status is Status.SUCCESS, retrace.feedback
    back = retrace.outputs["back"]
    assert back.times[-1] == pytest.approx(out.times[-1])
    assert tick_node("ExecuteTrajectory", {"arm": "left", "trajectory": back}, backend=hiro).status is Status.SUCCESS
    np.testing.assert_allclose(hiro.arms["left"].state().positions, start, atol=2e-3)
    wrong_arm = tick_node("PlanRetrace", {"arm": "right", "trajectory": out}, backend=hiro)
    assert wrong_arm.status is Status.FAILURE
    assert "not arm right's" in wrong_arm.feedback


class _Planner(PlannerNode):
    INPUT_PORTS: dict[str, Any] = {}
    OUTPUT_PORTS: dict[str, Any] = {}


def test_planner_nodes_of_one_run_share_one_planning_scene(hiro: Any) -> None:
    resources = RunResources()
    first, second = _Planner("First"), _Planner("Second")
    for node in (first, second):
        node.setup(clock=hiro, backend=hiro, resources=resources)
    try:
        assert first.planning_scene() is second.planning_scene()
        assert resources.keys() == ["clutterbt.skills.core.planning_scene"]
    finally:
        assert resources.close() == []


def test_a_robot_node_refuses_a_backend_that_is_not_a_robot() -> None:
    with pytest.raises(SetupError, match="is not a robot backend"):
        NodeHarness("PlanHome", {"arm": "left"}, backend=object())


def test_check_seal_waits_for_the_sensor_then_fails_open_to_air(hiro: Any) -> None:
    assert tick_node("SetSuction", {"vacuum": True}, backend=hiro).status is Status.SUCCESS
    assert hiro.suction.is_on
    result = tick_node("CheckSeal", {"settle_s": 0.3}, backend=hiro)
    assert result.status is Status.FAILURE
    assert result.ticks == 7  # RUNNING for 0.3 s of 50 ms ticks, then the reading
    assert result.outputs["pressure_kpa"] > 90.0
    assert result.feedback.startswith("not sealed: ")
    assert result.feedback.endswith(">= 60 kPa")
    assert tick_node("SetSuction", {"vacuum": False}, backend=hiro).status is Status.SUCCESS
    assert not hiro.suction.is_on


def test_check_seal_succeeds_on_a_sealed_block() -> None:
    from clutterbt.backends.sim.factory import create

    for seed in range(6):
        with create({"world": "bin", "seed": seed, "n_blocks": 12, "renderer": "tiny"}) as backend:
            if simtools.press_and_seal(backend) is None:
                continue
            result = tick_node("CheckSeal", {}, backend=backend)
            assert result.status is Status.SUCCESS, result.feedback
            assert result.outputs["pressure_kpa"] < 60.0
            assert result.feedback.startswith("sealed: ")
            return
    pytest.skip("no generated pile had a large block face pointing up")


def test_suction_nodes_fail_clearly_on_a_robot_without_suction(mico: Any) -> None:
    for node, inputs in (("SetSuction", {"vacuum": True}), ("CheckSeal", {"settle_s": 0.0})):
        result = tick_node(node, inputs, backend=mico)
        assert result.status is Status.FAILURE
        assert result.feedback == "the backend's robot has no suction tool"
