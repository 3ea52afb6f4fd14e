"""The pinhole camera model shared by the simulator's cameras and perception.

Pixel ``(u, v)`` has ``u`` to the right and ``v`` down, origin at the top-left pixel's
centre; the optical frame has ``z`` forward, ``x`` right, ``y`` down; depth is the distance
along the optical axis (``z``), in metres, NaN where invalid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class CameraIntrinsics:
    """Image size (pixels) and pinhole parameters (pixels)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fov(cls, width: int, height: int, hfov_deg: float, vfov_deg: float) -> CameraIntrinsics:
        """Intrinsics of a ``width`` x ``height`` image with the given full fields of view (degrees).

        The principal point is the image centre. Kinect V2's depth camera: 512 x 424, 70.6 x 60 degrees.
        """
        fx = (width / 2.0) / math.tan(math.radians(hfov_deg) / 2.0)
        fy = (height / 2.0) / math.tan(math.radians(vfov_deg) / 2.0)
        return cls(width, height, fx, fy, (width - 1) / 2.0, (height - 1) / 2.0)

    @property
    def K(self) -> NDArray[np.float64]:  # noqa: N802 - K is the standard name of the intrinsic matrix
        """The 3x3 intrinsic matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def fov_deg(self) -> tuple[float, float]:
        """Horizontal and vertical full field of view, degrees."""
        return (2 * math.degrees(math.atan(self.width / 2.0 / self.fx)), 2 * math.degrees(math.atan(self.height / 2.0 / self.fy)))

    def project(self, points_camera: NDArray[np.float64]) -> NDArray[np.float64]:
        """Pixel coordinates (N, 2) ``(u, v)`` of points (N, 3) in the optical frame (z > 0)."""
        pts = np.asarray(points_camera, dtype=np.float64).reshape(-1, 3)
        return np.stack([self.fx * pts[:, 0] / pts[:, 2] + self.cx, self.fy * pts[:, 1] / pts[:, 2] + self.cy], axis=1)

    def rays(self) -> NDArray[np.float64]:
        """Per-pixel ray directions (H, W, 3) in the optical frame, scaled so ``z == 1``."""
        u = np.arange(self.width, dtype=np.float64)
        v = np.arange(self.height, dtype=np.float64)
        uu, vv = np.meshgrid(u, v)
        return np.stack([(uu - self.cx) / self.fx, (vv - self.cy) / self.fy, np.ones_like(uu)], axis=-1)

    def deproject(self, depth: NDArray[np.floating]) -> NDArray[np.float64]:
        """Points (H, W, 3) in the optical frame from a depth image (H, W) in metres (NaN stays NaN)."""
        if depth.shape != (self.height, self.width):
            raise ValueError(f"depth image is {depth.shape}, the camera is {self.height}x{self.width}")
        return self.rays() * np.asarray(depth, dtype=np.float64)[..., None]

    def scaled(self, width: int, height: int) -> CameraIntrinsics:
        """The same camera at another resolution (same fields of view)."""
        sx, sy = width / self.width, height / self.height
        return CameraIntrinsics(width, height, self.fx * sx, self.fy * sy, (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5)


KINECT_V2_DEPTH = CameraIntrinsics.from_fov(512, 424, 70.6, 60.0)
"""Kinect V2's depth (and registered colour) camera: 512 x 424 pixels, 70.6 x 60 degrees."""

KINECT_V2_COLOUR_QHD = CameraIntrinsics.from_fov(960, 540, 84.1, 53.8)
"""Kinect V2's colour camera at quarter-HD (960 x 540), 84.1 x 53.8 degrees."""
