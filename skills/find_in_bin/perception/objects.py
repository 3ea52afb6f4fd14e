"""Paper A's clustering of identified surfaces into objects, and each object's pose and extent (Sec. III-C).

The paper joins neighbouring surfaces into one object "if they are close enough (< 10 mm) to each
other and their relative angle is small enough (< 90 deg)". Two surfaces are joined here when
(:func:`surfaces_join`):

1. they have the same colour;
2. the minimum 3-D distance between their point sets is < ``max_gap_mm`` (10 mm; a
   :class:`scipy.spatial.cKDTree` query);
3. the angle between their outward normals at the closest pair of points (a cylinder's normal at
   that point: radial, away from its axis) is <= ``max_angle_deg + angle_tol_deg`` (90 + 10 deg);
4. they form a *convex* corner: neither surface's points lie in front of the other's tangent plane
   (at the nearest point) by more than ``convex_tol_mm`` (5 mm; tested on the 90th percentile of
   the signed distances, so a few noisy points do not decide).

**The angle rule.** Adjacent faces of a box have normals exactly 90 deg apart, so the literal
"< 90 deg between normals" would split every block into faces by a coin toss of the estimation
noise; the paper's blocks are clustered into objects (Fig. 10), so its "relative angle" must accept
a convex box corner. Read as the angle between normals, what "< 90" rejects is pairs whose normals
point *against* each other: faces facing each other (two blocks side by side, their inner faces
seen into the gap, normals 180 deg apart) or back to back. We keep the paper's 90 deg as the nominal
bound and add a tolerance for estimation noise (``angle_tol_deg``), and add the convexity test,
which is what actually tells "two faces of one convex block" (each face lies behind the other's
plane) from "two touching blocks" (a concave corner: a block's side face standing on another's top,
a small block stacked on a large one, a tall block next to a short one — one surface lies in front
of the other's plane). Faces of one convex block always pass both tests; facing faces of two
blocks fail the angle test; faces meeting in a concave corner fail the convexity test.

**What the rule cannot do.** Two touching blocks of the same colour whose visible faces are
co-planar (tops of equal-height blocks side by side, gap < 10 mm) form a flat, convex pair and are
joined, as with the paper's rule; only the later identification (sizes) can notice. Faces of a
convex object whose normals differ by more than 100 deg (a triangular prism's two slanted faces,
120 deg apart) are not joined by default; raise ``max_angle_deg`` for such a database.

Joining is transitive: union-find over all joined pairs, so chains of surfaces become one object.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
from clutterbt.skills.core.perception.vec import cross3, plane_basis, unit3
from clutterbt.skills.find_in_bin.perception.occlusion import cylinder_axis_point
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface, FloatArray, SurfaceIdentity
from numpy.typing import NDArray
from scipy.spatial import cKDTree

DEFAULT_MAX_GAP_MM = 10.0
DEFAULT_MAX_ANGLE_DEG = 90.0
DEFAULT_ANGLE_TOL_DEG = 10.0
DEFAULT_CONVEX_TOL_MM = 5.0
_CONVEX_PERCENTILE = 90.0


def cluster_surfaces(
    identities: Sequence[SurfaceIdentity],
    max_gap_mm: float = DEFAULT_MAX_GAP_MM,
    max_angle_deg: float = DEFAULT_MAX_ANGLE_DEG,
    *,
    angle_tol_deg: float = DEFAULT_ANGLE_TOL_DEG,
    convex_tol_mm: float = DEFAULT_CONVEX_TOL_MM,
) -> list[list[SurfaceIdentity]]:
    """Group identified surfaces into objects (Sec. III-C; the rule is the module's).

    Args:
        identities: the frame's identified surfaces (points in the world, m).
        max_gap_mm: surfaces closer than this (minimum point-to-point distance, mm) may join.
        max_angle_deg: nominal bound on the angle between their normals at the closest points, deg.
        angle_tol_deg: tolerance added to ``max_angle_deg`` for normal-estimation noise, deg.
        convex_tol_mm: how far one surface may lie in front of the other's tangent plane, mm.

    Returns:
        The objects, each a list of its surfaces in input order; objects ordered by their first
        surface's input position. Every input surface is in exactly one object.
    """
    n = len(identities)
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    # Each surface's points and bounding box once, not once per pair (its KD-tree once, when needed).
    prepared = [_Prepared.of(identity.surface) for identity in identities]
    # Exact pruning before the KD-tree test: two surfaces whose axis-aligned bounding boxes are
    # max_gap_mm or more apart cannot have a point pair closer than that (surfaces_join says no).
    # The boxes' separations of all pairs at once (n x n), then the candidate pairs in (i, j) order.
    gap = max_gap_mm / 1000.0
    if n < 2:
        return [[identity] for identity in identities]
    lo, hi = np.stack([a.lo for a in prepared]), np.stack([a.hi for a in prepared])
    separation = np.maximum(np.maximum(lo[:, None, :] - hi[None, :, :], lo[None, :, :] - hi[:, None, :]), 0.0)
    near = np.sqrt((separation * separation).sum(axis=2)) < gap
    colours = [a.surface.colour for a in prepared]
    names = sorted(set(colours))
    code = np.array([names.index(c) for c in colours])
    near &= code[:, None] == code[None, :]
    filled = np.array([len(a.points) > 0 for a in prepared])
    near &= filled[:, None] & filled[None, :]
    rows, cols = np.nonzero(np.triu(near, k=1))
    for i, j in zip(rows.tolist(), cols.tolist(), strict=True):
        if find(i) == find(j):
            continue
        if _join(prepared[i], prepared[j], max_gap_mm, max_angle_deg, angle_tol_deg, convex_tol_mm):
            parent[max(find(i), find(j))] = min(find(i), find(j))
    groups: dict[int, list[SurfaceIdentity]] = {}
    for i, identity in enumerate(identities):
        groups.setdefault(find(i), []).append(identity)
    return [groups[root] for root in sorted(groups)]


def surfaces_join(
    a: DetectedSurface,
    b: DetectedSurface,
    max_gap_mm: float = DEFAULT_MAX_GAP_MM,
    max_angle_deg: float = DEFAULT_MAX_ANGLE_DEG,
    *,
    angle_tol_deg: float = DEFAULT_ANGLE_TOL_DEG,
    convex_tol_mm: float = DEFAULT_CONVEX_TOL_MM,
    trees: tuple[cKDTree | None, cKDTree | None] | None = None,
) -> bool:
    """Whether two surfaces belong to one object: same colour, close, angle within bound, convex corner (see the module).

    Arguments as for :func:`cluster_surfaces`; ``trees`` optionally passes KD-trees of ``a``'s and
    ``b``'s points already built (as :func:`cluster_surfaces` does, to build each once).
    """
    if a.colour != b.colour:
        return False
    prepared_a, prepared_b = _Prepared.of(a, trees[0] if trees else None), _Prepared.of(b, trees[1] if trees else None)
    return _join(prepared_a, prepared_b, max_gap_mm, max_angle_deg, angle_tol_deg, convex_tol_mm)


class _Prepared:
    """A surface with what the join test needs of it: finite points (N, 3), their KD-tree and box, and (lazily) its axis point."""

    def __init__(self, surface: DetectedSurface, points: FloatArray, tree: cKDTree | None) -> None:
        self.surface = surface
        self.points = points
        self._tree = tree
        self.lo: FloatArray = points.min(axis=0) if len(points) else np.zeros(3)
        self.hi: FloatArray = points.max(axis=0) if len(points) else np.zeros(3)
        self._axis_point: FloatArray | None = None

    @classmethod
    def of(cls, surface: DetectedSurface, tree: cKDTree | None = None) -> _Prepared:
        return cls(surface, _points(surface), tree)

    @property
    def tree(self) -> cKDTree:
        """The points' KD-tree, built on first use (most surfaces never pass the box test); needs points."""
        if self._tree is None:
            self._tree = cKDTree(self.points)
        return self._tree

    def normal_at(self, points: FloatArray) -> FloatArray:
        """:func:`_normal_at` with the cylinder's axis point computed once."""
        if self._axis_point is None and self.surface.kind == "cylinder" and self.surface.axis is not None and self.surface.radius is not None:
            self._axis_point = cylinder_axis_point(self.surface)
        return _normal_at(self.surface, points, self._axis_point)


def _join(a: _Prepared, b: _Prepared, max_gap_mm: float, max_angle_deg: float, angle_tol_deg: float, convex_tol_mm: float) -> bool:
    """:func:`surfaces_join` on prepared surfaces (colours already compared)."""
    pa, pb = a.points, b.points
    if len(pa) == 0 or len(pb) == 0:
        return False
    gap = max_gap_mm / 1000.0
    # Only a's points within gap of b's bounding box can be within gap of b's points: the bounded
    # query (the closest pair) on those alone gives the same pair, in a fraction of the time.
    near = np.flatnonzero(np.all((pa > b.lo - gap) & (pa < b.hi + gap), axis=1))
    if len(near) == 0:
        return False
    distances, nearest = b.tree.query(pa[near], k=1, distance_upper_bound=gap)
    i = int(np.argmin(distances))
    if not np.isfinite(distances[i]) or distances[i] >= gap:
        return False
    closest_a, closest_b = pa[near[i]], pb[int(nearest[i])]
    cos_angle = float(np.clip(a.normal_at(closest_a[None])[0] @ b.normal_at(closest_b[None])[0], -1.0, 1.0))
    if np.degrees(np.arccos(cos_angle)) > max_angle_deg + angle_tol_deg:
        return False
    tol = convex_tol_mm / 1000.0
    return _convex_from(a, pb, tol) and _convex_from(b, pa, tol)


def _convex_from(own: _Prepared, other_points: FloatArray, tol: float) -> bool:
    """Whether ``other_points`` (M, 3) lie at most ``tol`` m in front of ``own`` (:func:`_signed_front` <= tol).

    For a plane the nearest-neighbour query is skipped when bounds decide: the anchor's height
    along the normal lies between the own points' least and greatest, so the 90th percentile of
    the signed distances lies between that of the other points' heights minus the greatest and
    minus the least; only when ``tol`` falls between the two (within a 1 nm guard against
    rounding) are the neighbours needed.
    """
    surface = own.surface
    if surface.kind != "cylinder" or surface.axis is None or surface.radius is None:
        normal = unit3(np.asarray(surface.normal, dtype=np.float64))
        heights = own.points @ normal
        level = float(np.percentile(other_points @ normal, _CONVEX_PERCENTILE))
        if level - float(heights.min()) <= tol - 1e-9:
            return True
        if level - float(heights.max()) > tol + 1e-9:
            return False
    _, nearest = own.tree.query(other_points, k=1)
    return _signed_front(own, other_points, nearest) <= tol


def object_pose_extent(surfaces: Sequence[SurfaceIdentity | DetectedSurface]) -> tuple[FloatArray, FloatArray]:
    """An object's pose and size from its surfaces' points.

    The pose (4, 4), in the world: origin at the centroid of all the object's points; z along the
    outward normal (at its centroid) of the largest surface (largest by the area of its points'
    convex hull in its plane, or unrolled for a cylinder); x along that surface's principal in-plane
    direction — the longer side of the minimum-area rectangle around its points projected on the
    plane orthogonal to z (exact for a rectangular face, and well defined for a square one, where a
    PCA direction is not), signed so its largest world component is positive; y = z x x.

    The extent (3,), m: max - min of all the object's points along the pose's x, y, z (the origin is
    the centroid, not necessarily the middle of the extent).

    Raises:
        ValueError: no surfaces, or no points.
    """
    detected = [s.surface if isinstance(s, SurfaceIdentity) else s for s in surfaces]
    if not detected:
        raise ValueError("an object needs at least one surface")
    points = np.concatenate([_points(s) for s in detected], axis=0)
    if len(points) == 0:
        raise ValueError("the object's surfaces have no points")
    largest = detected[0] if len(detected) == 1 else max(detected, key=_area)  # one surface: no areas needed
    z = unit3(_normal_at(largest, np.asarray(largest.centroid, dtype=np.float64)[None])[0])
    e1, e2 = plane_basis(z)
    own = _points(largest)
    source = own if len(own) >= 3 else points
    coords = np.stack([source @ e1, source @ e2], axis=1)
    direction = _min_area_rectangle_direction(coords)
    x = unit3(direction[0] * e1 + direction[1] * e2)
    if x[int(np.argmax(np.abs(x)))] < 0:
        x = -x
    y = cross3(z, x)
    rotation = np.stack([x, y, z], axis=1)
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = points.mean(axis=0)
    local = points @ rotation
    extent: FloatArray = local.max(axis=0) - local.min(axis=0)
    return pose, extent


# --- helpers --------------------------------------------------------------------------------------


def _points(surface: DetectedSurface) -> FloatArray:
    """The surface's points (N, 3), world, m, finite only."""
    pts: FloatArray = np.asarray(surface.points, dtype=np.float64).reshape(-1, 3)
    if np.isfinite(pts).all():  # the usual case: no row filter, no copy
        return pts
    finite: FloatArray = pts[np.all(np.isfinite(pts), axis=1)]
    return finite


def _normal_at(surface: DetectedSurface, points: FloatArray, axis_point: FloatArray | None = None) -> FloatArray:
    """Unit outward normals (N, 3) of the surface at (near) ``points`` (N, 3): a plane's normal, a cylinder's radial direction.

    ``axis_point`` optionally passes the cylinder's :func:`cylinder_axis_point` already computed.
    """
    normal = unit3(np.asarray(surface.normal, dtype=np.float64))
    if surface.kind != "cylinder" or surface.axis is None or surface.radius is None:
        return np.repeat(normal[None], len(points), axis=0)
    axis = unit3(np.asarray(surface.axis, dtype=np.float64))
    rel = points - (cylinder_axis_point(surface) if axis_point is None else axis_point)
    radial = rel - (rel @ axis)[:, None] * axis
    norms = np.linalg.norm(radial, axis=1, keepdims=True)
    out: FloatArray = np.where(norms > 1e-9, radial / np.maximum(norms, 1e-12), normal)
    return out


def _signed_front(own: _Prepared, other_points: FloatArray, nearest: NDArray[np.intp]) -> float:
    """How far ``other_points`` (M, 3) lie in front of ``own``'s tangent planes at their nearest own points (indices (M,)), m.

    The 90th percentile of the signed distances (positive: on the outward side); <= 0 for the other
    faces of a convex object.
    """
    if len(other_points) == 0:
        return 0.0
    anchors = own.points[np.asarray(nearest, dtype=np.int64)]
    normals = own.normal_at(anchors)
    signed = np.einsum("ij,ij->i", other_points - anchors, normals)
    return float(np.percentile(signed, _CONVEX_PERCENTILE))


def _area(surface: DetectedSurface) -> float:
    """The area of the surface's points' convex hull in its plane (unrolled for a cylinder), m^2; point count as a fallback."""
    pts = _points(surface)
    if len(pts) < 3:
        return 0.0
    if surface.kind == "cylinder" and surface.axis is not None and surface.radius is not None:
        axis = unit3(np.asarray(surface.axis, dtype=np.float64))
        normal = np.asarray(surface.normal, dtype=np.float64)
        c1 = unit3(normal - (normal @ axis) * axis)
        c2 = cross3(axis, c1)
        rel = pts - cylinder_axis_point(surface)
        coords = np.stack([rel @ axis, float(surface.radius) * np.arctan2(rel @ c2, rel @ c1)], axis=1)
    else:
        e1, e2 = plane_basis(unit3(np.asarray(surface.normal, dtype=np.float64)))
        coords = np.stack([pts @ e1, pts @ e2], axis=1)
    return _hull_area(coords, len(pts))


def _hull_vertices(coords: FloatArray) -> NDArray[np.int64] | None:
    """Indices of the convex hull's vertices (in cyclic order) of ``coords`` (N, 2); None when degenerate (fewer than 3).

    ``cv2.convexHull`` on the coordinates shifted and scaled to [0, 1] for its float32 (about a
    tenth of scipy's ``ConvexHull``'s cost); the same vertices but for points within float32
    rounding (~1e-7 of the extent) of the hull's edges.
    """
    if len(coords) < 3 or not np.all(np.isfinite(coords)):
        return None
    low = coords.min(axis=0)
    scale = float(np.max(coords.max(axis=0) - low))
    if scale < 1e-12:
        return None
    hull = np.asarray(cv2.convexHull(((coords - low) / scale).astype(np.float32), returnPoints=False), dtype=np.int64).reshape(-1)
    return hull if len(hull) >= 3 else None


def _hull_area(coords: FloatArray, count: int) -> float:
    """Area of the convex hull of ``coords`` (N, 2), m^2 (``1e-12 * count`` when degenerate).

    The float64 shoelace over :func:`_hull_vertices`: scipy's ``ConvexHull(coords).volume`` to rounding.
    """
    hull = _hull_vertices(coords)
    if hull is None:
        return 1e-12 * count
    polygon = coords[hull]
    x, y = polygon[:, 0], polygon[:, 1]
    area = 0.5 * abs(float(np.sum(x * np.concatenate([y[1:], y[:1]]) - np.concatenate([x[1:], x[:1]]) * y)))
    return area if area > 0.0 else 1e-12 * count


def _min_area_rectangle_direction(coords: FloatArray) -> FloatArray:
    """Unit 2-D direction (2,) of the longer side of the minimum-area rectangle around ``coords`` (N, 2)."""
    hull_index = _hull_vertices(coords)
    if hull_index is not None:
        hull = coords[hull_index]
    else:
        centred = coords - coords.mean(axis=0)
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        first: FloatArray = vt[0]
        return first
    edges = np.concatenate([hull[1:], hull[:1]], axis=0) - hull  # np.roll(hull, -1, axis=0) - hull
    lengths = np.linalg.norm(edges, axis=1)
    edges, lengths = edges[lengths > 1e-12], lengths[lengths > 1e-12]
    best: tuple[float, FloatArray] | None = None
    if len(edges):
        us = edges / lengths[:, None]
        vs = np.stack([-us[:, 1], us[:, 0]], axis=1)
        su, sv = hull @ us.T, hull @ vs.T  # (hull points, edges): all rotations at once
        wus = (su.max(axis=0) - su.min(axis=0)).tolist()
        wvs = (sv.max(axis=0) - sv.min(axis=0)).tolist()
        for k, (wu, wv) in enumerate(zip(wus, wvs, strict=True)):
            area = wu * wv
            if best is None or area < best[0] - 1e-15:
                best = (area, us[k] if wu >= wv else vs[k])
    if best is None:
        return np.array([1.0, 0.0])
    return best[1]
