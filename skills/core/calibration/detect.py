"""Find the ChArUco target in a colour image and estimate its pose in the camera frame.

:func:`detect_target` runs OpenCV's ``cv2.aruco.CharucoDetector`` (ArUco markers, then the
chessboard corners between them, refined to sub-pixel) on the image, matches the corners to the
board (:meth:`~clutterbt.backends.calibration_target.CharucoTarget.corner_points`), and solves the
board's pose with ``cv2.solvePnP`` (IPPE for a plane, then Levenberg-Marquardt on the reprojection
error), with the image's pinhole model and no distortion (the frames are rectified:
:class:`~clutterbt.backends.types.RGBDFrame`).

A view is refused, with the reason, when the target is not seen, fewer than ``min_corners`` corners
are found, the corners found lie on one line (the pose is not determined), the pose reprojects
worse than ``max_rms_px``, or the board is seen more obliquely than ``max_view_angle_deg`` (its
corners are then located poorly along the line of sight).

Frames: ``T_camera_target`` is the target frame (the board's, see
:mod:`clutterbt.backends.calibration_target`) in the camera's optical frame (z forward, x right, y
down), m. Pixels ``(u, v)``: u right, v down, the top-left pixel's centre at (0, 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import cv2
import numpy as np
from clutterbt.backends.calibration_target import CharucoTarget
from clutterbt.backends.camera_model import CameraIntrinsics
from numpy.typing import NDArray

__all__ = ["DetectionParams", "DetectionResult", "TargetDetection", "detect_target", "reprojection_rms_px"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DetectionParams:
    """When a view of the target is good enough to calibrate with.

    Attributes:
        min_corners: fewest chessboard corners found.
        max_rms_px: largest RMS reprojection error of the board's own pose fit, pixels.
        max_view_angle_deg: largest angle between the board's normal and the line of sight to it, degrees.
    """

    min_corners: int = 8
    max_rms_px: float = 1.0
    max_view_angle_deg: float = 60.0


@dataclass(frozen=True)
class TargetDetection:
    """The target seen in one image.

    Attributes:
        ids: (N,) int ChArUco corner ids found.
        image_points: (N, 2) their pixels (u, v) in the image.
        target_points: (N, 3) the same corners in the target frame, m.
        T_camera_target: 4x4 pose of the target in the camera's optical frame, m.
        rms_px: RMS reprojection error of that pose over the corners, pixels.
        view_angle_deg: angle between the board's normal and the line of sight to its centre, degrees.
    """

    ids: NDArray[np.int64]
    image_points: FloatArray
    target_points: FloatArray
    T_camera_target: FloatArray
    rms_px: float
    view_angle_deg: float


@dataclass(frozen=True)
class DetectionResult:
    """The outcome of :func:`detect_target`: a detection, or None and why (one line)."""

    detection: TargetDetection | None
    reason: str = ""

    @property
    def ok(self) -> bool:
        """True when the target was found and passed every check."""
        return self.detection is not None


@lru_cache(maxsize=8)
def _board(target: CharucoTarget) -> tuple[Any, Any]:
    """OpenCV's ``CharucoBoard`` of ``target`` and a ``CharucoDetector`` for it (built once per target)."""
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, target.dictionary))
    board = cv2.aruco.CharucoBoard(target.squares, target.square_m, target.marker_m, dictionary)
    return board, cv2.aruco.CharucoDetector(board)


def reprojection_rms_px(
    target_points: FloatArray,
    image_points: FloatArray,
    T_camera_target: FloatArray,  # noqa: N803 - frame names are capitalised
    intrinsics: CameraIntrinsics,
) -> float:
    """RMS distance (pixels) between ``image_points`` (N, 2) and ``target_points`` (N, 3, target frame) projected through ``T_camera_target``."""
    camera = target_points @ T_camera_target[:3, :3].T + T_camera_target[:3, 3]
    return float(np.sqrt(np.mean(np.sum((intrinsics.project(camera) - image_points) ** 2, axis=1))))


def detect_target(
    rgb: NDArray[np.uint8], intrinsics: CameraIntrinsics, target: CharucoTarget, params: DetectionParams | None = None
) -> DetectionResult:
    """Find ``target`` in the colour image ``rgb`` (H, W, 3) uint8 of a camera with ``intrinsics`` (see the module docstring).

    Returns:
        The detection (corners, ``T_camera_target``, fit), or None with the reason it was refused.
    """
    params = params or DetectionParams()
    image = np.asarray(rgb)
    if image.ndim != 3 or image.shape[:2] != (intrinsics.height, intrinsics.width):
        raise ValueError(f"the colour image is {image.shape}, the camera model is {intrinsics.width} x {intrinsics.height}")
    board, detector = _board(target)
    grey = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    corners, ids, _marker_corners, marker_ids = detector.detectBoard(grey)
    n_markers = 0 if marker_ids is None else len(marker_ids)
    n = 0 if ids is None else len(ids)
    if n == 0:
        return DetectionResult(None, "target not seen" if n_markers == 0 else f"{n_markers} markers but no chessboard corner found")
    if n < params.min_corners:
        return DetectionResult(None, f"only {n} of the target's {target.n_corners} corners found (need {params.min_corners})")
    corner_ids = np.asarray(ids, dtype=np.int64).reshape(-1)
    if board.checkCharucoCornersCollinear(corner_ids.astype(np.int32).reshape(-1, 1)):
        return DetectionResult(None, f"the {n} corners found lie on one line")
    image_points = np.asarray(corners, dtype=np.float64).reshape(-1, 2)
    target_points = target.corner_points()[corner_ids]
    K = intrinsics.K  # noqa: N806 - K is the standard name
    ok, rvec, tvec = cv2.solvePnP(target_points, image_points, K, None, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        return DetectionResult(None, "the board's pose could not be solved")
    rvec, tvec = cv2.solvePnPRefineLM(target_points, image_points, K, None, rvec, tvec)
    T_camera_target = np.eye(4)  # noqa: N806 - frame names are capitalised
    T_camera_target[:3, :3] = cv2.Rodrigues(rvec)[0]
    T_camera_target[:3, 3] = np.asarray(tvec, dtype=np.float64).reshape(3)
    rms = reprojection_rms_px(target_points, image_points, T_camera_target, intrinsics)
    centre = T_camera_target[:3, :3] @ target.centre_point() + T_camera_target[:3, 3]
    line_of_sight = centre / np.linalg.norm(centre)
    angle = math.degrees(math.acos(float(np.clip(T_camera_target[:3, 2] @ line_of_sight, -1.0, 1.0))))
    if rms > params.max_rms_px:
        return DetectionResult(None, f"the board's pose fits its corners badly ({rms:.2f} px RMS > {params.max_rms_px:g} px)")
    if angle > params.max_view_angle_deg:
        return DetectionResult(None, f"the board is seen too obliquely ({angle:.0f} deg > {params.max_view_angle_deg:g} deg)")
    return DetectionResult(TargetDetection(corner_ids, image_points, target_points, T_camera_target, rms, angle))
