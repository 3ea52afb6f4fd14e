"""Rigid transforms: poses as 4x4 homogeneous matrices, and conversions to (position, quaternion).

Conventions (everywhere in clutterbt): SI units, right-handed frames, quaternions in
``(x, y, z, w)`` order (pybullet's), and ``T_a_b`` is the pose of frame ``b`` in frame ``a``,
so ``p_a = T_a_b @ p_b`` for homogeneous points.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Matrix = NDArray[np.float64]


def quaternion_to_matrix(quaternion_xyzw: Sequence[float] | NDArray[np.float64]) -> Matrix:
    """The 3x3 rotation of a unit quaternion ``(x, y, z, w)`` (normalised here)."""
    x, y, z, w = np.asarray(quaternion_xyzw, dtype=np.float64) / np.linalg.norm(quaternion_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quaternion(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """The unit quaternion ``(x, y, z, w)`` with ``w >= 0`` of a 3x3 rotation matrix."""
    m = np.asarray(rotation, dtype=np.float64)[:3, :3]
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array([0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s])
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = np.array([(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s])
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = np.array([(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s])
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def pose_matrix(position: Sequence[float] | NDArray[np.float64], quaternion_xyzw: Sequence[float] | NDArray[np.float64] = (0, 0, 0, 1)) -> Matrix:
    """The 4x4 transform of a position (m) and quaternion ``(x, y, z, w)``."""
    transform = np.eye(4)
    transform[:3, :3] = quaternion_to_matrix(quaternion_xyzw)
    transform[:3, 3] = np.asarray(position, dtype=np.float64)
    return transform


def matrix_pose(transform: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(position (3,), quaternion (4,) xyzw)`` of a 4x4 transform."""
    matrix = np.asarray(transform, dtype=np.float64)
    return matrix[:3, 3].copy(), matrix_to_quaternion(matrix[:3, :3])


def invert(transform: NDArray[np.float64]) -> Matrix:
    """The inverse of a rigid 4x4 transform (``T_b_a`` from ``T_a_b``)."""
    matrix = np.asarray(transform, dtype=np.float64)
    inverse = np.eye(4)
    inverse[:3, :3] = matrix[:3, :3].T
    inverse[:3, 3] = -matrix[:3, :3].T @ matrix[:3, 3]
    return inverse


def transform_points(transform: NDArray[np.float64], points: NDArray[np.float64]) -> NDArray[np.float64]:
    """``points`` (N, 3) in frame ``b`` expressed in frame ``a``, for ``transform`` = ``T_a_b``."""
    matrix = np.asarray(transform, dtype=np.float64)
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return pts @ matrix[:3, :3].T + matrix[:3, 3]


def look_at(eye: Sequence[float], target: Sequence[float], up: Sequence[float] = (0.0, 0.0, 1.0)) -> Matrix:
    """``T_world_camera`` of an optical frame (z forward, x right, y down) at ``eye`` looking at ``target``."""
    eye_v, target_v, up_v = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    z = target_v - eye_v
    z /= np.linalg.norm(z)
    x = np.cross(z, up_v)
    if np.linalg.norm(x) < 1e-9:  # looking straight along `up`: any perpendicular x will do
        x = np.cross(z, np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0]))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    transform = np.eye(4)
    transform[:3, 0], transform[:3, 1], transform[:3, 2], transform[:3, 3] = x, y, z, eye_v
    return transform


def unit(vector: NDArray[np.float64]) -> NDArray[np.float64]:
    """``vector`` scaled to length 1 (no guard: a zero vector gives NaN)."""
    out: NDArray[np.float64] = vector / float(np.linalg.norm(vector))
    return out


def axis_angle_matrix(axis: Sequence[float] | NDArray[np.float64], angle: float) -> Matrix:
    """Rotation matrix (3x3) of ``angle`` rad about the unit vector ``axis`` (Rodrigues' formula)."""
    x, y, z = (float(v) for v in axis)
    k: Matrix = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    rotation: Matrix = np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)
    return rotation


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion ``(x, y, z, w)`` of a rotation of ``yaw`` rad about the world z axis."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))
