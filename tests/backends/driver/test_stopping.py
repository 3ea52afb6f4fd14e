"""The stopping plan: all joints decelerate together, within their acceleration limits, to rest."""

from __future__ import annotations

import numpy as np
from clutterbt.backends.driver.stopping import stopping_plan
from clutterbt.backends.robot_model import JointLimits

DT = 1.0 / 240.0
NAMES = ("a", "b", "c")
LIMITS = {"a": JointLimits("a", -3, 3, 0.5, 1.0, 5.0), "b": JointLimits("b", -3, 3, 0.5, 2.0, 5.0), "c": JointLimits("c", -3, 3, 0.5, 1.0, 5.0)}


def test_the_slowest_joint_stops_at_its_limit_and_the_others_with_it() -> None:
    position, velocity = np.array([0.1, 0.2, 0.3]), np.array([0.4, -0.5, 0.1])
    plan = stopping_plan(NAMES, position, velocity, LIMITS, DT)
    duration = 0.4  # joint a: 0.4 rad/s at 1 rad/s^2 (b needs 0.25 s, c 0.1 s)
    assert plan.last == round(duration / DT)
    np.testing.assert_array_equal(plan.positions[0], position)
    np.testing.assert_array_equal(plan.velocities[0], velocity)
    np.testing.assert_allclose(plan.velocities[-1], 0.0, atol=1e-12)  # every joint at rest at the same sample
    deceleration = np.abs(np.diff(plan.velocities, axis=0)) / DT
    assert np.all(deceleration <= np.array([1.0, 2.0, 1.0]) + 1e-9)
    np.testing.assert_allclose(plan.positions[-1], position + velocity * duration / 2)  # a uniform stop covers v T / 2


def test_the_arm_keeps_its_direction_while_it_stops() -> None:
    velocity = np.array([0.4, -0.5, 0.1])
    plan = stopping_plan(NAMES, np.zeros(3), velocity, LIMITS, DT)
    moved = plan.positions - plan.positions[0]
    for row in moved[1:]:
        np.testing.assert_allclose(row / np.linalg.norm(row), velocity / np.linalg.norm(velocity), atol=1e-9)
    assert np.all(np.sign(plan.velocities[:-1]) == np.sign(velocity))  # no joint reverses


def test_an_arm_at_rest_holds_where_it_is() -> None:
    position = np.array([0.1, 0.2, 0.3])
    plan = stopping_plan(NAMES, position, np.zeros(3), LIMITS, DT)
    assert plan.last == 1
    np.testing.assert_array_equal(plan.positions, [position, position])
    np.testing.assert_array_equal(plan.velocities, np.zeros((2, 3)))
