"""Where to hold the target for the camera: arm configurations for the calibration's views.

:func:`plan_views` draws arm configurations uniformly inside the joint limits (seeded), and keeps
those that show the target well to a camera believed to be at ``T_world_camera`` (the workspace's
nominal mount is enough: the check leaves margins):

- the board's centre ``min_distance_m``..``max_distance_m`` in front of the camera;
- its normal within ``max_view_angle_deg`` of the line of sight (:mod:`.detect` measures the same angle);
- its four outer corners at least ``margin_px`` inside the image;
- the robot with the target collision-free in the planning scene (:meth:`PlanningScene.is_valid`;
  the caller attaches the plate's box to the tool, so the target is checked too);
- no robot link between the camera and the board's corners or centre (rays in the planning scene).

Of those it picks ``n_views`` far apart (greedy farthest point: a view's distance to another is
the angle between their board orientations in degrees plus their distance in centimetres), so the
rotations between views turn about many axes (what :func:`.handeye.check_motion` asks for), and
orders them as a nearest-neighbour tour in joint space from the start, for short motions.

Continuous joints (a range of 2 pi or more) are drawn and then moved by whole turns to the
nearest of their equivalents to the start configuration, so no motion unwinds a full turn.

Frames: world (the planning scene's), the camera's optical frame, the target's
(:mod:`clutterbt.backends.calibration_target`); metres, radians (degrees where named).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pybullet as p
from clutterbt.backends.calibration_target import CharucoTarget
from clutterbt.backends.camera_model import CameraIntrinsics
from clutterbt.backends.frames import invert
from clutterbt.skills.core.planning.kinematics import arm_chain, rotation_log
from clutterbt.skills.core.planning.scene import PlanningScene
from numpy.typing import NDArray

__all__ = ["CalibrationView", "ViewParams", "plan_views", "view_geometry"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ViewParams:
    """What makes a good view, and how many configurations to draw.

    Attributes:
        samples: configurations drawn (more: more candidates, slower).
        min_distance_m: nearest the board's centre may be to the camera, along its line of sight, m.
        max_distance_m: farthest, m.
        max_view_angle_deg: largest angle between the board's normal and the line of sight, degrees.
        margin_px: the board's outer corners stay this far inside the image, pixels.
    """

    samples: int = 20000
    min_distance_m: float = 0.4
    max_distance_m: float = 0.8
    max_view_angle_deg: float = 40.0
    margin_px: float = 20.0


@dataclass(frozen=True)
class CalibrationView:
    """A planned view: where the arm goes and what the camera should then see.

    Attributes:
        q: (J,) the arm's joint positions, rad.
        T_world_target: 4x4 where the target then is (forward kinematics and the target's nominal mount), m.
        distance_m: the board centre's distance from the camera, m.
        view_angle_deg: the angle between the board's normal and the line of sight, degrees.
    """

    q: FloatArray
    T_world_target: FloatArray
    distance_m: float
    view_angle_deg: float


def view_geometry(
    T_camera_targets: FloatArray,  # noqa: N803 - frame names are capitalised
    target: CharucoTarget,
    intrinsics: CameraIntrinsics,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """How the camera sees the target at each of the poses ``T_camera_targets`` (S, 4, 4).

    Returns:
        (S,) each board centre's distance from the camera, m; (S,) the angle between the board's
        normal and the line of sight to its centre, degrees; (S,) the least margin of its four outer
        corners inside the image, pixels (negative outside, -inf when one is behind the camera).
    """
    poses = np.asarray(T_camera_targets, dtype=np.float64).reshape(-1, 4, 4)
    rotations, translations = poses[:, :3, :3], poses[:, :3, 3]
    centres = rotations @ target.centre_point() + translations
    distances = np.linalg.norm(centres, axis=1)
    cosines = np.einsum("si,si->s", rotations[:, :, 2], centres) / distances
    angles = np.degrees(np.arccos(np.clip(cosines, -1.0, 1.0)))
    outline = np.einsum("sij,kj->ski", rotations, target.outline_points()) + translations[:, None, :]
    depth = outline[..., 2]
    safe = np.where(depth > 0.0, depth, 1.0)
    u = intrinsics.fx * outline[..., 0] / safe + intrinsics.cx
    v = intrinsics.fy * outline[..., 1] / safe + intrinsics.cy
    margins = np.min(np.stack([u, intrinsics.width - 1 - u, v, intrinsics.height - 1 - v]), axis=(0, 2))
    margins = np.where(np.all(depth > 0.0, axis=1), margins, -np.inf)
    return distances, angles, margins


def _occluded(scene: PlanningScene, camera_position: FloatArray, points: FloatArray) -> bool:
    """Whether a robot link lies between ``camera_position`` (3,) and any of ``points`` (N, 3), world, in the scene's current state."""
    ends = camera_position + (points - camera_position) * 0.995  # stop short of the board itself
    hits = p.rayTestBatch([camera_position.tolist()] * len(points), ends.tolist(), physicsClientId=scene.client)
    return any(hit[0] == scene.robot for hit in hits)


def plan_views(
    scene: PlanningScene,
    arm: str,
    start_q: FloatArray,
    T_world_camera: FloatArray,  # noqa: N803 - frame names are capitalised
    intrinsics: CameraIntrinsics,
    target: CharucoTarget,
    n_views: int,
    *,
    seed: int = 0,
    params: ViewParams | None = None,
    joint_positions: Mapping[str, float] | None = None,
) -> list[CalibrationView]:
    """Up to ``n_views`` configurations of ``arm`` showing the target to the camera (see the module docstring), in visiting order.

    Args:
        scene: the planning scene (the target's box attached to the arm's tool by the caller); its
            robot is left in the last configuration checked.
        arm: the arm carrying the target.
        start_q: (J,) where the arm is now, rad.
        T_world_camera: 4x4 the camera's pose as believed (nominal mount or a previous calibration).
        intrinsics: the colour image's pinhole model.
        target: the target carried (its ``T_tool_target`` places it).
        n_views: how many views (>= 1).
        seed: seeds the configurations drawn.
        params: what makes a good view.
        joint_positions: the robot's other joints (rad; the arm's own are ignored), for the chain's
            fixed part; missing ones at the model's home.

    Returns:
        The views, fewer than ``n_views`` when fewer good configurations were drawn (none when none was).
    """
    if n_views < 1:
        raise ValueError(f"n_views must be >= 1, got {n_views}")
    params = params or ViewParams()
    model = scene.model
    chain = arm_chain(model, arm, joint_positions)
    start = np.asarray(start_q, dtype=np.float64).reshape(chain.dof)
    rng = np.random.default_rng(seed)
    draws = rng.uniform(chain.lower, chain.upper, size=(params.samples, chain.dof))
    turn = 2.0 * math.pi
    continuous = (chain.upper - chain.lower) >= turn - 1e-9
    wrapped = start + np.mod(draws - start + math.pi, turn) - math.pi
    inside = (wrapped >= chain.lower) & (wrapped <= chain.upper)
    draws = np.where(continuous & inside, wrapped, draws)
    camera_world = invert(np.asarray(T_world_camera, dtype=np.float64))
    camera_position = np.asarray(T_world_camera, dtype=np.float64)[:3, 3]
    tool_target = target.T_tool_target
    world_targets = np.array([chain.fk(q) for q in draws]) @ tool_target
    distances, angles, margins = view_geometry(camera_world @ world_targets, target, intrinsics)
    seen = (
        (distances >= params.min_distance_m)
        & (distances <= params.max_distance_m)
        & (angles <= params.max_view_angle_deg)
        & (margins >= params.margin_px)
    )
    candidates: list[CalibrationView] = []
    for k in np.flatnonzero(seen):
        q, world_target, distance, angle = draws[k], world_targets[k], float(distances[k]), float(angles[k])
        if not scene.is_valid(arm, q):
            continue
        checked = np.vstack([target.outline_points(), target.centre_point()]) @ world_target[:3, :3].T + world_target[:3, 3]
        if _occluded(scene, camera_position, checked):
            continue
        candidates.append(CalibrationView(q.copy(), world_target, distance, angle))
    if not candidates:
        return []
    return _tour(_farthest(candidates, start, n_views), start)


def _view_distance(a: CalibrationView, b: CalibrationView) -> float:
    """Degrees between the boards' orientations plus centimetres between their origins."""
    angle = math.degrees(float(np.linalg.norm(rotation_log(a.T_world_target[:3, :3].T @ b.T_world_target[:3, :3]))))
    return angle + 100.0 * float(np.linalg.norm(a.T_world_target[:3, 3] - b.T_world_target[:3, 3]))


def _farthest(candidates: list[CalibrationView], start: FloatArray, n: int) -> list[CalibrationView]:
    """Greedy farthest-point choice of ``n`` candidates, from the one nearest ``start`` in joint space."""
    first = int(np.argmin([np.linalg.norm(c.q - start) for c in candidates]))
    chosen = [first]
    nearest = np.array([_view_distance(candidates[first], c) for c in candidates])
    while len(chosen) < min(n, len(candidates)):
        best = int(np.argmax(nearest))
        if nearest[best] <= 0.0:
            break
        chosen.append(best)
        nearest = np.minimum(nearest, [_view_distance(candidates[best], c) for c in candidates])
    return [candidates[i] for i in chosen]


def _tour(views: list[CalibrationView], start: FloatArray) -> list[CalibrationView]:
    """``views`` in nearest-neighbour order in joint space, from ``start``."""
    left = list(views)
    order: list[CalibrationView] = []
    here = start
    while left:
        k = int(np.argmin([np.linalg.norm(v.q - here) for v in left]))
        here = left[k].q
        order.append(left.pop(k))
    return order
