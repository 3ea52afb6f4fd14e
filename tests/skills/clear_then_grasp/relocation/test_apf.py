"""The artificial potential field (Eq. 1-3): attraction to the obstacle's own place, height-scaled Gaussian repulsion, and their minimum.

Hand-made layouts on the paper's 100 cm square (1 cm cells) unless said otherwise; metres throughout.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from clutterbt.backends.workspace import TableGeometry
from clutterbt.skills.clear_then_grasp.relocation.apf import PAPER_PARAMS, ApfParams, PlacementGrid, attraction_map, potential_field, repulsion_map
from clutterbt.skills.clear_then_grasp.relocation.placement import PlacementParams, apf_spot, relocate
from clutterbt.skills.clear_then_grasp.types import TableObject

from tests.skills.clear_then_grasp.layouts import APPLE_H, APPLE_R, BANANA_H, BOTTLE_H, BOTTLE_R, CUP_R, standing

SQUARE = PlacementGrid.square((0.5, 0.0), 1.0, 0.01)
"""The paper's maps: a 100 cm x 100 cm square, here on the table in front of the robot."""


def test_the_paper_s_square_has_100_by_100_cells_of_a_centimetre() -> None:
    assert SQUARE.shape == (100, 100)
    assert SQUARE.bounds == pytest.approx((0.0, 1.0, -0.5, 0.5))
    assert SQUARE.x[0] == pytest.approx(0.005)
    table = PlacementGrid.over_table(TableGeometry((0.45, 0.0), (0.9, 1.2), 0.04, 0.0), 0.01)
    assert table.shape == (120, 90)


def test_attraction_is_k_at_times_the_distance_to_the_obstacle() -> None:
    attraction = attraction_map(SQUARE, np.array([0.505, 0.005]), 0.18)
    assert attraction[50, 50] == pytest.approx(0.0)
    assert attraction[50, 60] == pytest.approx(0.18 * 0.10)
    assert attraction[80, 50] == pytest.approx(0.18 * 0.30)


def test_repulsion_peaks_at_k_re_times_the_height_and_falls_as_a_gaussian_of_sigma() -> None:
    bottle = standing(1, (0.505, 0.005), BOTTLE_R, BOTTLE_H)
    repulsion = repulsion_map(SQUARE, [bottle], PAPER_PARAMS)
    assert repulsion.max() == pytest.approx(BOTTLE_H)
    assert repulsion[50, 50] == pytest.approx(BOTTLE_H)
    assert repulsion[50, 60] == pytest.approx(BOTTLE_H * math.exp(-0.5)), "one sigma (10 cm) away"
    assert repulsion[50, 70] == pytest.approx(BOTTLE_H * math.exp(-2.0))
    shifted = repulsion_map(SQUARE, [bottle], ApfParams(u_m=0.05))
    assert shifted[50, 55] == pytest.approx(BOTTLE_H), "u moves the peak u away from the object: a ring"


def test_repulsion_sums_over_objects_and_scales_with_their_height() -> None:
    apple, bottle = standing(1, (0.3, 0.2), APPLE_R, APPLE_H), standing(2, (0.7, -0.2), BOTTLE_R, BOTTLE_H)
    both = repulsion_map(SQUARE, [apple, bottle])
    assert both == pytest.approx(repulsion_map(SQUARE, [apple]) + repulsion_map(SQUARE, [bottle]))
    assert repulsion_map(SQUARE, [bottle]).max() / repulsion_map(SQUARE, [apple]).max() == pytest.approx(BOTTLE_H / APPLE_H)


def test_the_total_is_repulsion_plus_attraction_and_the_obstacle_does_not_repel_itself() -> None:
    obstacle = standing(0, (0.5, 0.0), CUP_R, 0.095)
    target = standing(1, (0.5, 0.1), APPLE_R, APPLE_H)
    field = potential_field(SQUARE, obstacle, [obstacle, target])
    assert field.repellers == (1,)
    assert field.total == pytest.approx(field.attraction + field.repulsion)
    assert field.repulsion == pytest.approx(repulsion_map(SQUARE, [target]))


def test_the_paper_s_centimetre_parameters_give_the_same_minimum_as_metres() -> None:
    """Both terms are a gain times a length: in cm the field is 100 times the metres' one, with the same argmin."""
    obstacle = standing(0, (0.5, 0.0), CUP_R, 0.095)
    others = [standing(1, (0.5, 0.1), APPLE_R, APPLE_H), standing(2, (0.62, -0.05), BOTTLE_R, BOTTLE_H)]
    metres = potential_field(SQUARE, obstacle, others)

    def in_cm(o: TableObject) -> TableObject:
        return replace(o, centroid=o.centroid * 100, footprint=o.footprint * 100, height=o.height * 100)

    square_cm = PlacementGrid(SQUARE.x * 100, SQUARE.y * 100, 1.0)
    cm = potential_field(square_cm, in_cm(obstacle), [in_cm(o) for o in others], ApfParams(k_at=0.18, k_re=1.0, u_m=0.0, sigma_m=10.0))
    assert cm.total == pytest.approx(100 * metres.total)
    assert np.argmin(cm.total) == np.argmin(metres.total)


