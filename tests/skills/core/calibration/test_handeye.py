"""The eye-to-hand solve on synthetic views with known answers: exact without noise, refused when the motion is degenerate."""

from __future__ import annotations

import math

import cv2
import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.calibration_target import CALIBRATION_TARGET
from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD
from clutterbt.backends.frames import axis_angle_matrix, invert
from clutterbt.skills.core.calibration.handeye import (
    METHODS,
    CalibrationError,
    HandEyeView,
    check_motion,
    closed_form_eye_to_hand,
    mean_transform,
    motion_spread,
    pose_difference,
    solve_eye_to_hand,
    view_residuals,
)
from clutterbt.skills.core.planning.kinematics import rotation_exp

Array = npt.NDArray[np.float64]
K = KINECT_V2_COLOUR_QHD


def _pose(rotation: Array, position: list[float] | Array) -> Array:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


# The answers: the overhead camera off its nominal mount, and the target off its nominal mounting.
X_TRUE = _pose(np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]) @ rotation_exp(np.radians([1.1, -0.6, 2.3])), [0.462, -0.018, 1.094])
Y_TRUE = CALIBRATION_TARGET.T_tool_target @ _pose(rotation_exp(np.radians([0.4, 0.3, -0.8])), [0.003, -0.002, 0.004])


def _tool_poses(n: int, seed: int = 0) -> list[Array]:
    """Tool poses holding the target up to the camera: tool z up, tilted up to ~25 degrees, turned about z, around (0.45, 0, 0.5)."""
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(n):
        tilt = np.append(rng.normal(0.0, 0.25, 2), 0.0)
        turn = np.array([0.0, 0.0, rng.uniform(-1.2, 1.2)])
        poses.append(_pose(rotation_exp(tilt) @ rotation_exp(turn), [rng.uniform(0.35, 0.55), rng.uniform(-0.15, 0.15), rng.uniform(0.45, 0.6)]))
    return poses


def _view(tool: Array, pixel_noise: float = 0.0, rng: np.random.Generator | None = None, pnp: bool = False) -> HandEyeView:
    """The view of the target the camera at X_TRUE takes with the tool at ``tool``: exact, or with pixel noise (and the pose from PnP on the noisy corners)."""
    points = CALIBRATION_TARGET.corner_points()
    camera_target = invert(X_TRUE) @ tool @ Y_TRUE
    pixels = K.project(points @ camera_target[:3, :3].T + camera_target[:3, 3])
    if pixel_noise > 0.0:
        assert rng is not None
        pixels = pixels + rng.normal(0.0, pixel_noise, pixels.shape)
    if pnp:
        ok, rvec, tvec = cv2.solvePnP(points, pixels, K.K, None, flags=cv2.SOLVEPNP_IPPE)
        assert ok
        camera_target = _pose(cv2.Rodrigues(rvec)[0], np.asarray(tvec).reshape(3))
    return HandEyeView(tool, camera_target, pixels, points)


def _errors(estimate: Array, truth: Array) -> tuple[float, float]:
    """(mm, degrees) between two poses."""
    moved, turned = pose_difference(truth, estimate)
    return moved * 1000.0, math.degrees(turned)


@pytest.mark.parametrize("method", sorted(METHODS))
def test_noise_free_views_recover_the_camera_and_the_target_exactly(method: str) -> None:
    views = [_view(tool) for tool in _tool_poses(8)]
    X, Y = closed_form_eye_to_hand([v.T_world_tool for v in views], [v.T_camera_target for v in views], method)  # noqa: N806
    assert max(_errors(X, X_TRUE)) < 1e-6  # mm, degrees
    assert max(_errors(Y, Y_TRUE)) < 1e-6
    solution = solve_eye_to_hand(views, K, method=method)
    assert max(_errors(solution.T_world_camera, X_TRUE)) < 1e-6
    assert max(_errors(solution.T_tool_target, Y_TRUE)) < 1e-6
    assert solution.reprojection_rms_px < 1e-6
    assert solution.used == tuple(range(8))
    assert solution.rejected == ()
    assert solution.method == f"{method} + reprojection least squares"


def test_the_residuals_of_the_exact_answer_are_zero_and_of_a_wrong_one_are_not() -> None:
    views = [_view(tool) for tool in _tool_poses(5)]
    exact = view_residuals(views, K, X_TRUE, Y_TRUE)
    assert all(r.reprojection_rms_px < 1e-9 and r.position_mm < 1e-9 and r.rotation_deg < 1e-9 and r.corners == 20 for r in exact)
    nudged = X_TRUE @ _pose(np.eye(3), [0.0, 0.0, 0.005])  # 5 mm along the optical axis
    assert all(r.position_mm == pytest.approx(5.0, rel=1e-6) and r.reprojection_rms_px > 0.5 for r in view_residuals(views, K, nudged, Y_TRUE))


