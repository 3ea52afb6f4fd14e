"""Relocating an object with the nodes: grasp a cup, carry it to a spot, lower, release, retreat; it stands there.

The spot is given (the potential field's job is to choose it); the oracle scores where the cup ends up.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import py_trees
import pytest
from clutterbt.backends.sim.oracle import SimOracle
from clutterbt.executive.testing import tick_node
from py_trees.common import Status

from tests.skills.clear_then_grasp.tablescene import Place, perceive, table_scene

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


def test_a_cup_is_carried_to_a_spot_released_and_stands_there() -> None:
    spot = (0.38, 0.18)
    with table_scene(Place("cup", (0.47, 0.05), 0.3), (Place("apple", (0.40, -0.12)),)) as backend:
        estimate = perceive(backend)
        taken = tick_node("PlanPlace", {"estimate": estimate, "grasp": "cup", "spot": spot, "arm": ARM}, backend=backend)
        assert taken.status is Status.FAILURE
        assert taken.feedback == "grasp must be PlanGrasp's grasp (a GraspPlan), got str"
        planned = step("PlanGrasp", {"estimate": estimate, "arm": ARM}, backend)
        grasp = planned.outputs["grasp"]
        for node, inputs in (
            ("ExecuteTrajectory", {"arm": ARM, "trajectory": planned.outputs["approach"]}),
            ("CloseGripper", {}),
            ("ExecuteTrajectory", {"arm": ARM, "trajectory": planned.outputs["lift"]}),
        ):
            step(node, inputs, backend)
        occupied = tick_node("PlanPlace", {"estimate": estimate, "grasp": grasp, "spot": (0.41, -0.10), "arm": ARM}, backend=backend)
        assert occupied.status is Status.FAILURE
        assert occupied.feedback.startswith("place object 0 at (0.410, -0.100): the spot is taken by object 1 (")
        bad = tick_node("PlanPlace", {"estimate": estimate, "grasp": grasp, "spot": "there", "arm": ARM}, backend=backend)
        assert bad.feedback == "spot must be (x, y) in metres, got 'there'"
        placed = step("PlanPlace", {"estimate": estimate, "grasp": grasp, "spot": spot, "arm": ARM}, backend)
        assert placed.feedback == "object 0 to (0.380, 0.180)"
        step("ExecuteTrajectory", {"arm": ARM, "trajectory": placed.outputs["carry"]}, backend)
        assert backend.gripper.grasp_detected()  # carried, not dropped
        step("ExecuteTrajectory", {"arm": ARM, "trajectory": placed.outputs["lower"]}, backend)
        step("OpenGripper", {}, backend)
        step("ExecuteTrajectory", {"arm": ARM, "trajectory": placed.outputs["retreat"]}, backend)
        backend.advance(0.5)
        assert backend.gripper_held() is None
        with SimOracle(backend) as oracle:
            pose = oracle.pose(backend.scene.objects[0].body_id)
        assert float(np.linalg.norm(pose[:2, 3] - spot)) < 0.02  # where it was put
        assert float(pose[2, 2]) > 0.99  # standing upright
        assert abs(float(pose[2, 3]) - backend.workspace.table.top_z) < 0.005  # on the table
