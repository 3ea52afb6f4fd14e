"""The robot descriptions (robots/*.urdf, robots/limits.yaml) and robot_model's forward kinematics.

pybullet is the reference: both URDFs must load in it with exactly the documented joints and limits,
and robot_model's pure-numpy forward kinematics must agree with pybullet's link states.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pybullet as p
import pytest
from clutterbt.backends import robot_model as rm
from clutterbt.backends.robot_model import (
    HIRO_FRAMES,
    MICO2_FINGER_JOINTS,
    MICO2_FRAMES,
    MICO2_MAX_OPENING,
    RobotModel,
    forward_kinematics,
    hiro_model,
    mico2_finger_positions,
    mico2_model,
    mico2_opening,
    parse_urdf,
)
from clutterbt.backends.workspace import shipped_workspace

Array = npt.NDArray[np.float64]

BIN_WORLD = shipped_workspace("bin")
assert BIN_WORLD.container is not None
BIN_CENTRE = np.array([*BIN_WORLD.container.center_xy, BIN_WORLD.table.top_z])
"""The bin HIRO searches, on the table: the point its home head pose looks at."""
TABLE_TOP_Z = {"hiro": BIN_WORLD.table.top_z, "mico2": shipped_workspace("table").table.top_z}
"""World z of the table top each robot stands at, in its shipped world."""

HIRO_JOINTS = (
    "CHEST_JOINT0",
    "HEAD_JOINT0",
    "HEAD_JOINT1",
    *(f"RARM_JOINT{i}" for i in range(6)),
    *(f"LARM_JOINT{i}" for i in range(6)),
)
MICO2_JOINTS = (*(f"mico_joint_{i}" for i in range(1, 7)), "mico_joint_finger_1", "mico_joint_finger_2")

# The published position limits (HiroNX.urdf; LARM_JOINT3 mirrored as in NextageOpen.urdf).
HIRO_POSITION_LIMITS = {
    "CHEST_JOINT0": (-2.84489, 2.84489),
    "HEAD_JOINT0": (-1.22173, 1.22173),
    "HEAD_JOINT1": (-0.349066, 1.22173),
    **{
        f"{side}_JOINT{i}": lim
        for side in ("RARM", "LARM")
        for i, lim in enumerate(
            [
                (-1.53589, 1.53589),
                (-2.44346, 1.0472),
                (-2.75762, 0.0),
                (-2.87979, 1.8326) if side == "RARM" else (-1.8326, 2.87979),
                (-1.74533, 1.74533),
                (-2.84489, 2.84489),
            ]
        )
    },
}
# kinova-ros m1n6s200: joints 2 and 3 limited, the continuous ones written as +-2 pi.
MICO2_POSITION_LIMITS = {
    "mico_joint_1": (-2 * math.pi, 2 * math.pi),
    "mico_joint_2": (math.radians(50), math.radians(310)),
    "mico_joint_3": (math.radians(35), math.radians(325)),
    "mico_joint_4": (-2 * math.pi, 2 * math.pi),
    "mico_joint_5": (-2 * math.pi, 2 * math.pi),
    "mico_joint_6": (-2 * math.pi, 2 * math.pi),
    "mico_joint_finger_1": (0.0, 0.0425),
    "mico_joint_finger_2": (0.0, 0.0425),
}
VELOCITY_LIMITS = {
    **dict.fromkeys(HIRO_JOINTS, 0.5),
    **dict.fromkeys(("mico_joint_1", "mico_joint_2", "mico_joint_3"), math.radians(36)),
    **dict.fromkeys(("mico_joint_4", "mico_joint_5", "mico_joint_6"), math.radians(48)),
    **dict.fromkeys(MICO2_FINGER_JOINTS, 0.04),
}

MODELS: dict[str, Callable[[], RobotModel]] = {"hiro": hiro_model, "mico2": mico2_model}


# ----------------------------------------------------------------------------------------------
# pybullet helpers (explicit client id everywhere)
# ----------------------------------------------------------------------------------------------


@pytest.fixture
def client() -> Iterator[int]:
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(physicsClientId=cid)


@dataclass(frozen=True)
class Loaded:
    client: int
    body: int
    links: dict[str, int]  # link name -> pybullet link index (-1 = base)
    joints: dict[str, int]  # joint name -> pybullet joint index
    joint_types: dict[str, int]


def load(client: int, model: RobotModel) -> Loaded:
    body = p.loadURDF(str(model.urdf_path), useFixedBase=True, flags=p.URDF_USE_IMPLICIT_CYLINDER, physicsClientId=client)
    links = {parse_urdf(model.urdf_path).root: -1}
    joints: dict[str, int] = {}
    types: dict[str, int] = {}
    for i in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, i, physicsClientId=client)
        joints[info[1].decode()] = i
        types[info[1].decode()] = info[2]
        links[info[12].decode()] = i
    return Loaded(client, body, links, joints, types)


def set_joints(robot: Loaded, positions: Mapping[str, float]) -> None:
    for name, value in positions.items():
        p.resetJointState(robot.body, robot.joints[name], value, physicsClientId=robot.client)


def pb_pose(robot: Loaded, link: str) -> Array:
    """The URDF link frame in pybullet's world (= the base frame: the base is at the origin)."""
    if robot.links[link] == -1:  # pybullet reports the base's inertial frame: undo its offset
        com_pos, com_quat = p.getBasePositionAndOrientation(robot.body, physicsClientId=robot.client)
        local_pos, local_quat = p.getDynamicsInfo(robot.body, -1, physicsClientId=robot.client)[3:5]
        inv_pos, inv_quat = p.invertTransform(local_pos, local_quat, physicsClientId=robot.client)
        pos, quat = p.multiplyTransforms(com_pos, com_quat, inv_pos, inv_quat, physicsClientId=robot.client)
    else:
        state = p.getLinkState(robot.body, robot.links[link], computeForwardKinematics=True, physicsClientId=robot.client)
        pos, quat = state[4], state[5]
    pose = np.eye(4)
    pose[:3, :3] = np.reshape(p.getMatrixFromQuaternion(quat, physicsClientId=robot.client), (3, 3))
    pose[:3, 3] = pos
    return pose