def test_noisy_views_land_well_within_the_tolerance_and_the_refinement_helps() -> None:
    rng = np.random.default_rng(7)
    views = [_view(tool, pixel_noise=0.3, rng=rng, pnp=True) for tool in _tool_poses(12, seed=3)]
    solution = solve_eye_to_hand(views, K)
    mm, deg = _errors(solution.T_world_camera, X_TRUE)
    closed_mm, _ = _errors(solution.closed_form_T_world_camera, X_TRUE)
    assert mm < 1.0
    assert deg < 0.1
    assert mm < closed_mm  # the closed form weighs every PnP pose alike; the refinement weighs pixels
    assert 0.2 < solution.reprojection_rms_px < 0.4  # the noise put in


def test_views_that_only_translate_the_target_are_refused() -> None:
    rotation = rotation_exp(np.array([0.2, -0.1, 0.4]))
    views = [_view(_pose(rotation, [0.4 + 0.05 * k, 0.02 * k, 0.5 - 0.01 * k])) for k in range(6)]
    with pytest.raises(CalibrationError, match=r"the views barely rotate the target \(0\.0 deg RMS between views, need 5\): pure translations"):
        solve_eye_to_hand(views, K)


def test_views_that_rotate_the_target_about_one_axis_only_are_refused_naming_it() -> None:
    axis = np.array([0.0, 0.0, 1.0])
    views = [_view(_pose(axis_angle_matrix(axis, 0.3 * k) @ rotation_exp(np.array([0.2, 0.0, 0.0])), [0.45, 0.03 * k, 0.5])) for k in range(6)]
    with pytest.raises(CalibrationError) as caught:
        solve_eye_to_hand(views, K)
    message = str(caught.value)
    assert "the views rotate the target about one axis only (world axis (+0.00, +0.00, +1.00); 0.0 deg RMS about any other" in message
    assert "tilt the target about another axis" in message


def test_fewer_than_three_views_are_refused() -> None:
    views = [_view(tool) for tool in _tool_poses(2)]
    with pytest.raises(CalibrationError, match="need at least 3 usable views of the target, got 2"):
        solve_eye_to_hand(views, K)


def test_a_view_that_disagrees_with_the_others_is_dropped() -> None:
    rng = np.random.default_rng(1)
    views = [_view(tool, pixel_noise=0.1, rng=rng, pnp=True) for tool in _tool_poses(10, seed=5)]
    bad = views[4]
    slipped = bad.T_world_tool @ _pose(rotation_exp(np.radians([0.0, 0.0, 1.0])), [0.01, 0.0, 0.0])  # the target slipped 1 cm in the gripper
    views[4] = HandEyeView(slipped, bad.T_camera_target, bad.image_points, bad.target_points)
    solution = solve_eye_to_hand(views, K)
    assert [index for index, _ in solution.rejected] == [4]
    assert "disagrees with the other views" in solution.rejected[0][1]
    assert 4 not in solution.used
    assert len(solution.used) == 9
    mm, deg = _errors(solution.T_world_camera, X_TRUE)
    assert mm < 0.5
    assert deg < 0.05


def test_motion_spread_measures_rotation_about_principal_axes() -> None:
    spread, axes = motion_spread([np.eye(4), _pose(axis_angle_matrix(np.array([1.0, 0.0, 0.0]), math.radians(30.0)), [0, 0, 0])])
    assert spread == pytest.approx([30.0, 0.0, 0.0], abs=1e-9)
    assert abs(axes[0] @ [1.0, 0.0, 0.0]) == pytest.approx(1.0)
    assert np.allclose(check_motion(_tool_poses(6)), motion_spread(_tool_poses(6))[0])
    assert np.array_equal(motion_spread([np.eye(4)])[0], np.zeros(3))


def test_mean_transform_averages_rotations_on_the_group() -> None:
    a = _pose(axis_angle_matrix(np.array([0.0, 1.0, 0.0]), 0.4), [0.0, 0.0, 0.0])
    b = _pose(axis_angle_matrix(np.array([0.0, 1.0, 0.0]), -0.4), [0.2, 0.0, 0.0])
    mean = mean_transform([a, b])
    assert np.allclose(mean[:3, :3], np.eye(3), atol=1e-12)
    assert np.allclose(mean[:3, 3], [0.1, 0.0, 0.0])


def test_an_unknown_method_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown hand-eye method 'magic'; choose one of park, tsai"):
        closed_form_eye_to_hand([np.eye(4)] * 3, [np.eye(4)] * 3, "magic")