def test_an_obstacle_alone_stays_where_it_is() -> None:
    obstacle = standing(0, (0.505, 0.005), CUP_R, 0.095)
    relocation = relocate("apf", SQUARE, obstacle, [obstacle])
    assert relocation.spot is not None
    assert relocation.spot.xy == pytest.approx([0.505, 0.005])
    assert relocation.spot.distance_m == pytest.approx(0.0)


def test_vetoed_there_it_goes_to_the_nearest_allowed_cell() -> None:
    obstacle = standing(0, (0.505, 0.005), CUP_R, 0.095)

    def not_within_10_cm(xy: np.ndarray) -> np.ndarray:
        return np.hypot(xy[:, 0] - 0.505, xy[:, 1] - 0.005) > 0.10

    relocation = relocate("apf", SQUARE, obstacle, [obstacle], valid=not_within_10_cm)
    assert relocation.spot is not None
    assert 0.10 < relocation.spot.distance_m <= 0.10 + 0.01 * math.sqrt(2)
    assert relocation.spot.total == pytest.approx(PAPER_PARAMS.k_at * relocation.spot.distance_m)


def test_a_tall_neighbour_pushes_the_minimum_away_farther_than_a_low_one() -> None:
    obstacle = standing(0, (0.505, 0.005), CUP_R, 0.095)
    spots = {}
    for name, height in (("bottle", BOTTLE_H), ("banana", BANANA_H)):
        neighbour = standing(1, (0.505, 0.085), 0.03, height)  # 8 cm to the obstacle's left (+y)
        relocation = relocate("apf", SQUARE, obstacle, [obstacle, neighbour], placement=PlacementParams(clearance_m=0.0))
        assert relocation.spot is not None
        spots[name] = relocation.spot
    assert spots["bottle"].xy[1] < 0.005 - 0.05, "pushed to the right, away from the bottle"
    assert abs(spots["bottle"].xy[0] - 0.505) <= 0.01, "straight away from it"
    assert spots["bottle"].distance_m > spots["banana"].distance_m


def test_the_minimum_keeps_clear_of_the_target_and_of_every_footprint() -> None:
    obstacle = standing(0, (0.50, 0.0), CUP_R, 0.095)
    target = standing(1, (0.50, APPLE_R + 0.02 + CUP_R), APPLE_R, APPLE_H)
    wall = standing(2, (0.50, -0.16), 0.05, BOTTLE_H)
    relocation = relocate("apf", SQUARE, obstacle, [obstacle, target, wall], target=1)
    spot = relocation.spot
    assert spot is not None
    assert relocation.free[spot.cell]
    reach = float(np.max(np.linalg.norm(obstacle.footprint - obstacle.position, axis=1)))
    assert np.linalg.norm(spot.xy - target.position) - APPLE_R - reach > 0.05 - 0.001
    assert np.linalg.norm(spot.xy - wall.position) - 0.05 - reach > 0.02 - 0.001


def test_ties_go_to_the_cell_nearest_the_obstacle() -> None:
    obstacle = standing(0, (0.505, 0.005), CUP_R, 0.095)
    flat = potential_field(SQUARE, obstacle, [obstacle], ApfParams(k_at=0.0))  # F = 0 everywhere: every cell ties
    free = np.ones(SQUARE.shape, dtype=bool)
    free[40:61, 40:61] = False  # a 21 cm square around the obstacle vetoed
    spot = apf_spot(flat, free)
    assert spot is not None
    assert spot.distance_m == pytest.approx(0.11), "the middle of the square's nearest side"
    total = flat.total.copy()
    total[20, 50] = -1e-10  # far, and lower by less than the tolerance: still a tie, lost on distance
    total[50, 90] = -1e-6  # far, and lower by more: the minimum
    lower = apf_spot(replace(flat, total=total), free)
    assert lower is not None
    assert lower.cell == (50, 90)
    total[50, 90] = 0.0
    tied = apf_spot(replace(flat, total=total), free)
    assert tied is not None
    assert tied.distance_m == pytest.approx(0.11)


def test_the_mask_may_be_a_boolean_grid_and_must_fit_the_grid() -> None:
    obstacle = standing(0, (0.505, 0.005), CUP_R, 0.095)
    left_only = np.zeros(SQUARE.shape, dtype=bool)
    left_only[SQUARE.y > 0.2, :] = True
    relocation = relocate("apf", SQUARE, obstacle, [obstacle], valid=left_only)
    assert relocation.spot is not None
    assert relocation.spot.xy[1] > 0.2
    assert not relocation.free[SQUARE.y <= 0.2, :].any()
    with pytest.raises(ValueError, match="validity grid"):
        relocate("apf", SQUARE, obstacle, [obstacle], valid=np.ones((3, 3), dtype=bool))


def test_nowhere_to_go_no_spot() -> None:
    obstacle = standing(0, (0.505, 0.005), CUP_R, 0.095)
    relocation = relocate("apf", SQUARE, obstacle, [obstacle], valid=np.zeros(SQUARE.shape, dtype=bool))
    assert relocation.spot is None
