"""World points into an image: the projection inverts the frame's deprojection, in the depth and the colour image."""

from __future__ import annotations

import numpy as np
from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD, KINECT_V2_DEPTH
from clutterbt.backends.frames import look_at
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.core.perception.projection import colour_model, in_box, project_points


def _frame() -> RGBDFrame:
    """A tilted Kinect V2 seeing a bumpy surface, colour (960 x 540) not registered to depth (512 x 424)."""
    v, u = np.mgrid[0 : KINECT_V2_DEPTH.height, 0 : KINECT_V2_DEPTH.width]
    depth = (1.0 + 0.1 * np.sin(u / 30.0) * np.cos(v / 40.0)).astype(np.float32)
    rgb = np.zeros((KINECT_V2_COLOUR_QHD.height, KINECT_V2_COLOUR_QHD.width, 3), dtype=np.uint8)
    return RGBDFrame(rgb, depth, KINECT_V2_DEPTH, look_at((0.2, -0.3, 1.1), (0.5, 0.1, 0.0)), 0.0, rgb_intrinsics=KINECT_V2_COLOUR_QHD)


def test_projecting_the_deprojected_depth_pixels_gives_them_back() -> None:
    frame = _frame()
    points, _ = frame.points_world()
    uv, visible = project_points(points, frame.T_world_camera, frame.intrinsics)
    v, u = np.mgrid[0 : KINECT_V2_DEPTH.height, 0 : KINECT_V2_DEPTH.width]
    assert visible.all()
    assert np.max(np.abs(uv - np.column_stack([u.ravel(), v.ravel()]))) < 1e-6


def test_in_the_unregistered_colour_image_a_depth_pixel_lands_where_the_shared_rays_say() -> None:
    frame = _frame()
    points, _ = frame.points_world()
    uv, visible = project_points(points, frame.T_world_camera, colour_model(frame))
    rays = frame.intrinsics.rays().reshape(-1, 3)  # same optical centre: a colour pixel is K_rgb of the depth pixel's ray
    expected = np.column_stack(
        [KINECT_V2_COLOUR_QHD.fx * rays[:, 0] + KINECT_V2_COLOUR_QHD.cx, KINECT_V2_COLOUR_QHD.fy * rays[:, 1] + KINECT_V2_COLOUR_QHD.cy]
    )
    assert np.max(np.abs(uv - expected)) < 1e-6
    assert visible.mean() > 0.6, "the colour camera's narrower vertical view leaves out the top and bottom rows"


def test_points_behind_the_camera_are_not_visible() -> None:
    frame = _frame()
    behind = frame.T_world_camera[:3, 3] - 0.5 * frame.T_world_camera[:3, 2]
    uv, visible = project_points(behind[None, :], frame.T_world_camera, frame.intrinsics)
    assert not visible[0]
    assert np.isnan(uv[0]).all()


def test_in_box_is_closed_and_never_holds_nan() -> None:
    uv = np.array([[10.0, 20.0], [30.0, 40.0], [31.0, 20.0], [np.nan, 25.0]])
    assert in_box(uv, (10.0, 20.0, 30.0, 40.0)).tolist() == [True, True, False, False]
