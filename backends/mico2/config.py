"""The Kinova MICO2's configuration as its own software knows it: names, interfaces, poses, gripper, camera.

The arm is an m1n6s200 (MICO, 6 DOF, non-spherical wrist, 2 fingers). kinova-ros names its joints
``m1n6s200_joint_1..6`` and ``m1n6s200_joint_finger_1/2``; the shared model (``robots/mico2.urdf``,
which the sim and the planner use) names them ``mico_joint_1..6`` and ``mico_joint_finger_1/2``.
The driver presents the shared names through the contract (every skill, tree, URDF and limit is
written with them) and maps them at the transport seam (:data:`JOINT_NAMES`): everything the robot
is sent, and the command log, carries kinova-ros' names, and what it reports is mapped back. So a
person reading ``commands.jsonl`` sees what kinova-ros would see, and a real transport needs no
knowledge of the project's names.

Sources (public, BSD):

- Kinovarobotics/kinova-ros, ``kinova_description/urdf/m1n6s200.xacro``: position limits (joint 2
  50-310 deg, joint 3 35-325 deg, the others continuous, written +-2 pi) and velocity limits
  (36 deg/s for joints 1-3, 48 deg/s for 4-6): the shared URDF's. Accelerations are the project's
  (``robots/limits.yaml``: full speed in about 0.5 s); Kinova publishes none for the ROS interface;
- ``kinova_driver/src/joint_trajectory_action/joint_trajectory_action_server.cpp``: the
  ``control_msgs/FollowJointTrajectory`` action at ``/<robot>/follow_joint_trajectory``; a new goal
  cancels the active one; a cancelled goal stops the controller;
- ``kinova_driver/src/kinova_joint_trajectory_controller.cpp``: the controller plays each point's
  velocities (deg/s to the arm) for that point's duration at 100 Hz: it integrates velocities from
  where the arm is, it does not servo to the positions;
- ``kinova_driver/src/kinova_fingers_action.cpp`` and the README: ``fingers_action/finger_positions``
  (``kinova_msgs/SetFingersPosition``, finger positions in turns, 0 open to about 6800 closed); a
  finger goal that stops moving for 0.5 s is aborted (stalled);
- ``kinova_driver/src/kinova_arm.cpp``: ``in/home_arm``, ``in/stop``, ``in/start`` services,
  ``out/joint_state`` (rad, the fingers too), ``out/finger_position`` (turns);
- ``kinova_moveit/robot_configs/m1n6s300_moveit_config/config/m1n6s300.srdf``: the arm's ``Home``
  state (the same arm with three fingers), where ``in/home_arm`` goes unless it was redefined.

The limits themselves are not repeated here: the driver reads them from the shared model
(``robot_model.mico2_model()``), so the planner, the sim and the driver cannot disagree.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from ..driver.tools import ToolWiring
from ..robot_model import MICO2_FINGER_JOINTS, MICO2_MAX_OPENING, RobotModel

__all__ = [
    "CAMERA",
    "CAMERA_DEPTH_SIZE",
    "CONTROL_PERIOD",
    "FINGER_MAX_TURN",
    "FINGER_POSITIONS_ACTION",
    "FINGER_STALL_S",
    "FOLLOW_JOINT_TRAJECTORY",
    "GRASP_MIN_WIDTH",
    "HOME_ARM",
    "JOINT_NAMES",
    "JOINT_STATE",
    "KINOVA_HOME",
    "ROBOT_NAMES",
    "ROBOT_TYPE",
    "SLIP_WIDTH",
    "START_TOLERANCE",
    "TOOLS",
    "WORLD",
    "home_pose",
    "opening_of_turns",
    "turns_of_opening",
]

ROBOT_TYPE = "m1n6s200"
"""kinova-ros' robot type (and its default robot name): the prefix of its joints, topics, actions and services."""

JOINT_NAMES: Mapping[str, str] = MappingProxyType(
    {**{f"mico_joint_{i}": f"{ROBOT_TYPE}_joint_{i}" for i in range(1, 7)}, **{n: n.replace("mico_", f"{ROBOT_TYPE}_") for n in MICO2_FINGER_JOINTS}}
)
"""The shared model's joint name -> kinova-ros' (``mico_joint_1`` -> ``m1n6s200_joint_1``, the fingers likewise).

kinova-ros' fingers are revolute (its ``out/joint_state`` gives them in rad, turns x 80/6800 deg);
the shared model's are prismatic (m): the driver reads the fingers as turns (``out/finger_position``)."""

