"""Where to hold a lifted object so the camera sees two of its faces (paper A, Fig. 12).

The held object hangs on the nozzle by one face, which the nozzle hides. :func:`presentation_poses`
puts the object's centre ``distance_m`` from the camera towards ``look_at`` with the nozzle axis at
``tilt`` degrees from the line to the camera. At 90 degrees a side face looks straight at the camera;
beyond it the nozzle turns away from the camera (it never sits between the two) and the side face
is seen at ``tilt - 90`` degrees off its normal. The second pose turns the wrist 90 degrees about the
nozzle axis, so another side face comes into view: two different surfaces over the two views.
The first pose offered holds the nozzle straight down (world -z): the hand is then above the object,
out of the head camera's line of sight, and the side faces are seen at the camera's depression angle
(~50 degrees off their normals for HIRO). Tilts from the line to the camera follow (:data:`TILTS_DEG`),
for robots that can do better. A nozzle pointing towards the camera (tilt below 90) would show the
far face too, but HIRO's right arm reaches no tilt below ~120 degrees at 0.55 m from its head camera
(measured over 0-180 in 15-degree steps), and beyond 90 its own hand hides the object.

Frames: world (z up), metres; tool frame +z out of the nozzle into the object.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np
from clutterbt.backends.frames import axis_angle_matrix, unit
from clutterbt.backends.types import JointTrajectory
from clutterbt.skills.core.planning.commands import PlanFailure
from clutterbt.skills.core.planning.kinematics import arm_chain, solve_ik
from clutterbt.skills.core.planning.timing import time_path
from numpy.typing import NDArray

if TYPE_CHECKING:
    from clutterbt.skills.core.planning.scene import PlanningScene

__all__ = ["HOLDING_SCALE", "TILTS_DEG", "plan_presentation", "presentation_poses"]

FloatArray = NDArray[np.float64]

HOLDING_SCALE = 0.5
"""Velocity and acceleration scale of the motions that carry the held object to the camera: at half
speed the swing does not peel the seal (the suction's load model counts the peel moment)."""

TILTS_DEG: tuple[float, ...] = (120.0, 130.0, 140.0, 110.0, 150.0)
"""Angles between the nozzle axis and the line to the camera, deg, tried in order (nearest 90 that HIRO reaches first)."""


def presentation_poses(
    camera_pose: FloatArray, look_at: FloatArray, distance_m: float, offset_m: float, tilts_deg: tuple[float, ...] = TILTS_DEG
) -> Iterator[tuple[float, FloatArray, FloatArray]]:
    """(tilt deg, first ``world_T_tool``, second ``world_T_tool``) for each tilt, best first.

    Args:
        camera_pose: ``T_world_camera`` 4x4 (optical frame: z forward).
        look_at: (3,) world point: the object is held on the ray from the camera towards it, m.
            Away from the arm's own links (they hide it) and 7 cm clear of the pile (the held-object
            mask's radius); VerifyHeld's default is in front of the bin.
        distance_m: object centre to camera, m (a Kinect V2 sees nothing nearer than 0.5 m).
        offset_m: nozzle tip to object centre along the nozzle axis, m.
        tilts_deg: the tilts to offer.
    """
    cam = np.asarray(camera_pose, dtype=np.float64)
    centre = cam[:3, 3] + distance_m * unit(np.asarray(look_at, dtype=np.float64) - cam[:3, 3])
    to_camera = unit(cam[:3, 3] - centre)
    across = unit(np.cross(to_camera, cam[:3, 1]))
    down = np.array([0.0, 0.0, -1.0])
    candidates = [(math.degrees(math.acos(float(np.clip(down @ to_camera, -1.0, 1.0)))), down)]
    candidates += [(tilt, axis_angle_matrix(unit(across), math.radians(tilt)) @ to_camera) for tilt in tilts_deg]
    for tilt, z in candidates:
        x = unit(np.cross(cam[:3, 0], z)) if abs(float(cam[:3, 0] @ z)) < 0.99 else unit(np.cross(cam[:3, 1], z))
        first = np.eye(4)
        first[:3, 0], first[:3, 1], first[:3, 2] = x, np.cross(z, x), z
        first[:3, 3] = centre - offset_m * z
        second = first.copy()
        second[:3, :3] = first[:3, :3] @ axis_angle_matrix(unit(np.array([0.0, 0.0, 1.0])), math.pi / 2.0)
        yield tilt, first, second


def plan_presentation(
    scene: PlanningScene,
    arm: str,
    q_start: FloatArray,
    camera_pose: FloatArray,
    look_at: FloatArray,
    distance_m: float,
    offset_m: float,
    *,
    holding_scale: float = HOLDING_SCALE,
) -> list[JointTrajectory] | PlanFailure:
    """The two motions that show the held object to the camera (to the first view, then the second), or why not.

    Tilts are tried in :func:`presentation_poses`' order; for each, both views' poses are solved by
    IK from the previous configuration, checked in ``scene`` against the workspace's fixed
    geometry and the robot (the perceived cloud is cleared: the object has left the pile) and
    planned with OMPL; the first tilt whose two views plan wins. The motions carry the object, at
    ``holding_scale`` of the joints' velocity and acceleration limits.

    Args:
        scene: the planning scene, the robot at its measured joints.
        arm: the suction arm.
        q_start: (J,) its joints now, rad.
        camera_pose: ``T_world_camera`` 4x4 of the camera the object is shown to.
        look_at: (3,) world point the object is held towards, m (see :func:`presentation_poses`).
        distance_m: object centre to camera, m.
        offset_m: nozzle tip to object centre along the nozzle axis, m.
        holding_scale: velocity and acceleration scale of the motions.
    """
    model = scene.model
    chain = arm_chain(model, arm)
    scene.clear_obstacles()
    why = "no tilt reachable"
    for tilt, *poses in presentation_poses(camera_pose, look_at, distance_m, offset_m):
        qs, motions = [np.asarray(q_start, dtype=np.float64)], []
        for k, pose in enumerate(poses):
            ik = solve_ik(model, arm, pose, qs[-1], chain=chain, seed=k)
            if ik.q is None or not scene.is_valid(arm, ik.q):
                why = f"tilt {tilt:g} deg: view {k + 1} {'out of reach' if ik.q is None else 'in collision'}"
                break
            plan = scene.plan(arm, qs[-1], ik.q, seed=k)
            if plan.path is None:
                why = f"tilt {tilt:g} deg: view {k + 1}: {plan.reason}"
                break
            motions.append(
                time_path(plan.path, model.arms[arm].joints, model.joint_limits, velocity_scale=holding_scale, acceleration_scale=holding_scale)
            )
            qs.append(ik.q)
        else:
            return motions
    return PlanFailure(why)
