"""Eye-to-hand calibration: the fixed camera's pose from views of a target the arm carries (AX = XB).

Frames (4x4 homogeneous, ``T_a_b`` = pose of frame b in frame a, metres): ``world`` (the robot's
world: the tool poses are in it), ``tool`` (the arm's tool frame), ``target`` (the board's), and
``camera`` (the camera's optical frame: z forward, x right, y down). In view ``i`` the arm's forward
kinematics gives ``A_i = T_world_tool_i`` (from the measured joints) and the image gives
``B_i = T_camera_target_i``. Two unknowns are constant: ``X = T_world_camera`` (the camera is fixed)
and ``Y = T_tool_target`` (the target is fixed to the tool), and every view closes the loop

    X B_i = A_i Y.

Between views i and j this is ``(A_j A_i^-1) X = X (B_j B_i^-1)``: AX = XB, with A the tool's
motion in the world and B the target's motion seen by the camera. :func:`solve_eye_to_hand`:

1. **Motion check** (:func:`motion_spread`): X is determined only if the tool's rotations between
   views turn about at least two different axes. The relative rotations of all pairs of views,
   as rotation vectors, are stacked, and their singular values give the RMS rotation about three
   principal axes. The views are refused (:class:`CalibrationError`) when the largest is under
   ``min_rotation_deg`` (the target barely rotates: pure translations leave X's rotation
   undetermined) or the second is (it turns about one axis only: X is then free to rotate about
   it and slide along it).
2. **Closed form** (OpenCV's ``cv2.calibrateHandEye``, Park-Martin by default): OpenCV solves
   the eye-in-hand loop ``T_base_gripper_i T_gripper_cam T_cam_target_i = const``. Written for the
   eye-to-hand loop, ``T_tool_world_i X B_i = Y``, so OpenCV is given the *inverted* tool poses
   ``A_i^-1`` as "gripper to base" and ``B_i`` as "target to camera", and its "camera to
   gripper" answer is ``X = T_world_camera``. Then ``Y`` is the mean of ``A_i^-1 X B_i`` (rotations
   averaged by projecting their sum onto the rotations).
3. **Refinement** (``scipy.optimize.least_squares``, Levenberg-Marquardt): X and Y together
   (12 parameters, as small rotations and translations applied to the closed form) minimising the
   reprojection error of every corner of every view through the whole chain,
   ``u_ij = project(K, X^-1 A_i Y p_j)``. This weighs each measurement by what the camera measures
   (pixels); per-view PnP poses are uncertain mostly along the line of sight, and the closed form
   weighs them all alike.
4. **Outliers**: a view whose reprojection RMS after the fit exceeds ``outlier_factor`` times the
   median (and ``max_view_rms_px``) is dropped, and steps 1-3 run again without it.

Residuals per view (:class:`ViewResidual`): the reprojection RMS through the chain (pixels), and the
loop's disagreement ``(A_i Y)^-1 X B_i`` as a translation (mm) and a rotation (degrees).

Pure: numpy, scipy and OpenCV's solver; no I/O, no randomness.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from clutterbt.backends.camera_model import CameraIntrinsics
from clutterbt.backends.frames import invert
from clutterbt.skills.core.planning.kinematics import rotation_exp, rotation_log
from numpy.typing import NDArray
from scipy.optimize import least_squares

__all__ = [
    "METHODS",
    "CalibrationError",
    "EyeToHandSolution",
    "HandEyeView",
    "ViewResidual",
    "closed_form_eye_to_hand",
    "mean_transform",
    "motion_spread",
    "pose_difference",
    "refine_eye_to_hand",
    "solve_eye_to_hand",
    "view_residuals",
]

FloatArray = NDArray[np.float64]

METHODS: dict[str, int] = {
    "park": cv2.CALIB_HAND_EYE_PARK,
    "tsai": cv2.CALIB_HAND_EYE_TSAI,
    "horaud": cv2.CALIB_HAND_EYE_HORAUD,
    "andreff": cv2.CALIB_HAND_EYE_ANDREFF,
    "daniilidis": cv2.CALIB_HAND_EYE_DANIILIDIS,
}
"""OpenCV's closed-form hand-eye methods by name (:func:`closed_form_eye_to_hand`)."""


class CalibrationError(ValueError):
    """The views cannot determine the camera's pose (too few, or a degenerate motion); the message says why and what to change."""


@dataclass(frozen=True)
class HandEyeView:
    """One view: where the tool was and what the camera saw.

    Attributes:
        T_world_tool: 4x4 tool pose from the arm's measured joints (forward kinematics), m.
        T_camera_target: 4x4 target pose estimated from the image alone (PnP), m.
        image_points: (N, 2) the target's corners found in the image, pixels.
        target_points: (N, 3) the same corners in the target frame, m.
    """

    T_world_tool: FloatArray
    T_camera_target: FloatArray
    image_points: FloatArray
    target_points: FloatArray


