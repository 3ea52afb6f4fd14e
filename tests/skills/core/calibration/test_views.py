"""Planning the calibration's views, and the obstacles the calibration's planning scene is built from."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.calibration_target import CALIBRATION_TARGET
from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD, KINECT_V2_DEPTH
from clutterbt.backends.frames import invert
from clutterbt.backends.robot_model import mico2_model
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.skills.core.calibration.procedure import obstacle_points
from clutterbt.skills.core.calibration.views import ViewParams, plan_views, view_geometry
from clutterbt.skills.core.planning.kinematics import arm_chain, rotation_exp
from clutterbt.skills.core.planning.scene import PlanningScene

Array = npt.NDArray[np.float64]
WORKSPACE = shipped_workspace("table")
CAMERA = WORKSPACE.camera("overhead").pose()
MODEL = mico2_model()
HOME = arm_chain(MODEL, "arm").home_q(MODEL)
FEW = ViewParams(samples=6000)


@pytest.fixture(scope="module")
def scene() -> Iterator[PlanningScene]:
    with PlanningScene.create(MODEL, WORKSPACE, margin_m=0.02) as planning:
        sx, sy, sz = CALIBRATION_TARGET.plate_size_m
        planning.attach("arm", np.array([sx / 2, sy / 2, sz / 2]), CALIBRATION_TARGET.T_tool_plate)
        yield planning


def test_view_geometry_of_a_board_facing_the_camera() -> None:
    facing = np.eye(4)
    facing[:3, 3] = -CALIBRATION_TARGET.centre_point() + [0.0, 0.0, 0.6]  # its centre 0.6 m ahead, on the axis
    tilted = facing.copy()
    tilted[:3, :3] = rotation_exp(np.radians([30.0, 0.0, 0.0]))
    behind = facing.copy()
    behind[:3, 3] = [0.0, 0.0, -0.6]
    distances, angles, margins = view_geometry(np.stack([facing, tilted, behind]), CALIBRATION_TARGET, KINECT_V2_COLOUR_QHD)
    assert distances[0] == pytest.approx(0.6)
    assert angles[0] == pytest.approx(0.0, abs=1e-6)
    half_height_px = KINECT_V2_COLOUR_QHD.fy * CALIBRATION_TARGET.board_size_m[1] / 2 / 0.6
    assert margins[0] == pytest.approx((KINECT_V2_COLOUR_QHD.height - 1) / 2 - half_height_px, abs=0.5)
    assert angles[1] == pytest.approx(30.0, abs=2.0)
    assert margins[2] == -np.inf


def test_the_views_show_the_target_to_the_camera_from_many_orientations(scene: PlanningScene) -> None:
    views = plan_views(scene, "arm", HOME, CAMERA, KINECT_V2_COLOUR_QHD, CALIBRATION_TARGET, 8, seed=3, params=FEW)
    assert len(views) == 8
    poses = np.stack([invert(CAMERA) @ v.T_world_target for v in views])
    distances, angles, margins = view_geometry(poses, CALIBRATION_TARGET, KINECT_V2_COLOUR_QHD)
    assert np.all((distances >= FEW.min_distance_m) & (distances <= FEW.max_distance_m))
    assert np.all(angles <= FEW.max_view_angle_deg)
    assert np.all(margins >= FEW.margin_px)
    assert all(scene.is_valid("arm", v.q) for v in views)
    chain = arm_chain(MODEL, "arm")
    assert all(np.allclose(chain.fk(v.q) @ CALIBRATION_TARGET.T_tool_target, v.T_world_target) for v in views)
    assert np.all(
        np.abs(np.stack([v.q for v in views]) - HOME)[:, [0, 3, 4, 5]] <= np.pi + 1e-9
    )  # continuous joints: within half a turn of the start
    # far apart: no two boards turned less than 10 degrees from each other
    rotations = [v.T_world_target[:3, :3] for v in views]
    gaps = [np.degrees(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1))) for i, a in enumerate(rotations) for b in rotations[i + 1 :]]
    assert min(gaps) > 10.0


def test_the_views_are_the_same_for_a_seed(scene: PlanningScene) -> None:
    first = plan_views(scene, "arm", HOME, CAMERA, KINECT_V2_COLOUR_QHD, CALIBRATION_TARGET, 4, seed=1, params=FEW)
    again = plan_views(scene, "arm", HOME, CAMERA, KINECT_V2_COLOUR_QHD, CALIBRATION_TARGET, 4, seed=1, params=FEW)
    other = plan_views(scene, "arm", HOME, CAMERA, KINECT_V2_COLOUR_QHD, CALIBRATION_TARGET, 4, seed=2, params=FEW)
    assert all(np.array_equal(a.q, b.q) for a, b in zip(first, again, strict=True))
    assert not all(np.array_equal(a.q, b.q) for a, b in zip(first, other, strict=True))


def test_a_camera_out_of_the_arm_s_reach_gets_no_views(scene: PlanningScene) -> None:
    far = CAMERA.copy()
    far[2, 3] = 4.0
    assert plan_views(scene, "arm", HOME, far, KINECT_V2_COLOUR_QHD, CALIBRATION_TARGET, 4, params=FEW) == []
    with pytest.raises(ValueError, match="n_views must be >= 1"):
        plan_views(scene, "arm", HOME, CAMERA, KINECT_V2_COLOUR_QHD, CALIBRATION_TARGET, 0)


def _frame(T_world_camera: Array, heights: Array) -> RGBDFrame:  # noqa: N803 - frame names are capitalised
    """A depth frame of the true overhead camera seeing world heights ``heights`` (H, W) straight below each pixel (the camera looks down)."""
    depth = (CAMERA[2, 3] - heights).astype(np.float32)
    rgb = np.zeros((KINECT_V2_DEPTH.height, KINECT_V2_DEPTH.width, 3), dtype=np.uint8)
    return RGBDFrame(rgb, depth, KINECT_V2_DEPTH, T_world_camera, 0.0, camera="overhead")


def _column_at(x: float, y: float, height: float, radius_m: float = 0.03) -> Array:
    """Heights (H, W): the table (0) with a square column of ``height`` m at world (x, y), as the nominal overhead camera sees it."""
    world = KINECT_V2_DEPTH.deproject(np.full((KINECT_V2_DEPTH.height, KINECT_V2_DEPTH.width), CAMERA[2, 3])) @ CAMERA[:3, :3].T + CAMERA[:3, 3]
    inside = (np.abs(world[..., 0] - x) < radius_m) & (np.abs(world[..., 1] - y) < radius_m)
    return np.where(inside, height, 0.0)


def test_obstacles_are_the_points_above_the_table_that_are_not_the_robot() -> None:
    tool = MODEL.base_pose @ arm_chain(MODEL, "arm").fk(HOME)  # the arm at home: its tool over (0.35, 0)
    heights = _column_at(0.6, -0.2, 0.12) + _column_at(float(tool[0, 3]), float(tool[1, 3]), 0.2)
    cloud = obstacle_points(_frame(CAMERA, heights), MODEL, MODEL.home, 0.0, "mico_end_effector", CALIBRATION_TARGET)
    assert len(cloud) > 50
    # the object (a 6 cm square column; its top seen nearer the image centre than its foot); the column under the tool is the robot
    assert np.all(np.linalg.norm(cloud[:, :2] - [0.6, -0.2], axis=1) < 0.07)
    assert np.allclose(cloud[:, 2], 0.12, atol=1e-4)


def test_the_table_is_fitted_so_a_camera_believed_a_degree_off_sees_no_table_obstacles() -> None:
    believed = CAMERA.copy()
    believed[:3, :3] = believed[:3, :3] @ rotation_exp(np.radians([1.0, -0.8, 0.0]))
    cloud = obstacle_points(_frame(believed, _column_at(0.6, -0.2, 0.12)), MODEL, MODEL.home, 0.0, "mico_end_effector", CALIBRATION_TARGET)
    assert len(cloud) > 50
    assert np.all(np.linalg.norm(cloud[:, :2] - [0.6, -0.2], axis=1) < 0.08)
