"""Paper A's occlusion status check (Sec. III-B, Fig. 7): does anything lie between the camera and a surface's surroundings.

A detected surface is *un-occluded* when the camera has a clear view of the region just outside its
boundary: then the visible region is the whole surface and a generic shape may be fitted to it. It is
*occluded* when other geometry lies in front of that region, so the surface may continue under it.

The check (pure: reads only the surface, the frame and its camera model):

1. **Ring.** Points on a ring just outside the surface's boundary, offset outward by ``ring_mm`` *in
   the surface*: for a plane, in its plane (the boundary's edges are sampled every ``spacing_mm`` and
   each sample is pushed along its edge's outward in-plane normal); for a cylinder, in its unrolled
   surface (boundary mapped to (axial, arc-length) coordinates, offset there, and wrapped back onto
   the cylinder). The ring points are where the surface *would* continue if it did.
2. **Rays.** Each ring point is put in the optical frame (``T_world_camera``), its depth (optical z)
   is the *expected* depth, and it is projected to the nearest pixel, where the *measured* depth is
   read.
3. **Verdict per ring point** (:class:`RingStatus`):

   - ``OBSTRUCTED``: measured depth < expected depth - ``depth_margin_mm``, i.e. something lies in
     front of the ring point (a black line of Fig. 7). For a cylinder, a measured point that lies on
     the cylinder itself (within the margin of its radius and axial extent) is its own surface
     curving away, not an obstruction.
   - ``CLEAR``: measured depth is about the expected one (the surface's own pixels, the ring lands on
     its edge) or larger (the floor or lower objects seen past the edge: a block on the floor seen
     from above) — a red line of Fig. 7.
   - ``UNKNOWN``: the depth there is invalid (NaN). Invalid depth is *not evidence of an occluder*
     (Kinect drops pixels at depth edges and on dark or shiny material), so it is counted as not
     obstructed.
   - ``OUTSIDE``: the ring point is behind the camera, projects outside the image, or outside the
     optional ``mask`` (e.g. the container's pixels). Nothing can be said there, and the container's
     wall or the table is not "another object", so it is counted as not obstructed too. (A surface cut
     by the image edge is therefore judged un-occluded; with the bin in the middle of the view this
     does not arise.)

4. **Surface verdict.** Occluded when the obstructed fraction of *all* ring points (unknown and outside
   ones stay in the denominator) exceeds ``min_fraction`` (default 0.1: an occluder must cover at
   least a tenth of the surroundings, so a few noisy pixels do not flip a surface). A surface without
   a usable boundary (fewer than 3 distinct boundary points and too few points to make one) cannot be
   checked and is reported occluded, the conservative answer (its identification then only uses size
   bounds, Eq. 3).

Defaults: ``ring_mm = 6`` (2-3 Kinect V2 depth pixels at 0.8-0.9 m, far enough to step off the edge's
mixed pixels, close enough to stay in the occluder's shadow); ``depth_margin_mm = 10`` (a few times the
Kinect's depth noise at 1 m, thinner than any object of the set).
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.core.perception.vec import cross3, plane_basis, unit3
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface, FloatArray
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

_Map = Callable[[FloatArray], FloatArray]
"""A map from world points (N, 3) to a surface's 2-D coordinates (N, 2), or back."""

DEFAULT_RING_MM = 6.0
DEFAULT_DEPTH_MARGIN_MM = 10.0
DEFAULT_MIN_FRACTION = 0.1
DEFAULT_SPACING_MM = 2.0


class RingStatus(enum.IntEnum):
    """What the camera sees at one ring point (values stored in :attr:`OcclusionRays.status`)."""

    CLEAR = 0
    OBSTRUCTED = 1
    UNKNOWN = 2
    OUTSIDE = 3


