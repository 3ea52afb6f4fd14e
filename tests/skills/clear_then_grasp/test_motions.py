"""Grasp motions without a simulator: a synthetic estimate in the MICO2's planning scene; the plain helpers.

The objects are the top faces of cylinders (what the overhead camera sees), world frame, the table at z = 0.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
from clutterbt.backends.robot_model import mico2_model
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.skills.clear_then_grasp.grasp.interference import find_interfering
from clutterbt.skills.clear_then_grasp.grasp.motions import (
    GraspPlan,
    concatenate,
    hand_open_positions,
    object_id,
    object_name,
    plan_grasp,
)
from clutterbt.skills.clear_then_grasp.types import TableEstimate, TableObject
from clutterbt.skills.core.planning.commands import ArmMotion, PlanFailure
from clutterbt.skills.core.planning.kinematics import arm_chain
from clutterbt.skills.core.planning.scene import PlanningScene
from clutterbt.skills.core.planning.timing import timed_motion

from tests.skills.clear_then_grasp.test_candidates import cylinder_top

MODEL = mico2_model()
ARM = "arm"
HOME = np.array([MODEL.home[j] for j in MODEL.arms[ARM].joints])
HAND = hand_open_positions(MODEL.home, set(MODEL.arms[ARM].joints))


@pytest.fixture(scope="module")
def scene() -> Iterator[PlanningScene]:
    with PlanningScene.create(MODEL, shipped_workspace("table")) as s:
        yield s


def estimate_of(*objects: tuple[tuple[float, float], float, float]) -> TableEstimate:
    """Cylinders ((x, y), radius, height); the first is the target."""
    made = []
    for k, (xy, radius, height) in enumerate(objects):
        pts = cylinder_top(xy, radius, height)
        made.append(TableObject(k, pts, pts.mean(axis=0), pts[:, :2], height))
    return TableEstimate(detections=(), objects=tuple(made), target=0, table_z=0.0, stamp=0.0)


def test_object_names_round_trip() -> None:
    assert object_name(3) == "object 3"
    assert object_id("object 3") == 3
    assert object_id("table") is None
    assert object_id("object x") is None


def test_the_hand_open_joints_are_the_ones_in_no_arm_group() -> None:
    assert HAND == {"mico_joint_finger_1": 0.0425, "mico_joint_finger_2": 0.0425}


def test_a_grasp_plan_reaches_the_pose_its_candidate_names(scene: PlanningScene) -> None:
    plan = plan_grasp(scene, estimate_of(((0.45, 0.05), 0.04, 0.095)), 0, HOME, arm=ARM, hand_open=HAND)
    assert isinstance(plan, GraspPlan), plan
    chain = arm_chain(MODEL, ARM)
    reached = chain.fk(plan.approach.end)
    np.testing.assert_allclose(reached[:3, 3], plan.candidate.centre, atol=1e-3)
    np.testing.assert_allclose(reached[:3, :3], plan.candidate.pose[:3, :3], atol=6e-3)  # the Cartesian path's 5 mrad
    lifted = chain.fk(plan.lift.end)
    np.testing.assert_allclose(lifted[:3, 3] - plan.candidate.centre, [0.0, 0.0, 0.10], atol=2e-3)
    reach = plan.reach
    assert reach.duration == pytest.approx(plan.transit.duration + plan.approach.duration)
    np.testing.assert_allclose(reach.positions[0], HOME, atol=1e-9)
    np.testing.assert_allclose(reach.positions[-1], plan.approach.end, atol=1e-9)
    assert plan.width_m == pytest.approx(0.080, abs=0.002)


def test_a_target_out_of_reach_fails_with_every_candidate_s_reason(scene: PlanningScene) -> None:
    estimate = estimate_of(((0.80, 0.0), 0.037, 0.06))
    plan = plan_grasp(scene, estimate, 0, HOME, arm=ARM, hand_open=HAND)
    assert isinstance(plan, PlanFailure)
    assert plan.reason.startswith("grasp: no collision-free approach, close and lift for object 0 (")
    assert plan.attempts
    assert all("out of reach" in a or "approach: " in a or "lever out" in a for a in plan.attempts)
    report = find_interfering(scene, estimate, HOME, arm=ARM, hand_open=HAND)
    assert not report.graspable
    assert report.feasible == ()
    assert report.must_move() == ()


def test_an_object_boxed_in_by_tall_neighbours_names_them(scene: PlanningScene) -> None:
    d = 0.037 + 0.04 + 0.008
    ring = [((0.45 + d * np.cos(a), d * np.sin(a)), 0.04, 0.12) for a in np.radians([0.0, 90.0, 180.0, 270.0])]
    estimate = estimate_of(((0.45, 0.0), 0.037, 0.06), *ring)
    plan = plan_grasp(scene, estimate, 0, HOME, arm=ARM, hand_open=HAND)
    assert isinstance(plan, PlanFailure)
    assert any("blocked by object" in a for a in plan.attempts)
    report = find_interfering(scene, estimate, HOME, arm=ARM, hand_open=HAND)
    assert not report.graspable
    assert set(report.interfering) <= {1, 2, 3, 4}
    assert report.interfering
    assert report.must_move("fewest")


def test_concatenate_joins_motions_end_to_start() -> None:
    a = timed_motion(MODEL, ARM, np.stack([HOME, HOME + 0.1]), "a")
    b = timed_motion(MODEL, ARM, np.stack([HOME + 0.1, HOME + 0.2, HOME]), "b")
    joined = concatenate((a, b))
    assert joined.label == "a+b"
    assert joined.duration == pytest.approx(a.duration + b.duration)
    np.testing.assert_allclose(joined.path, np.stack([HOME, HOME + 0.1, HOME + 0.2, HOME]))
    at_join, _ = joined.trajectory.sample(a.duration)
    np.testing.assert_allclose(at_join, HOME + 0.1, atol=1e-9)
    with pytest.raises(ValueError, match="does not start where the previous motion ends"):
        concatenate((a, a))
    with pytest.raises(ValueError, match="no motions"):
        concatenate(())
    still = ArmMotion(ARM, timed_motion(MODEL, ARM, HOME[None, :] + 0.1).trajectory, (HOME + 0.1)[None, :], "still")
    assert concatenate((a, still)).duration == pytest.approx(a.duration)
