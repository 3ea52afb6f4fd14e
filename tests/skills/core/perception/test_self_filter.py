"""The robot self-filter: points inside the URDF's collision primitives (padded) at the measured joints are the robot's."""

from __future__ import annotations

import numpy as np
import pytest
from clutterbt.backends.robot_model import forward_kinematics, mico2_model
from clutterbt.skills.core.perception.self_filter import collision_primitives, robot_points, self_filter


def test_the_mico2s_primitives_are_read_from_its_urdf() -> None:
    primitives = collision_primitives(mico2_model().urdf_path)
    assert {p.kind for p in primitives} <= {"box", "cylinder"}
    assert "mico_link_base" in {p.link for p in primitives}
    base = next(p for p in primitives if p.link == "mico_link_base")
    assert base.kind == "cylinder"
    assert base.size == (0.042, 0.042, 0.14)


def test_points_on_a_link_are_the_robots_and_points_away_from_it_are_not() -> None:
    model = mico2_model()
    hand = (model.base_pose @ forward_kinematics(model, model.home, "mico_link_6"))[:3, 3]
    up = np.array([0.0, 0.0, 1.0])
    points = np.array([hand, hand + 0.5 * up, [0.6, 0.3, 0.05], model.base_pose[:3, 3] + 0.07 * up])
    assert robot_points(points, model, model.home).tolist() == [True, False, False, True]


def test_the_padding_grows_every_primitive() -> None:
    model = mico2_model()
    top_of_base = model.base_pose[:3, 3] + np.array([0.0, 0.0, 0.14 + 0.015])  # 1.5 cm over the base cylinder's top
    assert not robot_points(top_of_base[None, :], model, model.home, padding_m=0.0)[0]
    assert robot_points(top_of_base[None, :], model, model.home, padding_m=0.02)[0]
    with pytest.raises(ValueError, match="padding_m"):
        robot_points(top_of_base[None, :], model, model.home, padding_m=-0.01)


def test_the_filter_follows_the_joints() -> None:
    model = mico2_model()
    moved = dict(model.home, mico_joint_1=model.home["mico_joint_1"] + 1.0)
    hand_at_home = (model.base_pose @ forward_kinematics(model, model.home, "mico_link_6"))[:3, 3]
    assert self_filter(model, model.home)(hand_at_home[None, :])[0]
    assert not self_filter(model, moved)(hand_at_home[None, :])[0], "the arm turned away from where its hand was"
