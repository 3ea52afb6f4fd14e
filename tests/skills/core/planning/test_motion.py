"""Joint-space planning with OMPL on plain validity functions (toy worlds, no pybullet)."""

from __future__ import annotations

import itertools
import time

import numpy as np
import pytest
from clutterbt.skills.core.planning.motion import PLANNERS, STRAIGHT_LINE, first_invalid_segment, plan_joint_path
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

# A 2-D world [0, 1]^2 with a wall x in [0.4, 0.6], y in [0, 0.8]: from the left of it to the
# right of it, a path must go over its top.
LOWER, UPPER = np.zeros(2), np.ones(2)
LEFT, RIGHT = np.array([0.1, 0.1]), np.array([0.9, 0.1])


def outside_wall(q: FloatArray) -> bool:
    return not (0.4 <= q[0] <= 0.6 and q[1] <= 0.8)


def densely_sampled(path: FloatArray, step: float) -> FloatArray:
    points = [path[0]]
    for a, b in itertools.pairwise(path):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        points.extend(a + (b - a) * (i / n) for i in range(1, n + 1))
    return np.array(points)


def test_a_path_around_the_wall_is_found_valid_and_goes_over_it() -> None:
    result = plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, resolution_rad=0.01)

    assert result.ok, result.reason
    assert result.reason == ""
    assert result.planner == "RRTConnect"
    path = result.path
    assert path is not None
    np.testing.assert_array_equal(path[0], LEFT)
    np.testing.assert_array_equal(path[-1], RIGHT)
    assert first_invalid_segment(outside_wall, path, 0.01) is None
    # Sampled far finer than the planning resolution, the path never gets into the wall deeper
    # than the resolution lets it (a corner clipped between two checks).
    points = densely_sampled(path, 0.0005)
    inside = (points[:, 0] > 0.41) & (points[:, 0] < 0.59) & (points[:, 1] < 0.79)
    assert not inside.any()
    assert points[:, 1].max() > 0.8  # it goes over the top
    assert np.all((points >= LOWER) & (points <= UPPER))
    assert 0.0 < result.planning_time_s < 1.0


def test_the_same_seed_gives_the_same_path_and_another_seed_another() -> None:
    first = plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, seed=7)
    again = plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, seed=7)
    other = plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, seed=8)

    assert first.path is not None
    assert again.path is not None
    assert other.path is not None
    np.testing.assert_array_equal(first.path, again.path)
    assert first.path.shape != other.path.shape or not np.array_equal(first.path, other.path)


def test_simplification_shortens_the_path_without_invalidating_it() -> None:
    raw = plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, seed=3, simplify=False)
    simplified = plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, seed=3)

    assert raw.path is not None
    assert simplified.path is not None

    def length(p: FloatArray) -> float:
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())

    assert length(simplified.path) <= length(raw.path)
    assert len(simplified.path) <= len(raw.path)
    assert first_invalid_segment(outside_wall, simplified.path, 0.02) is None


@pytest.mark.parametrize("planner", PLANNERS)
def test_every_listed_planner_solves_the_wall_world(planner: str) -> None:
    # A wall-clock budget: generous, so a loaded CI machine does not decide the test (FMT and BFMT
    # spend theirs sampling before they connect anything).
    result = plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, planner=planner, timeout_s=5.0)

    assert result.ok, result.reason
    assert result.planner == planner
    assert result.path is not None
    assert first_invalid_segment(outside_wall, result.path, 0.02) is None


def test_a_clear_straight_line_is_returned_without_calling_ompl() -> None:
    start, goal = np.array([0.1, 0.9]), np.array([0.9, 0.9])  # above the wall

    result = plan_joint_path(outside_wall, start, goal, LOWER, UPPER)

    assert result.ok
    assert result.planner == STRAIGHT_LINE
    assert result.path is not None
    np.testing.assert_array_equal(result.path, np.stack([start, goal]))


