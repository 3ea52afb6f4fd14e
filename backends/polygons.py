"""Convex polygons in the plane: placing a footprint, the convex hull, and the gap between two polygons.

Pure numpy functions, shared by the simulator's scene generation and by skills (a footprint on the
table, an object's outline). A polygon is an (K, 2) float64 array of its vertices, counter-clockwise,
in metres (any planar frame; the callers use the world's x-y plane, the table plane).
"""

from __future__ import annotations

import math
from typing import TypeAlias

import numpy as np
from numpy.typing import NDArray

__all__ = ["convex_hull", "footprint", "polygon_gap", "separated"]

FloatArray: TypeAlias = NDArray[np.float64]


def footprint(outline: FloatArray, xy: tuple[float, float], yaw: float) -> FloatArray:
    """A convex footprint (K, 2), counter-clockwise, of an object outline (K, 2) in its own frame placed at ``xy`` (m), turned by ``yaw`` (rad)."""
    c, s = math.cos(yaw), math.sin(yaw)
    rotation = np.array([[c, -s], [s, c]])
    placed: FloatArray = np.asarray(outline, dtype=np.float64) @ rotation.T + np.asarray(xy, dtype=np.float64)
    return placed


def _cross2(a: FloatArray, b: FloatArray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def convex_hull(points: FloatArray) -> FloatArray:
    """The convex hull (K, 2), counter-clockwise, of 2-D points (N, 2) (Andrew's monotone chain; points rounded to 1 nm first).

    Fewer than three distinct points are returned as they are (sorted, deduplicated).
    """
    pts: FloatArray = np.unique(np.round(np.asarray(points, dtype=np.float64), 9), axis=0).astype(np.float64)
    if len(pts) < 3:
        return pts

    def half(seq: FloatArray) -> list[FloatArray]:
        hull: list[FloatArray] = []
        for q in seq:
            while len(hull) >= 2 and _cross2(hull[-1] - hull[-2], q - hull[-2]) <= 0.0:
                hull.pop()
            hull.append(q)
        return hull

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _segments_points_distance(poly: FloatArray, points: FloatArray) -> float:
    """Least distance (m) from any of ``points`` (P, 2) to any edge of the closed polygon ``poly`` (K, 2)."""
    a = poly
    ab = np.roll(poly, -1, axis=0) - a  # (K, 2) edges
    ap = points[None, :, :] - a[:, None, :]  # (K, P, 2)
    t = np.clip(np.einsum("kpi,ki->kp", ap, ab) / np.maximum(np.einsum("ki,ki->k", ab, ab), 1e-18)[:, None], 0.0, 1.0)
    closest = a[:, None, :] + t[..., None] * ab[:, None, :]
    return float(np.sqrt(np.min(np.sum((closest - points[None, :, :]) ** 2, axis=-1))))


def separated(a: FloatArray, b: FloatArray) -> bool:
    """Whether two convex counter-clockwise polygons (K, 2), (L, 2) are strictly apart (separating axis theorem)."""
    for poly, other in ((a, b), (b, a)):
        edges = np.roll(poly, -1, axis=0) - poly
        outward = np.stack([edges[:, 1], -edges[:, 0]], axis=1)  # (K, 2)
        # For each edge: the least signed distance of `other`'s vertices along its outward normal.
        least = np.min(np.einsum("kpi,ki->kp", other[None, :, :] - poly[:, None, :], outward), axis=1)
        if bool(np.any(least > 0.0)):
            return True
    return False


def polygon_gap(a: FloatArray, b: FloatArray) -> float:
    """Distance (m) between two convex polygons (K, 2), (L, 2) (counter-clockwise); 0 when they touch or overlap."""
    if not separated(a, b):
        return 0.0
    return min(_segments_points_distance(a, b), _segments_points_distance(b, a))