@dataclass(frozen=True)
class OcclusionRays:
    """The per-ring-point result of the occlusion check, for the verdict and for overlays (Fig. 7).

    Attributes:
        camera_origin: (3,) the optical centre in the world, m (the rays start here).
        ring_points: (M, 3) ring points just outside the surface's boundary, world, m.
        pixels: (M, 2) int64 (row, col) each ring point projects to, -1 where it falls outside the image.
        expected_depth: (M,) optical-axis depth of each ring point, m.
        measured_depth: (M,) the depth image at its pixel, m (NaN when invalid or outside).
        status: (M,) int8 :class:`RingStatus` codes.
    """

    camera_origin: FloatArray
    ring_points: FloatArray
    pixels: NDArray[np.int64]
    expected_depth: FloatArray
    measured_depth: FloatArray
    status: NDArray[np.int8]

    @property
    def obstructed(self) -> NDArray[np.bool_]:
        """(M,) True where something lies in front of the ring point (Fig. 7's black lines)."""
        flags: NDArray[np.bool_] = self.status == RingStatus.OBSTRUCTED
        return flags

    @property
    def obstructed_fraction(self) -> float:
        """Obstructed ring points / all ring points (1.0 when there are no ring points: nothing could be checked)."""
        if len(self.status) == 0:
            return 1.0
        return float(np.mean(self.obstructed))


def occlusion_rays(
    surface: DetectedSurface,
    frame: RGBDFrame,
    ring_mm: float = DEFAULT_RING_MM,
    depth_margin_mm: float = DEFAULT_DEPTH_MARGIN_MM,
    *,
    spacing_mm: float = DEFAULT_SPACING_MM,
    mask: NDArray[np.bool_] | None = None,
) -> OcclusionRays:
    """The ring around ``surface``'s boundary and what the camera sees at each ring point (see the module).

    Args:
        surface: the detected surface (world frame, m).
        frame: the RGB-D frame it was detected in (depth m, NaN invalid; ``T_world_camera``).
        ring_mm: outward offset of the ring from the boundary, in the surface, mm.
        depth_margin_mm: how much nearer than the ring point the measured depth must be to count as
            an obstruction, mm.
        spacing_mm: spacing of ring samples along the boundary, mm.
        mask: optional (H, W) bool of the pixels that may hold occluders (e.g. the container's);
            ring points outside it are ``OUTSIDE``.

    Returns:
        The :class:`OcclusionRays` (empty arrays when the surface has no usable boundary).
    """
    ring = _ring_points(surface, ring_mm / 1000.0, spacing_mm / 1000.0)
    origin = np.asarray(frame.T_world_camera, dtype=np.float64)[:3, 3].copy()
    if len(ring) == 0:
        return OcclusionRays(origin, ring, np.full((0, 2), -1, dtype=np.int64), np.zeros(0), np.full(0, np.nan), np.zeros(0, dtype=np.int8))
    pixels, expected, measured, status = _ring_status(ring, frame, depth_margin_mm / 1000.0, mask)
    if surface.kind == "cylinder":
        _clear_own_cylinder(surface, frame, pixels, measured, status, depth_margin_mm / 1000.0, ring_mm / 1000.0)
    return OcclusionRays(origin, ring, pixels, expected, measured, status)


def _ring_status(
    ring: FloatArray, frame: RGBDFrame, margin: float, mask: NDArray[np.bool_] | None
) -> tuple[NDArray[np.int64], FloatArray, FloatArray, NDArray[np.int8]]:
    """Pixels (M, 2), expected and measured depths (M,) and statuses (M,) of ring points (M, 3), world, m (module, steps 2-3).

    Obstructed ring points of a cylinder are not yet checked against the cylinder itself (:func:`_clear_own_cylinder`).
    """
    T = np.asarray(frame.T_world_camera, dtype=np.float64)  # noqa: N806 - transform naming convention
    rotation, origin = T[:3, :3], T[:3, 3]
    m = len(ring)
    pixels = np.full((m, 2), -1, dtype=np.int64)
    measured = np.full(m, np.nan)
    status = np.full(m, RingStatus.OUTSIDE, dtype=np.int8)
    points_camera = (ring - origin) @ rotation  # R^T (p - t), row-wise
    expected = points_camera[:, 2].copy()
    in_front = expected > 1e-6
    uv = np.full((m, 2), -1.0)
    uv[in_front] = frame.intrinsics.project(points_camera[in_front])
    cols, rows = np.rint(uv[:, 0]), np.rint(uv[:, 1])
    height, width = frame.depth.shape
    inside = in_front & (cols >= 0) & (cols < width) & (rows >= 0) & (rows < height)
    pixels[inside, 0] = rows[inside].astype(np.int64)
    pixels[inside, 1] = cols[inside].astype(np.int64)
    if mask is not None:
        if mask.shape != frame.depth.shape:
            raise ValueError(f"mask is {mask.shape}, the depth image is {frame.depth.shape}")
        inside[inside] = mask[pixels[inside, 0], pixels[inside, 1]]
        pixels[~inside] = -1
    idx = np.flatnonzero(inside)
    measured[idx] = frame.depth[pixels[idx, 0], pixels[idx, 1]].astype(np.float64)
    valid = np.isfinite(measured)
    status[inside & ~valid] = RingStatus.UNKNOWN
    nearer = np.zeros(m, dtype=bool)
    nearer[valid] = measured[valid] < expected[valid] - margin
    status[valid & ~nearer] = RingStatus.CLEAR
    status[valid & nearer] = RingStatus.OBSTRUCTED
    return pixels, expected, measured, status


