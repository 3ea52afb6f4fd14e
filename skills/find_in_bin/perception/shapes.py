"""Generic shape fitting by minimum bounding shape (paper A, Sec. III-B-1, Fig. 8).

An un-occluded planar surface is fitted with each generic planar shape's *minimum bounding* shape:

- ``rectangle``: the minimum-area bounding rectangle (:func:`cv2.minAreaRect`);
- ``triangle``: the minimum-area enclosing triangle (:func:`cv2.minEnclosingTriangle`);
- ``circle``: the minimum enclosing circle (:func:`cv2.minEnclosingCircle`).

A fit is accepted when the *area ratio* = detected area / fitted area is at least ``min_area_ratio``
(the paper's 0.7). Sizes come out in the object database's convention (``objectdb`` module
docstring): rectangle (long edge, short edge), triangle (longest side, altitude onto it), circle
(diameter, diameter), cylinder (diameter, length along the axis).

Units: the 2-D functions take points **in millimetres** in the surface's plane (or, for a cylinder,
in its unrolled surface). :func:`fit_surface` takes a :class:`DetectedSurface` (metres, world frame)
and does the projection itself. Fitted outlines (``ShapeFit.outline``) are in metres: lifted into
the world through an optional plane frame, else the in-plane coordinates with z = 0.

Detected area (:func:`region_area_mm2`): the area of the *rasterised inlier mask*
(:func:`detected_area_mm2`: the points binned into ``cell_mm`` cells, sampling gaps narrower than
``gap_mm`` closed morphologically, the traced contours' area, outer boundaries minus holes) —
unless the region is *nearly convex*, when it is the area of the points' convex hull. Why: a real
sensor loses pixels along a face's edges (mixed depths, dropouts at depth jumps, normals blurred by
the smoothing), so the inlier region of a whole 60 x 30 mm face has a ragged boundary 1-3 mm inside
the face, while its minimum bounding rectangle reaches the outermost surviving pixels; the raster
area then scores a *complete* rectangle at 0.72-0.80, under or barely over the paper's 0.7 (the
paper's "detected surface" is the face, not its noise). Nearly convex = raster area / hull area >=
``min_solidity`` (0.8; ragged faces score 0.85-0.95): the hull bridges the boundary's notches and
the ratio of a complete face is 0.9-1.0. A clearly concave region (an L-shaped visible part, solidity
0.6) keeps its raster area, so it is not credited with the area of its hull.

Pure functions (numpy, cv2); nothing mutates its inputs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from clutterbt.skills.core.perception.vec import cross3
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface, FloatArray, ShapeFit
from scipy.spatial import cKDTree

__all__ = [
    "MIN_AREA_RATIO",
    "MIN_SOLIDITY",
    "PLANAR_SHAPES",
    "detected_area_mm2",
    "fit_cylinder",
    "fit_planar_shapes",
    "fit_surface",
    "plane_frame",
    "project_to_plane_mm",
    "region_area_mm2",
    "sampling_gap_mm",
    "unroll_cylinder_mm",
    "visible_extent_mm",
]

MIN_AREA_RATIO = 0.7
"""Paper A's acceptance threshold on detected area / fitted area (Sec. III-B-1)."""

MIN_SOLIDITY = 0.8
"""A region whose raster area is at least this fraction of its convex hull's is measured by its hull."""

PLANAR_SHAPES: tuple[str, ...] = ("rectangle", "triangle", "circle")
"""The generic planar shapes, in the order fits are returned."""

_M_PER_MM = 1e-3

PlaneFrame = tuple[FloatArray, FloatArray, FloatArray]
"""(origin (3,) m, u (3,) unit, v (3,) unit): in-plane (x, y) mm maps to origin + (x u + y v) / 1000."""


# --------------------------------------------------------------------------------------------------
# Area