@dataclass(frozen=True)
class ViewResidual:
    """How well one view agrees with a solution (X, Y).

    Attributes:
        reprojection_rms_px: RMS distance between the corners found and ``X^-1 A Y p`` projected, pixels.
        position_mm: translation of the loop's disagreement ``(A Y)^-1 X B``, mm.
        rotation_deg: its rotation angle, degrees.
        corners: how many corners the view has.
    """

    reprojection_rms_px: float
    position_mm: float
    rotation_deg: float
    corners: int


@dataclass(frozen=True)
class EyeToHandSolution:
    """The result of :func:`solve_eye_to_hand`.

    Attributes:
        T_world_camera: 4x4 the camera's optical frame in the world (X), m.
        T_tool_target: 4x4 the target in the tool frame (Y), m.
        closed_form_T_world_camera: 4x4 X from the closed form alone (before refinement).
        residuals: per view used, in the order of ``used``.
        used: indices (into the views given) of the views the solution is made from.
        rejected: (index, reason) of the views dropped as outliers.
        spread_deg: (3,) RMS rotation between views about their three principal axes, degrees, largest first.
        method: how it was computed (``park + reprojection least squares``).
    """

    T_world_camera: FloatArray
    T_tool_target: FloatArray
    closed_form_T_world_camera: FloatArray  # noqa: N815 - frame names are capitalised
    residuals: tuple[ViewResidual, ...]
    used: tuple[int, ...]
    rejected: tuple[tuple[int, str], ...]
    spread_deg: FloatArray
    method: str

    @property
    def reprojection_rms_px(self) -> float:
        """RMS reprojection error over every corner of the views used, pixels."""
        squares = sum(r.reprojection_rms_px**2 * r.corners for r in self.residuals)
        return math.sqrt(squares / max(sum(r.corners for r in self.residuals), 1))

    @property
    def position_rms_mm(self) -> float:
        """RMS over the views used of the loop's translation disagreement, mm."""
        return math.sqrt(float(np.mean([r.position_mm**2 for r in self.residuals])))

    @property
    def rotation_rms_deg(self) -> float:
        """RMS over the views used of the loop's rotation disagreement, degrees."""
        return math.sqrt(float(np.mean([r.rotation_deg**2 for r in self.residuals])))


# ----------------------------------------------------------------------------------------------
# Pieces (pure)
# ----------------------------------------------------------------------------------------------


def pose_difference(a: FloatArray, b: FloatArray) -> tuple[float, float]:
    """(translation m, rotation rad) of ``a^-1 b``: how far pose ``b`` (4x4) is from pose ``a`` (4x4)."""
    delta = invert(a) @ b
    return float(np.linalg.norm(delta[:3, 3])), float(np.linalg.norm(rotation_log(delta[:3, :3])))


def mean_transform(transforms: Sequence[FloatArray]) -> FloatArray:
    """The mean of rigid transforms (4x4 each): translations averaged, rotations by the chordal mean (their sum projected onto SO(3))."""
    stack = np.asarray(transforms, dtype=np.float64)
    u, _, vt = np.linalg.svd(stack[:, :3, :3].sum(axis=0))
    rotation = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    mean = np.eye(4)
    mean[:3, :3] = rotation
    mean[:3, 3] = stack[:, :3, 3].mean(axis=0)
    return mean


def motion_spread(T_world_tools: Sequence[FloatArray]) -> tuple[FloatArray, FloatArray]:  # noqa: N803 - frame names are capitalised
    """How the tool's orientation varies over the views: (3,) RMS rotation (degrees) about three principal axes, largest first, and the axes (3, 3) as rows.

    The rotation vectors of ``R_j R_i^T`` (world frame) for every pair of views i < j, stacked;
    their singular values over the square root of the number of pairs. Fewer than two views: zeros.
    """
    rotations = [np.asarray(t, dtype=np.float64)[:3, :3] for t in T_world_tools]
    pairs = [rotation_log(rotations[j] @ rotations[i].T) for i in range(len(rotations)) for j in range(i + 1, len(rotations))]
    if not pairs:
        return np.zeros(3), np.eye(3)
    _, singular, axes = np.linalg.svd(np.asarray(pairs), full_matrices=True)
    spread = np.zeros(3)
    spread[: len(singular)] = np.degrees(singular / math.sqrt(len(pairs)))
    return spread, axes