def _clear_own_cylinder(
    surface: DetectedSurface, frame: RGBDFrame, pixels: NDArray[np.int64], measured: FloatArray, status: NDArray[np.int8], margin: float, ring: float
) -> None:
    """Marks CLEAR, in ``status`` (M,) of the surface's own ring, the obstructed points whose measured point lies on the cylinder itself."""
    obstructed = status == RingStatus.OBSTRUCTED
    if np.any(obstructed):
        own = _on_own_cylinder(surface, frame, pixels, measured, obstructed, margin, ring)
        status[obstructed & own] = RingStatus.CLEAR


def occluded_surfaces(
    surfaces: Sequence[DetectedSurface],
    frame: RGBDFrame,
    ring_mm: float = DEFAULT_RING_MM,
    depth_margin_mm: float = DEFAULT_DEPTH_MARGIN_MM,
    min_fraction: float = DEFAULT_MIN_FRACTION,
    *,
    spacing_mm: float = DEFAULT_SPACING_MM,
    mask: NDArray[np.bool_] | None = None,
) -> list[bool]:
    """:func:`is_occluded` of every surface of a frame, their rings projected and read together (the same verdicts).

    The planes' rings are built together (:func:`_plane_rings`), every ring point is projected and
    looked up in one pass, and only a cylinder's obstructed points are checked against itself one
    surface at a time. Arguments as for :func:`is_occluded`.
    """
    ring, spacing, margin = ring_mm / 1000.0, spacing_mm / 1000.0, depth_margin_mm / 1000.0
    rings: list[FloatArray] = [np.zeros((0, 3))] * len(surfaces)
    planes = [i for i, s in enumerate(surfaces) if s.kind == "plane"]
    for i, points in zip(planes, _plane_rings([surfaces[i] for i in planes], ring, spacing), strict=True):
        rings[i] = points
    for i, s in enumerate(surfaces):
        if s.kind != "plane":
            rings[i] = _ring_points(s, ring, spacing)
    counts = np.array([len(r) for r in rings], dtype=np.int64)
    if counts.sum() == 0:
        return [True] * len(surfaces)
    pixels, _, measured, status = _ring_status(np.concatenate(rings, axis=0), frame, margin, mask)
    ends = np.cumsum(counts)
    for i, s in enumerate(surfaces):
        if s.kind != "plane" and counts[i]:
            part = slice(int(ends[i] - counts[i]), int(ends[i]))
            _clear_own_cylinder(s, frame, pixels[part], measured[part], status[part], margin, ring)
    obstructed = np.bincount(np.repeat(np.arange(len(surfaces)), counts), weights=status == RingStatus.OBSTRUCTED, minlength=len(surfaces))
    # The fraction k / m as OcclusionRays.obstructed_fraction computes it (1.0 without ring points).
    return [bool(counts[i] == 0 or obstructed[i] / counts[i] > min_fraction) for i in range(len(surfaces))]


def is_occluded(
    surface: DetectedSurface,
    frame: RGBDFrame,
    ring_mm: float = DEFAULT_RING_MM,
    depth_margin_mm: float = DEFAULT_DEPTH_MARGIN_MM,
    min_fraction: float = DEFAULT_MIN_FRACTION,
    *,
    spacing_mm: float = DEFAULT_SPACING_MM,
    mask: NDArray[np.bool_] | None = None,
) -> bool:
    """Whether something lies between the camera and the region around ``surface``'s boundary (Fig. 7).

    True when the obstructed fraction of the ring points (:func:`occlusion_rays`) exceeds
    ``min_fraction``, or when the surface has no usable boundary. Arguments as for
    :func:`occlusion_rays`; ``min_fraction`` is a fraction in [0, 1].
    """
    rays = occlusion_rays(surface, frame, ring_mm, depth_margin_mm, spacing_mm=spacing_mm, mask=mask)
    return rays.obstructed_fraction > min_fraction


