"""The gripper nodes on the simulated MICO2: open, close on an object and on nothing, pre-emption, the grasp check and a slip.

Each node runs alone through :class:`clutterbt.executive.testing.NodeHarness` on a real sim backend
(a tick lets 50 ms of physics pass). An object is put between the open fingers at home by hand (on
a static pedestal, as in ``tests/backends/test_sim_gripper.py``): the planner's grasps are tested
in ``tests/skills/clear_then_grasp``.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import py_trees
import pybullet as p
import pytest
from clutterbt.backends.table_objects import load_table_objects
from clutterbt.backends.types import ActionStatus
from clutterbt.executive.testing import NodeHarness, tick_node
from clutterbt.skills.core.nodes.gripper import EMPTY_BELOW_M
from py_trees.common import Status


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture
def mico() -> Iterator[Any]:
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "table", "seed": 0, "obstacles": 0, "renderer": "tiny"})
    yield backend
    backend.close()


def _open(backend: Any) -> None:
    assert tick_node("OpenGripper", {}, backend=backend).status is Status.SUCCESS


def _cup_between_the_fingers(backend: Any) -> int:
    """A cup on a static pedestal, its grasp height at the open fingers' grasp centre (the arm at home); its body id."""
    from clutterbt.backends.sim import table_world

    client = backend.client_id
    model = load_table_objects()["cup"]
    centre = backend.arms["arm"].tool_pose()[:3, 3]
    base = float(centre[2]) - model.grasp_height_m
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.05, 0.05, base / 2], physicsClientId=client)
    p.createMultiBody(0.0, shape, basePosition=[centre[0], centre[1], base / 2], physicsClientId=client)
    with tempfile.TemporaryDirectory() as tmp:
        placed = table_world.create_table_object(table_world.ShapeCache(client, Path(tmp)), model, (float(centre[0]), float(centre[1])), 0.0, z=base)
    backend.advance(0.1)
    return placed.body_id


def test_close_on_nothing_fails_clearly_and_open_reopens(mico: Any) -> None:
    result = tick_node("CloseGripper", {}, backend=mico)
    assert result.status is Status.FAILURE
    assert result.feedback.startswith("closed on nothing: the fingers closed to ")
    assert result.feedback.endswith("(< 5 mm), nothing is between them")
    assert result.outputs["width"] < EMPTY_BELOW_M
    assert result.ticks > 5  # it ran: about 1 s of closing
    opened = tick_node("OpenGripper", {}, backend=mico)
    assert opened.status is Status.SUCCESS
    assert mico.gripper.width() == pytest.approx(0.085, abs=0.002)
    grip = tick_node("CheckGrasp", {"watch_s": 0.0}, backend=mico)
    assert grip.status is Status.FAILURE
    assert grip.feedback.startswith("no grasp: the gripper holds nothing (opening 8")


def test_close_pre_empted_cancels_the_close_and_the_fingers_stop(mico: Any) -> None:
    with NodeHarness("CloseGripper", {}, backend=mico) as harness:
        for _ in range(6):
            assert harness.tick() is Status.RUNNING
        handle = harness.node.running_action
        assert handle is not None
        assert harness.node.feedback_message.endswith(" %")
        harness.halt()
        assert handle.status() is ActionStatus.CANCELLED
        assert harness.node.running_action is None
    width = mico.gripper.width()
    assert 0.02 < width < 0.07  # stopped part-way
    mico.advance(0.5)
    assert mico.gripper.width() == pytest.approx(width, abs=0.002)  # and holds there
    _open(mico)


def test_close_on_a_cup_holds_it_and_the_check_passes_then_a_slip_is_reported(mico: Any) -> None:
    cup = _cup_between_the_fingers(mico)
    closed = tick_node("CloseGripper", {}, backend=mico)
    assert closed.status is Status.SUCCESS, closed.feedback
    assert closed.outputs["width"] == pytest.approx(0.080, abs=0.006)
    assert closed.feedback.startswith("stalled at ")
    held = tick_node("CheckGrasp", {"expected_width": 0.080}, backend=mico)
    assert held.status is Status.SUCCESS, held.feedback
    assert held.ticks == 5  # watched for 0.2 s of 50 ms ticks
    assert held.feedback.startswith("holding at ")
    wrong = tick_node("CheckGrasp", {"expected_width": 0.050, "watch_s": 0.0}, backend=mico)
    assert wrong.status is Status.FAILURE
    assert wrong.feedback.startswith("not the expected grasp: held at ")
    assert "wider than the expected 50.0 mm (tolerance 15 mm)" in wrong.feedback
    p.removeBody(cup, physicsClientId=mico.client_id)  # the object slips out: the squeezing fingers close on
    with NodeHarness("CheckGrasp", {"expected_width": 0.080, "watch_s": 2.0}, backend=mico) as harness:
        status = Status.RUNNING
        while status is Status.RUNNING:
            status = harness.tick()
        assert status is Status.FAILURE
        assert harness.ticks < 20  # at once, not at the end of the watch
        assert harness.node.feedback_message.startswith(("slipping: the opening shrank from 8", "grasp lost: the fingers closed from 8"))
        assert harness.node.feedback_message.endswith(("the object slipped out", "of watching"))
    _open(mico)


def test_gripper_nodes_fail_clearly_on_a_robot_without_a_gripper() -> None:
    from clutterbt.backends.sim.factory import create

    with create({"world": "bin", "seed": 0, "n_blocks": 1, "renderer": "tiny"}) as hiro:
        for node in ("OpenGripper", "CloseGripper", "CheckGrasp"):
            result = tick_node(node, {}, backend=hiro)
            assert result.status is Status.FAILURE
            assert result.feedback == "the backend's robot has no gripper"