def rotation_angle(a: Array, b: Array) -> float:
    """The angle (rad) of the rotation between two 3x3 rotation matrices, accurate near 0."""
    r = a.T @ b
    s = 0.5 * np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    c = 0.5 * (np.trace(r) - 1.0)
    return math.atan2(float(s), float(c))


def adjacent_pairs(model: RobotModel) -> set[frozenset[str]]:
    return {frozenset((j.parent, j.child)) for j in parse_urdf(model.urdf_path).joints}


def closest_non_adjacent(robot: Loaded, model: RobotModel, margin: float = 0.05) -> tuple[float, tuple[str, str]]:
    """The smallest distance (m) between two links not joined by a joint, and which links."""
    adjacent = adjacent_pairs(model)
    best = (math.inf, ("", ""))
    for a, b in itertools.combinations(robot.links, 2):
        if frozenset((a, b)) in adjacent:
            continue
        points = p.getClosestPoints(robot.body, robot.body, margin, robot.links[a], robot.links[b], physicsClientId=robot.client)
        for point in points:
            if point[8] < best[0]:
                best = (point[8], (a, b))
    return best


def random_configuration(model: RobotModel, rng: np.random.Generator) -> dict[str, float]:
    return {name: float(rng.uniform(lim.lower, lim.upper)) for name, lim in model.joint_limits.items()}


def jacobian(model: RobotModel, q: Mapping[str, float], joints: tuple[str, ...], frame: str) -> Array:
    """The 6xN geometric Jacobian (linear; angular) of ``frame`` by central differences."""
    jac = np.zeros((6, len(joints)))
    h = 1e-6
    for k, name in enumerate(joints):
        plus, minus = dict(q), dict(q)
        plus[name] += h
        minus[name] -= h
        tp, tm = forward_kinematics(model, plus, frame), forward_kinematics(model, minus, frame)
        jac[:3, k] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        dr = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ forward_kinematics(model, q, frame)[:3, :3].T
        jac[3:, k] = (dr[2, 1], dr[0, 2], dr[1, 0])
    return jac