def detected_area_mm2(points_mm: FloatArray, *, cell_mm: float = 1.0, gap_mm: float = 5.0) -> float:
    """Area (mm^2) of the 2-D region the points cover: the rasterised inlier mask's area.

    Args:
        points_mm: (N, 2) in-plane points, mm.
        cell_mm: raster cell size, mm (about the points' spacing or finer).
        gap_mm: sampling gaps up to about this width are closed (morphological closing with a
            square kernel of this size); 0 disables closing.

    Returns:
        The summed area of the mask's outer contours minus its holes (contours through boundary
        cell centres), mm^2; 0 for fewer than 3 points or a degenerate region.
    """
    pts = np.asarray(points_mm, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 3:
        return 0.0
    k = max(1, round(gap_mm / cell_mm)) if gap_mm > 0 else 0
    pad = k + 2
    lo = pts.min(axis=0)
    ij = np.floor((pts - lo) / cell_mm).astype(np.int64) + pad
    w, h = int(ij[:, 0].max()) + pad + 1, int(ij[:, 1].max()) + pad + 1
    raw = np.zeros((h, w), dtype=np.uint8)
    raw[ij[:, 1], ij[:, 0]] = 1
    mask = np.asarray(cv2.morphologyEx(raw, cv2.MORPH_CLOSE, np.ones((k, k), dtype=np.uint8)), dtype=np.uint8) if k > 1 else raw
    contours, hierarchy = cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_NONE)
    if len(contours) == 0:
        return 0.0
    area_cells = 0.0
    for contour, info in zip(contours, hierarchy[0], strict=True):
        a = float(cv2.contourArea(contour))
        area_cells += -a if info[3] >= 0 else a  # a contour with a parent is a hole
    return max(area_cells, 0.0) * cell_mm * cell_mm


