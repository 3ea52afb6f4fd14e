"""Handling skills on the simulated HIRO: a suction lift seals, a put-aside frees the nozzle, a sweep tree runs end to end.

Planning sees only the estimate of a captured frame; the simulator is the world the plans run in.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import py_trees
import pytest
from clutterbt.executive.loading.load import load_tree
from clutterbt.executive.testing import run_tree
from clutterbt.skills.core.planning.commands import PlanFailure
from clutterbt.skills.core.planning.scene import PlanningScene
from clutterbt.skills.find_in_bin.handling.place import plan_place_aside
from clutterbt.skills.find_in_bin.handling.suction import SuctionPlan, plan_suction
from clutterbt.skills.find_in_bin.perception.pipeline import estimate_scene


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture
def backend() -> Iterator[Any]:
    from clutterbt.backends.sim.factory import create

    sim: Any = create({"world": "bin", "seed": 1})
    yield sim
    sim.close()


def _run(backend: Any, arm: Any, trajectory: Any) -> Any:
    handle = arm.execute(trajectory)
    while not handle.status().done:
        backend.advance(0.05)
    return handle


def test_a_planned_suction_lift_seals_and_a_put_aside_releases_on_the_table(backend: Any) -> None:
    estimate = estimate_scene(backend.cameras["head"].capture(), workspace=backend.workspace)
    arm = backend.arms["right"]
    with PlanningScene.create(backend.description, backend.workspace) as scene:
        lifted = None
        for obj in estimate.objects[:12]:
            plan = plan_suction(scene, estimate, obj, arm.state().positions)
            if not isinstance(plan, SuctionPlan):
                continue
            off_normal = math.degrees(math.acos(min(1.0, float(plan.contact_pose[:3, 2] @ -plan.surface.surface.normal))))
            assert off_normal == pytest.approx(0.0 if plan.axis == "aligned" else 10.0, abs=1e-3)  # the inward normal, or tilted 10 deg
            for motion in (plan.approach, plan.descend):
                assert _run(backend, arm, motion.trajectory).reason == ""
            backend.suction.set(True)
            backend.advance(0.3)
            _run(backend, arm, plan.lift.trajectory)
            backend.advance(0.3)
            if backend.suction.pressure_kpa() < 60.0 and backend.suction_attached() is not None:
                lifted = obj
                break
            backend.suction.set(False)  # a block held down by its neighbours loses the seal: try the next one
            backend.advance(0.3)
        assert lifted is not None, "no planned lift sealed on any of the first 12 objects"
        points = np.concatenate([s.surface.points for s in lifted.surfaces])
        place = plan_place_aside(scene, estimate.cloud, lifted.extent, arm.state().positions, held_points=points)
        assert not isinstance(place, PlanFailure), place
        _run(backend, arm, place.transfer.trajectory)
        backend.suction.set(False)
        backend.advance(0.5)
        _run(backend, arm, place.retreat.trajectory)
        assert backend.suction_attached() is None
        assert abs(place.spot[1]) > 0.2  # outside the bin's rim


def test_suction_on_an_object_without_a_flat_upward_face_fails_with_its_reason(backend: Any) -> None:
    estimate = estimate_scene(backend.cameras["head"].capture(), workspace=backend.workspace)
    obj = estimate.objects[0]
    flat_down = type(obj)(obj.id, obj.colour, (), obj.probabilities, obj.pose, obj.extent, obj.pixels)
    with PlanningScene.create(backend.description, backend.workspace) as scene:
        result = plan_suction(scene, estimate, flat_down, backend.arms["right"].state().positions)
    assert isinstance(result, PlanFailure)
    assert "no flat upward surface" in result.reason


def test_the_sweep_tree_sweeps_and_brings_the_plate_home(backend: Any) -> None:
    tree = load_tree("sweep_once")
    result, _ = run_tree(tree, backend=backend)
    assert result.outcome == "SUCCESS", result.reason
    home = np.array([backend.description.home[j] for j in backend.description.arms["left"].joints])
    assert np.allclose(backend.arms["left"].state().positions, home, atol=0.02)


def test_the_lift_tree_validates() -> None:
    assert load_tree("lift_once").resolved is not None


def test_put_aside_spots_lie_on_the_table_top_beside_the_container() -> None:
    from clutterbt.backends.workspace import TableGeometry, shipped_workspace
    from clutterbt.skills.find_in_bin.handling.place import PlaceParams, aside_spots

    workspace = shipped_workspace("bin")
    container = workspace.container
    assert container is not None
    spots = np.array(aside_spots(container, workspace.table))
    assert len(spots) == PlaceParams().rows * PlaceParams().columns
    assert np.all(spots[:, 2] == workspace.table.top_z)
    assert np.all(spots[:, 1] < container.center_xy[1] - container.rim_radius)  # the suction arm's side, outside the rim
    raised = TableGeometry(center_xy=(0.45, -0.3), size_xy=(0.9, 0.6), thickness=0.04, top_z=0.72)
    assert {float(z) for z in np.array(aside_spots(container, raised))[:, 2]} == {0.72}


def test_putting_aside_needs_a_container_to_put_things_beside() -> None:
    from clutterbt.backends.robot_model import hiro_model
    from clutterbt.backends.workspace import shipped_workspace

    model = hiro_model()
    q = np.array([model.home[j] for j in model.arms["right"].joints])
    with PlanningScene.create(model, shipped_workspace("table")) as scene:
        plan = plan_place_aside(scene, np.zeros((0, 3)), np.full(3, 0.03), q)
    assert isinstance(plan, PlanFailure)
    assert "no container" in plan.reason


def test_approach_axes_are_the_normal_then_tilted_towards_each_target() -> None:
    from clutterbt.skills.find_in_bin.handling.suction import approach_axes

    point = np.array([0.45, 0.0, 0.05])
    normal = np.array([0.0, 0.0, 1.0])
    axes = approach_axes(point, normal, [np.array([0.0, 0.0, 0.8]), point + normal], (10.0,))
    assert [label for label, _ in axes] == ["aligned", "tilted 10 deg towards the robot"]  # a target on the normal gives none
    aligned, tilted = axes[0][1], axes[1][1]
    assert np.allclose(aligned, normal)
    assert np.linalg.norm(tilted) == pytest.approx(1.0)
    assert math.degrees(math.acos(float(tilted @ normal))) == pytest.approx(10.0)
    assert tilted[0] < 0.0  # leaning back towards the robot at x = 0
    assert abs(tilted[1]) < 1e-12