def solve_position_and_axis(
    model: RobotModel, group: str, target: Array, axis: Array, iterations: int = 200
) -> tuple[dict[str, float], float, float]:
    """Damped least squares from the home pose: put the tool at ``target`` (base frame) with its +z on ``axis``.

    Returns the solution, its position error (m) and its axis error (rad).
    """
    arm = model.arms[group]
    q = dict(model.home)
    for _ in range(iterations):
        pose = forward_kinematics(model, q, arm.tool_frame)
        error = np.concatenate([target - pose[:3, 3], np.cross(pose[:3, 2], axis)])
        if np.linalg.norm(error) < 1e-9:
            break
        jac = jacobian(model, q, arm.joints, arm.tool_frame)
        step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), error)
        for k, name in enumerate(arm.joints):
            lim = model.joint_limits[name]
            q[name] = float(np.clip(q[name] + step[k], lim.lower, lim.upper))
    pose = forward_kinematics(model, q, arm.tool_frame)
    return q, float(np.linalg.norm(target - pose[:3, 3])), math.acos(float(np.clip(pose[:3, 2] @ axis, -1.0, 1.0)))


# ----------------------------------------------------------------------------------------------
# The URDFs in pybullet
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["hiro", "mico2"])
def test_urdf_loads_with_exactly_the_documented_joints_in_order(client: int, name: str) -> None:
    model = MODELS[name]()
    robot = load(client, model)
    expected = HIRO_JOINTS if name == "hiro" else MICO2_JOINTS
    actuated = [j for j, t in robot.joint_types.items() if t != p.JOINT_FIXED]
    assert actuated == list(expected)
    assert list(model.joint_limits) == list(expected)
    assert list(model.home) == list(expected)
    # parse_urdf's tree order is pybullet's numbering, fixed joints included
    assert [j.name for j in parse_urdf(model.urdf_path).joints] == list(robot.joints)
    for joint in expected:
        want = p.JOINT_PRISMATIC if joint in MICO2_FINGER_JOINTS else p.JOINT_REVOLUTE
        assert robot.joint_types[joint] == want, joint


@pytest.mark.parametrize("name", ["hiro", "mico2"])
def test_urdf_limits_are_the_documented_ones(client: int, name: str) -> None:
    model = MODELS[name]()
    robot = load(client, model)
    documented = HIRO_POSITION_LIMITS if name == "hiro" else MICO2_POSITION_LIMITS
    for joint, (lower, upper) in documented.items():
        info = p.getJointInfo(robot.body, robot.joints[joint], physicsClientId=client)
        assert info[8] == pytest.approx(lower, abs=1e-6), joint
        assert info[9] == pytest.approx(upper, abs=1e-6), joint
        assert info[11] == pytest.approx(VELOCITY_LIMITS[joint], abs=1e-6), joint
        lim = model.joint_limits[joint]
        assert (lim.lower, lim.upper, lim.velocity) == pytest.approx((info[8], info[9], info[11]), abs=1e-12)
        assert lim.acceleration > 0.0
        assert lim.jerk > 0.0
        assert lim.lower <= model.home[joint] <= lim.upper, joint


