"""Two-finger grasp candidates from points alone (no simulator): the column model, the axes, the depth, width and reach rules.

The clouds are what an overhead camera sees of simple shapes: the top face of a box or a cylinder
(with its rim), every 3 mm, world frame, the table at z = 0.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest
from clutterbt.backends.robot_model import mico2_model
from clutterbt.skills.clear_then_grasp.grasp.candidates import GraspParams, column_samples, grasp_candidates, principal_axes
from clutterbt.skills.clear_then_grasp.grasp.hand import DEFAULT_HAND, grasp_frame
from clutterbt.skills.clear_then_grasp.types import TableObject

ROBOT = np.zeros(2)


def table_object(points: np.ndarray, object_id: int = 0) -> TableObject:
    return TableObject(object_id, points, points.mean(axis=0), points[:, :2], float(points[:, 2].max()))


def box_top(centre: tuple[float, float], size: tuple[float, float], height: float, yaw: float = 0.0, spacing: float = 0.003) -> np.ndarray:
    xs = np.arange(-size[0] / 2, size[0] / 2 + 1e-9, spacing)
    ys = np.arange(-size[1] / 2, size[1] / 2 + 1e-9, spacing)
    gx, gy = np.meshgrid(xs, ys)
    c, s = math.cos(yaw), math.sin(yaw)
    x, y = c * gx.ravel() - s * gy.ravel(), s * gx.ravel() + c * gy.ravel()
    return np.column_stack([x + centre[0], y + centre[1], np.full(x.size, height)])


def cylinder_top(centre: tuple[float, float], radius: float, height: float, spacing: float = 0.003) -> np.ndarray:
    pts = box_top(centre, (2 * radius, 2 * radius), height, spacing=spacing)
    inside = np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]) <= radius
    angles = np.linspace(0, 2 * math.pi, 90, endpoint=False)
    rim = np.column_stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles), np.full(90, height)])
    return np.vstack([pts[inside], rim])


def test_columns_stand_every_point_on_the_table_and_keep_the_outline() -> None:
    pts = np.array([[0.1, 0.2, 0.02], [0.1005, 0.2005, 0.01], [0.3, 0.2, 0.0085], [0.5, 0.5, -0.01]])
    samples = column_samples(pts, 0.0, cell_m=0.004, step_m=0.004)
    first = samples[np.isclose(samples[:, 0], 0.1)]
    assert sorted(first[:, 2].round(4)) == [0.0, 0.004, 0.008, 0.012, 0.016, 0.02]  # the cell's highest point, down to the table
    assert not np.any(np.isclose(samples[:, 0], 0.1005))  # a lower point of the same cell adds nothing
    assert np.isclose(samples[:, 0], 0.3).sum() == 3  # 8.5 mm: 8.5, 4.5, 0.5 mm
    assert not np.any(samples[:, 0] == 0.5)  # below the table: dropped
    assert column_samples(np.zeros((0, 3)), 0.0).shape == (0, 3)


def test_principal_axes_find_the_long_and_the_narrow_extent() -> None:
    pts = box_top((0.4, 0.1), (0.18, 0.04), 0.03, yaw=math.radians(30))[:, :2]
    major, minor, long_extent, short_extent = principal_axes(pts)
    assert abs(float(major @ [math.cos(math.radians(30)), math.sin(math.radians(30))])) == pytest.approx(1.0, abs=1e-6)
    assert float(major @ minor) == pytest.approx(0.0, abs=1e-9)
    assert long_extent == pytest.approx(0.18, abs=0.004)
    assert short_extent == pytest.approx(0.04, abs=0.004)


def test_the_hand_geometry_is_the_mico2_urdf_s_open_hand() -> None:
    """The pads, the palm and the wrist of HandGeometry's defaults, against the URDF's collision boxes at home (open), in the tool frame."""
    model = mico2_model()
    client = p.connect(p.DIRECT)
    try:
        robot = p.loadURDF(str(model.urdf_path), useFixedBase=True, flags=p.URDF_USE_IMPLICIT_CYLINDER, physicsClientId=client)
        names = {p.getJointInfo(robot, i, physicsClientId=client)[12].decode(): i for i in range(p.getNumJoints(robot, physicsClientId=client))}
        for i in range(p.getNumJoints(robot, physicsClientId=client)):
            joint = p.getJointInfo(robot, i, physicsClientId=client)[1].decode()
            if joint in model.home:
                p.resetJointState(robot, i, model.home[joint], physicsClientId=client)

        def frame(link: int, com: bool) -> np.ndarray:
            state = p.getLinkState(robot, link, computeForwardKinematics=True, physicsClientId=client)
            pos, orn = (state[0], state[1]) if com else (state[4], state[5])
            pose = np.eye(4)
            pose[:3, :3] = np.reshape(p.getMatrixFromQuaternion(orn), (3, 3))
            pose[:3, 3] = pos
            return pose

        tool = np.linalg.inv(frame(names["mico_end_effector"], com=False))

        def box_in_tool(link: str, index: int = 0) -> tuple[np.ndarray, np.ndarray]:
            shape = p.getCollisionShapeData(robot, names[link], physicsClientId=client)[index]
            local = np.eye(4)
            local[:3, :3] = np.reshape(p.getMatrixFromQuaternion(shape[6]), (3, 3))
            local[:3, 3] = shape[5]
            half = np.asarray(shape[3]) / 2.0
            corners = np.array([[sx * half[0], sy * half[1], sz * half[2], 1.0] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            pts = (tool @ frame(names[link], com=True) @ local @ corners.T).T[:, :3]
            return pts.min(axis=0), pts.max(axis=0)

        hand = DEFAULT_HAND
        lo, hi = box_in_tool("mico_link_finger_1")
        np.testing.assert_allclose(lo, [hand.open_half_m, -hand.pad_width_m / 2, hand.pad_root_m], atol=1e-4)
        np.testing.assert_allclose(hi, [hand.open_half_m + hand.pad_thickness_m, hand.pad_width_m / 2, hand.pad_tip_m], atol=1e-4)
        lo, hi = box_in_tool("mico_link_finger_2")
        np.testing.assert_allclose(hi[0], -hand.open_half_m, atol=1e-4)
        palm_lo, palm_hi = box_in_tool("mico_link_6", 1)
        np.testing.assert_allclose(palm_hi, [hand.palm_half_x_m, hand.palm_half_y_m, hand.pad_root_m], atol=1e-4)
        np.testing.assert_allclose(palm_lo, [-hand.palm_half_x_m, -hand.palm_half_y_m, hand.palm_back_m], atol=1e-4)
    finally:
        p.disconnect(physicsClientId=client)


def test_a_cup_sized_cylinder_is_grasped_top_down_across_its_width_below_the_rim() -> None:
    cup = table_object(cylinder_top((0.45, 0.05), 0.040, 0.095))
    found = grasp_candidates(cup, 0.0, ROBOT)
    best = found.candidates[0]
    assert best.label.startswith("top-down")
    assert best.rank == 0
    assert best.width_m == pytest.approx(0.080, abs=0.002)
    assert best.opening_m == pytest.approx(best.width_m + 0.004)
    np.testing.assert_allclose(best.approach, [0.0, 0.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(best.centre[:2], [0.45, 0.05], atol=0.002)
    # the palm 8 mm above the rim: the grasp centre 45 mm below the palm's face
    assert best.centre[2] == pytest.approx(0.095 + 0.008 - 0.045, abs=0.005)
    assert best.grip_bottom_z < 0.095 / 2
    rotation = best.pose[:3, :3]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
    assert np.linalg.det(rotation) == pytest.approx(1.0)


def test_an_elongated_object_is_grasped_across_its_narrow_axis_first_and_at_offsets_along_it() -> None:
    yaw = math.radians(20)
    bar = table_object(box_top((0.45, 0.0), (0.18, 0.035), 0.03, yaw=yaw))
    found = grasp_candidates(bar, 0.0, ROBOT)
    best = found.candidates[0]
    long_axis = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    assert abs(float(best.closing_axis @ long_axis)) < math.sin(math.radians(1.0))  # closing across the bar (the points' axes, to a degree)
    assert best.width_m == pytest.approx(0.035, abs=0.004)
    assert any(" at " in c.label for c in found.candidates)  # offsets along the long axis
    assert any("too wide" in r or "wider than the open hand" in r for r in found.rejected)  # along its length it does not fit


def bottle_top(centre: tuple[float, float], spacing: float = 0.003) -> np.ndarray:
    """What the overhead camera sees of the table world's bottle: the 31 mm cap at 21 cm, the shoulder sloping to the 65 mm body at 15 cm."""
    cap = cylinder_top(centre, 0.0155, 0.21, spacing)
    rings = []
    for radius, height in zip(np.linspace(0.017, 0.0325, 6), np.linspace(0.185, 0.15, 6), strict=True):
        angles = np.linspace(0, 2 * math.pi, int(2 * math.pi * radius / spacing), endpoint=False)
        rings.append(np.column_stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles), np.full(angles.size, height)]))
    return np.vstack([cap, *rings])


