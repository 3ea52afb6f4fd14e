"""The Kawada HIRO's configuration as its own software knows it: joint groups, poses, tool wiring, camera.

Joint names are hironx's (``CHEST_JOINT0``, ``HEAD_JOINT0/1``, ``RARM_JOINT0-5``, ``LARM_JOINT0-5``);
the shared model (``backends/robots/hiro.urdf``, which the sim and the planner use) has the same
names, so the driver passes them through unchanged.

Sources (public, BSD):

- start-jsk/rtmros_hironx, ``hironx_ros_bridge/src/hironx_ros_bridge/hironx_client.py``: the joint
  groups (``HIRONX.Groups``), ``OffPose`` and ``_InitialPose`` (degrees, in the groups' order);
- start-jsk/rtmros_hironx, ``hironx_moveit_config/models/HiroNX.urdf``: position limits and 0.5 rad/s
  on every joint (the shared URDF's; Kawada publishes no other per-joint figures), and
  ``hironx_moveit_config/config/joint_limits.yaml``: 1.0 rad/s^2 (``robots/limits.yaml`` keeps it);
- fkanehiro/hrpsys-base, ``idl/SequencePlayerService.idl`` and ``python/hrpsys_config.py``:
  ``playPatternOfGroup(gname, pos [rad], tm [s between postures])``, ``clearOfGroup(gname, tm)``,
  ``setInterpolationMode(LINEAR | HOFFARBIB)``, ``writeDigitalOutputWithMask(dout, mask)`` (32 bits);
- tork-a/rtmros_nextage, ``nextage_ros_bridge/src/nextage_ros_bridge/hands_05.py`` and
  ``command/airhand_command.py``: the suction ("airhand") pins of the right hand, DIO 25 (draw in)
  and DIO 26 (release, a blow-off that ends after 3 s: ``_SLEEP_POST_RELEASE``), through
  ``writeDigitalOutputWithMask`` (pin n is bit n - 1).

The limits themselves are not repeated here: the driver reads them from the shared model
(``robot_model.hiro_model()``: the URDF's positions and velocities, ``limits.yaml``'s accelerations),
so the planner, the sim and the driver cannot disagree.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

from ..driver.tools import ToolWiring
from ..robot_model import RobotModel

__all__ = [
    "BLOW_OFF_S",
    "CAMERA",
    "CAMERA_DEPTH_SIZE",
    "CAMERA_JOINTS",
    "CAMERA_LINK",
    "DIO_BITS",
    "GROUPS",
    "HIRONX_GROUPS",
    "INITIAL_POSE_DEG",
    "OFF_POSE_DEG",
    "PATTERN_PERIOD",
    "START_TOLERANCE",
    "SUCTION_BLOW_OFF_PIN",
    "SUCTION_DRAW_IN_PIN",
    "TOOLS",
    "WORLD",
    "home_pose",
    "pose_radians",
    "safe_pose",
]

HIRONX_GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("torso", ("CHEST_JOINT0",)),
    ("head", ("HEAD_JOINT0", "HEAD_JOINT1")),
    ("rarm", tuple(f"RARM_JOINT{i}" for i in range(6))),
    ("larm", tuple(f"LARM_JOINT{i}" for i in range(6))),
)
"""``HIRONX.Groups``: the sequence player's joint groups and their joints; ``getActualState().angle`` is in this order (15 joints)."""

GROUPS: Mapping[str, str] = MappingProxyType({"waist": "torso", "head": "head", "right": "rarm", "left": "larm"})
"""The contract's arm (the shared model's group) -> the sequence player's group."""

OFF_POSE_DEG: Mapping[str, tuple[float, ...]] = MappingProxyType(
    {"torso": (0.0,), "head": (0.0, 0.0), "rarm": (25.0, -139.0, -157.0, 45.0, 0.0, 0.0), "larm": (-25.0, -139.0, -157.0, -45.0, 0.0, 0.0)}
)
"""``HIRONX.OffPose`` (degrees): the safe pose, arms folded down, where ``goOffPose()`` puts the robot before its servos go off."""

