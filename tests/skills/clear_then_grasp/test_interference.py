"""The planning-scene interference check on hand-placed layouts with known answers, and where it parts from the paper's rule.

The paper's rule (Sec. III, Fig. 7: "close to the target object and higher than the target object")
is computed here in its plainest form — a footprint gap under 3.5 cm (the scene generator's
``INTERFERING_GAP``) and a greater height — only to show the layouts where the two disagree; the
planning-scene answer is what is asserted.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import py_trees
import pytest
from clutterbt.executive.testing import tick_node
from clutterbt.skills.clear_then_grasp.grasp.interference import InterferenceReport, find_interfering
from clutterbt.skills.clear_then_grasp.grasp.motions import hand_open_positions
from clutterbt.skills.clear_then_grasp.types import TableEstimate
from clutterbt.skills.core.planning.scene import PlanningScene
from py_trees.common import Status

from tests.skills.clear_then_grasp.tablescene import Place, perceive, table_scene

ARM = "arm"
APPLE_R, CUP_R, BOTTLE_R, BANANA_HALF_LENGTH, BANANA_HALF_WIDTH = 0.0375, 0.040, 0.0325, 0.092, 0.018


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def check(target: Place, obstacles: tuple[Place, ...]) -> tuple[InterferenceReport, TableEstimate]:
    with table_scene(target, obstacles) as backend:
        estimate = perceive(backend)
        assert [o.id for o in estimate.objects] == list(range(1 + len(obstacles)))
        model = backend.description
        with PlanningScene.create(model, backend.workspace) as scene:
            report = find_interfering(
                scene, estimate, backend.arms[ARM].state().positions, arm=ARM, hand_open=hand_open_positions(model.home, set(model.arms[ARM].joints))
            )
    return report, estimate


def paper_rule(estimate: TableEstimate, gap_m: float = 0.035) -> set[int]:
    """Close (footprints nearer than ``gap_m``) and higher than the target: the paper's interfering obstacles."""
    target = estimate.objects[0]
    close_and_higher = set()
    for obj in estimate.obstacles:
        gap = float(np.min(np.linalg.norm(obj.points[:, None, :2] - target.points[None, ::3, :2], axis=2)))
        if gap < gap_m and obj.height > target.height:
            close_and_higher.add(obj.id)
    return close_and_higher


def test_fig7_two_taller_cups_close_to_the_apple_interfere_and_the_bottle_further_away_does_not() -> None:
    apple = (0.45, 0.0)
    d = APPLE_R + CUP_R + 0.01  # 1 cm between the footprints
    report, estimate = check(
        Place("apple", apple), (Place("cup", (apple[0] + d, apple[1])), Place("cup", (apple[0], apple[1] + d)), Place("bottle", (0.62, -0.18)))
    )
    assert not report.graspable
    assert report.interfering == (2, 1)  # both cups, the one nearer the robot first
    assert not report.verdict(3).interferes
    assert report.verdict(3).reason == "not interfering: it is in no candidate's way"
    for cup in (1, 2):
        verdict = report.verdict(cup)
        assert verdict.reason.startswith("interferes: ")
        assert verdict.frees  # removing it alone lets a grasp through
        assert any("closing volume" in b or "mico_link" in b for b in verdict.blocks)
    assert len(report.must_move("fewest")) == 1  # moving one of them frees a grasp
    assert set(report.must_move("fewest")) <= {1, 2}
    assert set(report.must_move("best")) == {1, 2}  # the best-ranked grasp has both in its way
    assert report.must_move("all") == (2, 1)
    assert paper_rule(estimate) == {1, 2}  # here the paper's rule agrees


def test_a_lone_target_or_one_with_far_obstacles_has_nothing_in_the_way() -> None:
    report, _ = check(Place("cup", (0.46, 0.0)), (Place("apple", (0.46, 0.2)),))
    assert report.graspable
    assert report.free.startswith("top-down")
    assert report.interfering == ()
    assert report.must_move() == ()
    assert report.verdict(1).reason.startswith("not interfering: the target can be grasped as things are (top-down")


def test_a_tall_bottle_beyond_the_banana_s_tip_is_close_and_higher_but_the_fingers_never_go_there() -> None:
    banana = (0.45, 0.0)  # lying along y
    report, estimate = check(Place("banana", banana, math.pi / 2), (Place("bottle", (banana[0], banana[1] + BANANA_HALF_LENGTH + 0.015 + BOTTLE_R)),))
    assert paper_rule(estimate) == {1}  # the paper's rule would move the bottle first
    assert report.graspable  # the planning scene: the grasp across the banana's middle passes it
    assert report.interfering == ()
    assert not report.verdict(1).interferes


def test_a_flat_box_lower_than_the_banana_still_blocks_the_fingers() -> None:
    banana = (0.45, 0.0)  # lying along y; a 2 cm high slab 1 cm beside it, as long as it
    report, estimate = check(
        Place("banana", banana, math.pi / 2), (Place("box", (banana[0] + BANANA_HALF_WIDTH + 0.01 + 0.015, 0.0), 0.0, (0.03, 0.22, 0.02)),)
    )
    assert paper_rule(estimate) == set()  # lower than the target: the paper's rule would try the grasp
    assert not report.graspable
    assert report.interfering == (1,)
    verdict = report.verdict(1)
    assert "closing volume" in verdict.reason  # the fingers would close on it
    assert report.must_move() == (1,)


def test_the_find_interfering_node_writes_the_ids_to_move_with_their_reasons() -> None:
    apple = (0.45, 0.0)
    d = APPLE_R + CUP_R + 0.01
    with table_scene(Place("apple", apple), (Place("cup", (apple[0] + d, apple[1])), Place("cup", (apple[0], apple[1] + d)))) as backend:
        estimate = perceive(backend)
        result = tick_node("FindInterfering", {"estimate": estimate, "arm": ARM, "select": "all"}, backend=backend)
        assert result.status is Status.SUCCESS, result.feedback
        assert result.outputs["interfering"] == [2, 1]
        assert result.outputs["first"] == 2
        assert [r.startswith("interferes: ") for r in result.outputs["reasons"]] == [True, True]
        assert result.feedback == "move 2, 1 (all)"
        assert isinstance(result.outputs["report"], InterferenceReport)
        paper = tick_node("FindInterfering", {"estimate": estimate, "arm": ARM, "rule": "paper"}, backend=backend)
        assert paper.status is Status.SUCCESS, paper.feedback
        assert sorted(paper.outputs["interfering"]) == [1, 2]  # close and higher: both cups, by the paper's rule too
        assert all(r.endswith("cm higher") for r in paper.outputs["reasons"])
        assert paper.feedback.endswith("(paper's rule)")
        failed = tick_node("FindInterfering", {"estimate": estimate, "arm": ARM, "select": "some"}, backend=backend)
        assert failed.status is Status.FAILURE
        assert failed.feedback == "unknown select 'some': expected one of fewest, best, all"
        with pytest.raises(TypeError, match="one_of\\('planning', 'paper'\\)"):  # a tree file says so at load (tests/trees)
            tick_node("FindInterfering", {"estimate": estimate, "arm": ARM, "rule": "guess"}, backend=backend)
