"""Grasping lone objects on the simulated table with the nodes, as a tree would: plan, open, reach, close, lift, check.

Each scene is hand-placed (:mod:`tests.skills.clear_then_grasp.tablescene`); perception is the
frame's points grouped by the sim's segmentation (the test's stand-in for the clusters). The oracle
is read only to score: the object rose with the hand and is between the fingers.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import py_trees
import pybullet as p
import pytest
from clutterbt.executive.testing import tick_node
from clutterbt.skills.clear_then_grasp.grasp.motions import GraspPlan
from py_trees.common import Status

from tests.skills.clear_then_grasp.tablescene import Place, body_height, perceive, table_scene

ARM = "arm"


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def step(node: str, inputs: dict[str, Any], backend: Any) -> Any:
    result = tick_node(node, inputs, backend=backend, max_ticks=2000)
    assert result.status is Status.SUCCESS, f"{node}: {result.feedback}"
    return result


@pytest.mark.parametrize("cls", ["apple", "cup", "banana", "bottle"])
def test_a_lone_object_is_grasped_lifted_10_cm_and_held(cls: str) -> None:
    with table_scene(Place(cls, (0.47, 0.02), 0.4)) as backend:
        estimate = perceive(backend)
        planned = step("PlanGrasp", {"estimate": estimate, "arm": ARM}, backend)
        grasp: GraspPlan = planned.outputs["grasp"]
        if cls == "bottle":
            assert grasp.candidate.tilt_deg >= 30.0  # a top-down grasp would hold only its shoulder
            assert "must reach 50 % of its height" in " ".join(grasp.tried)
        else:
            assert grasp.candidate.label.startswith("top-down")
        assert planned.feedback.startswith("object 0: ")
        body = backend.scene.objects[0].body_id
        z0 = body_height(backend, body)
        step("OpenGripper", {}, backend)
        step("ExecuteTrajectory", {"arm": ARM, "trajectory": planned.outputs["approach"]}, backend)
        closed = step("CloseGripper", {}, backend)
        assert closed.outputs["width"] == pytest.approx(planned.outputs["width"], abs=0.015)
        step("ExecuteTrajectory", {"arm": ARM, "trajectory": planned.outputs["lift"]}, backend)
        step("CheckGrasp", {"expected_width": planned.outputs["width"], "watch_s": 0.5}, backend)
        assert backend.gripper.grasp_detected()
        assert backend.gripper_held() == body
        assert body_height(backend, body) - z0 == pytest.approx(0.10, abs=0.015)


def test_a_grasp_that_closes_on_nothing_is_reported() -> None:
    with table_scene(Place("apple", (0.46, -0.03))) as backend:
        planned = step("PlanGrasp", {"estimate": perceive(backend), "arm": ARM}, backend)
        body = backend.scene.objects[0].body_id  # taken away before the fingers close: to the table's far corner
        p.resetBasePositionAndOrientation(body, (0.85, 0.55, 0.04), (0.0, 0.0, 0.0, 1.0), physicsClientId=backend.client_id)
        step("ExecuteTrajectory", {"arm": ARM, "trajectory": planned.outputs["approach"]}, backend)
        closed = tick_node("CloseGripper", {}, backend=backend)
        assert closed.status is Status.FAILURE
        assert closed.feedback.startswith("closed on nothing: the fingers closed to ")
        checked = tick_node("CheckGrasp", {"expected_width": planned.outputs["width"]}, backend=backend)
        assert checked.status is Status.FAILURE
        assert checked.feedback.startswith("no grasp: the fingers are closed on nothing (0.0 mm apart)")


def test_plan_grasp_fails_clearly() -> None:
    with table_scene(Place("cup", (0.46, 0.0))) as backend:
        estimate = perceive(backend)
        missing = tick_node("PlanGrasp", {"estimate": estimate, "object": 7, "arm": ARM}, backend=backend)
        assert missing.status is Status.FAILURE
        assert missing.feedback == "grasp: no object 7 in the estimate (objects [0])"
        wrong_arm = tick_node("PlanGrasp", {"estimate": estimate, "arm": "left"}, backend=backend)
        assert wrong_arm.status is Status.FAILURE
        assert wrong_arm.feedback == "unknown arm 'left': the backend has arm"