def check_motion(T_world_tools: Sequence[FloatArray], min_rotation_deg: float = 5.0) -> FloatArray:  # noqa: N803 - frame names are capitalised
    """The views' :func:`motion_spread` (3,) degrees, after checking they can determine the camera's pose.

    Raises:
        CalibrationError: fewer than 3 views; the target barely rotates between views; it rotates
            about one axis only (the message names the axis).
    """
    if len(T_world_tools) < 3:
        raise CalibrationError(f"need at least 3 usable views of the target, got {len(T_world_tools)}")
    spread, axes = motion_spread(T_world_tools)
    if spread[0] < min_rotation_deg:
        raise CalibrationError(
            f"the views barely rotate the target ({spread[0]:.1f} deg RMS between views, need {min_rotation_deg:g}): "
            "pure translations leave the camera's rotation undetermined; turn the target between views"
        )
    if spread[1] < min_rotation_deg:
        direction = axes[0] * np.sign(axes[0][int(np.argmax(np.abs(axes[0])))])  # its largest component positive
        axis = ", ".join(f"{round(float(v), 2) + 0.0:+.2f}" for v in direction)
        raise CalibrationError(
            f"the views rotate the target about one axis only (world axis ({axis}); {spread[1]:.1f} deg RMS about any other, "
            f"need {min_rotation_deg:g}): the camera's pose is then free to turn about that axis and slide along it; tilt the target about another axis"
        )
    return spread


def closed_form_eye_to_hand(
    T_world_tools: Sequence[FloatArray],  # noqa: N803 - frame names are capitalised
    T_camera_targets: Sequence[FloatArray],  # noqa: N803
    method: str = "park",
) -> tuple[FloatArray, FloatArray]:
    """``(T_world_camera, T_tool_target)`` (4x4 each) from OpenCV's closed form (see the module docstring, step 2).

    Args:
        T_world_tools: the tool poses A_i (4x4, world).
        T_camera_targets: the target poses B_i (4x4, camera), as many.
        method: a key of :data:`METHODS`.
    """
    if method not in METHODS:
        raise ValueError(f"unknown hand-eye method {method!r}; choose one of {', '.join(METHODS)}")
    if len(T_world_tools) != len(T_camera_targets):
        raise ValueError(f"need as many tool poses as target poses, got {len(T_world_tools)} and {len(T_camera_targets)}")
    tool_world = [invert(np.asarray(a, dtype=np.float64)) for a in T_world_tools]
    targets = [np.asarray(b, dtype=np.float64) for b in T_camera_targets]
    rotation, translation = cv2.calibrateHandEye(
        [t[:3, :3] for t in tool_world],
        [t[:3, 3].reshape(3, 1) for t in tool_world],
        [b[:3, :3] for b in targets],
        [b[:3, 3].reshape(3, 1) for b in targets],
        method=METHODS[method],
    )
    world_camera = np.eye(4)
    world_camera[:3, :3] = _nearest_rotation(np.asarray(rotation, dtype=np.float64))
    world_camera[:3, 3] = np.asarray(translation, dtype=np.float64).reshape(3)
    tool_target = mean_transform([a @ world_camera @ b for a, b in zip(tool_world, targets, strict=True)])
    return world_camera, tool_target


def _nearest_rotation(matrix: FloatArray) -> FloatArray:
    """The rotation matrix (3, 3) nearest ``matrix`` (3, 3) in the Frobenius norm."""
    u, _, vt = np.linalg.svd(matrix)
    result: FloatArray = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    return result


def _perturbed(base: FloatArray, delta: FloatArray) -> FloatArray:
    """``base @ [exp(delta[:3]), delta[3:]]``: a 4x4 pose moved by a small rotation vector (rad) and translation (m) in its own frame."""
    step = np.eye(4)
    step[:3, :3] = rotation_exp(delta[:3])
    step[:3, 3] = delta[3:]
    return base @ step


def _reprojection(
    params: FloatArray,
    X0: FloatArray,  # noqa: N803 - frame names are capitalised
    Y0: FloatArray,  # noqa: N803
    tools: FloatArray,
    points: FloatArray,
    pixels: FloatArray,
    intrinsics: CameraIntrinsics,
) -> FloatArray:
    """Reprojection residuals (2M,) pixels of M corners, for X, Y moved by ``params`` (12,); ``tools`` (M, 4, 4) is each corner's A_i."""
    camera_world = invert(_perturbed(X0, params[:6]))
    tool_target = _perturbed(Y0, params[6:])
    in_tool = points @ tool_target[:3, :3].T + tool_target[:3, 3]
    in_world = np.einsum("mij,mj->mi", tools[:, :3, :3], in_tool) + tools[:, :3, 3]
    in_camera = in_world @ camera_world[:3, :3].T + camera_world[:3, 3]
    return (intrinsics.project(in_camera) - pixels).reshape(-1)


