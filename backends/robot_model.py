"""Descriptions of the two shipped robots (Kawada HIRO, Kinova MICO2) and their forward kinematics.

Pure Python: numpy and ``xml.etree`` only, no simulator. The robot descriptions themselves are the
URDF files in ``robots/`` beside this module (``hiro.urdf``, ``mico2.urdf``: where their kinematics
come from is written at the top of each) and ``robots/limits.yaml`` (velocity, acceleration and jerk
limits, which a URDF cannot carry in full).

Frames and units: SI (metres, radians, seconds). A robot's *base frame* is the frame of its URDF root
link (HIRO: ``WAIST``, the waist mount; MICO2: ``mico_link_base``, the bottom of the base, z up).
``RobotModel.base_pose`` places that frame in the world (``world_T_base``, 4x4 homogeneous) of the
shipped scenes, whose frame is that of :mod:`.workspace`: z up, the origin on the table top below the
robot's base (the shipped workspaces' ``top_z`` is 0), x pointing away from the robot (its front), y
to its left. The table, the bin and the cameras' mounts are the workspace's (``workspaces/*.yaml``).

Typical use::

    model = hiro_model()
    base_T_tip = forward_kinematics(model, model.home, "suction_tip")  # 4x4, base frame
    world_T_tip = model.base_pose @ base_T_tip
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from .frames import axis_angle_matrix

__all__ = [
    "HIRO_FRAMES",
    "HIRO_HEAD_TILT_HOME",
    "HIRO_URDF",
    "HIRO_WAIST_HEIGHT",
    "LIMITS_YAML",
    "MICO2_BASE_POSITION",
    "MICO2_FINGER_JOINTS",
    "MICO2_FRAMES",
    "MICO2_MAX_OPENING",
    "MICO2_URDF",
    "ROBOTS_DIR",
    "ArmGroup",
    "JointLimits",
    "KinematicTree",
    "RobotModel",
    "UrdfJoint",
    "forward_kinematics",
    "hiro_model",
    "mico2_finger_positions",
    "mico2_model",
    "mico2_opening",
    "parse_urdf",
]

Matrix4 = npt.NDArray[np.float64]
"""A 4x4 homogeneous transform ``a_T_b`` (maps points in frame b to frame a), float64."""

ROBOTS_DIR: Path = Path(__file__).resolve().parent / "robots"
"""The folder of the robot descriptions (installed as package data of ``clutterbt.backends``)."""
HIRO_URDF: Path = ROBOTS_DIR / "hiro.urdf"
MICO2_URDF: Path = ROBOTS_DIR / "mico2.urdf"
LIMITS_YAML: Path = ROBOTS_DIR / "limits.yaml"

# ----------------------------------------------------------------------------------------------
# Where the robots stand in the shipped worlds (world frame: z up, origin on the table top below the
# robot's base, x forward; the table and the bin are the workspaces', ``workspaces/*.yaml``)
# ----------------------------------------------------------------------------------------------

HIRO_WAIST_HEIGHT: float = 0.05
"""World z of HIRO's waist mount (its base frame), metres: 0.05 m above the bin world's table top (z = 0).