# --- the ring -------------------------------------------------------------------------------------


def _ring_points(surface: DetectedSurface, ring: float, spacing: float) -> FloatArray:
    """(M, 3) world points ``ring`` m outside the surface's boundary, about every ``spacing`` m."""
    if surface.kind == "plane":
        origin = np.asarray(surface.centroid, dtype=np.float64)
        normal = unit3(np.asarray(surface.normal, dtype=np.float64))
        e1, e2 = plane_basis(normal)

        def to_2d(points: FloatArray) -> FloatArray:
            rel = points - origin
            return np.stack([rel @ e1, rel @ e2], axis=1)

        def to_3d(coords: FloatArray) -> FloatArray:
            lifted: FloatArray = origin + coords[:, :1] * e1 + coords[:, 1:2] * e2
            return lifted

        polygon = _boundary_2d(surface, to_2d)
        if polygon is None:
            return np.zeros((0, 3))
        return to_3d(_offset_polygon(polygon, ring, spacing))

    if surface.axis is None or surface.radius is None:
        raise ValueError(f"cylinder surface {surface.id} has no axis or radius")
    axis_point, axis, c1, c2 = _cylinder_frame(surface)
    radius = float(surface.radius)

    def unroll(points: FloatArray) -> FloatArray:
        rel = points - axis_point
        theta = np.arctan2(rel @ c2, rel @ c1)
        return np.stack([rel @ axis, radius * theta], axis=1)

    def roll(coords: FloatArray) -> FloatArray:
        theta = coords[:, 1:2] / radius
        rolled: FloatArray = axis_point + coords[:, :1] * axis + radius * (np.cos(theta) * c1 + np.sin(theta) * c2)
        return rolled

    polygon = _boundary_2d(surface, unroll)
    if polygon is None:
        return np.zeros((0, 3))
    return roll(_offset_polygon(polygon, ring, spacing))


def _plane_rings(surfaces: Sequence[DetectedSurface], ring: float, spacing: float) -> list[FloatArray]:
    """:func:`_ring_points` of planar surfaces (each (M_i, 3), world, m), their boundaries offset together.

    A surface whose boundary is not a polygon of non-zero area takes :func:`_ring_points`'s own
    path (its points' hull); the rest are offset as one batch of polygons, each point in its own
    surface's plane frame, in the same arithmetic as one at a time.
    """
    out: list[FloatArray] = [np.zeros((0, 3))] * len(surfaces)
    batch: list[int] = []
    polygons: list[FloatArray] = []
    areas: list[float] = []
    frames: list[tuple[FloatArray, FloatArray, FloatArray]] = []
    for i, surface in enumerate(surfaces):
        origin = np.asarray(surface.centroid, dtype=np.float64)
        e1, e2 = plane_basis(unit3(np.asarray(surface.normal, dtype=np.float64)))
        boundary = _open_boundary(surface)
        if len(boundary) >= 3:
            rel = boundary - origin
            polygon = np.stack([rel @ e1, rel @ e2], axis=1)
            area = _signed_area(polygon)
            if abs(area) > 1e-12:
                batch.append(i)
                polygons.append(polygon)
                areas.append(area)
                frames.append((origin, e1, e2))
                continue
        out[i] = _ring_points(surface, ring, spacing)
    if not batch:
        return out
    samples, owner = _offset_polygons(polygons, areas, ring, spacing)
    origins, e1s, e2s = (np.stack([f[k] for f in frames])[owner] for k in range(3))
    lifted: FloatArray = origins + samples[:, :1] * e1s + samples[:, 1:2] * e2s
    ends = np.cumsum(np.bincount(owner, minlength=len(batch)))
    for k, i in enumerate(batch):
        out[i] = lifted[(ends[k - 1] if k else 0) : ends[k]]
    return out


