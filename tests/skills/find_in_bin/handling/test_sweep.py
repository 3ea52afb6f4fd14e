"""Sweep planning (paper A, Sec. IV-B) on hand-made clouds whose right answer is known."""

from __future__ import annotations

import numpy as np
import pytest
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.skills.find_in_bin.handling.sweep import (
    SweepParams,
    choose_sweep,
    height_map,
    sweep_candidates,
    sweep_candidates_at,
    top_height,
)
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from numpy.typing import NDArray

BIN_WORLD = shipped_workspace("bin")
BIN = BIN_WORLD.container
assert BIN is not None

PARAMS = SweepParams()
STEP = 0.0025
"""Lattice of the hand-made clouds, m (half a height-map cell, off the cells' edges)."""


def patch(x: tuple[float, float], y: tuple[float, float], z: float | None = None) -> NDArray[np.float64]:
    """Points on a lattice over [x0, x1) x [y0, y1): at height ``z``, or 3 mm above the bowl (an object lying flat)."""
    xs = np.arange(x[0] + STEP / 2, x[1], STEP)
    ys = np.arange(y[0] + STEP / 2, y[1], STEP)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    xy = np.stack([gx.ravel(), gy.ravel()], axis=1)
    bowl = BIN.inner_surface_z(xy)
    keep = np.isfinite(bowl)
    zs = bowl[keep] + 0.003 if z is None else np.full(int(keep.sum()), z)
    return np.column_stack([xy[keep], zs])


def floor() -> NDArray[np.float64]:
    """A layer of flat objects over the whole bowl."""
    r = BIN.rim_radius
    return patch((BIN.center_xy[0] - r, BIN.center_xy[0] + r), (-r, r))


def box(centre: tuple[float, float, float], extent: tuple[float, float, float], oid: int = 0) -> ObjectEstimate:
    """An axis-aligned object estimate."""
    pose = np.eye(4)
    pose[:3, 3] = centre
    return ObjectEstimate(
        id=oid, colour="red", surfaces=(), probabilities={1: 1.0}, pose=pose, extent=np.asarray(extent), pixels=np.zeros((0, 2), dtype=np.int64)
    )


def test_arc_is_15_mm_below_the_top_and_concentric_with_the_bowl() -> None:
    cloud = np.vstack([floor(), patch((0.43, 0.47), (-0.02, 0.02), z=0.06)])
    candidates = sweep_candidates(cloud, container=BIN)
    assert PARAMS.depth_below_top == 0.015  # the paper's value
    assert len(candidates) >= 10
    assert {c.direction for c in candidates} == {1, -1}
    centre = BIN.sphere_center
    for c in candidates:
        # the plate's far corners along the whole edge path keep at least the clearance to the sphere
        for dx in (-PARAMS.plate_width / 2, PARAMS.plate_width / 2):
            corners = c.edge_path + np.array([dx, 0.0, 0.0])
            distance = BIN.radius - np.linalg.norm(corners - centre, axis=1)
            assert distance.min() >= PARAMS.min_clearance - 1e-9
        # concentric: a constant radius about the cross-section's centre
        assert np.allclose(np.linalg.norm(c.edge_path - c.arc_center, axis=1), c.arc_radius)
        assert np.allclose(c.edge_path[:, 0], c.x_c)
        # from the rim's height on one side to the rim's height on the other
        assert c.start[2] == pytest.approx(BIN.rim_z)
        assert c.end[2] == pytest.approx(BIN.rim_z)
        assert np.sign(c.end[1] - c.start[1]) == c.direction
    middle = next(c for c in candidates if c.x_c == pytest.approx(0.45))
    # the top is 55 mm above the bowl's bottom at its centre; the arc 15 mm below that
    assert middle.edge_path[:, 2].min() == pytest.approx(0.06 - 0.015, abs=5e-4)


def test_arc_is_raised_where_15_mm_below_the_top_would_scrape_the_bin() -> None:
    candidates = sweep_candidates(floor(), container=BIN)  # the top is 3 mm above the bowl: 15 mm below would be inside the wall
    assert candidates
    for c in candidates:
        assert c.clearance == pytest.approx(PARAMS.min_clearance)
    assert not choose_sweep((floor(), ()), 2, container=BIN).best  # and so nothing lies above the arc


def test_plate_edge_down_normal_along_the_motion() -> None:
    for c in sweep_candidates_at(0.07, container=BIN):
        rot = c.poses[:, :3, :3]
        assert np.allclose(rot @ rot.transpose(0, 2, 1), np.eye(3))
        assert np.allclose(np.linalg.det(rot), 1.0)
        motion = np.gradient(c.edge_path, axis=0)
        normal, side, out = rot[:, :, 0], rot[:, :, 1], rot[:, :, 2]
        assert np.all(np.sum(normal * motion, axis=1) > 0)  # +x along the motion
        assert np.allclose(np.abs(side[:, 0]), 1.0)  # the 100 mm edge along world x
        mid = len(c.poses) // 2
        assert np.allclose(normal[mid], (0, c.direction, 0))  # sideways at the bottom
        assert np.allclose(out[mid], (0, 0, -1))  # edge down
        # the edge is half the plate's length from the frame along +z
        assert np.allclose(c.poses[:, :3, 3] + PARAMS.plate_length / 2 * out, c.edge_path)


