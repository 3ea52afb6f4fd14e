"""The contract's pure pieces: transforms, the pinhole model, frames, trajectories (the workspace: ``test_workspace.py``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from clutterbt.backends.camera_model import KINECT_V2_DEPTH, CameraIntrinsics
from clutterbt.backends.frames import invert, look_at, matrix_pose, matrix_to_quaternion, pose_matrix, quaternion_to_matrix, transform_points
from clutterbt.backends.types import ActionStatus, JointTrajectory, RGBDFrame
from hypothesis import given, settings
from hypothesis import strategies as st

quaternions = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(quaternions)
def test_a_quaternion_survives_the_round_trip_through_a_rotation_matrix(q: list[float]) -> None:
    unit = np.asarray(q) / np.linalg.norm(q)
    unit = unit if unit[3] >= 0 else -unit
    back = matrix_to_quaternion(quaternion_to_matrix(unit))
    assert np.allclose(back, unit, atol=1e-9) or np.allclose(back, -unit, atol=1e-9)


@settings(max_examples=50, deadline=None, derandomize=True)
@given(quaternions, st.lists(st.floats(-2, 2), min_size=3, max_size=3))
def test_inverting_a_pose_undoes_it(q: list[float], p: list[float]) -> None:
    transform = pose_matrix(p, q)
    assert np.allclose(invert(transform) @ transform, np.eye(4), atol=1e-9)
    position, quaternion = matrix_pose(transform)
    assert np.allclose(pose_matrix(position, quaternion), transform, atol=1e-9)


def test_transform_points_applies_rotation_then_translation() -> None:
    quarter_turn_about_z = pose_matrix([1.0, 0.0, 0.0], [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)])
    assert np.allclose(transform_points(quarter_turn_about_z, np.array([[1.0, 0.0, 0.0]])), [[1.0, 1.0, 0.0]])


def test_look_at_gives_an_optical_frame_with_z_towards_the_target_and_y_down() -> None:
    pose = look_at([0.0, 0.0, 1.0], [1.0, 0.0, 1.0])
    assert np.allclose(pose[:3, 2], [1, 0, 0])
    assert np.allclose(pose[:3, 1], [0, 0, -1]), "image y points down in the world"
    assert np.isclose(np.linalg.det(pose[:3, :3]), 1.0)


def test_the_kinect_v2_depth_camera_has_its_published_fields_of_view() -> None:
    hfov, vfov = KINECT_V2_DEPTH.fov_deg
    assert (KINECT_V2_DEPTH.width, KINECT_V2_DEPTH.height) == (512, 424)
    assert hfov == pytest.approx(70.6)
    assert vfov == pytest.approx(60.0)


def test_a_point_projects_to_the_pixel_whose_ray_passes_through_it() -> None:
    camera = CameraIntrinsics(640, 480, 500.0, 510.0, 319.5, 239.5)
    point = np.array([[0.1, -0.05, 2.0]])
    ((u, v),) = camera.project(point)
    assert (u, v) == pytest.approx((319.5 + 500 * 0.05, 239.5 - 510 * 0.025))
    depth = np.full((480, 640), 2.0, dtype=np.float32)
    back = camera.deproject(depth)[round(v), round(u)]
    assert np.allclose(back, point[0], atol=2.0 / 500), "deprojecting the pixel at the point's depth lands on the point"


def test_deprojection_keeps_invalid_depth_invalid() -> None:
    depth = np.full((KINECT_V2_DEPTH.height, KINECT_V2_DEPTH.width), 1.0, dtype=np.float32)
    depth[10, 20] = np.nan
    points = KINECT_V2_DEPTH.deproject(depth)
    assert np.isnan(points[10, 20]).all()
    assert np.isfinite(points[11, 20]).all()


def _frame(depth: np.ndarray) -> RGBDFrame:
    camera = CameraIntrinsics(4, 3, 2.0, 2.0, 1.5, 1.0)
    return RGBDFrame(np.zeros((3, 4, 3), np.uint8), depth.astype(np.float32), camera, look_at([0, 0, 1], [0, 0, 0], up=(1, 0, 0)), 0.0)


def test_a_frame_rejects_images_of_the_wrong_shape_or_type() -> None:
    with pytest.raises(ValueError, match="depth must be float32"):
        RGBDFrame(np.zeros((3, 4, 3), np.uint8), np.zeros((3, 4)), CameraIntrinsics(4, 3, 2, 2, 1.5, 1), np.eye(4), 0.0)
    with pytest.raises(ValueError, match="rgb must be uint8"):
        RGBDFrame(np.zeros((4, 4, 3), np.uint8), np.zeros((3, 4), np.float32), CameraIntrinsics(4, 3, 2, 2, 1.5, 1), np.eye(4), 0.0)


def test_a_frame_gives_its_valid_points_in_the_world() -> None:
    depth = np.ones((3, 4))
    depth[0, 0] = np.nan
    points, mask = _frame(depth).points_world()
    assert mask.sum() == 11
    assert points.shape == (11, 3)
    assert np.allclose(points[:, 2], 0.0), "a camera 1 m above the floor looking down sees the floor at z = 0"


def test_a_trajectory_validates_its_shape_and_times() -> None:
    with pytest.raises(ValueError, match="start at 0"):
        JointTrajectory(("a",), np.array([0.1, 0.2]), np.zeros((2, 1)))
    with pytest.raises(ValueError, match="positions must be"):
        JointTrajectory(("a", "b"), np.array([0.0, 1.0]), np.zeros((2, 1)))


def test_a_trajectory_is_sampled_exactly_at_its_waypoints_and_smoothly_between() -> None:
    trajectory = JointTrajectory(("a",), np.array([0.0, 1.0, 2.0]), np.array([[0.0], [1.0], [1.0]]), np.array([[0.0], [0.5], [0.0]]))
    assert trajectory.sample(1.0)[0] == pytest.approx([1.0])
    assert trajectory.sample(1.0)[1] == pytest.approx([0.5])
    assert trajectory.sample(5.0)[0] == pytest.approx([1.0]), "clamped at the end"
    mid, _ = trajectory.sample(0.5)
    assert 0.0 < mid[0] < 1.0


def test_action_status_knows_when_it_is_done() -> None:
    assert not ActionStatus.RUNNING.done
    assert all(s.done for s in ActionStatus if s is not ActionStatus.RUNNING)