def test_a_bottle_is_not_grasped_top_down_but_tilted_or_from_the_side_from_the_robot() -> None:
    """Top-down, the pads would close on its neck and shoulder (8 cm of 21): it would slide out."""
    bottle = table_object(bottle_top((0.45, 0.1)))
    found = grasp_candidates(bottle, 0.0, ROBOT)
    assert found.candidates
    assert all(c.tilt_deg >= 30.0 for c in found.candidates)
    assert any(r.startswith("top-down") and "must reach 50 % of its height" in r for r in found.rejected)
    towards = np.array([0.45, 0.1]) / np.hypot(0.45, 0.1)
    for c in found.candidates:
        lean = c.approach[:2] / np.linalg.norm(c.approach[:2])
        assert float(lean @ towards) >= math.cos(math.radians(45.0)) - 1e-9  # from the robot's side
        assert abs(float(c.closing_axis[2])) < 1e-9  # the fingers close horizontally
    side = [c for c in found.candidates if c.label.startswith("side")]
    assert side
    assert side[0].centre[2] >= DEFAULT_HAND.wrist_radius_m + 0.008 - 1e-9


def test_a_tall_straight_box_is_grasped_top_down_high_on_its_flat_sides() -> None:
    """A 27 cm box held by its top 6 cm hangs plumb below the pads: no taper for them to slide off."""
    box = table_object(box_top((0.45, 0.1), (0.06, 0.08), 0.27))
    found = grasp_candidates(box, 0.0, ROBOT)
    top_down = [c for c in found.candidates if c.tilt_deg == 0.0]
    assert top_down
    assert top_down[0].width_m == pytest.approx(0.06, abs=0.004)
    assert top_down[0].grip_bottom_z > 0.5 * 0.27 + 0.005, "held above half its height"