@pytest.mark.parametrize("name", ["hiro", "mico2"])
def test_every_link_has_collision_geometry_and_inertia(client: int, name: str) -> None:
    model = MODELS[name]()
    robot = load(client, model)
    frames = set(HIRO_FRAMES if name == "hiro" else MICO2_FRAMES)
    primitives = {p.GEOM_BOX, p.GEOM_CYLINDER, p.GEOM_SPHERE}
    for link, index in robot.links.items():
        shapes = p.getCollisionShapeData(robot.body, index, physicsClientId=client)
        mass, _, inertia, *_ = p.getDynamicsInfo(robot.body, index, physicsClientId=client)
        if link in frames:
            assert not shapes, f"{link} is a frame: no geometry"
            assert 0.0 < mass <= 0.001, link
            continue
        assert shapes, f"{link} has no collision geometry"
        assert {s[2] for s in shapes} <= primitives, f"{link}: collision geometry must be primitives"
        if index == -1:
            continue  # a fixed base has no mass in pybullet: the file is checked below
        assert 0.01 <= mass <= 30.0, f"{link}: mass {mass}"
        assert min(inertia) > 0.0, f"{link}: inertia {inertia}"
    # and in the file itself: every link declares an inertial with a positive mass and inertia
    for link_el in ET.parse(model.urdf_path).getroot().findall("link"):
        inertial = link_el.find("inertial")
        assert inertial is not None, link_el.get("name")
        mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
        assert mass_el is not None
        assert inertia_el is not None
        assert float(mass_el.attrib["value"]) > 0.0
        assert min(float(inertia_el.attrib[k]) for k in ("ixx", "iyy", "izz")) > 0.0
        visuals, collisions = link_el.findall("visual"), link_el.findall("collision")
        assert len(visuals) == len(collisions), f"{link_el.get('name')}: the visual repeats the collision primitives"


# ----------------------------------------------------------------------------------------------
# Forward kinematics
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["hiro", "mico2"])
def test_forward_kinematics_agrees_with_pybullet(client: int, name: str) -> None:
    model = MODELS[name]()
    robot = load(client, model)
    rng = np.random.default_rng(20240611)
    for _ in range(25):
        q = random_configuration(model, rng)
        set_joints(robot, q)
        for link in robot.links:
            mine, theirs = forward_kinematics(model, q, link), pb_pose(robot, link)
            assert np.linalg.norm(mine[:3, 3] - theirs[:3, 3]) < 1e-6, link
            assert rotation_angle(mine[:3, :3], theirs[:3, :3]) < 1e-6, link


