"""Robot self-filter: which cloud points lie on the robot itself (MoveIt's ``robot_self_filter``, in numpy).

A camera that sees the workspace sees the arm too: the MICO2's links reach over paper B's table
in the overhead camera's view, HIRO's arms over paper A's bin. Clustering those points would give
obstacles that are the robot. :func:`robot_points` marks every point inside one of the robot's
collision primitives, each padded by ``padding_m``, with the links placed by forward kinematics
at the robot's measured joint positions.

The primitives are the ``<collision>`` elements of the robot's URDF (``RobotModel.urdf_path``):
``<box size>`` and ``<cylinder radius length>`` (z along the cylinder's axis), at their
``<origin xyz rpy>`` in the link frame. A ``<sphere>`` is read too; any other geometry (a mesh) is
an error, so a robot whose links this module cannot see is never silently unfiltered.

Frames: the URDF's link frames, the robot's base frame (``RobotModel.base_pose`` places it in the
world) and the world frame of the points (z up, metres).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from clutterbt.backends.robot_model import RobotModel, forward_kinematics
from numpy.typing import NDArray

__all__ = ["DEFAULT_PADDING_M", "CollisionPrimitive", "collision_primitives", "robot_points", "self_filter"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

DEFAULT_PADDING_M = 0.02
"""Padding added to every primitive, m: the depth noise (~2.5 mm at 1.1 m), the sensor's edge
pixels and the joint encoders' error at the hand (~1 cm) with room to spare."""


@dataclass(frozen=True, eq=False)
class CollisionPrimitive:
    """One collision shape of a link.

    Attributes:
        link: the URDF link it belongs to.
        kind: ``box``, ``cylinder`` or ``sphere``.
        link_T_shape: 4x4 pose of the shape's frame in the link frame (the ``<origin>``).
        size: box: full lengths (x, y, z); cylinder: (radius, radius, length); sphere: (radius,) * 3; m.
    """

    link: str
    kind: str
    link_T_shape: FloatArray  # noqa: N815 - frame names are capitalised
    size: tuple[float, float, float]


def _rpy(roll: float, pitch: float, yaw: float) -> FloatArray:
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _numbers(text: str | None, count: int) -> list[float]:
    values = [float(v) for v in (text or "").split()] or [0.0] * count
    if len(values) != count:
        raise ValueError(f"expected {count} numbers, got {text!r}")
    return values


def collision_primitives(urdf_path: Path) -> tuple[CollisionPrimitive, ...]:
    """Every ``<collision>`` primitive of a URDF file, in file order (memoised per path and modification time).

    Raises:
        ValueError: a collision geometry that is not a box, cylinder or sphere.
        OSError: the file cannot be read.
    """
    resolved = Path(urdf_path).resolve()
    return _primitives_cached(str(resolved), resolved.stat().st_mtime_ns)


@lru_cache(maxsize=8)
def _primitives_cached(path: str, _mtime_ns: int) -> tuple[CollisionPrimitive, ...]:
    found: list[CollisionPrimitive] = []
    for link in ET.parse(path).getroot().findall("link"):
        name = link.attrib["name"]
        for collision in link.findall("collision"):
            origin = collision.find("origin")
            pose = np.eye(4)
            pose[:3, :3] = _rpy(*_numbers(None if origin is None else origin.get("rpy"), 3))
            pose[:3, 3] = _numbers(None if origin is None else origin.get("xyz"), 3)
            geometry = collision.find("geometry")
            shape = None if geometry is None or len(geometry) == 0 else geometry[0]
            if shape is None:
                raise ValueError(f"{path}: link {name!r} has a <collision> without geometry")
            if shape.tag == "box":
                sx, sy, sz = _numbers(shape.get("size"), 3)
                size = (sx, sy, sz)
            elif shape.tag == "cylinder":
                radius, length = float(shape.attrib["radius"]), float(shape.attrib["length"])
                size = (radius, radius, length)
            elif shape.tag == "sphere":
                radius = float(shape.attrib["radius"])
                size = (radius, radius, radius)
            else:
                raise ValueError(f"{path}: link {name!r} has <{shape.tag}> collision geometry; the self-filter reads box, cylinder and sphere only")
            pose.setflags(write=False)
            found.append(CollisionPrimitive(name, shape.tag, pose, size))
    return tuple(found)


def _inside(local: FloatArray, primitive: CollisionPrimitive, padding_m: float) -> BoolArray:
    """Which points (N, 3) in the shape's frame lie inside the padded primitive."""
    if primitive.kind == "box":
        half = np.asarray(primitive.size) / 2.0 + padding_m
        box: BoolArray = np.all(np.abs(local) <= half, axis=1)
        return box
    if primitive.kind == "cylinder":
        radius, _, length = primitive.size
        cylinder: BoolArray = (local[:, 0] ** 2 + local[:, 1] ** 2 <= (radius + padding_m) ** 2) & (np.abs(local[:, 2]) <= length / 2.0 + padding_m)
        return cylinder
    sphere: BoolArray = np.sum(local**2, axis=1) <= (primitive.size[0] + padding_m) ** 2
    return sphere


def robot_points(
    points_world: FloatArray, model: RobotModel, joint_positions: Mapping[str, float], padding_m: float = DEFAULT_PADDING_M
) -> BoolArray:
    """Which points lie on the robot: inside a collision primitive padded by ``padding_m``.

    Args:
        points_world: (N, 3), world frame, m.
        model: the robot (its URDF and ``base_pose``, world_T_base).
        joint_positions: joint name -> measured position (rad, m for prismatic joints); joints left
            out take ``model.home``'s value (:func:`~clutterbt.backends.robot_model.forward_kinematics`).
        padding_m: added to every primitive's half-extents and radius, m (>= 0).

    Returns:
        (N,) bool, True on the robot.
    """
    if padding_m < 0.0:
        raise ValueError(f"padding_m must be >= 0, got {padding_m}")
    pts = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
    on_robot = np.zeros(len(pts), dtype=bool)
    if len(pts) == 0:
        return on_robot
    link_poses: dict[str, FloatArray] = {}
    for primitive in collision_primitives(model.urdf_path):
        if primitive.link not in link_poses:
            link_poses[primitive.link] = model.base_pose @ forward_kinematics(model, joint_positions, primitive.link)
        world_T_shape = link_poses[primitive.link] @ primitive.link_T_shape  # noqa: N806 - frame names are capitalised
        reach = float(np.linalg.norm(primitive.size)) + padding_m  # a bounding sphere first: most points are far from most links
        near = np.flatnonzero(np.sum((pts - world_T_shape[:3, 3]) ** 2, axis=1) <= reach**2)
        if len(near) == 0:
            continue
        local = (pts[near] - world_T_shape[:3, 3]) @ world_T_shape[:3, :3]
        on_robot[near[_inside(local, primitive, padding_m)]] = True
    return on_robot


def self_filter(model: RobotModel, joint_positions: Mapping[str, float], padding_m: float = DEFAULT_PADDING_M) -> Callable[[FloatArray], BoolArray]:
    """:func:`robot_points` bound to one robot state: a function of points (N, 3) -> (N,) bool, True on the robot."""
    positions = dict(joint_positions)

    def on_robot(points_world: FloatArray) -> BoolArray:
        return robot_points(points_world, model, positions, padding_m)

    return on_robot