def test_a_straight_cylinder_is_held_high_but_a_taper_is_not() -> None:
    column = grasp_candidates(table_object(cylinder_top((0.45, 0.1), 0.0325, 0.21)), 0.0, ROBOT)
    bottle = grasp_candidates(table_object(bottle_top((0.45, 0.1))), 0.0, ROBOT)
    assert any(c.tilt_deg == 0.0 for c in column.candidates)
    assert not any(c.tilt_deg == 0.0 for c in bottle.candidates)


def test_an_object_wider_than_the_open_hand_has_no_candidate_and_says_why() -> None:
    crate = table_object(box_top((0.45, 0.0), (0.12, 0.12), 0.06))
    found = grasp_candidates(crate, 0.0, ROBOT)
    assert found.candidates == ()
    assert found.rejected
    assert all("wider than the open hand (1" in r for r in found.rejected if r.startswith("top-down"))
    assert all("wider than the open hand" in r or "lever out" in r for r in found.rejected)  # tilted: it fits only its top corner


def test_candidates_turn_the_wrist_least_and_are_deterministic() -> None:
    apple = table_object(cylinder_top((0.45, -0.05), 0.037, 0.06))
    first = grasp_candidates(apple, 0.0, ROBOT, reference_x=np.array([0.0, 1.0, 0.0]))
    again = grasp_candidates(apple, 0.0, ROBOT, reference_x=np.array([0.0, 1.0, 0.0]))
    assert [c.label for c in first.candidates] == [c.label for c in again.candidates]
    assert all(float(c.closing_axis @ [0.0, 1.0, 0.0]) >= 0.0 for c in first.candidates)
    flipped = grasp_candidates(apple, 0.0, ROBOT, reference_x=np.array([0.0, -1.0, 0.0]))
    assert all(float(c.closing_axis @ [0.0, -1.0, 0.0]) >= 0.0 for c in flipped.candidates)


def test_a_grasp_frame_is_right_handed() -> None:
    rotation = grasp_frame(np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, -1.0]))
    np.testing.assert_allclose(rotation[:, 1], [1.0, 0.0, 0.0], atol=1e-12)  # y = z x x
    assert np.linalg.det(rotation) == pytest.approx(1.0)


def test_the_closing_box_lies_between_the_pads_and_the_palm() -> None:
    half, centre = DEFAULT_HAND.closing_box(0.0015)
    assert centre[0] == 0.0
    assert centre[2] + half[2] == pytest.approx(DEFAULT_HAND.pad_tip_m - 0.0015)
    assert centre[2] - half[2] == pytest.approx(DEFAULT_HAND.pad_root_m + 0.0015)
    assert half[0] == pytest.approx(DEFAULT_HAND.open_half_m - 0.0015)


def test_params_change_the_rules() -> None:
    bottle = table_object(cylinder_top((0.45, 0.1), 0.0325, 0.21))
    lenient = grasp_candidates(bottle, 0.0, ROBOT, params=GraspParams(hold_below=0.9))
    assert lenient.candidates[0].label.startswith("top-down")  # grips the top 8 cm when allowed to