def test_forward_kinematics_returns_a_fresh_homogeneous_matrix() -> None:
    model = hiro_model()
    pose = forward_kinematics(model, model.home, "suction_tip")
    assert pose.shape == (4, 4)
    assert pose.dtype == np.float64
    np.testing.assert_allclose(pose[3], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    pose[0, 3] = 99.0  # the caller owns it
    assert forward_kinematics(model, model.home, "suction_tip")[0, 3] != 99.0
    np.testing.assert_allclose(forward_kinematics(model, {}, "WAIST"), np.eye(4))


def test_forward_kinematics_defaults_missing_joints_to_home_and_rejects_unknown_names() -> None:
    model = hiro_model()
    only_arm = {n: model.home[n] for n in model.arms["right"].joints}
    np.testing.assert_allclose(forward_kinematics(model, only_arm, "suction_tip"), forward_kinematics(model, model.home, "suction_tip"))
    turned = forward_kinematics(model, {"CHEST_JOINT0": 0.3}, "suction_tip")
    assert not np.allclose(turned, forward_kinematics(model, model.home, "suction_tip"))
    with pytest.raises(KeyError, match="no_such_link"):
        forward_kinematics(model, model.home, "no_such_link")
    with pytest.raises(ValueError, match="RARM_JOINT9"):
        forward_kinematics(model, {"RARM_JOINT9": 0.0}, "suction_tip")


def test_limits_yaml_must_agree_with_the_urdf(tmp_path: Path) -> None:
    text = rm.LIMITS_YAML.read_text(encoding="utf-8")
    bad = tmp_path / "limits.yaml"
    bad.write_text(text.replace("CHEST_JOINT0: {velocity: 0.5,", "CHEST_JOINT0: {velocity: 0.7,"), encoding="utf-8")
    with pytest.raises(ValueError, match=r"CHEST_JOINT0: velocity 0\.7 differs"):
        rm._load_limits("hiro", parse_urdf(rm.HIRO_URDF), bad)
    missing = tmp_path / "missing.yaml"
    missing.write_text(text.replace("  HEAD_JOINT0: {velocity: 0.5, acceleration: 1.0, jerk: 5.0}\n", ""), encoding="utf-8")
    with pytest.raises(ValueError, match="no limits for joint 'HEAD_JOINT0'"):
        rm._load_limits("hiro", parse_urdf(rm.HIRO_URDF), missing)


def test_parse_urdf_rejects_what_it_cannot_chain(tmp_path: Path) -> None:
    two_roots = tmp_path / "two_roots.urdf"
    two_roots.write_text('<robot name="x"><link name="a"/><link name="b"/></robot>', encoding="utf-8")
    with pytest.raises(ValueError, match="one root link"):
        parse_urdf(two_roots)
    floating = tmp_path / "floating.urdf"
    floating.write_text(
        '<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="floating"><parent link="a"/><child link="b"/></joint></robot>',
        encoding="utf-8",
    )
    with pytest.raises(ValueError, match="unsupported type 'floating'"):
        parse_urdf(floating)


# ----------------------------------------------------------------------------------------------
# The models
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["hiro", "mico2"])
def test_models_name_their_groups_frames_and_base(name: str) -> None:
    model = MODELS[name]()
    tree = parse_urdf(model.urdf_path)
    assert model.urdf_path.is_file()
    assert model.base_pose.shape == (4, 4)
    assert not model.base_pose.flags.writeable
    for group in model.arms.values():
        assert group.tool_frame in tree.links
        assert set(group.joints) <= set(model.joint_limits)
        # the group's joints are the actuated joints of the chain to its tool, in order
        chain = [j.name for j in tree.chain(group.tool_frame) if j.actuated]
        assert list(group.joints) == chain[-len(group.joints) :]
    if name == "hiro":
        assert set(model.arms) == {"right", "left", "waist", "head"}
        assert model.arms["right"].tool_frame == "suction_tip"
        assert model.arms["left"].tool_frame == "sweep_plate_center"
        assert len(model.arms["right"].joints) == len(model.arms["left"].joints) == 6
        assert model.camera_frame == "head_camera_optical"
        assert model.base_pose[2, 3] > TABLE_TOP_Z["hiro"]
    else:
        assert set(model.arms) == {"arm"}
        assert model.arms["arm"].tool_frame == "mico_end_effector"
        assert model.camera_frame is None
        assert model.base_pose[2, 3] == TABLE_TOP_Z["mico2"]


def test_hiro_tool_frames_sit_at_the_ends_of_their_tools(client: int) -> None:
    model = hiro_model()
    robot = load(client, model)
    q = model.home
    # suction nozzle: a cylinder 80 mm x r 10 mm; suction_tip is at its far end, +z pointing out of it
    (shape,) = p.getCollisionShapeData(robot.body, robot.links["suction_nozzle"], physicsClientId=client)
    assert shape[2] == p.GEOM_CYLINDER
    assert (shape[3][0], shape[3][1]) == pytest.approx((0.08, 0.01))  # (length, radius)
    nozzle, tip, hand = (forward_kinematics(model, q, f) for f in ("suction_nozzle", "suction_tip", "RARM_JOINT5_Link"))
    np.testing.assert_allclose(tip[:3, 3], nozzle[:3, 3] + 0.08 * nozzle[:3, 2], atol=1e-12)
    np.testing.assert_allclose(tip[:3, :3], nozzle[:3, :3], atol=1e-12)
    assert (tip[:3, 3] - hand[:3, 3]) @ tip[:3, 2] > 0.1  # the tip is away from the hand, along +z
    # sweep plate: a box 150 x 100 x 5 mm (5 mm along x, its normal); sweep_plate_center is its centre
    (shape,) = p.getCollisionShapeData(robot.body, robot.links["sweep_plate"], physicsClientId=client)
    assert shape[2] == p.GEOM_BOX
    assert shape[3] == pytest.approx((0.005, 0.10, 0.15))
    set_joints(robot, q)
    state = p.getLinkState(robot.body, robot.links["sweep_plate"], computeForwardKinematics=True, physicsClientId=client)
    com_rotation = np.reshape(p.getMatrixFromQuaternion(state[1], physicsClientId=client), (3, 3))
    box_centre = np.array(state[0]) + com_rotation @ np.array(shape[5])  # shape frames are relative to the link's inertial frame
    centre = forward_kinematics(model, q, "sweep_plate_center")
    np.testing.assert_allclose(centre[:3, 3], box_centre, atol=1e-6)
    shape_rotation = com_rotation @ np.reshape(p.getMatrixFromQuaternion(shape[6], physicsClientId=client), (3, 3))
    assert rotation_angle(centre[:3, :3], shape_rotation) < 1e-6