def refine_eye_to_hand(
    views: Sequence[HandEyeView],
    intrinsics: CameraIntrinsics,
    T_world_camera: FloatArray,  # noqa: N803 - frame names are capitalised
    T_tool_target: FloatArray,  # noqa: N803
) -> tuple[FloatArray, FloatArray]:
    """X and Y (4x4 each) refined together on the reprojection error of every corner (module docstring, step 3), from the given start."""
    tools = np.concatenate([np.repeat(np.asarray(v.T_world_tool, dtype=np.float64)[None], len(v.image_points), axis=0) for v in views])
    points = np.concatenate([np.asarray(v.target_points, dtype=np.float64) for v in views])
    pixels = np.concatenate([np.asarray(v.image_points, dtype=np.float64) for v in views])
    X0, Y0 = np.asarray(T_world_camera, dtype=np.float64), np.asarray(T_tool_target, dtype=np.float64)  # noqa: N806
    fit = least_squares(_reprojection, np.zeros(12), method="lm", x_scale=0.01, args=(X0, Y0, tools, points, pixels, intrinsics))
    return _perturbed(X0, fit.x[:6]), _perturbed(Y0, fit.x[6:])


def view_residuals(
    views: Sequence[HandEyeView],
    intrinsics: CameraIntrinsics,
    T_world_camera: FloatArray,  # noqa: N803 - frame names are capitalised
    T_tool_target: FloatArray,  # noqa: N803
) -> tuple[ViewResidual, ...]:
    """Each view's agreement with (X, Y) (:class:`ViewResidual`)."""
    camera_world = invert(np.asarray(T_world_camera, dtype=np.float64))
    out = []
    for view in views:
        predicted = camera_world @ np.asarray(view.T_world_tool, dtype=np.float64) @ T_tool_target
        in_camera = view.target_points @ predicted[:3, :3].T + predicted[:3, 3]
        rms = float(np.sqrt(np.mean(np.sum((intrinsics.project(in_camera) - view.image_points) ** 2, axis=1))))
        distance, angle = pose_difference(predicted, np.asarray(view.T_camera_target, dtype=np.float64))
        out.append(ViewResidual(rms, distance * 1000.0, math.degrees(angle), len(view.image_points)))
    return tuple(out)


# ----------------------------------------------------------------------------------------------
# The whole solve
# ----------------------------------------------------------------------------------------------


def solve_eye_to_hand(
    views: Sequence[HandEyeView],
    intrinsics: CameraIntrinsics,
    *,
    method: str = "park",
    refine: bool = True,
    min_rotation_deg: float = 5.0,
    outlier_factor: float = 3.0,
    max_view_rms_px: float = 1.0,
) -> EyeToHandSolution:
    """The camera's pose ``T_world_camera`` from views of the carried target (see the module docstring).

    Args:
        views: the views, each with its tool pose, target pose and corners.
        intrinsics: the pinhole model of the images the corners were found in (the colour image).
        method: the closed form's method (:data:`METHODS`).
        refine: refine X and Y on the reprojection error (step 3); False keeps the closed form.
        min_rotation_deg: the motion check's threshold (step 1), degrees.
        outlier_factor: a view is an outlier above this many times the median reprojection RMS ...
        max_view_rms_px: ... and above this many pixels.

    Raises:
        CalibrationError: fewer than 3 views, or a degenerate motion (:func:`check_motion`).
    """
    used = list(range(len(views)))
    rejected: list[tuple[int, str]] = []
    while True:
        chosen = [views[i] for i in used]
        spread = check_motion([v.T_world_tool for v in chosen], min_rotation_deg)
        X, Y = closed_form_eye_to_hand([v.T_world_tool for v in chosen], [v.T_camera_target for v in chosen], method)  # noqa: N806
        closed_form = X
        if refine:
            X, Y = refine_eye_to_hand(chosen, intrinsics, X, Y)  # noqa: N806
        residuals = view_residuals(chosen, intrinsics, X, Y)
        rms = np.array([r.reprojection_rms_px for r in residuals])
        limit = max(outlier_factor * float(np.median(rms)), max_view_rms_px)
        worst = int(np.argmax(rms))
        if rejected or rms[worst] <= limit or len(used) <= 3:
            break
        outliers = [i for i, value in zip(used, rms, strict=True) if value > limit]
        rejected = [
            (i, f"disagrees with the other views: {value:.2f} px RMS after the fit (median {np.median(rms):.2f} px)")
            for i, value in zip(used, rms, strict=True)
            if value > limit
        ]
        used = [i for i in used if i not in outliers]
    label = f"{method} + reprojection least squares" if refine else method
    return EyeToHandSolution(X, Y, closed_form, residuals, tuple(used), tuple(rejected), spread, label)
