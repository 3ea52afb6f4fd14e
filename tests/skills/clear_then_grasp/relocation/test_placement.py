"""Free cells and the comparison policies: ``nearest`` (least motion) and ``random`` (seeded), on the same grid and mask as ``apf``."""

from __future__ import annotations

import numpy as np
import pytest
from clutterbt.skills.clear_then_grasp.relocation.apf import PlacementGrid
from clutterbt.skills.clear_then_grasp.relocation.placement import (
    POLICIES,
    ReachBounds,
    distance_to_polygon,
    footprint_radius,
    free_cells,
    moved,
    ranked_spots,
    relocate,
)

from tests.skills.clear_then_grasp.layouts import APPLE_H, APPLE_R, BOTTLE_H, BOTTLE_R, CUP_H, CUP_R, disc, standing

SQUARE = PlacementGrid.square((0.5, 0.0), 1.0, 0.01)


def _fig7() -> list:
    """The interfering white cup (id 1) 2 cm from the apple (target, id 0), a pink cup (2) and a bottle (3) around."""
    return [
        standing(0, (0.50, 0.00), APPLE_R, APPLE_H, "apple"),
        standing(1, (0.50, APPLE_R + 0.02 + CUP_R), CUP_R, CUP_H, "cup"),
        standing(2, (0.50 + APPLE_R + 0.03 + CUP_R, 0.0), CUP_R, CUP_H, "cup"),
        standing(3, (0.50, -0.30), BOTTLE_R, BOTTLE_H, "bottle"),
    ]


def test_distance_to_a_convex_polygon_is_zero_inside_and_the_edge_distance_outside() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    points = np.array([[0.5, 0.5], [1.5, 0.5], [2.0, 2.0], [0.0, 0.0]])
    assert distance_to_polygon(points, square) == pytest.approx([0.0, 0.5, np.sqrt(2.0), 0.0])
    assert distance_to_polygon(points[:1], np.array([[0.5, 1.5]])) == pytest.approx([1.0]), "a point"
    assert distance_to_polygon(points[:1], np.array([[0.0, 1.5], [1.0, 1.5]])) == pytest.approx([1.0]), "a segment"


def test_free_cells_keep_the_obstacles_disc_clear_of_everything_and_on_the_table() -> None:
    objects = _fig7()
    cup = objects[1]
    free = free_cells(SQUARE, cup, objects, target=0)
    centres = SQUARE.xy()[free]
    radius = footprint_radius(cup)
    assert radius == pytest.approx(CUP_R)
    assert np.all(distance_to_polygon(centres, objects[0].footprint) > radius + 0.05), "5 cm from the target"
    for other in objects[2:]:
        assert np.all(distance_to_polygon(centres, other.footprint) > radius + 0.02), "2 cm from the others"
    x0, x1, y0, y1 = SQUARE.bounds
    assert np.all((centres[:, 0] - radius >= x0) & (centres[:, 0] + radius <= x1) & (centres[:, 1] - radius >= y0) & (centres[:, 1] + radius <= y1))
    assert not free[SQUARE.cell_of(cup.position)], "where it stands it is too close to the target: it must move"


def test_nearest_is_the_least_motion_that_frees_the_target() -> None:
    objects = _fig7()
    relocation = relocate("nearest", SQUARE, objects[1], objects, target=0)
    spot = relocation.spot
    assert spot is not None
    distances = SQUARE.distance_to(objects[1].position)
    assert spot.distance_m == pytest.approx(float(distances[relocation.free].min()))
    assert np.linalg.norm(spot.xy - objects[0].position) - APPLE_R - CUP_R == pytest.approx(0.05, abs=0.015), "just beyond the target's clearance"