INITIAL_POSE_DEG: Mapping[str, tuple[float, ...]] = MappingProxyType(
    {"torso": (0.0,), "head": (0.0, 0.0), "rarm": (-0.6, 0.0, -100.0, 15.2, 9.4, 3.2), "larm": (0.6, 0.0, -100.0, -15.2, 9.4, -3.2)}
)
"""``HIRONX._InitialPose`` (degrees): where ``goInitial()`` puts it (the tools level with a table top).

Not the trees' home: with this scene's tools the nozzle would be 2.6 cm below the table, so the
shared model's home (``robot_model``: tools pointing down 0.23 m above the table) is the home the
trees plan to, and where the fake controller starts."""

PATTERN_PERIOD = 0.01
"""The driver's clock step and the period of the postures it sends, s.

A trajectory is validated by the kit at this period and sent as ``playPatternOfGroup`` postures
this far apart; the sequence player (200 Hz) interpolates linearly between them
(``setInterpolationMode(LINEAR)``, set when the driver connects), so the robot follows exactly
the samples whose velocities and accelerations the kit checked by finite differences."""

START_TOLERANCE = 0.005
"""How far (rad) a trajectory's first waypoint may be from the measured joints: stricter than the kit's 0.02.

The sequence player reaches the first posture from where the arm is in one period (10 ms): an
offset of 0.005 rad there is 0.5 rad/s, the HIRO's velocity limit. The planners start from the
measured joints, so their trajectories are within 1e-6 rad."""

SUCTION_DRAW_IN_PIN = 25
"""DIO pin of the right hand's vacuum (draw in): on holds, off with the blow-off pin off keeps (NEXTAGE OPEN's airhand wiring)."""

SUCTION_BLOW_OFF_PIN = 26
"""DIO pin of the right hand's blow-off (release): on pushes air out to let go."""

DIO_BITS = 32
"""The length of ``writeDigitalOutputWithMask``'s bit lists."""

BLOW_OFF_S = 3.0
"""How long a release blows before both pins go off (``AirhandCommand._SLEEP_POST_RELEASE``), s."""

TOOLS: tuple[ToolWiring, ...] = (
    ToolWiring(
        "suction",
        "right hand",
        "suction_tip",
        ("on", "off"),
        f"vacuum on DIO {SUCTION_DRAW_IN_PIN} (draw in) and {SUCTION_BLOW_OFF_PIN} (blow-off) through writeDigitalOutputWithMask; "
        "a pressure sensor on the nozzle (absolute kPa)",
    ),
    ToolWiring("sweep_plate", "left hand", "sweep_plate_center", (), "a rigid plate: no I/O"),
)
"""The HIRO's tools in this cell: the suction nozzle with its pressure sensor on the right hand, the sweep plate on the left."""

CAMERA = "head"
"""The head's Kinect V2: the backend's camera name (the workspace's mount)."""

CAMERA_LINK = "head_camera_optical"
"""The URDF link that is its optical frame (it moves with CHEST_JOINT0, HEAD_JOINT0 and HEAD_JOINT1)."""

CAMERA_JOINTS: tuple[str, ...] = ("CHEST_JOINT0", "HEAD_JOINT0", "HEAD_JOINT1")
"""The joints that move the head camera (compared with each recorded frame's)."""

CAMERA_DEPTH_SIZE = (512, 424)
"""The Kinect V2's depth image, width x height (its frames are registered: colour on depth, the same size)."""

WORLD = "bin"
"""The shipped workspace of the HIRO's cell (``backends/workspaces/bin.yaml``), the ``world`` option's one value."""


def pose_radians(pose_deg: Mapping[str, tuple[float, ...]]) -> dict[str, float]:
    """A pose given per hironx group in degrees (``OFF_POSE_DEG``) as joint positions by name, rad."""
    joints = dict(HIRONX_GROUPS)
    return {name: math.radians(value) for group, values in pose_deg.items() for name, value in zip(joints[group], values, strict=True)}


def home_pose(model: RobotModel) -> dict[str, float]:
    """The trees' home (the shared model's), rad, for every joint of the sequence player's groups."""
    return {name: model.home[name] for _, names in HIRONX_GROUPS for name in names}


def safe_pose() -> dict[str, float]:
    """The safe pose (``HIRONX.OffPose``), rad."""
    return pose_radians(OFF_POSE_DEG)