def _open_boundary(surface: DetectedSurface) -> FloatArray:
    """The surface's boundary (K, 3) without a closing point that repeats the first."""
    boundary = np.asarray(surface.boundary, dtype=np.float64).reshape(-1, 3)
    # np.allclose's test (rtol 1e-5, atol 1e-8) written out: np.allclose costs ~20 us a call.
    if len(boundary) >= 2 and bool(np.all(np.abs(boundary[0] - boundary[-1]) <= 1e-8 + 1e-5 * np.abs(boundary[-1]))):
        boundary = boundary[:-1]
    return boundary


def _offset_polygons(polygons: Sequence[FloatArray], areas: Sequence[float], offset: float, spacing: float) -> tuple[FloatArray, NDArray[np.int64]]:
    """:func:`_offset_polygon` of several polygons (K_i, 2) with their signed areas at once: the samples (M, 2) in polygon order and each one's polygon (M,)."""
    sizes = np.array([len(p) for p in polygons], dtype=np.int64)
    starts = np.cumsum(sizes) - sizes
    owner_of_vertex = np.repeat(np.arange(len(polygons)), sizes)
    vertices = np.concatenate(polygons, axis=0)
    index = np.arange(len(vertices))
    following = index + 1  # the next vertex of the same polygon
    following[starts + sizes - 1] = starts
    reverse = np.asarray(areas) < 0  # each polygon counter-clockwise, as _offset_polygon does
    if reverse.any():
        flipped = starts[owner_of_vertex] + (sizes[owner_of_vertex] - 1 - (index - starts[owner_of_vertex]))
        index = np.where(reverse[owner_of_vertex], flipped, index)
        vertices = vertices[index]
    start = vertices
    d = vertices[following] - start
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length >= 1e-9
    start, d, length, owner = start[keep], d[keep], length[keep], owner_of_vertex[keep]
    outward = np.stack([d[:, 1], -d[:, 0]], axis=1) / length[:, None]  # counter-clockwise polygon: right of the edge
    counts = np.maximum(1, np.rint(length / spacing)).astype(np.int64)  # rint rounds half to even, as round()
    edge = np.repeat(np.arange(len(counts)), counts)
    first = np.cumsum(counts) - counts
    s = ((np.arange(len(edge)) - first[edge]) + 0.5) / counts[edge]
    out: FloatArray = start[edge] + s[:, None] * d[edge] + offset * outward[edge]
    return out, owner[edge]


def _boundary_2d(surface: DetectedSurface, to_2d: _Map) -> FloatArray | None:
    """The surface's boundary polygon (K, 2) in its 2-D coordinates; the points' hull when the boundary is missing."""
    boundary = np.asarray(surface.boundary, dtype=np.float64).reshape(-1, 3)
    # np.allclose's test (rtol 1e-5, atol 1e-8) written out: np.allclose costs ~20 us a call.
    if len(boundary) >= 2 and bool(np.all(np.abs(boundary[0] - boundary[-1]) <= 1e-8 + 1e-5 * np.abs(boundary[-1]))):
        boundary = boundary[:-1]
    if len(boundary) >= 3:
        polygon = to_2d(boundary)
        if abs(_signed_area(polygon)) > 1e-12:
            return polygon
    points = np.asarray(surface.points, dtype=np.float64).reshape(-1, 3)
    if len(points) < 3:
        return None
    coords = to_2d(points)
    try:
        hull = ConvexHull(coords)
    except (QhullError, ValueError):
        return None
    hull_polygon: FloatArray = coords[hull.vertices]
    return hull_polygon


def _offset_polygon(polygon: FloatArray, offset: float, spacing: float) -> FloatArray:
    """Samples (M, 2) along the closed polygon's edges, each pushed ``offset`` along its edge's outward normal.

    Each edge of length L gets ``max(1, round(L / spacing))`` samples at the middles of equal parts;
    all edges at once (a per-edge loop cost ~0.15 ms a surface, most of the check's time).
    """
    if _signed_area(polygon) < 0:
        polygon = polygon[::-1]
    start = polygon
    d = np.concatenate([polygon[1:], polygon[:1]], axis=0) - start
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length >= 1e-9
    if not keep.any():
        return np.zeros((0, 2))
    start, d, length = start[keep], d[keep], length[keep]
    outward = np.stack([d[:, 1], -d[:, 0]], axis=1) / length[:, None]  # counter-clockwise polygon: right of the edge
    counts = np.maximum(1, np.rint(length / spacing)).astype(np.int64)  # rint rounds half to even, as round()
    edge = np.repeat(np.arange(len(counts)), counts)
    first = np.cumsum(counts) - counts
    s = ((np.arange(len(edge)) - first[edge]) + 0.5) / counts[edge]
    out: FloatArray = start[edge] + s[:, None] * d[edge] + offset * outward[edge]
    return out