def test_hiro_optical_frame_is_z_forward_x_right_y_down() -> None:
    model = hiro_model()
    body = forward_kinematics(model, model.home, "head_camera")  # x forward, y left, z up
    optical = forward_kinematics(model, model.home, "head_camera_optical")
    np.testing.assert_allclose(optical[:3, 3], body[:3, 3], atol=1e-12)
    np.testing.assert_allclose(optical[:3, 2], body[:3, 0], atol=1e-6)
    np.testing.assert_allclose(optical[:3, 0], -body[:3, 1], atol=1e-6)
    np.testing.assert_allclose(optical[:3, 1], -body[:3, 2], atol=1e-6)


def test_hiro_home_has_no_self_collision(client: int) -> None:
    model = hiro_model()
    robot = load(client, model)
    set_joints(robot, model.home)
    distance, pair = closest_non_adjacent(robot, model)
    assert distance > 0.0, f"{pair} collide at home"
    table_in_base = TABLE_TOP_Z["hiro"] - model.base_pose[2, 3]
    for link, index in robot.links.items():
        if link not in HIRO_FRAMES:
            assert p.getAABB(robot.body, index, physicsClientId=client)[0][2] > table_in_base + 0.01, f"{link} touches the table"


def test_hiro_home_camera_looks_at_the_bin() -> None:
    model = hiro_model()
    assert model.camera_frame is not None
    camera_in_world = model.base_pose @ forward_kinematics(model, model.home, model.camera_frame)
    to_bin = BIN_CENTRE - camera_in_world[:3, 3]
    assert 0.5 < np.linalg.norm(to_bin) < 1.5  # inside the Kinect V2's depth range
    angle = math.degrees(math.acos(float(camera_in_world[:3, 2] @ to_bin / np.linalg.norm(to_bin))))
    assert angle < 10.0
    assert BIN_CENTRE[0] == pytest.approx(model.base_pose[0, 3] + 0.45)  # 0.45 m in front of the waist


def test_hiro_home_tools_point_down_above_the_table() -> None:
    model = hiro_model()
    for group in ("right", "left"):
        tool_in_world = model.base_pose @ forward_kinematics(model, model.home, model.arms[group].tool_frame)
        assert tool_in_world[2, 2] < -0.99, group  # +z (out of the tool) points down
        assert tool_in_world[2, 3] > TABLE_TOP_Z["hiro"] + 0.15, group  # above a bin's rim
        assert tool_in_world[0, 3] > model.base_pose[0, 3] + 0.2, group  # in front
    # the sweep plate's normal lies along the world y axis: the sideways sweep direction
    plate = model.base_pose @ forward_kinematics(model, model.home, "sweep_plate_center")
    assert abs(plate[1, 0]) > 0.99


@pytest.mark.parametrize(("name", "group"), [("hiro", "right"), ("hiro", "left"), ("mico2", "arm")])
def test_home_poses_are_not_singular(name: str, group: str) -> None:
    model = MODELS[name]()
    arm = model.arms[group]
    singular_values = np.linalg.svd(jacobian(model, model.home, arm.joints, arm.tool_frame), compute_uv=False)
    assert singular_values[-1] > 0.03