def test_random_is_a_free_cell_reproducible_for_a_seed() -> None:
    objects = _fig7()
    spots = [relocate("random", SQUARE, objects[1], objects, target=0, seed=s).spot for s in range(8)]
    assert all(s is not None for s in spots)
    again = relocate("random", SQUARE, objects[1], objects, target=0, seed=3).spot
    assert again is not None
    assert spots[3] is not None
    assert again.cell == spots[3].cell
    assert len({s.cell for s in spots if s is not None}) > 4, "different seeds, different cells"
    free = free_cells(SQUARE, objects[1], objects, target=0)
    assert all(free[s.cell] for s in spots if s is not None)


def test_the_three_policies_choose_among_the_same_free_cells_and_apf_has_the_least_total() -> None:
    objects = _fig7()
    runs = {policy: relocate(policy, SQUARE, objects[1], objects, target=0, seed=1) for policy in POLICIES}
    assert all(np.array_equal(runs["apf"].free, r.free) for r in runs.values())
    totals = {p: r.spot.total for p, r in runs.items() if r.spot is not None}
    assert totals["apf"] == min(totals.values())
    assert totals["apf"] == pytest.approx(float(runs["apf"].field.total[runs["apf"].free].min()))
    with pytest.raises(ValueError, match="unknown placement policy 'closest'"):
        relocate("closest", SQUARE, objects[1], objects)  # type: ignore[arg-type]


def test_a_moved_object_is_translated_whole() -> None:
    cup = standing(1, (0.5, 0.1), CUP_R, CUP_H)
    there = moved(cup, np.array([0.3, -0.2]))
    assert there.position == pytest.approx([0.3, -0.2])
    assert there.footprint == pytest.approx(disc((0.3, -0.2), CUP_R))
    assert there.height == cup.height
    assert there.id == cup.id
    assert cup.position == pytest.approx([0.5, 0.1]), "the original is untouched"


@pytest.mark.parametrize("policy", ["apf", "nearest", "random"])
def test_ranked_spots_begin_with_the_policys_choice_and_list_free_cells_only(policy: str) -> None:
    grid = PlacementGrid.square((0.45, 0.0), 0.6, 0.02)
    target, obstacle = standing(0, (0.45, 0.0), APPLE_R, APPLE_H), standing(1, (0.45 + APPLE_R + CUP_R + 0.01, 0.0), CUP_R, CUP_H)
    other = standing(2, (0.55, 0.20), BOTTLE_R, BOTTLE_H)
    relocation = relocate(policy, grid, obstacle, [target, obstacle, other], target=0, seed=7)  # type: ignore[arg-type]
    ranked = ranked_spots(relocation, 25, seed=7)
    assert len(ranked) == 25
    assert all(relocation.free[s.cell] for s in ranked)
    assert len({s.cell for s in ranked}) == 25
    if policy != "random":
        assert relocation.spot is not None
        assert ranked[0].cell == relocation.spot.cell
    if policy == "apf":
        totals = [s.total for s in ranked]
        assert totals == sorted(totals)
    if policy == "nearest":
        distances = [s.distance_m for s in ranked]
        assert distances == sorted(distances)
    assert ranked_spots(relocation, 0) == []


def test_reach_bounds_admit_the_arm_s_annulus_and_shrink_from_the_side_a_place_was_out_of_reach() -> None:
    bounds = ReachBounds.annulus(0.25, 0.66)
    assert bounds.admits(0.4)
    assert not bounds.admits(0.7)
    assert not bounds.admits(0.2)
    far = bounds.narrowed(0.65)
    assert far.outer_m == pytest.approx(0.63), "out of reach at 65 cm: nothing from 63 cm out"
    assert far.inner_m == 0.25
    assert not far.admits(0.64)
    near = far.narrowed(0.3)
    assert near.inner_m == pytest.approx(0.32), "too near at 30 cm: nothing within 32 cm"
    assert near.outer_m == pytest.approx(0.63)
    assert near.admits(0.4)
    assert far.narrowed(0.70).outer_m == pytest.approx(0.63), "a failure farther out never widens them"