def test_a_goal_in_collision_fails_at_once_with_the_reason() -> None:
    result = plan_joint_path(outside_wall, LEFT, np.array([0.5, 0.5]), LOWER, UPPER, timeout_s=5.0)

    assert not result.ok
    assert result.path is None
    assert result.reason == "goal configuration in collision"
    assert result.planning_time_s < 0.05


def test_a_start_in_collision_fails_at_once_with_the_reason() -> None:
    result = plan_joint_path(outside_wall, np.array([0.5, 0.5]), RIGHT, LOWER, UPPER, timeout_s=5.0)

    assert result.reason == "start configuration in collision"
    assert result.planning_time_s < 0.05


def test_a_start_or_goal_outside_the_limits_fails_naming_the_joint() -> None:
    start = plan_joint_path(outside_wall, np.array([0.1, 1.2]), RIGHT, LOWER, UPPER)
    goal = plan_joint_path(outside_wall, LEFT, np.array([-0.5, 0.1]), LOWER, UPPER)

    assert start.reason == "start outside the joint limits: joint 1 at 1.2000 is outside [0.0000, 1.0000]"
    assert goal.reason == "goal outside the joint limits: joint 0 at -0.5000 is outside [0.0000, 1.0000]"


def test_an_enclosed_goal_fails_by_timeout_with_the_reason() -> None:
    # The goal (0.8, 0.8) sits inside a closed square ring: no path exists, so the planner uses
    # its whole budget and reports it.
    def outside_ring(q: FloatArray) -> bool:
        distance = float(np.max(np.abs(q - 0.8)))
        return not 0.1 <= distance <= 0.15

    began = time.perf_counter()
    result = plan_joint_path(outside_ring, LEFT, np.array([0.8, 0.8]), LOWER, UPPER, timeout_s=0.3)
    elapsed = time.perf_counter() - began

    assert not result.ok
    assert result.reason == "no path found within 0.3 s by RRTConnect"
    assert 0.3 <= elapsed < 0.3 + 2.0  # it stops at its budget (the slack is for a loaded machine, not the planner)


def test_a_6d_problem_around_a_box_obstacle_is_solved() -> None:
    # Joint space [-pi, pi]^6 with a box |q_j| < 1 in the middle; start and goal either side of it.
    lower, upper = np.full(6, -np.pi), np.full(6, np.pi)

    def outside_box(q: FloatArray) -> bool:
        return bool(np.max(np.abs(q)) >= 1.0)

    start, goal = np.full(6, -1.5), np.full(6, 1.5)
    start[1], goal[1] = 0.0, 0.0

    result = plan_joint_path(outside_box, start, goal, lower, upper, seed=1, timeout_s=2.0)

    assert result.ok, result.reason
    assert result.planner == "RRTConnect"  # the straight line crosses the box
    assert result.path is not None
    assert result.path.shape[1] == 6
    assert first_invalid_segment(outside_box, result.path, 0.02) is None


def test_an_unknown_planner_is_a_value_error_listing_the_choices() -> None:
    with pytest.raises(ValueError, match=r"unknown planner 'RRTfast'; choose one of RRTConnect, RRT, "):
        plan_joint_path(outside_wall, LEFT, RIGHT, LOWER, UPPER, planner="RRTfast")


@pytest.mark.parametrize(
    ("start", "goal", "lower", "message"),
    [
        (np.array([0.1, 0.1, 0.1]), RIGHT, LOWER, r"start must have shape \(2,\)"),
        (LEFT, np.array([np.nan, 0.1]), LOWER, "goal must be finite"),
        (LEFT, RIGHT, np.array([0.0, 1.0]), "lower must be below upper"),
    ],
)
def test_malformed_arguments_are_value_errors(start: FloatArray, goal: FloatArray, lower: FloatArray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        plan_joint_path(outside_wall, start, goal, lower, UPPER)


def test_an_exception_in_the_validity_function_propagates_out_of_ompl() -> None:
    def broken(q: FloatArray) -> bool:
        if 0.3 < q[0] < 0.7:
            raise RuntimeError("scene lost")
        return outside_wall(q)

    with pytest.raises(RuntimeError, match="scene lost"):
        plan_joint_path(broken, LEFT, RIGHT, LOWER, UPPER)
