"""Finding the ChArUco target in an image: its pose from a synthetic view, and a clear reason for every refused view."""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.calibration_target import CALIBRATION_TARGET
from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD
from clutterbt.backends.sim.calibration_plate import board_image
from clutterbt.skills.core.calibration.detect import DetectionParams, detect_target
from clutterbt.skills.core.calibration.handeye import pose_difference
from clutterbt.skills.core.planning.kinematics import rotation_exp

Array = npt.NDArray[np.float64]
K = KINECT_V2_COLOUR_QHD
PIXELS_PER_M = 1000  # a texel a millimetre: about a camera pixel at 0.55 m


def _camera_target(tilt_deg: float, position: list[float]) -> Array:
    """The target facing the camera (its z along the optical axis), tilted about the image's x axis, its origin at ``position`` (camera frame, m)."""
    pose = np.eye(4)
    pose[:3, :3] = rotation_exp(np.array([math.radians(tilt_deg), 0.0, 0.3]))
    pose[:3, 3] = position
    return pose


def _image(camera_target: Array) -> npt.NDArray[np.uint8]:
    """A 960 x 540 RGB view of the board at ``camera_target`` on a grey background (the board's image warped by its homography)."""
    texture = board_image(CALIBRATION_TARGET, PIXELS_PER_M)
    margin = CALIBRATION_TARGET.margin_m
    texel_to_target = np.array(
        [[1.0 / PIXELS_PER_M, 0.0, 0.5 / PIXELS_PER_M - margin], [0.0, 1.0 / PIXELS_PER_M, 0.5 / PIXELS_PER_M - margin], [0.0, 0.0, 1.0]]
    )
    plane = np.column_stack([camera_target[:3, 0], camera_target[:3, 1], camera_target[:3, 3]])  # target z = 0 -> camera
    homography = K.K @ plane @ texel_to_target
    grey = cv2.warpPerspective(texture, homography, (K.width, K.height), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=150)
    return np.asarray(cv2.cvtColor(grey, cv2.COLOR_GRAY2RGB), dtype=np.uint8)


def test_the_board_s_pose_is_found_to_a_fraction_of_a_millimetre() -> None:
    truth = _camera_target(25.0, [-0.08, -0.06, 0.55])
    found = detect_target(_image(truth), K, CALIBRATION_TARGET)
    assert found.ok, found.reason
    detection = found.detection
    assert detection is not None
    assert sorted(detection.ids.tolist()) == list(range(20))
    moved, turned = pose_difference(truth, detection.T_camera_target)
    assert moved < 0.001
    assert math.degrees(turned) < 0.2
    assert detection.rms_px < 0.3
    assert detection.view_angle_deg == pytest.approx(29.0, abs=1.0)  # 25 degrees of tilt, seen off the optical axis
    assert np.allclose(detection.target_points, CALIBRATION_TARGET.corner_points()[detection.ids])


def test_an_image_without_the_target_says_so() -> None:
    blank = np.full((K.height, K.width, 3), 120, dtype=np.uint8)
    assert detect_target(blank, K, CALIBRATION_TARGET).reason == "target not seen"


def test_a_board_mostly_outside_the_image_has_too_few_corners() -> None:
    found = detect_target(_image(_camera_target(0.0, [0.44, 0.0, 0.55])), K, CALIBRATION_TARGET)  # a sliver at the right edge
    assert found.reason == "only 3 of the target's 20 corners found (need 8)"


@pytest.mark.parametrize(
    ("params", "reason"),
    [
        (DetectionParams(min_corners=30), "only 20 of the target's 20 corners found (need 30)"),
        (DetectionParams(max_view_angle_deg=10.0), "the board is seen too obliquely (29 deg > 10 deg)"),
        (DetectionParams(max_rms_px=1e-4), "the board's pose fits its corners badly"),
    ],
)
def test_a_view_below_the_bar_is_refused_with_the_reason(params: DetectionParams, reason: str) -> None:
    found = detect_target(_image(_camera_target(25.0, [-0.08, -0.06, 0.55])), K, CALIBRATION_TARGET, params)
    assert found.detection is None
    assert found.reason.startswith(reason)


def test_an_image_of_another_size_than_the_camera_model_is_an_error() -> None:
    with pytest.raises(ValueError, match=r"the colour image is \(424, 512, 3\), the camera model is 960 x 540"):
        detect_target(np.zeros((424, 512, 3), dtype=np.uint8), K, CALIBRATION_TARGET)
