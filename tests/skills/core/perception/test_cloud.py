"""The point-cloud primitives: the pass-through box, the seeded RANSAC plane, Euclidean clusters, x-y hulls."""

from __future__ import annotations

import numpy as np
import pytest
from clutterbt.skills.core.perception.cloud import Plane, convex_hull_xy, crop_box, euclidean_clusters, fit_plane


def _table_with_blobs(seed: int = 0) -> np.ndarray:
    """A 1 m x 1 m table at z = 0.02 (2 mm noise) with 3 blobs on it: 20 000 + 3 x 300 points."""
    rng = np.random.default_rng(seed)
    table = np.column_stack([rng.uniform(0, 1, 20000), rng.uniform(0, 1, 20000), 0.02 + rng.normal(0, 0.002, 20000)])
    blobs = [
        np.column_stack([c[0] + rng.uniform(-0.02, 0.02, 300), c[1] + rng.uniform(-0.02, 0.02, 300), rng.uniform(0.03, 0.1, 300)])
        for c in ((0.2, 0.2), (0.5, 0.8), (0.8, 0.3))
    ]
    return np.vstack([table, *blobs])


def test_crop_box_keeps_the_closed_box() -> None:
    points = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [1.0001, 0.5, 0.5], [0.5, 0.5, -0.1]])
    assert crop_box(points, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)).tolist() == [True, True, False, False]


def test_ransac_finds_the_table_plane_among_objects() -> None:
    plane, inliers = fit_plane(_table_with_blobs(), distance_m=0.006, seed=3)
    assert plane.tilt_deg() < 0.5
    assert plane.height_at((0.5, 0.5)) == pytest.approx(0.02, abs=5e-4)
    assert plane.normal[2] > 0, "oriented up"
    assert int(inliers[:20000].sum()) > 19500
    assert int(inliers[20000:].sum()) == 0


def test_ransac_is_reproducible_for_a_seed() -> None:
    cloud = _table_with_blobs()
    a, mask_a = fit_plane(cloud, distance_m=0.006, seed=5)
    b, mask_b = fit_plane(cloud, distance_m=0.006, seed=5)
    assert np.array_equal(a.normal, b.normal)
    assert a.offset == b.offset
    assert np.array_equal(mask_a, mask_b)


def test_ransac_refuses_too_few_points_and_a_bad_distance() -> None:
    with pytest.raises(ValueError, match="at least 3 points"):
        fit_plane(np.zeros((2, 3)), distance_m=0.01)
    with pytest.raises(ValueError, match="distance_m"):
        fit_plane(np.zeros((5, 3)), distance_m=0.0)


def test_plane_signed_distance_and_height() -> None:
    plane = Plane(np.array([0.0, 0.0, 1.0]), -0.5)
    assert plane.signed_distance(np.array([[0.0, 0.0, 0.7], [1.0, 2.0, 0.4]])) == pytest.approx([0.2, -0.1])
    assert plane.height_at((3.0, 4.0)) == pytest.approx(0.5)


def test_euclidean_clusters_are_the_connected_components_at_the_tolerance() -> None:
    line = np.column_stack([np.arange(10) * 0.009, np.zeros(10), np.zeros(10)])  # 9 mm steps: one chain
    far = line + np.array([1.0, 0.0, 0.0])
    speck = np.array([[5.0, 5.0, 5.0]])
    clusters = euclidean_clusters(np.vstack([line, far, speck]), tolerance_m=0.01, min_points=2)
    assert [c.tolist() for c in clusters] == [list(range(10)), list(range(10, 20))], "largest first, equal sizes by index; the speck is too small"
    assert len(euclidean_clusters(line, tolerance_m=0.008)) == 10, "8 mm breaks every 9 mm step"


def test_z_scale_zero_clusters_in_the_plane_below_the_points() -> None:
    stack = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.05], [0.005, 0.0, 0.1]])  # one above the other, 5 cm apart in z
    assert len(euclidean_clusters(stack, tolerance_m=0.01)) == 3
    assert len(euclidean_clusters(stack, tolerance_m=0.01, z_scale=0.0)) == 1
    with pytest.raises(ValueError, match="tolerance_m"):
        euclidean_clusters(stack, tolerance_m=0.0)
    assert euclidean_clusters(np.zeros((0, 3)), tolerance_m=0.01) == ()


def test_convex_hull_xy_is_counter_clockwise_and_degenerate_inputs_fall_back() -> None:
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(-1, 1, (200, 2)), rng.uniform(0, 1, 200)])
    hull = convex_hull_xy(points)
    edges = np.roll(hull, -1, axis=0) - hull
    following = np.roll(edges, -1, axis=0)
    assert np.all(edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0] > 0), "left turns only"
    assert convex_hull_xy(np.array([[0.0, 0.0, 1.0], [1.0, 1.0, 0.0], [2.0, 2.0, 0.5]])).shape == (2, 2), "collinear: the end points"
