"""World points into an image: the pinhole projection through a camera pose, and boxes of pixels.

Paper B's Eq. 4-5 take a pixel to the camera frame (``K^-1 (u, v, 1) z``) and on to the robot's
(the eye-to-hand calibration ``T``); :meth:`~clutterbt.backends.types.RGBDFrame.points_world`
does that for every depth pixel. This module goes back: world points into the pixels of an image
whose model is ``intrinsics`` and whose optical frame is at ``T_world_camera`` (a colour image
that is not registered to the depth image shares the depth camera's pose, see
:class:`~clutterbt.backends.types.RGBDFrame`, so it is the frame's ``rgb_intrinsics`` with its
``T_world_camera``).

Pixels ``(u, v)``: u to the right, v down, the top-left pixel's centre at (0, 0)
(:mod:`clutterbt.backends.camera_model`).
"""

from __future__ import annotations

import numpy as np
from clutterbt.backends.camera_model import CameraIntrinsics
from clutterbt.backends.types import RGBDFrame
from numpy.typing import NDArray

__all__ = ["colour_model", "in_box", "project_points"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def project_points(points_world: FloatArray, T_world_camera: FloatArray, intrinsics: CameraIntrinsics) -> tuple[FloatArray, BoolArray]:  # noqa: N803 - frame names
    """Pixels of world points in an image.

    Args:
        points_world: (N, 3), world frame, m.
        T_world_camera: 4x4 pose of the image's optical frame (z forward, x right, y down) in the world.
        intrinsics: the image's pinhole model.

    Returns:
        ``uv`` (N, 2) pixels (NaN for points not in front of the camera) and ``visible`` (N,):
        in front of the camera (z > 0) and inside the image (``-0.5 <= u < width - 0.5``, same for v).
    """
    pts = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
    pose = np.asarray(T_world_camera, dtype=np.float64)
    rotation, translation = pose[:3, :3], pose[:3, 3]
    camera = (pts - translation) @ rotation  # R^T (p - t), row-wise
    front = camera[:, 2] > 1e-9
    uv = np.full((len(pts), 2), np.nan)
    if np.any(front):
        uv[front] = intrinsics.project(camera[front])
    with np.errstate(invalid="ignore"):
        visible: BoolArray = (
            front & (uv[:, 0] >= -0.5) & (uv[:, 0] < intrinsics.width - 0.5) & (uv[:, 1] >= -0.5) & (uv[:, 1] < intrinsics.height - 0.5)
        )
    return uv, visible


def colour_model(frame: RGBDFrame) -> CameraIntrinsics:
    """The pinhole model of the frame's colour image: ``rgb_intrinsics``, or the depth image's when registered."""
    return frame.rgb_intrinsics or frame.intrinsics


def in_box(uv: FloatArray, box: tuple[float, float, float, float]) -> BoolArray:
    """Which pixels (N, 2) lie in the box ``(u0, v0, u1, v1)`` (closed; NaN pixels never do): (N,) bool."""
    u0, v0, u1, v1 = box
    pixels = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    with np.errstate(invalid="ignore"):
        inside: BoolArray = (pixels[:, 0] >= u0) & (pixels[:, 0] <= u1) & (pixels[:, 1] >= v0) & (pixels[:, 1] <= v1)
    return inside
