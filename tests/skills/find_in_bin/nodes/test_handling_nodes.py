"""Paper A's handling nodes on their own: choosing what to lift, putting aside, showing a held block to the camera.

A seed-0 bin with one cube left in it, lying on a face; each node runs through
:func:`clutterbt.executive.testing.tick_node` on the sim backend (the simulation is the world, the
nodes see only perception's estimate of the head camera's frame).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import py_trees
import pybullet as p
import pytest
from clutterbt.backends.types import ActionStatus
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.executive.testing import NodeHarness, tick_node
from clutterbt.skills.find_in_bin.handling.place import PlaceParams
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from py_trees.common import Status

AWAY = (5.0, 5.0, -5.0)
CUBE = 1
LOOK_AT = [0.70, -0.05, 0.05]
VERIFY = {"arm": "right", "camera": "head", "look_at": LOOK_AT}
BIN = shipped_workspace("bin").container
assert BIN is not None


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(scope="module")
def lone_cube() -> Iterator[tuple[Any, str]]:
    """The seed-0 bin world with only one cube left in the bin, and the cube's colour."""
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "bin", "seed": 0})
    try:
        cube = next(o for o in backend.scene.objects if o.model_name == "cube")
        for o in backend.scene.objects:
            p.resetBasePositionAndOrientation(o.body_id, AWAY, (0, 0, 0, 1), physicsClientId=backend.client_id)
        quat = p.getQuaternionFromEuler((0.0, 0.0, 0.5))
        cx, cy = BIN.center_xy
        p.resetBasePositionAndOrientation(cube.body_id, (cx, cy, BIN.bottom_z + 0.027), quat, physicsClientId=backend.client_id)
        yield backend, cube.colour
    finally:
        backend.close()


def _perceived(backend: Any) -> tuple[SceneEstimate, ObjectEstimate]:
    perceived = tick_node("Perceive", {"camera": "head"}, backend=backend)
    assert perceived.status is Status.SUCCESS, perceived.feedback
    scene = perceived.outputs["scene"]
    found = tick_node("TargetFound", {"scene": scene, "target": {"model": CUBE}})
    assert found.status is Status.SUCCESS, found.feedback
    return scene, found.outputs["candidate"]


def _execute(backend: Any, trajectory: Any) -> None:
    result = tick_node("ExecuteTrajectory", {"arm": "right", "trajectory": trajectory}, backend=backend)
    assert result.status is Status.SUCCESS, result.feedback


@pytest.fixture(scope="module")
def held_cube(lone_cube: tuple[Any, str]) -> tuple[Any, str, ObjectEstimate]:
    """The lone cube lifted on the right nozzle by the lift nodes (plan, approach, descend, vacuum, lift, seal, rise)."""
    backend, colour = lone_cube
    scene, cube = _perceived(backend)
    plan = tick_node("PlanSuction", {"arm": "right", "scene": scene, "candidate": cube}, backend=backend)
    assert plan.status is Status.SUCCESS, plan.feedback
    _execute(backend, plan.outputs["approach"])
    _execute(backend, plan.outputs["descend"])
    assert tick_node("SetSuction", {"vacuum": True}, backend=backend).status is Status.SUCCESS
    _execute(backend, plan.outputs["lift"])
    assert tick_node("CheckSeal", {}, backend=backend).status is Status.SUCCESS
    _execute(backend, plan.outputs["clear"])
    assert backend.suction_attached() is not None
    return backend, colour, cube


def test_select_liftable_takes_the_lone_cube(lone_cube: tuple[Any, str]) -> None:
    backend, _ = lone_cube
    scene, cube = _perceived(backend)
    result = tick_node("SelectLiftable", {"arm": "right", "scene": scene}, backend=backend)
    assert result.status is Status.SUCCESS, result.feedback
    assert result.outputs["candidate"].id == cube.id
    assert result.feedback == f"object {cube.id}"


def test_select_liftable_fails_on_an_empty_scene_or_without_tries(lone_cube: tuple[Any, str]) -> None:
    backend, _ = lone_cube
    empty = SceneEstimate(objects=(), cloud=np.zeros((0, 3)), stamp=0.0)
    result = tick_node("SelectLiftable", {"arm": "right", "scene": empty}, backend=backend)
    assert (result.status, result.feedback) == (Status.FAILURE, "no object to lift: the scene is empty")
    scene, _ = _perceived(backend)
    result = tick_node("SelectLiftable", {"arm": "right", "scene": scene, "max_tries": 0}, backend=backend)
    assert (result.status, result.feedback) == (Status.FAILURE, "none of the 0 most liftable objects can be lifted")


def test_plan_place_aside_never_reuses_a_spot_it_was_told_of(lone_cube: tuple[Any, str]) -> None:
    backend, _ = lone_cube
    scene, cube = _perceived(backend)
    inputs = {"arm": "right", "scene": scene, "candidate": cube}
    first = tick_node("PlanPlaceAside", inputs, backend=backend)
    assert first.status is Status.SUCCESS, first.feedback
    used = first.outputs["used_spots_out"]
    assert len(used) == 1
    second = tick_node("PlanPlaceAside", {**inputs, "used_spots": used}, backend=backend)
    assert second.status is Status.SUCCESS, second.feedback
    spots = np.asarray(second.outputs["used_spots_out"])
    assert len(spots) == 2
    np.testing.assert_allclose(spots[0], used[0])
    assert np.linalg.norm(spots[1, :2] - spots[0, :2]) >= PlaceParams().min_spacing_m
    for trajectory in (second.outputs["transfer"], second.outputs["retreat"]):
        assert trajectory.joint_names == backend.arms["right"].joint_names


def test_verify_held_pre_empted_cancels_its_motion(held_cube: tuple[Any, str, ObjectEstimate]) -> None:
    backend, colour, cube = held_cube
    inputs = {**VERIFY, "target": {"model": CUBE, "colour": colour}, "candidate": cube}
    with NodeHarness("VerifyHeld", inputs, backend=backend) as harness:
        for _ in range(3):
            assert harness.tick() is Status.RUNNING
        handle = harness.node.running_action
        assert handle is not None
        assert harness.node.feedback_message.startswith("to view 1: ")
        harness.halt()
        assert handle.status() is ActionStatus.CANCELLED
    backend.advance(0.6)
    assert float(np.max(np.abs(backend.arms["right"].state().velocities))) < 1e-3


def test_verify_held_accepts_the_cube_from_two_views(held_cube: tuple[Any, str, ObjectEstimate]) -> None:
    backend, colour, cube = held_cube
    result = tick_node("VerifyHeld", {**VERIFY, "target": {"model": CUBE, "colour": colour}, "candidate": cube}, backend=backend)
    assert result.status is Status.SUCCESS, result.feedback
    assert result.outputs["probability"] >= 0.5
    assert result.feedback.startswith("verified: P = ")
    assert result.feedback.endswith(" surfaces")


def test_verify_held_rejects_a_wrong_target_and_an_unknown_camera(held_cube: tuple[Any, str, ObjectEstimate]) -> None:
    backend, _, cube = held_cube
    plank = tick_node("VerifyHeld", {**VERIFY, "target": {"model": 4}, "candidate": cube}, backend=backend)
    assert plank.status is Status.FAILURE
    assert plank.feedback.startswith("not verified: ")
    assert plank.outputs["probability"] < 0.5
    blind = tick_node("VerifyHeld", {**VERIFY, "camera": "tail", "target": {"model": CUBE}, "candidate": cube}, backend=backend)
    assert (blind.status, blind.feedback) == (Status.FAILURE, "cannot show the object to the camera: unknown camera 'tail'")