HIRO's shoulders are 0.37 m above the waist and the reach of arm, hand and nozzle is ~0.7 m: with
the waist 0.05 m above the table, both tools reach a bin's bottom at 0.45 m in front of the waist
(the bin world's container, ``workspaces/bin.yaml``) pointing straight down (to ~0.5 m), and the
head camera sees the bin from ~0.8 m, inside the Kinect V2's 0.5-4.5 m range. The waist's mount
plate (the base link's geometry) stays 2 cm above the table.
"""

MICO2_BASE_POSITION: tuple[float, float, float] = (0.0, 0.0, 0.0)
"""World position (metres) of the MICO2's base frame: standing on the table world's table top (z = 0), base +x forward.

The base link's geometry touches the table: leave the pair (``mico_link_base``, table) out of
collision checks, as MoveIt's allowed-collision matrix would.
"""

MICO2_FINGER_JOINTS: tuple[str, str] = ("mico_joint_finger_1", "mico_joint_finger_2")
"""The MICO2 gripper's prismatic finger joints (metres; 0 = finger pad on the grasp plane)."""

MICO2_MAX_OPENING: float = 0.085
"""The MICO2 gripper's widest opening between the finger pads, metres (each finger travels half)."""


# ----------------------------------------------------------------------------------------------
# Data types
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class JointLimits:
    """Limits of one actuated joint.

    Revolute joints: positions in rad, velocity rad/s, acceleration rad/s^2, jerk rad/s^3.
    Prismatic joints (the MICO2 fingers): m, m/s, m/s^2, m/s^3. ``lower``/``upper`` and
    ``velocity`` come from the URDF, ``acceleration`` and ``jerk`` from ``robots/limits.yaml``.
    """

    name: str
    lower: float
    upper: float
    velocity: float
    acceleration: float
    jerk: float


@dataclass(frozen=True)
class ArmGroup:
    """A named kinematic group: the joints that move a tool frame, ordered from the base out.

    ``tool_frame`` is a URDF link name; its pose comes from ``forward_kinematics``.
    """

    name: str
    joints: tuple[str, ...]
    tool_frame: str


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A robot: its description file, where it stands, its groups, limits and home pose.

    Attributes:
        name: "hiro" or "mico2".
        urdf_path: the URDF file (absolute path).
        base_pose: ``world_T_base``, 4x4 float64, read-only: the base frame (URDF root link) in the
            world of the shipped scene.
        arms: kinematic groups by name (HIRO: "right" suction arm, "left" sweep arm, "waist",
            "head"; MICO2: "arm").
        joint_limits: every actuated joint in URDF tree order (the order pybullet numbers them).
        home: a position for every actuated joint (rad, or m for fingers): a non-singular start
            pose with the arms in front.
        camera_frame: the optical frame of the robot's own camera (z forward, x right, y down), or
            None when the robot carries none.

    Equality is identity (the fields hold arrays and dicts).
    """

    name: str
    urdf_path: Path
    base_pose: Matrix4
    arms: dict[str, ArmGroup]
    joint_limits: dict[str, JointLimits]
    home: dict[str, float]
    camera_frame: str | None


@dataclass(frozen=True, eq=False)
class UrdfJoint:
    """One URDF joint as forward kinematics needs it.

    Attributes:
        name: joint name.
        type: "revolute", "continuous", "prismatic" or "fixed".
        parent: parent link name.
        child: child link name.
        origin: ``parent_T_joint`` at position 0, 4x4 float64 (URDF ``<origin xyz rpy>``).
        axis: unit axis (3,) in the joint frame (URDF ``<axis>``; zeros for fixed joints).
        lower: position lower limit (rad or m; -inf when unlimited or fixed).
        upper: position upper limit (rad or m; +inf when unlimited or fixed).
        velocity: URDF velocity limit (rad/s or m/s; 0 for fixed joints).
    """

    name: str
    type: str
    parent: str
    child: str
    origin: Matrix4
    axis: npt.NDArray[np.float64]
    lower: float
    upper: float
    velocity: float

    @property
    def actuated(self) -> bool:
        """True for joints that move (everything but fixed)."""
        return self.type != "fixed"

    def transform(self, position: float) -> Matrix4:
        """``parent_T_child`` at ``position`` (rad for revolute/continuous, m for prismatic)."""
        if self.type == "fixed":
            return self.origin
        motion = np.eye(4)
        if self.type == "prismatic":
            motion[:3, 3] = self.axis * position
        else:
            motion[:3, :3] = axis_angle_matrix(self.axis, position)
        result: Matrix4 = self.origin @ motion
        return result


@dataclass(frozen=True, eq=False)
class KinematicTree:
    """The kinematic tree of a URDF.

    Attributes:
        name: the ``<robot name>``.
        root: the root link (the base frame).
        links: every link name, in file order.
        joints: every joint, in tree order (depth first from the root, children in file order:
            the order pybullet numbers joints).
        parent_joint: the joint whose child each non-root link is, by link name.
    """

    name: str
    root: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    parent_joint: Mapping[str, UrdfJoint]

    @property
    def actuated_joints(self) -> tuple[UrdfJoint, ...]:
        """The joints that move, in tree order."""
        return tuple(j for j in self.joints if j.actuated)

    def chain(self, frame: str) -> tuple[UrdfJoint, ...]:
        """The joints from the root out to link ``frame``, root first. Raises KeyError for an unknown link."""
        if frame not in self.links:
            raise KeyError(f"unknown frame {frame!r} in robot {self.name!r}")
        joints: list[UrdfJoint] = []
        link = frame
        while link != self.root:
            joint = self.parent_joint[link]
            joints.append(joint)
            link = joint.parent
        return tuple(reversed(joints))


# ----------------------------------------------------------------------------------------------
# Geometry helpers (pure)
# ----------------------------------------------------------------------------------------------


def _rpy_matrix(roll: float, pitch: float, yaw: float) -> npt.NDArray[np.float64]:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) @ Ry(pitch) @ Rx(roll), 3x3."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _floats(text: str | None, count: int, default: float, what: str) -> list[float]:
    if text is None:
        return [default] * count
    values = [float(v) for v in text.split()]
    if len(values) != count:
        raise ValueError(f"{what}: expected {count} numbers, got {text!r}")
    return values


def _readonly(array: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    array.setflags(write=False)
    return array


# ----------------------------------------------------------------------------------------------
# URDF parsing
# ----------------------------------------------------------------------------------------------

_SUPPORTED_JOINTS = frozenset({"revolute", "continuous", "prismatic", "fixed"})


def parse_urdf(path: Path) -> KinematicTree:
    """Parse the kinematic tree of a URDF file (links, joints, origins, axes, limits).

    Only what forward kinematics needs is read; geometry and inertia are ignored. Results are
    memoised per file path and modification time (the returned tree is immutable).

    Raises:
        ValueError: the file is not a single-rooted tree of revolute, continuous, prismatic and
            fixed joints.
        OSError: the file cannot be read.
    """
    resolved = path.resolve()
    return _parse_urdf_cached(str(resolved), resolved.stat().st_mtime_ns)


@lru_cache(maxsize=16)
def _parse_urdf_cached(path: str, _mtime_ns: int) -> KinematicTree:
    root_el = ET.parse(path).getroot()
    if root_el.tag != "robot":
        raise ValueError(f"{path}: the root element is <{root_el.tag}>, not <robot>")
    links = tuple(el.attrib["name"] for el in root_el.findall("link"))
    joints_in_file: list[UrdfJoint] = []
    for el in root_el.findall("joint"):
        name = el.attrib["name"]
        kind = el.attrib["type"]
        if kind not in _SUPPORTED_JOINTS:
            raise ValueError(f"{path}: joint {name!r} has unsupported type {kind!r}")
        parent_el, child_el = el.find("parent"), el.find("child")
        if parent_el is None or child_el is None:
            raise ValueError(f"{path}: joint {name!r} needs <parent> and <child>")
        origin_el = el.find("origin")
        xyz = _floats(None if origin_el is None else origin_el.get("xyz"), 3, 0.0, f"{path}: joint {name!r} origin xyz")
        rpy = _floats(None if origin_el is None else origin_el.get("rpy"), 3, 0.0, f"{path}: joint {name!r} origin rpy")
        origin = np.eye(4)
        origin[:3, :3] = _rpy_matrix(*rpy)
        origin[:3, 3] = xyz
        axis = np.zeros(3)
        lower, upper, velocity = -math.inf, math.inf, 0.0
        if kind != "fixed":
            axis_el = el.find("axis")
            axis = np.array(_floats(None if axis_el is None else axis_el.get("xyz"), 3, 0.0, f"{path}: joint {name!r} axis"))
            if axis_el is None:
                axis = np.array([1.0, 0.0, 0.0])  # the URDF default
            norm = float(np.linalg.norm(axis))
            if norm == 0.0:
                raise ValueError(f"{path}: joint {name!r} has a zero axis")
            axis = axis / norm
            limit_el = el.find("limit")
            if limit_el is not None:
                velocity = float(limit_el.get("velocity", "0"))
                if kind != "continuous":
                    lower = float(limit_el.get("lower", "0"))
                    upper = float(limit_el.get("upper", "0"))
            elif kind != "continuous":
                raise ValueError(f"{path}: {kind} joint {name!r} needs a <limit>")
        joints_in_file.append(
            UrdfJoint(
                name=name,
                type=kind,
                parent=parent_el.attrib["link"],
                child=child_el.attrib["link"],
                origin=_readonly(origin),
                axis=_readonly(axis),
                lower=lower,
                upper=upper,
                velocity=velocity,
            )
        )
    parent_joint: dict[str, UrdfJoint] = {}
    for joint in joints_in_file:
        for link in (joint.parent, joint.child):
            if link not in links:
                raise ValueError(f"{path}: joint {joint.name!r} names unknown link {link!r}")
        if joint.child in parent_joint:
            raise ValueError(f"{path}: link {joint.child!r} is the child of two joints")
        parent_joint[joint.child] = joint
    roots = [link for link in links if link not in parent_joint]
    if len(roots) != 1:
        raise ValueError(f"{path}: expected one root link, found {roots}")
    children: dict[str, list[UrdfJoint]] = {}
    for joint in joints_in_file:
        children.setdefault(joint.parent, []).append(joint)
    ordered: list[UrdfJoint] = []
    stack = list(reversed(children.get(roots[0], [])))
    while stack:
        joint = stack.pop()
        ordered.append(joint)
        stack.extend(reversed(children.get(joint.child, [])))
    if len(ordered) != len(joints_in_file):
        raise ValueError(f"{path}: the joints do not form a tree from {roots[0]!r} (a cycle?)")
    return KinematicTree(
        name=root_el.get("name", ""),
        root=roots[0],
        links=links,
        joints=tuple(ordered),
        parent_joint=MappingProxyType(parent_joint),
    )


# ----------------------------------------------------------------------------------------------
# Forward kinematics
# ----------------------------------------------------------------------------------------------


def forward_kinematics(model: RobotModel, joint_positions: Mapping[str, float], frame: str) -> Matrix4:
    """The pose of link ``frame`` in the robot's base frame: ``base_T_frame``, 4x4 float64.

    Computed from the URDF's joint origins and axes (no simulator).

    Args:
        model: the robot.
        joint_positions: joint name -> position (rad, or m for prismatic joints). Actuated joints on
            the chain that are missing take their ``model.home`` value.
        frame: a URDF link name (e.g. ``"suction_tip"``, ``"head_camera_optical"``,
            ``"mico_end_effector"``).

    Raises:
        KeyError: ``frame`` is not a link of the robot.
        ValueError: ``joint_positions`` names a joint the robot does not actuate.
    """
    tree = parse_urdf(model.urdf_path)
    unknown = set(joint_positions) - {j.name for j in tree.actuated_joints}
    if unknown:
        raise ValueError(f"{model.name}: unknown joint(s) {sorted(unknown)}")
    pose = np.eye(4)
    for joint in tree.chain(frame):
        position = 0.0
        if joint.actuated:
            position = float(joint_positions.get(joint.name, model.home.get(joint.name, 0.0)))
        pose = pose @ joint.transform(position)
    return pose


# ----------------------------------------------------------------------------------------------
# Limits
# ----------------------------------------------------------------------------------------------


def _load_limits(robot: str, tree: KinematicTree, path: Path = LIMITS_YAML) -> dict[str, JointLimits]:
    """Joint limits of ``robot`` in tree order: positions and velocity from the URDF, the rest from limits.yaml.

    Raises ValueError when limits.yaml misses a joint, names an unknown one, or states a velocity
    that differs from the URDF's.
    """
    data: Any = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or not isinstance(data.get(robot), dict):
        raise ValueError(f"{path}: no section {robot!r}")
    section: dict[str, Any] = data[robot]
    actuated = {j.name: j for j in tree.actuated_joints}
    extra = set(section) - set(actuated)
    if extra:
        raise ValueError(f"{path}: {robot}: unknown joint(s) {sorted(extra)}")
    limits: dict[str, JointLimits] = {}
    for name, joint in actuated.items():
        entry = section.get(name)
        if not isinstance(entry, dict):
            raise ValueError(f"{path}: {robot}: no limits for joint {name!r}")
        values = {key: float(entry[key]) for key in ("velocity", "acceleration", "jerk")}
        if any(v <= 0.0 for v in values.values()):
            raise ValueError(f"{path}: {robot}: {name}: limits must be positive, got {values}")
        if not math.isclose(values["velocity"], joint.velocity, rel_tol=1e-9):
            raise ValueError(f"{path}: {robot}: {name}: velocity {values['velocity']} differs from the URDF's {joint.velocity}")
        limits[name] = JointLimits(name, joint.lower, joint.upper, values["velocity"], values["acceleration"], values["jerk"])
    return limits


def _translation(x: float, y: float, z: float) -> Matrix4:
    pose = np.eye(4)
    pose[:3, 3] = (x, y, z)
    return _readonly(pose)


# ----------------------------------------------------------------------------------------------
# The two robots
# ----------------------------------------------------------------------------------------------

_HIRO_RIGHT = tuple(f"RARM_JOINT{i}" for i in range(6))
_HIRO_LEFT = tuple(f"LARM_JOINT{i}" for i in range(6))

# HIRO home, degrees. Derived from the factory initial pose (hironx_ros_bridge hironx_client.py,
# HIRONX.InitialPose: RARM -0.6, 0, -100, 15.2, 9.4, 3.2), which leaves the nozzle tip 2.6 cm below
# this scene's table top: here the shoulders pitch forward (-37), the elbows bend further (-130) and
# the forearm yaw / wrist pitch (+-50, 70) bring the tools back to vertical. Result: both tools point
# straight down, 0.23 m above the table at (0.29, -+0.31) m from the waist: above a bin's rim, beside
# the camera's view of the bin, inside every limit, collision-free, and away from singularities (the
# smallest singular value of each arm's 6x6 Jacobian is ~0.075; 0 at a singularity). The wrist rolls
# (+-48) turn the sweep plate's normal onto the world y axis, the sideways sweep direction.
_HIRO_RIGHT_HOME_DEG = (0.0, -37.0, -130.0, 50.0, 70.0, 48.0)
_HIRO_LEFT_HOME_DEG = (0.0, -37.0, -130.0, -50.0, 70.0, -48.0)

HIRO_HEAD_TILT_HOME: float = 0.85
"""HEAD_JOINT1 at home, rad (~49 deg down; the camera's bracket adds 20 deg): the optical axis passes
within 1 deg of the bin world's bin centre on the table ((0.45, 0, 0), ``workspaces/bin.yaml``). HEAD_JOINT0 (pan) and CHEST_JOINT0 (waist) are 0 at home."""

HIRO_FRAMES: tuple[str, ...] = ("head_camera_optical", "suction_tip", "sweep_plate_center")
"""HIRO's frame-only links: no geometry, negligible mass (every other link has both)."""


def hiro_model() -> RobotModel:
    """The Kawada HIRO upper body with a suction nozzle (right hand) and a sweep plate (left hand).

    Groups: "right" (RARM_JOINT0..5 -> ``suction_tip``), "left" (LARM_JOINT0..5 ->
    ``sweep_plate_center``), "waist" (CHEST_JOINT0 -> ``CHEST_JOINT0_Link``), "head"
    (HEAD_JOINT0, HEAD_JOINT1 -> ``head_camera_optical``). Base: ``WAIST`` at
    (0, 0, ``HIRO_WAIST_HEIGHT``) in the world, facing +x. Home: tools pointing down above the
    table beside the bin, waist 0, head looking down at the bin world's bin (see the comments on
    ``_HIRO_RIGHT_HOME_DEG`` and ``HIRO_HEAD_TILT_HOME``).
    """
    tree = parse_urdf(HIRO_URDF)
    home: dict[str, float] = {"CHEST_JOINT0": 0.0, "HEAD_JOINT0": 0.0, "HEAD_JOINT1": HIRO_HEAD_TILT_HOME}
    home.update({n: math.radians(d) for n, d in zip(_HIRO_RIGHT, _HIRO_RIGHT_HOME_DEG, strict=True)})
    home.update({n: math.radians(d) for n, d in zip(_HIRO_LEFT, _HIRO_LEFT_HOME_DEG, strict=True)})
    return RobotModel(
        name="hiro",
        urdf_path=HIRO_URDF,
        base_pose=_translation(0.0, 0.0, HIRO_WAIST_HEIGHT),
        arms={
            "right": ArmGroup("right", _HIRO_RIGHT, "suction_tip"),
            "left": ArmGroup("left", _HIRO_LEFT, "sweep_plate_center"),
            "waist": ArmGroup("waist", ("CHEST_JOINT0",), "CHEST_JOINT0_Link"),
            "head": ArmGroup("head", ("HEAD_JOINT0", "HEAD_JOINT1"), "head_camera_optical"),
        },
        joint_limits=_load_limits("hiro", tree),
        home={j.name: home[j.name] for j in tree.actuated_joints},
        camera_frame="head_camera_optical",
    )


_MICO2_ARM = tuple(f"mico_joint_{i}" for i in range(1, 7))

# MICO2 home, rad (kinova-ros joint conventions: joints 2 = 3 = pi is the straight-up "candle"):
# the grasp centre 0.35 m in front of the base (+x), 0.25 m above the table, approaching straight
# down, the fingers opening along the world y axis, fully open. Found numerically and rounded; the
# elbow is bent (joint 3 is 71 deg from straight), joints 2/3 are well inside their limits, the links
# keep >= 4.9 cm apart and clear of the table, and the smallest singular value of the 6x6 Jacobian
# is ~0.086 (non-singular).
_MICO2_HOME = (-0.21, 2.62, 4.38, 2.65, 1.65, -0.70)

MICO2_FRAMES: tuple[str, ...] = ("mico_end_effector",)
"""The MICO2's frame-only links: no geometry, negligible mass (every other link has both)."""


def mico2_model() -> RobotModel:
    """The Kinova MICO2 6-DOF arm (m1n6s200) with its 2-finger gripper.

    Group: "arm" (mico_joint_1..6 -> ``mico_end_effector``, the grasp centre between the finger
    pads, +z along the approach). The finger joints (``MICO2_FINGER_JOINTS``) are in
    ``joint_limits`` and ``home`` (open) but in no arm group. Base: ``mico_link_base`` at
    ``MICO2_BASE_POSITION`` (on the table), facing +x. No camera of its own.
    """
    tree = parse_urdf(MICO2_URDF)
    home: dict[str, float] = dict(zip(_MICO2_ARM, _MICO2_HOME, strict=True))
    home.update(mico2_finger_positions(MICO2_MAX_OPENING))
    return RobotModel(
        name="mico2",
        urdf_path=MICO2_URDF,
        base_pose=_translation(*MICO2_BASE_POSITION),
        arms={"arm": ArmGroup("arm", _MICO2_ARM, "mico_end_effector")},
        joint_limits=_load_limits("mico2", tree),
        home={j.name: home[j.name] for j in tree.actuated_joints},
        camera_frame=None,
    )


def mico2_finger_positions(opening: float) -> dict[str, float]:
    """Finger joint positions (m) for an opening of ``opening`` m between the pads, split evenly.

    Raises ValueError outside [0, ``MICO2_MAX_OPENING``].
    """
    if not 0.0 <= opening <= MICO2_MAX_OPENING:
        raise ValueError(f"MICO2 gripper opening {opening} m is outside [0, {MICO2_MAX_OPENING}]")
    return {name: opening / 2.0 for name in MICO2_FINGER_JOINTS}


def mico2_opening(joint_positions: Mapping[str, float]) -> float:
    """The opening between the MICO2 finger pads (m): the sum of the two finger joint positions."""
    return float(sum(joint_positions[name] for name in MICO2_FINGER_JOINTS))