def sampling_gap_mm(points_mm: FloatArray) -> float:
    """The gap (mm) between sampled points (N, 2) mm worth closing: 1.5 x the median distance to the 4th neighbour.

    A pixel grid projected onto a plane is a skewed lattice with spacings a <= b; the 4th neighbour
    is at about b, the coarser spacing, which a fixed gap misses on oblique faces. 0 for < 5 points.
    """
    pts = np.asarray(points_mm, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 5:
        return 0.0
    distances, _ = cKDTree(pts).query(pts, k=5)
    return 1.5 * float(np.median(distances[:, 4]))


def region_area_mm2(points_mm: FloatArray, *, cell_mm: float = 1.0, gap_mm: float = 5.0, min_solidity: float = MIN_SOLIDITY) -> float:
    """The detected area (mm^2) of a region sampled by points (N, 2) mm (module docstring).

    The raster closes gaps up to ``gap_mm`` or :func:`sampling_gap_mm`, whichever is wider (a face
    seen obliquely is sampled 4-6 mm apart across the view). The convex hull's area when the raster
    area (:func:`detected_area_mm2`) is at least
    ``min_solidity`` of it (a nearly convex region with a noisy boundary), else the raster area.
    ``min_solidity`` > 1 always takes the raster area.
    """
    pts = np.asarray(points_mm, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 3:
        return 0.0
    hull = float(cv2.contourArea(cv2.convexHull(pts.astype(np.float32).reshape(-1, 1, 2))))
    raster = detected_area_mm2(pts, cell_mm=cell_mm, gap_mm=gap_mm)
    if hull > 0.0 and raster >= min_solidity * hull:
        return hull
    # Only a region that looks concave at the fixed gap pays for the sampling estimate (a KD-tree).
    gap = sampling_gap_mm(pts)
    if gap > gap_mm:
        raster = detected_area_mm2(pts, cell_mm=cell_mm, gap_mm=gap)
        if hull > 0.0 and raster >= min_solidity * hull:
            return hull
    return raster


# --------------------------------------------------------------------------------------------------
# Planar fits


def _outline_m(outline_mm: FloatArray, frame: PlaneFrame | None) -> FloatArray:
    xy = np.asarray(outline_mm, dtype=np.float64).reshape(-1, 2)
    if frame is None:
        return np.column_stack([xy * _M_PER_MM, np.zeros(len(xy))])
    origin, u, v = frame
    out: FloatArray = origin[None, :] + (xy[:, :1] * u[None, :] + xy[:, 1:] * v[None, :]) * _M_PER_MM
    return out


def visible_extent_mm(points_mm: FloatArray) -> tuple[float, float]:
    """(long, short) edges (mm) of the points' minimum-area bounding rectangle.

    The "maximum and minimum size" of a visible part, as compared with models in Eq. 3.
    """
    pts = np.asarray(points_mm, dtype=np.float32).reshape(-1, 1, 2)
    if len(pts) == 0:
        return (0.0, 0.0)
    (_, _), (w, h), _ = cv2.minAreaRect(pts)
    return (float(max(w, h)), float(min(w, h)))


def fit_planar_shapes(
    points_mm: FloatArray,
    *,
    min_area_ratio: float = MIN_AREA_RATIO,
    shapes: Sequence[str] = PLANAR_SHAPES,
    cell_mm: float = 1.0,
    gap_mm: float = 5.0,
    min_solidity: float = MIN_SOLIDITY,
    frame: PlaneFrame | None = None,
    circle_segments: int = 36,
) -> tuple[ShapeFit, ...]:
    """Fit the minimum bounding rectangle, triangle and circle; return the accepted fits (Sec. III-B-1).

    Args:
        points_mm: (N, 2) the planar surface's inlier points projected into its plane, mm.
        min_area_ratio: accept a fit when detected area / fitted area >= this (paper: 0.7).
        shapes: which generic shapes to try (subset of ``rectangle``, ``triangle``, ``circle``).
        cell_mm: raster cell size of the detected area, mm (:func:`detected_area_mm2`).
        gap_mm: sampling gaps closed in the detected area, mm (:func:`detected_area_mm2`).
        min_solidity: a region at least this convex is measured by its hull (:func:`region_area_mm2`).
        frame: optional plane frame to lift the outlines into the world (see :data:`PlaneFrame`).
        circle_segments: vertices of a circle's outline.

    Returns:
        The accepted :class:`ShapeFit` s in the order of ``shapes``: ``size_mm`` in the database's
        convention (mm), ``area_ratio`` = detected / fitted, ``outline`` (K, 3) m. Empty when
        fewer than 3 points or nothing is accepted.
    """
    pts = np.asarray(points_mm, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 3:
        return ()
    area = region_area_mm2(pts, cell_mm=cell_mm, gap_mm=gap_mm, min_solidity=min_solidity)
    hull = cv2.convexHull(pts.astype(np.float32).reshape(-1, 1, 2))
    fits: list[ShapeFit] = []
    for shape in shapes:
        if shape == "rectangle":
            rect = cv2.minAreaRect(hull)
            (w, h) = rect[1]
            fitted = float(w * h)
            size = (float(max(w, h)), float(min(w, h)))
            outline = np.asarray(cv2.boxPoints(rect), dtype=np.float64)
        elif shape == "triangle":
            _, tri = cv2.minEnclosingTriangle(hull)
            corners = np.asarray(tri, dtype=np.float64).reshape(-1, 2)
            if corners.shape != (3, 2):
                continue
            sides = [float(np.linalg.norm(corners[(i + 1) % 3] - corners[i])) for i in range(3)]
            d1, d2 = corners[1] - corners[0], corners[2] - corners[0]
            fitted = 0.5 * abs(float(d1[0] * d2[1] - d1[1] * d2[0]))
            base = max(sides)
            size = (base, 2.0 * fitted / base if base > 0 else 0.0)
            outline = corners
        elif shape == "circle":
            (cx, cy), r = cv2.minEnclosingCircle(hull)
            fitted = math.pi * float(r) ** 2
            size = (2.0 * float(r), 2.0 * float(r))
            t = np.linspace(0.0, 2.0 * math.pi, circle_segments, endpoint=False)
            outline = np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])
        else:
            raise ValueError(f"unknown planar shape {shape!r} (expected one of {', '.join(PLANAR_SHAPES)})")
        if fitted <= 0.0:
            continue
        ratio = area / fitted
        if ratio >= min_area_ratio:
            fits.append(ShapeFit(shape=shape, size_mm=size, area_ratio=ratio, outline=_outline_m(outline, frame)))
    return tuple(fits)


# --------------------------------------------------------------------------------------------------
# Cylinder


def unroll_cylinder_mm(points_m: FloatArray, axis_point_m: FloatArray, axis: FloatArray, radius_m: float) -> FloatArray:
    """(N, 2) unrolled coordinates (arc length around the axis, position along the axis), mm.

    Angles are measured from the points' mean direction, so an arc of less than 360 degrees does
    not wrap. ``axis_point_m`` (3,) is any point on the axis (m), ``axis`` (3,) its direction.
    """
    p = np.asarray(points_m, dtype=np.float64).reshape(-1, 3) - np.asarray(axis_point_m, dtype=np.float64)
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    along = p @ a
    radial = p - along[:, None] * a[None, :]
    mean_dir = radial.mean(axis=0)
    if np.linalg.norm(mean_dir) < 1e-12:
        mean_dir = radial[0]
    e1 = mean_dir / np.linalg.norm(mean_dir)
    e2 = cross3(a, e1)
    angle = np.arctan2(radial @ e2, radial @ e1)
    out: FloatArray = np.column_stack([angle * radius_m, along]) / _M_PER_MM
    return out


def fit_cylinder(
    points_m: FloatArray,
    axis_point_m: FloatArray,
    axis: FloatArray,
    radius_m: float,
    *,
    min_area_ratio: float = MIN_AREA_RATIO,
    cell_mm: float = 1.0,
    gap_mm: float = 5.0,
    min_solidity: float = MIN_SOLIDITY,
) -> tuple[ShapeFit, ...]:
    """The generic cylindrical shape fit of a curved surface (Sec. III-B-1).

    Size parameters (mm): (diameter = 2 x the RANSAC radius, visible length along the axis = the
    inliers' extent along it). The area ratio is measured in the unrolled surface: the detected
    area (:func:`region_area_mm2`) over the bounding (arc extent x axial extent) rectangle, accepted when >=
    ``min_area_ratio``. Outline (4, 3), m: the visible length's two end points on the axis line
    through the points' mean direction, and back (a segment drawn twice; enough for an overlay).

    Args:
        points_m: (N, 3) inliers, m.
        axis_point_m: (3,) a point on the axis, m.
        axis: (3,) the axis direction (any length).
        radius_m: the fitted radius, m.
        min_area_ratio: acceptance threshold (paper: 0.7).
        cell_mm: raster cell size of the unrolled area, mm.
        gap_mm: sampling gaps closed in the unrolled area, mm.
        min_solidity: a region at least this convex is measured by its hull.

    Returns:
        A 1-tuple with the fit, or () when rejected or fewer than 3 points.
    """
    pts = np.asarray(points_m, dtype=np.float64).reshape(-1, 3)
    if len(pts) < 3 or radius_m <= 0:
        return ()
    uv = unroll_cylinder_mm(pts, axis_point_m, axis, radius_m)
    span = uv.max(axis=0) - uv.min(axis=0)
    fitted = float(span[0] * span[1])
    if fitted <= 0:
        return ()
    ratio = region_area_mm2(uv, cell_mm=cell_mm, gap_mm=gap_mm, min_solidity=min_solidity) / fitted
    if ratio < min_area_ratio:
        return ()
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    base = np.asarray(axis_point_m, dtype=np.float64)
    radial = pts - base - ((pts - base) @ a)[:, None] * a[None, :]
    surface_point = base + radial.mean(axis=0)
    lo, hi = float(uv[:, 1].min()), float(uv[:, 1].max())
    ends = np.array([surface_point + a * lo * _M_PER_MM, surface_point + a * hi * _M_PER_MM])
    outline = np.vstack([ends, ends[::-1]])
    return (ShapeFit(shape="cylinder", size_mm=(2.0 * radius_m / _M_PER_MM, float(span[1])), area_ratio=ratio, outline=outline),)


# --------------------------------------------------------------------------------------------------
# Detected surfaces


def plane_frame(centroid: FloatArray, normal: FloatArray) -> PlaneFrame:
    """A right-handed in-plane frame (origin = centroid, u, v with u x v = normal)."""
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = cross3(helper, n)
    u = u / np.linalg.norm(u)
    v = cross3(n, u)
    return (np.asarray(centroid, dtype=np.float64).copy(), u, v)


def project_to_plane_mm(points_m: FloatArray, frame: PlaneFrame) -> FloatArray:
    """(N, 2) in-plane coordinates (mm) of (N, 3) points (m) in the frame of :func:`plane_frame`."""
    origin, u, v = frame
    d = np.asarray(points_m, dtype=np.float64).reshape(-1, 3) - origin[None, :]
    out: FloatArray = np.column_stack([d @ u, d @ v]) / _M_PER_MM
    return out


def fit_surface(
    surface: DetectedSurface,
    *,
    min_area_ratio: float = MIN_AREA_RATIO,
    cell_mm: float = 1.0,
    gap_mm: float = 5.0,
    min_solidity: float = MIN_SOLIDITY,
) -> tuple[ShapeFit, ...]:
    """All accepted generic shape fits of a detected surface (planar shapes, or the cylinder).

    Planes: inliers projected into the plane through the centroid with the surface's normal, then
    :func:`fit_planar_shapes` (outlines lifted back into the world). Cylinders: :func:`fit_cylinder`
    with the axis through ``centroid - radius * normal``.
    """
    if surface.kind == "cylinder":
        if surface.axis is None or surface.radius is None:
            return ()
        axis_point = surface.centroid - surface.radius * surface.normal
        return fit_cylinder(
            surface.points,
            axis_point,
            surface.axis,
            surface.radius,
            min_area_ratio=min_area_ratio,
            cell_mm=cell_mm,
            gap_mm=gap_mm,
            min_solidity=min_solidity,
        )
    frame = plane_frame(surface.centroid, surface.normal)
    uv = project_to_plane_mm(surface.points, frame)
    return fit_planar_shapes(uv, min_area_ratio=min_area_ratio, cell_mm=cell_mm, gap_mm=gap_mm, min_solidity=min_solidity, frame=frame)