def test_swept_region_is_the_strip_above_the_arc() -> None:
    c = next(c for c in sweep_candidates_at(0.07, container=BIN) if c.x_c == pytest.approx(0.45))
    low = c.edge_path[:, 2].min()
    points = np.array(
        [
            [0.45, 0.0, low + 0.01],  # above the arc: swept
            [0.45 + 0.049, 0.0, low + 0.01],  # inside the plate's half-width
            [0.45 + 0.051, 0.0, low + 0.01],  # beside the plate
            [0.45, 0.0, low - 0.005],  # below the arc
            [0.45, c.region.y_max + 0.005, 0.09],  # beyond the arc's end
        ]
    )
    assert c.region.contains(points).tolist() == [True, True, False, False, False]


def test_criterion_2_picks_the_tall_pile() -> None:
    pile = patch((0.4005, 0.4995), (0.0, 0.06), z=0.08)  # 100 mm wide in x, centred on x = 0.45
    choice = choose_sweep((np.vstack([floor(), pile]), ()), 2, container=BIN)
    assert choice.best is not None, choice.reason
    assert choice.best.x_c == pytest.approx(0.45)
    assert choice.best.direction == -1  # the pile is on the +y half: push towards the emptier side
    assert choice.h_top == pytest.approx(0.08 - BIN.bottom_z, abs=5e-4)
    # the pile's 10 x 6 cm, at most 15 mm above the arc (the layer below the arc counts nothing)
    assert 0.10 * 0.06 * 0.008 < choice.cloud_volume[choice.chosen] < 0.10 * 0.06 * 0.015
    assert "criterion 2" in choice.reason


def test_criterion_1_picks_the_object_hovering_over_empty_space() -> None:
    # x = 0.45: a wide slab of objects standing on the bottom, top 70 mm: much cloud, nothing hidden below
    slab = patch((0.4005, 0.4995), (-0.10, 0.10), z=0.07)
    standing = [box((0.45, y, 0.035), (0.09, 0.045, 0.07), oid) for oid, y in enumerate((-0.075, -0.025, 0.025, 0.075))]
    # x = 0.55: one small object hovering at 85-95 mm over empty bowl: a large occluded volume beneath
    hover_top = patch((0.53, 0.57), (-0.02, 0.02), z=0.095)
    hovering = box((0.55, 0.0, 0.09), (0.04, 0.04, 0.01), 9)
    scene = (np.vstack([floor(), slab, hover_top]), (*standing, hovering))

    by_cloud = choose_sweep(scene, 2, container=BIN)
    assert by_cloud.best is not None
    assert by_cloud.best.x_c == pytest.approx(0.45)

    by_occlusion = choose_sweep(scene, 1, container=BIN)
    assert by_occlusion.best is not None, by_occlusion.reason
    assert by_occlusion.best.region.x_min < 0.55 < by_occlusion.best.region.x_max
    under = BIN.inner_surface_z(np.array([[0.55, 0.0]]))[0]
    assert by_occlusion.occluded_volume[by_occlusion.chosen] == pytest.approx(0.04 * 0.04 * (0.085 - under), rel=0.15)
    at_slab = [i for i, c in enumerate(by_occlusion.candidates) if c.x_c == pytest.approx(0.45)]
    assert np.allclose(by_occlusion.occluded_volume[at_slab], 0.0)
    # both scores are reported whichever criterion decides
    assert np.array_equal(by_cloud.occluded_volume, by_occlusion.occluded_volume)
    assert np.array_equal(by_cloud.cloud_volume, by_occlusion.cloud_volume)


def test_scene_estimate_and_tuple_agree() -> None:
    cloud = np.vstack([floor(), patch((0.4005, 0.4995), (0.0, 0.06), z=0.08)])
    objects = (box((0.45, 0.03, 0.07), (0.1, 0.06, 0.02)),)
    a = choose_sweep(SceneEstimate(objects=objects, cloud=cloud, stamp=0.0), 1, container=BIN)
    b = choose_sweep((cloud, objects), 1, container=BIN)
    assert a.chosen == b.chosen
    assert np.array_equal(a.occluded_volume, b.occluded_volume)


def test_empty_cloud_is_a_clear_empty_result() -> None:
    empty = np.zeros((0, 3))
    assert sweep_candidates(empty, container=BIN) == []
    assert np.isnan(top_height(height_map(empty, container=BIN)))
    for criterion in (1, 2):
        choice = choose_sweep((empty, ()), criterion, container=BIN)
        assert choice.chosen is None
        assert choice.best is None
        assert choice.candidates == ()
        assert "empty cloud" in choice.reason


def test_nothing_swept_says_so() -> None:
    choice = choose_sweep((floor(), ()), 2, container=BIN)
    assert choice.chosen is None
    assert choice.candidates
    assert "no candidate sweeps anything" in choice.reason
    no_objects = choose_sweep((np.vstack([floor(), patch((0.43, 0.47), (-0.02, 0.02), z=0.06)]), ()), 1, container=BIN)
    assert no_objects.chosen is None
    assert "no estimated objects" in no_objects.reason


def test_bad_input_raises() -> None:
    with pytest.raises(ValueError, match="criterion"):
        choose_sweep((floor(), ()), 3, container=BIN)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        choose_sweep((np.zeros((4, 2)), ()), 2, container=BIN)
    with pytest.raises(ValueError, match="sweep parameters"):
        SweepParams(cell=0.0)
