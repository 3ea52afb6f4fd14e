"""Perceive + TargetFound through executive.testing.tick_node with the sim backend."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import py_trees
import pybullet as p
import pytest
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.executive.testing import tick_node
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from py_trees.common import Status

BIN_WORLD = shipped_workspace("bin")
BIN = BIN_WORLD.container
assert BIN is not None

AWAY = (5.0, 5.0, -5.0)
CX, CY = BIN.center_xy
CUBE = 1


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="module")
def lone_cube() -> Iterator[Any]:
    """The seed-0 bin world with only one cube left in the bin, lying on a face."""
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "bin", "seed": 0})
    try:
        cube = next(o for o in backend.scene.objects if o.model_name == "cube")
        for o in backend.scene.objects:
            p.resetBasePositionAndOrientation(o.body_id, AWAY, (0, 0, 0, 1), physicsClientId=backend.client_id)
        quat = p.getQuaternionFromEuler((0.0, 0.0, 0.5))
        p.resetBasePositionAndOrientation(cube.body_id, (CX, CY, BIN.bottom_z + 0.027), quat, physicsClientId=backend.client_id)
        yield backend
    finally:
        backend.close()


def _perceive(backend: Any, **inputs: Any) -> SceneEstimate:
    result = tick_node("Perceive", {"camera": "head", **inputs}, backend=backend)
    assert result.status is Status.SUCCESS, result.feedback
    scene = result.outputs["scene"]
    assert isinstance(scene, SceneEstimate)
    return scene


def test_target_found_for_a_lone_cube(lone_cube: Any) -> None:
    scene = _perceive(lone_cube)
    assert len(scene.objects) == 1
    result = tick_node("TargetFound", {"scene": scene, "target": {"model": CUBE}}, backend=lone_cube)
    assert result.status is Status.SUCCESS, result.feedback
    assert isinstance(result.outputs["candidate"], ObjectEstimate)
    assert result.outputs["probability"] >= 0.9
    colour = result.outputs["candidate"].colour
    with_colour = tick_node("TargetFound", {"scene": scene, "target": {"model": CUBE, "colour": colour}})
    assert with_colour.status is Status.SUCCESS
    wrong_colour = tick_node("TargetFound", {"scene": scene, "target": {"model": CUBE, "colour": "no-such-colour"}})
    assert wrong_colour.status is Status.FAILURE


def test_target_not_found_for_a_model_not_present(lone_cube: Any) -> None:
    scene = _perceive(lone_cube, method="no_occlusion_aware")
    assert scene.method == "no_occlusion_aware"
    result = tick_node("TargetFound", {"scene": scene, "target": {"model": 6}, "threshold": 0.9})
    assert result.status is Status.FAILURE
    assert "best probability" in result.feedback
    assert "candidate" not in result.outputs


def test_perceive_fails_on_unknown_camera_and_method(lone_cube: Any) -> None:
    result = tick_node("Perceive", {"camera": "nope"}, backend=lone_cube)
    assert result.status is Status.FAILURE
    assert "unknown camera 'nope'" in result.feedback
    result = tick_node("Perceive", {"camera": "head", "method": "magic"}, backend=lone_cube)
    assert result.status is Status.FAILURE
    assert "unknown perception method" in result.feedback


def test_perception_and_sweeping_need_a_container_in_the_workspace(lone_cube: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    open_table = shipped_workspace("table")
    monkeypatch.setattr(type(lone_cube), "workspace", property(lambda self: open_table))
    result = tick_node("Perceive", {"camera": "head"}, backend=lone_cube)
    assert result.status is Status.FAILURE
    assert result.feedback == "perception needs a container to look into, and the backend's workspace has none"
    empty = SceneEstimate(objects=(), cloud=np.zeros((0, 3)), stamp=0.0)
    result = tick_node("PlanSweep", {"scene": empty, "arm": "left"}, backend=lone_cube)
    assert result.status is Status.FAILURE
    assert "workspace has no container to sweep in" in result.feedback
