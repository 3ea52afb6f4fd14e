"""Generic shape fitting by minimum bounding shape (paper A, Sec. III-B-1): synthetic rasterised polygons."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from clutterbt.skills.find_in_bin.perception.shapes import (
    detected_area_mm2,
    fit_cylinder,
    fit_planar_shapes,
    fit_surface,
    plane_frame,
    visible_extent_mm,
)
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface

CELL = 0.25  # mm, the synthetic sampling grid


def rasterise(polygon: np.ndarray, cell: float = CELL) -> np.ndarray:
    """The centres of the grid cells (mm) inside a polygon (mm)."""
    lo, hi = polygon.min(axis=0) - 1.0, polygon.max(axis=0) + 1.0
    xs, ys = np.meshgrid(np.arange(lo[0], hi[0], cell), np.arange(lo[1], hi[1], cell))
    points = np.column_stack([xs.ravel(), ys.ravel()])
    contour = polygon.astype(np.float32).reshape(-1, 1, 2)
    inside = np.array([cv2.pointPolygonTest(contour, (float(x), float(y)), False) >= 0 for x, y in points])
    return points[inside]


def rotate(points: np.ndarray, theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return points @ np.array([[c, -s], [s, c]]).T


RECTANGLE = np.array([[0.0, 0.0], [60.0, 0.0], [60.0, 30.0], [0.0, 30.0]])
RIGHT_TRIANGLE = np.array([[0.0, 0.0], [60.0, 0.0], [0.0, 30.0]])  # surface 8: (67.08, 26.83)
_T = np.linspace(0.0, 2.0 * math.pi, 360, endpoint=False)
DISC = np.column_stack([15.0 * np.cos(_T), 15.0 * np.sin(_T)])

CASES = [
    ("rectangle", RECTANGLE, (60.0, 30.0)),
    ("triangle", RIGHT_TRIANGLE, (math.hypot(60.0, 30.0), 60.0 * 30.0 / math.hypot(60.0, 30.0))),
    ("circle", DISC, (30.0, 30.0)),
]


@pytest.mark.parametrize(("shape", "polygon", "size"), CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("seed", range(3))
def test_fit_recovers_the_shape_at_random_rotations(shape: str, polygon: np.ndarray, size: tuple[float, float], seed: int) -> None:
    rng = np.random.default_rng(seed)
    points = rasterise(rotate(polygon, rng.uniform(0.0, 2.0 * math.pi)) + rng.uniform(-100.0, 100.0, 2))
    fits = {f.shape: f for f in fit_planar_shapes(points, cell_mm=0.5)}
    assert shape in fits
    fit = fits[shape]
    assert fit.area_ratio >= 0.9
    assert fit.size_mm == pytest.approx(size, abs=1.0)
    assert fit.outline.shape[1] == 3


def test_a_rectangle_is_not_accepted_as_a_triangle_or_circle() -> None:
    fits = fit_planar_shapes(rasterise(RECTANGLE), cell_mm=0.5)
    assert [f.shape for f in fits] == ["rectangle"]


def test_a_right_triangle_is_only_a_triangle() -> None:
    fits = fit_planar_shapes(rasterise(RIGHT_TRIANGLE), cell_mm=0.5)
    assert [f.shape for f in fits] == ["triangle"]


def test_a_disc_is_also_accepted_as_its_bounding_square() -> None:
    # pi/4 = 0.785 >= 0.7: the paper's threshold accepts a circle's bounding square too.
    fits = {f.shape: f for f in fit_planar_shapes(rasterise(DISC), cell_mm=0.5)}
    assert set(fits) == {"rectangle", "circle"}
    assert fits["rectangle"].area_ratio == pytest.approx(math.pi / 4.0, abs=0.03)


def test_threshold_is_a_parameter() -> None:
    fits = fit_planar_shapes(rasterise(RECTANGLE), min_area_ratio=0.45, cell_mm=0.5)
    assert {f.shape for f in fits} == {"rectangle", "triangle", "circle"}  # 0.5 and 0.51


def test_detected_area_is_the_mask_area_not_the_hull() -> None:
    l_shape = np.array([[0.0, 0.0], [40.0, 0.0], [40.0, 10.0], [10.0, 10.0], [10.0, 40.0], [0.0, 40.0]])
    area = detected_area_mm2(rasterise(l_shape), cell_mm=0.5, gap_mm=2.0)
    assert area == pytest.approx(700.0, rel=0.05)  # its hull is 1150 mm^2
    fits = fit_planar_shapes(rasterise(l_shape), cell_mm=0.5, gap_mm=2.0)
    assert fits == ()  # 700 / 1600 < 0.7


def test_sparse_sampling_gaps_are_closed() -> None:
    points = rasterise(RECTANGLE, cell=2.0)
    hull_area = cv2.contourArea(cv2.convexHull(points.astype(np.float32)))
    assert detected_area_mm2(points, cell_mm=1.0, gap_mm=5.0) == pytest.approx(hull_area, rel=0.03)
    assert detected_area_mm2(points, cell_mm=1.0, gap_mm=0.0) < 0.5 * hull_area  # unclosed: isolated cells


def test_too_few_points_give_nothing() -> None:
    assert fit_planar_shapes(np.zeros((2, 2))) == ()
    assert detected_area_mm2(np.zeros((0, 2))) == 0.0


def test_visible_extent() -> None:
    assert visible_extent_mm(rasterise(rotate(RECTANGLE, 0.3))) == pytest.approx((60.0, 30.0), abs=0.5)


def test_inputs_are_not_mutated() -> None:
    points = rasterise(RECTANGLE)
    before = points.copy()
    fit_planar_shapes(points)
    np.testing.assert_array_equal(points, before)


def cylinder_points(diameter_mm: float, length_mm: float, arc_deg: float, axis: np.ndarray, base: np.ndarray) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    e1 = np.cross(axis, [0.0, 0.0, 1.0] if abs(axis[2]) < 0.9 else [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    r = 0.5 * diameter_mm * 1e-3
    theta, z = np.meshgrid(np.radians(np.arange(-arc_deg / 2, arc_deg / 2, 1.0)), np.arange(0.0, length_mm + 1e-9, 0.5) * 1e-3)
    t, zz = theta.ravel(), z.ravel()
    return base + r * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2) + zz[:, None] * axis


def test_cylinder_fit_gives_diameter_and_visible_length() -> None:
    axis, base = np.array([0.3, -0.2, 0.9]), np.array([0.1, 0.2, 0.3])
    points = cylinder_points(30.0, 60.0, 150.0, axis, base)
    (fit,) = fit_cylinder(points, base, axis, 0.015)
    assert fit.shape == "cylinder"
    assert fit.size_mm == pytest.approx((30.0, 60.0), abs=0.6)
    assert fit.area_ratio >= 0.9


def test_fit_surface_dispatches_on_kind() -> None:
    frame = plane_frame(np.array([0.2, 0.0, 0.1]), np.array([0.0, 0.6, 0.8]))
    origin, u, v = frame
    xy = rasterise(RECTANGLE) - [30.0, 15.0]
    points = origin + (xy[:, :1] * u + xy[:, 1:] * v) * 1e-3
    plane = DetectedSurface(0, "red", "plane", points, np.zeros((len(points), 2), np.int64), points.mean(axis=0), np.array([0.0, 0.6, 0.8]))
    (fit,) = fit_surface(plane, cell_mm=0.5)
    assert fit.shape == "rectangle"
    assert fit.size_mm == pytest.approx((60.0, 30.0), abs=0.5)
    np.testing.assert_allclose(fit.outline.mean(axis=0), origin, atol=1e-3)

    axis = np.array([1.0, 0.0, 0.0])
    cyl = cylinder_points(30.0, 30.0, 120.0, axis, np.zeros(3))
    centroid = cyl.mean(axis=0)
    radial = centroid - (centroid @ axis) * axis
    normal = radial / np.linalg.norm(radial)
    centroid_on_surface = (centroid @ axis) * axis + 0.015 * normal
    surface = DetectedSurface(1, "red", "cylinder", cyl, np.zeros((len(cyl), 2), np.int64), centroid_on_surface, normal, axis=axis, radius=0.015)
    (cfit,) = fit_surface(surface)
    assert cfit.size_mm == pytest.approx((30.0, 30.0), abs=0.6)
