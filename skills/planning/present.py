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

import numpy as np
from numpy.typing import NDArray

__all__ = ["TILTS_DEG", "presentation_poses"]

FloatArray = NDArray[np.float64]

TILTS_DEG: tuple[float, ...] = (120.0, 130.0, 140.0, 110.0, 150.0)
"""Angles between the nozzle axis and the line to the camera, deg, tried in order (nearest 90 that HIRO reaches first)."""


def _unit(v: FloatArray) -> FloatArray:
    out: FloatArray = v / float(np.linalg.norm(v))
    return out


def _axis_angle(axis: FloatArray, angle: float) -> FloatArray:
    k = _unit(axis)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    out: FloatArray = np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * (kx @ kx)
    return out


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
    centre = cam[:3, 3] + distance_m * _unit(np.asarray(look_at, dtype=np.float64) - cam[:3, 3])
    to_camera = _unit(cam[:3, 3] - centre)
    across = _unit(np.cross(to_camera, cam[:3, 1]))
    down = np.array([0.0, 0.0, -1.0])
    candidates = [(math.degrees(math.acos(float(np.clip(down @ to_camera, -1.0, 1.0)))), down)]
    candidates += [(tilt, _axis_angle(across, math.radians(tilt)) @ to_camera) for tilt in tilts_deg]
    for tilt, z in candidates:
        x = _unit(np.cross(cam[:3, 0], z)) if abs(float(cam[:3, 0] @ z)) < 0.99 else _unit(np.cross(cam[:3, 1], z))
        first = np.eye(4)
        first[:3, 0], first[:3, 1], first[:3, 2] = x, np.cross(z, x), z
        first[:3, 3] = centre - offset_m * z
        second = first.copy()
        second[:3, :3] = first[:3, :3] @ _axis_angle(np.array([0.0, 0.0, 1.0]), math.pi / 2.0)
        yield tilt, first, second