ROBOT_NAMES: Mapping[str, str] = MappingProxyType({robot: shared for shared, robot in JOINT_NAMES.items()})
"""kinova-ros' joint name -> the shared model's."""

FOLLOW_JOINT_TRAJECTORY = f"/{ROBOT_TYPE}/follow_joint_trajectory"
"""The trajectory action (``control_msgs/FollowJointTrajectory``)."""

FINGER_POSITIONS_ACTION = f"/{ROBOT_TYPE}_driver/fingers_action/finger_positions"
"""The fingers' action (``kinova_msgs/SetFingersPosition``, turns)."""

HOME_ARM = f"/{ROBOT_TYPE}_driver/in/home_arm"
"""The service that takes the arm to its stored home (:data:`KINOVA_HOME`): not used by the contract."""

JOINT_STATE = f"/{ROBOT_TYPE}_driver/out/joint_state"
"""The measured joints (``sensor_msgs/JointState``, rad, rad/s)."""

CONTROL_PERIOD = 0.01
"""The driver's clock step and the spacing of the trajectory points it sends, s: the arm's DSP loops every 10 ms
and kinova-ros' controller publishes velocities at 100 Hz ("a requirement", its README)."""

START_TOLERANCE = 0.005
"""How far (rad) a trajectory's first waypoint may be from the measured joints: stricter than the kit's 0.02.

kinova-ros' controller integrates the points' velocities from where the arm is, so an offset at the
start stays for the whole trajectory; 0.005 rad keeps the end within the goal tolerance (0.01 rad)
and the first step within the velocity limits. The planners start from the measured joints."""

FINGER_MAX_TURN = 6800.0
"""The fingers' closed position, turns (0 is open): the README's reference value."""

FINGER_STALL_S = 0.5
"""A finger goal whose fingers stop short for this long is aborted as stalled (``stall_interval_seconds``), s."""

GRASP_MIN_WIDTH = 0.005
"""A close that stalls with the pads at least this far apart (m) holds something (as the sim's gripper and CheckGrasp count)."""

SLIP_WIDTH = 0.003
"""After a stall, the opening shrinking by more than this (m) means the object slipped: no grasp any more."""

KINOVA_HOME: Mapping[str, float] = MappingProxyType(
    {"mico_joint_1": 4.80469, "mico_joint_2": 2.92482, "mico_joint_3": 1.002, "mico_joint_4": 4.20319, "mico_joint_5": 1.4458, "mico_joint_6": 1.3233}
)
"""The arm's own home (``m1n6s300.srdf`` ``Home``), rad: the safe pose ``in/home_arm`` goes to, folded above its base.

Not the trees' home: the shared model's (``robot_model``: the grasp centre 0.35 m in front of the base,
0.25 m above the table, pointing down) is the home the trees plan to, and where the fake starts."""

TOOLS: tuple[ToolWiring, ...] = (
    ToolWiring(
        "gripper",
        "hand",
        "mico_end_effector",
        ("open", "close"),
        f"KG-2 two-finger gripper: {FINGER_POSITIONS_ACTION} goals in turns (0 open, {FINGER_MAX_TURN:g} closed), "
        f"read back on /{ROBOT_TYPE}_driver/out/finger_position",
    ),
)
"""The MICO2's one tool: its two-finger gripper."""

CAMERA = "overhead"
"""The Kinect V2 fixed above the table: the backend's camera name (the workspace's mount)."""

CAMERA_DEPTH_SIZE = (512, 424)
"""Its depth image, width x height (its colour is 960 x 540, from the same optical centre)."""

WORLD = "table"
"""The shipped workspace of the MICO2's cell (``backends/workspaces/table.yaml``), the ``world`` option's one value."""


def opening_of_turns(turns: float) -> float:
    """The opening between the pads (m) at a finger position in turns: linear, 0 turns fully open, :data:`FINGER_MAX_TURN` closed.

    An approximation (the KG-2's underactuated fingers do not close linearly): a real transport
    calibrates it against the fingers.
    """
    return MICO2_MAX_OPENING * (1.0 - min(max(turns, 0.0), FINGER_MAX_TURN) / FINGER_MAX_TURN)


def turns_of_opening(opening: float) -> float:
    """The finger position (turns) for an opening (m): the inverse of :func:`opening_of_turns`."""
    return FINGER_MAX_TURN * (1.0 - min(max(opening, 0.0), MICO2_MAX_OPENING) / MICO2_MAX_OPENING)


def home_pose(model: RobotModel) -> dict[str, float]:
    """The trees' home (the shared model's), rad, for the six arm joints."""
    return {name: model.home[name] for name in model.arms["arm"].joints}