@pytest.mark.parametrize("group", ["right", "left"])
def test_hiro_reaches_into_the_bin_from_home(group: str) -> None:
    model = hiro_model()
    bin_bottom = BIN_CENTRE + np.array([0.0, 0.0, 0.03]) - model.base_pose[:3, 3]
    _, position_error, axis_error = solve_position_and_axis(model, group, bin_bottom, np.array([0.0, 0.0, -1.0]))
    assert position_error < 1e-4
    assert axis_error < 1e-3


def test_mico2_reaches_the_table_from_home() -> None:
    model = mico2_model()
    target = np.array([0.40, 0.10, 0.05])  # base frame: 5 cm above the table top
    _, position_error, axis_error = solve_position_and_axis(model, "arm", target, np.array([0.0, 0.0, -1.0]))
    assert position_error < 1e-4
    assert axis_error < 1e-3


def test_mico2_home_is_free_and_above_the_table(client: int) -> None:
    model = mico2_model()
    robot = load(client, model)
    set_joints(robot, model.home)
    distance, pair = closest_non_adjacent(robot, model)
    assert distance > 0.0, f"{pair} collide at home"
    for link, index in robot.links.items():
        if index >= 0 and link not in MICO2_FRAMES:
            assert p.getAABB(robot.body, index, physicsClientId=client)[0][2] > 0.05, link
    ee = forward_kinematics(model, model.home, "mico_end_effector")
    assert ee[2, 2] < -0.99  # approaching straight down
    assert ee[0, 3] > 0.25  # in front of the base


def test_mico2_finger_range_opens_0_to_85_mm(client: int) -> None:
    model = mico2_model()
    robot = load(client, model)
    f1, f2 = (robot.links[f"mico_link_finger_{k}"] for k in (1, 2))
    for opening in (0.0, 0.04, MICO2_MAX_OPENING):
        q = {**model.home, **mico2_finger_positions(opening)}
        assert mico2_opening(q) == pytest.approx(opening)
        set_joints(robot, q)
        # the gap between the pads, measured on the collision boxes
        gap = min(pt[8] for pt in p.getClosestPoints(robot.body, robot.body, 0.2, f1, f2, physicsClientId=client))
        assert gap == pytest.approx(opening, abs=1e-5)
        # the grasp centre lies midway between the pads, on the opening axis (its x)
        ee = forward_kinematics(model, q, "mico_end_effector")
        pad1, pad2 = forward_kinematics(model, q, "mico_link_finger_1"), forward_kinematics(model, q, "mico_link_finger_2")
        np.testing.assert_allclose(ee[:3, :3].T @ (pad1[:3, 3] - ee[:3, 3]), [opening / 2, 0.0, -0.045], atol=1e-9)
        np.testing.assert_allclose(ee[:3, :3].T @ (pad2[:3, 3] - ee[:3, 3]), [-opening / 2, 0.0, -0.045], atol=1e-9)
    lows, highs = zip(*(MICO2_POSITION_LIMITS[f] for f in MICO2_FINGER_JOINTS), strict=True)
    assert sum(lows) == 0.0
    assert sum(highs) == pytest.approx(MICO2_MAX_OPENING)
    assert mico2_opening(model.home) == pytest.approx(MICO2_MAX_OPENING)  # open at home
    with pytest.raises(ValueError, match="outside"):
        mico2_finger_positions(0.09)


def test_mico2_end_effector_approaches_along_its_z(client: int) -> None:
    model = mico2_model()
    hand, ee = forward_kinematics(model, model.home, "mico_link_6"), forward_kinematics(model, model.home, "mico_end_effector")
    # kinova-ros: the end effector is D6 = 0.16 m out of the hand, along the hand's -z
    np.testing.assert_allclose(ee[:3, 3], hand[:3, 3] - 0.16 * hand[:3, 2], atol=1e-12)
    np.testing.assert_allclose(ee[:3, 2], -hand[:3, 2], atol=1e-12)