def _on_own_cylinder(
    surface: DetectedSurface,
    frame: RGBDFrame,
    pixels: NDArray[np.int64],
    measured: FloatArray,
    candidates: NDArray[np.bool_],
    margin: float,
    ring: float,
) -> NDArray[np.bool_]:
    """(M,) True where the measured point at a candidate ring pixel lies on the surface's own cylinder."""
    axis_point, axis, _, _ = _cylinder_frame(surface)
    radius = float(surface.radius or 0.0)
    idx = np.flatnonzero(candidates)
    rows, cols = pixels[idx, 0].astype(np.float64), pixels[idx, 1].astype(np.float64)
    intr = frame.intrinsics
    rays = np.stack([(cols - intr.cx) / intr.fx, (rows - intr.cy) / intr.fy, np.ones_like(cols)], axis=1)
    T = np.asarray(frame.T_world_camera, dtype=np.float64)  # noqa: N806 - transform naming convention
    world = (rays * measured[idx, None]) @ T[:3, :3].T + T[:3, 3]
    rel = world - axis_point
    along = rel @ axis
    radial = np.linalg.norm(rel - along[:, None] * axis, axis=1)
    extent = (np.asarray(surface.points, dtype=np.float64).reshape(-1, 3) - axis_point) @ axis
    lo, hi = (float(extent.min()), float(extent.max())) if len(extent) else (0.0, 0.0)
    own = np.zeros(len(candidates), dtype=bool)
    own[idx] = (np.abs(radial - radius) <= margin) & (along >= lo - ring - margin) & (along <= hi + ring + margin)
    return own


# --- geometry helpers -----------------------------------------------------------------------------


def cylinder_axis_point(surface: DetectedSurface) -> FloatArray:
    """The point (3,) of a cylinder surface's axis nearest its centroid, world, m.

    The centroid of an arc of points lies inside the cylinder, so ``centroid - radius * normal`` is
    not on the axis; the offset ``k`` along the normal is the median over the points of the ``k`` that
    puts each at ``radius`` from the axis (``centroid - radius * normal`` without points).
    """
    axis = unit3(np.asarray(surface.axis, dtype=np.float64))
    normal = np.asarray(surface.normal, dtype=np.float64)
    c1 = unit3(normal - (normal @ axis) * axis)
    centroid = np.asarray(surface.centroid, dtype=np.float64)
    radius = float(surface.radius or 0.0)
    points = np.asarray(surface.points, dtype=np.float64).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    if len(points) == 0:
        return centroid - radius * c1
    rel = points - centroid
    rel = rel - (rel @ axis)[:, None] * axis
    along = rel @ c1
    disc = along**2 - np.einsum("ij,ij->i", rel, rel) + radius**2
    ok = disc >= 0
    if not np.any(ok):
        return centroid - radius * c1
    k = float(np.median(-along[ok] + np.sqrt(disc[ok])))
    point: FloatArray = centroid - k * c1
    return point


def _cylinder_frame(surface: DetectedSurface) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(axis point nearest the centroid, unit axis, unit radial direction at the centroid, axis x radial)."""
    axis = unit3(np.asarray(surface.axis, dtype=np.float64))
    normal = np.asarray(surface.normal, dtype=np.float64)
    c1 = unit3(normal - (normal @ axis) * axis)
    c2 = cross3(axis, c1)
    return cylinder_axis_point(surface), axis, c1, c2


def _signed_area(polygon: FloatArray) -> float:
    """Shoelace area of a closed 2-D polygon (K, 2); positive when counter-clockwise."""
    x, y = polygon[:, 0], polygon[:, 1]
    xn, yn = np.concatenate([x[1:], x[:1]]), np.concatenate([y[1:], y[:1]])  # np.roll(., -1) without its overhead
    return 0.5 * float(np.sum(x * yn - xn * y))
