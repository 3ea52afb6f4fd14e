"""The paper's interference rule: an obstacle is moved when its footprint is within 5 cm of the target's and it is over 1 cm taller."""

from __future__ import annotations

import pytest
from clutterbt.skills.clear_then_grasp.obstacles.interference import PaperRule, paper_interference, paper_interfering
from clutterbt.skills.clear_then_grasp.types import TableEstimate

from tests.skills.clear_then_grasp.layouts import APPLE_H, APPLE_R, BANANA_H, BOTTLE_H, BOTTLE_R, CUP_H, CUP_R, standing


def _fig7() -> TableEstimate:
    """Paper B's Fig. 7: the apple (target), a white cup 2 cm and a pink cup 3 cm from it, a bottle 30 cm away."""
    apple = standing(0, (0.50, 0.00), APPLE_R, APPLE_H, "apple")
    white = standing(1, (0.50, APPLE_R + 0.02 + CUP_R), CUP_R, CUP_H, "cup")
    pink = standing(2, (0.50 + APPLE_R + 0.03 + CUP_R, 0.0), CUP_R, CUP_H, "cup")
    bottle = standing(3, (0.50, -0.30), BOTTLE_R, BOTTLE_H, "bottle")
    return TableEstimate(detections=(), objects=(apple, white, pink, bottle), target=0, table_z=0.0, stamp=0.0)


def test_fig7_both_cups_close_and_taller_interfere_the_far_bottle_is_harmless() -> None:
    estimate = _fig7()
    assert paper_interfering(estimate) == (1, 2), "the two cups, nearest first"
    verdicts = {v.obstacle: v for v in paper_interference(estimate.objects[0], estimate.obstacles)}
    assert verdicts[1].gap_m == pytest.approx(0.02, abs=2e-3)
    assert verdicts[2].gap_m == pytest.approx(0.03, abs=2e-3)
    assert verdicts[3].higher, "taller than the apple..."
    assert not verdicts[3].close, "...but 26 cm away"
    assert not verdicts[3].interferes


def test_a_close_but_lower_neighbour_does_not_interfere() -> None:
    apple = standing(0, (0.5, 0.0), APPLE_R, APPLE_H)
    banana = standing(1, (0.5, APPLE_R + 0.01 + 0.025), 0.025, BANANA_H)
    (verdict,) = paper_interference(apple, [banana])
    assert verdict.close
    assert not verdict.higher
    assert not verdict.interferes


def test_the_thresholds_are_a_footprint_gap_and_a_height_excess() -> None:
    apple = standing(0, (0.0, 0.0), APPLE_R, APPLE_H)
    just_in = standing(1, (APPLE_R + 0.049 + CUP_R, 0.0), CUP_R, CUP_H)
    just_out = standing(2, (-(APPLE_R + 0.052 + CUP_R), 0.0), CUP_R, CUP_H)
    barely_taller = standing(3, (0.0, APPLE_R + 0.02 + APPLE_R), APPLE_R, APPLE_H + 0.005)
    verdicts = {v.obstacle: v for v in paper_interference(apple, [just_in, just_out, barely_taller])}
    assert verdicts[1].interferes
    assert not verdicts[2].interferes
    assert not verdicts[3].interferes, "5 mm taller is within the height estimate's error"
    loose = {v.obstacle: v for v in paper_interference(apple, [just_out, barely_taller], PaperRule(max_gap_m=0.06, min_taller_m=0.0))}
    assert loose[2].interferes
    assert loose[3].interferes


def test_centre_distances_do_not_decide_a_wide_obstacle_is_close_by_its_footprint() -> None:
    apple = standing(0, (0.0, 0.0), APPLE_R, APPLE_H)
    wide = standing(1, (APPLE_R + 0.04 + 0.10, 0.0), 0.10, 0.15)  # its centre 17.75 cm away, its edge 4 cm
    (verdict,) = paper_interference(apple, [wide])
    assert verdict.distance_m == pytest.approx(0.1775, abs=1e-6)
    assert verdict.gap_m == pytest.approx(0.04, abs=2e-3)
    assert verdict.interferes


def test_no_target_nothing_to_move() -> None:
    estimate = _fig7()
    assert paper_interfering(TableEstimate(detections=(), objects=estimate.objects, target=None, table_z=0.0, stamp=0.0)) == ()
    assert paper_interference(estimate.objects[0], [estimate.objects[0]]) == (), "the target is no obstacle to itself"
