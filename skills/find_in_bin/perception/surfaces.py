"""RANSAC-based multiple surface fitting, planes and cylinders, per colour cluster (paper A, Sec. III-B).

For one :class:`ColourCluster`:

1. **Components.** The cluster mask is cut at depth discontinuities (a pixel whose 4-neighbour
   depth differs by more than ``depth_jump_m``, relative ``depth_jump_rel`` of the depth, is
   dropped), then split with ``cv2.connectedComponents`` (8-connectivity), so touching blocks of
   one colour at different depths separate.
2. **Normals** from the depth image: the component's points (camera optical frame) are smoothed
   with a masked (normalised) ``smooth_px`` box filter, normals are the cross product of the
   smoothed points' differences ``normal_step_px`` pixels apart (one-sided at the mask's edge),
   oriented towards the camera.
3. **Repeated fitting** in each component, until fewer than ``min_points`` points are left or the
   best model explains fewer: the best plane (3-point RANSAC) and the best cylinder (2 points with
   normals: axis = n1 x n2, centre where the two normal lines meet, radius their distance; RANSAC)
   are scored on a subsample of at most ``score_points`` points, refined on their inliers (plane:
   SVD; cylinder: axis = the normals' least-variance direction, centre and radius by an algebraic
   circle fit in the plane across the axis) and counted on all points. An inlier is within
   ``distance_m`` of the model with a normal within ``normal_deg`` of the model's. The cylinder
   wins when it explains at least ``cylinder_gain`` times the plane's inliers and its radius is in
   ``radius_range_m``. The winner's inliers are restricted to their largest 8-connected image
   region; that region becomes a surface (when it has at least ``min_points`` pixels) and leaves
   the pool.

Randomness: one ``np.random.Generator`` (passed in, else ``np.random.default_rng(params.seed)``).
Nothing here reads the simulator; the only state is in the arguments.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.core.perception.vec import cross, cross3
from clutterbt.skills.find_in_bin.perception.types import ColourCluster, DetectedSurface, FloatArray
from numpy.typing import NDArray

__all__ = ["SurfaceParams", "detect_all_surfaces", "detect_surfaces"]

_EPS = 1e-12
_X_AXIS = np.array([1.0, 0.0, 0.0])
_Y_AXIS = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class SurfaceParams:
    """Thresholds of :func:`detect_surfaces` (defaults tuned for the head camera at 0.6-0.7 m).

    Attributes:
        distance_m: inlier distance to a model, m (sensor sigma ~1.6 mm there, 1 mm quantum): 3 mm.
        normal_deg: largest angle between a point's estimated normal and the model's, deg: 30.
        min_points: smallest surface kept, pixels (a 30 mm face at 0.65 m is ~250 px; 40 keeps a
            sixth of one): 40.
        plane_iterations: RANSAC plane hypotheses per fit: 64.
        cylinder_iterations: RANSAC cylinder hypotheses per fit: 64.
        score_points: hypotheses are scored on a random subsample of at most this many points: 400.
        cylinder_gain: a cylinder must explain this many times the plane's inliers to win: 1.3.
        radius_range_m: accepted cylinder radii, m: (10, 25) mm around the database's 15 mm.
        min_normal_angle_deg: a cylinder hypothesis's two normals must differ by at least this, deg: 15.
        min_arc_deg: a cylinder's inliers' estimated normals must turn about its axis through at
            least this (their 10th to 90th percentile angle), deg: 40. A flat strip up to ~20 mm wide
            lies within ``distance_m`` of a 25 mm-radius cylinder, so distance alone takes a
            plank's narrow side for a drum; its normals, though, do not turn (a 30 mm cylinder's
            visible half turns them through ~150 degrees).
        max_normal_residual_deg: a cylinder's inliers' estimated normals must follow its radial
            directions: their 75th percentile angle to them at most this, deg: 15. Two faces of a
            box meeting at an edge fit a cylinder about the edge within ``distance_m`` and turn
            through 90 degrees, but in two steps: measured over seeds 0-5, real cylinders score
            8-14 degrees, edge-straddling false ones 17-23.
        depth_jump_m: absolute depth step between 4-neighbours that cuts a component, m: 8 mm.
        depth_jump_rel: relative part of the cut, times the depth: 0.01 (6.5 mm at 0.65 m; the
            larger of the two applies).
        smooth_px: side of the masked box filter smoothing points before normals, px: 5.
        normal_step_px: pixel offset of the differences that give normals, px: 2.
        max_surfaces: most surfaces taken from one component: 12.
        seed: seeds the generator when none is passed in.
    """

    distance_m: float = 0.003
    normal_deg: float = 30.0
    min_points: int = 40
    plane_iterations: int = 64
    cylinder_iterations: int = 64
    score_points: int = 400
    cylinder_gain: float = 1.3
    radius_range_m: tuple[float, float] = (0.010, 0.025)
    min_normal_angle_deg: float = 15.0
    min_arc_deg: float = 40.0
    max_normal_residual_deg: float = 15.0
    depth_jump_m: float = 0.008
    depth_jump_rel: float = 0.01
    smooth_px: int = 5
    normal_step_px: int = 2
    max_surfaces: int = 12
    seed: int = 0


DEFAULT_PARAMS = SurfaceParams()


@dataclass(frozen=True)
class _Model:
    """A fitted model in the camera frame: plane (normal, d: n.x + d = 0) or cylinder (axis, centre, radius)."""

    kind: str
    inliers: NDArray[np.bool_]
    normal: FloatArray
    offset: float = 0.0
    axis: FloatArray | None = None
    centre: FloatArray | None = None
    radius: float = 0.0
    count: int = 0


def _unit3(v: FloatArray) -> FloatArray:
    """:func:`_unit` of one 3-vector (the same sum of squares, in the same order)."""
    x, y, z = float(v[0]), float(v[1]), float(v[2])
    out: FloatArray = v / max(math.sqrt(x * x + y * y + z * z), _EPS)
    return out


def _unit(v: FloatArray) -> FloatArray:
    out: FloatArray = v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), _EPS)
    return out


def _depth_cut(depth: NDArray[np.float32], mask: NDArray[np.bool_], params: SurfaceParams) -> NDArray[np.bool_]:
    """``mask`` without the pixels at a depth discontinuity to any 4-neighbour."""
    z = np.where(mask, depth, np.nan).astype(np.float64)
    limit = np.maximum(params.depth_jump_m, params.depth_jump_rel * np.nan_to_num(z, nan=0.0))
    cut = np.zeros(mask.shape, dtype=bool)
    with np.errstate(invalid="ignore"):
        dv = np.abs(z[1:, :] - z[:-1, :])
        jv = dv > np.minimum(limit[1:, :], limit[:-1, :])
        cut[1:, :] |= jv
        cut[:-1, :] |= jv
        dh = np.abs(z[:, 1:] - z[:, :-1])
        jh = dh > np.minimum(limit[:, 1:], limit[:, :-1])
        cut[:, 1:] |= jh
        cut[:, :-1] |= jh
    out: NDArray[np.bool_] = mask & ~cut
    return out


def _normals(points: FloatArray, mask: NDArray[np.bool_], params: SurfaceParams) -> FloatArray:
    """Normals (h, w, 3) of the masked points (h, w, 3) of a crop, towards the camera; NaN where unknown."""
    w = mask.astype(np.float64)
    filled = np.where(mask[..., None], points, 0.0)
    k = (params.smooth_px, params.smooth_px)
    weight = cv2.boxFilter(w, -1, k, normalize=False, borderType=cv2.BORDER_CONSTANT)
    # One 3-channel call: cv2 filters each channel exactly as a separate call would.
    summed = np.asarray(cv2.boxFilter(filled, -1, k, normalize=False, borderType=cv2.BORDER_CONSTANT), dtype=np.float64).reshape(points.shape)
    smooth = np.where(mask[..., None], summed / np.maximum(weight, _EPS)[..., None], np.nan)
    s = params.normal_step_px

    def diff(axis: int) -> FloatArray:
        """Central differences ``s`` px apart along ``axis`` where both sides are known, else the known one-sided one."""
        fwd = np.full_like(smooth, np.nan)
        bwd = np.full_like(smooth, np.nan)
        step = smooth[:, s:] - smooth[:, :-s] if axis == 1 else smooth[s:] - smooth[:-s]
        if axis == 1:
            fwd[:, :-s] = step
            bwd[:, s:] = step
        else:
            fwd[:-s] = step
            bwd[s:] = step
        ok_f = np.isfinite(fwd[..., 0])
        both = (ok_f & np.isfinite(bwd[..., 0]))[..., None]
        out: FloatArray = np.where(ok_f[..., None], fwd, bwd)
        central = fwd + bwd
        central *= 0.5
        np.copyto(out, central, where=both)
        return out

    n = cross(diff(1), diff(0))
    n = _unit(n)
    flip = np.sum(n * smooth, axis=-1) > 0  # towards the camera (the optical centre is the origin)
    n[flip] *= -1.0
    return n


_YZX = np.array([1, 2, 0])
_ZXY = np.array([2, 0, 1])


def _cross_pairs(e: FloatArray) -> FloatArray:
    """Cross products (K, 3) of the pairs (K, 2, 3): ``e[:, 0] x e[:, 1]``, the same products and differences as :func:`cross`."""
    r1, r2 = e[..., _YZX], e[..., _ZXY]
    out: FloatArray = r1[:, 0] * r2[:, 1]
    out -= r2[:, 0] * r1[:, 1]
    return out


def _fit_plane(pn: FloatArray, scored: FloatArray, rng: np.random.Generator, params: SurfaceParams) -> _Model | None:
    """The best plane on the points and normals ``pn`` (2, N, 3), hypotheses scored on ``scored`` (2, M, 3); None when degenerate.

    Every hypothesis (3 random points) is scored at once: (M, K) point-to-plane distances and
    normal alignments, M points by K hypotheses.
    """
    p = pn[0]
    cos_tol = math.cos(math.radians(params.normal_deg))
    idx = rng.integers(0, len(p), size=(params.plane_iterations, 3))
    tri = p[idx]  # (K, 3, 3): a, b, c of each hypothesis
    normals = _cross_pairs(tri[:, 1:] - tri[:, :1])  # (b - a) x (c - a)
    length = np.sqrt((normals * normals).sum(axis=1))  # np.linalg.norm's sum, in its order
    a = tri[:, 0]
    good = length > 1e-9
    if not good.all():
        if not good.any():
            return None
        normals, length, a = normals[good], length[good], a[good]
    normals /= np.maximum(length, _EPS)[:, None]
    dist = scored[0] @ normals.T
    dist -= (a * normals).sum(axis=1)
    np.abs(dist, out=dist)
    hit = dist < params.distance_m
    align = scored[1] @ normals.T
    np.abs(align, out=align)
    hit &= align > cos_tol
    best = int(np.argmax(np.count_nonzero(hit, axis=0)))
    normal, point = normals[best], a[best]

    def inliers(normal: FloatArray, offset: float) -> tuple[NDArray[np.bool_], int]:
        """Inliers (N,) of the plane n.x + offset = 0 and their count: within distance_m, normal within normal_deg."""
        d, c = pn @ normal  # (2, N): p.normal, n.normal
        d += offset
        inl = np.abs(d) < params.distance_m
        inl &= np.abs(c) > cos_tol
        return inl, int(np.count_nonzero(inl))

    inl, count = inliers(normal, -float(point @ normal))
    for _ in range(2):  # refine by least squares on the inliers
        if count < 3:
            break
        q = p[inl]
        centre = q.mean(axis=0)
        # The least-squares normal: the scatter matrix's least eigenvector (the centred points'
        # last right singular vector, up to rounding; a 3x3 eigh is ~3x cheaper than the N x 3 SVD).
        rel = q - centre
        _, vecs = np.linalg.eigh(rel.T @ rel)
        normal = vecs[:, 0]
        refined, refined_count = inliers(normal, -float(centre @ normal))
        if refined_count < count:
            break
        inl, count, point = refined, refined_count, centre
    if count and float((p[inl] @ normal).sum()) > 0:  # towards the camera at the origin (the sum's sign is the mean's)
        normal = -normal
    return _Model("plane", inl, normal, offset=-float(point @ normal), count=count)


def _circle_fit(xy: FloatArray) -> tuple[FloatArray, float]:
    """Algebraic (Kasa) circle fit to points (N, 2): centre (2,), radius."""
    a = np.empty((len(xy), 3))
    np.multiply(xy, 2.0, out=a[:, :2])
    a[:, 2] = 1.0
    b = (xy * xy).sum(axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = sol[:2]
    return centre, math.sqrt(max(float(sol[2] + centre @ centre), 0.0))


def _cylinder_inliers(pn: FloatArray, axis: FloatArray, centre: FloatArray, radius: float, params: SurfaceParams) -> tuple[NDArray[np.bool_], int]:
    """Inliers (N,) of a cylinder among the points and normals ``pn`` (2, N, 3), and their count.

    Within ``distance_m`` of the surface, the normal within ``normal_deg`` of the radial direction.
    """
    p, n = pn[0], pn[1]
    v = p - centre
    perp = v - np.multiply.outer(v @ axis, axis)
    dist = np.sqrt((perp * perp).sum(axis=1))  # np.linalg.norm's sum, in its order
    cos_r = (n * perp).sum(axis=1)
    cos_r /= np.maximum(dist, _EPS)  # n.radial without the (N, 3) radial
    dist -= radius
    out: NDArray[np.bool_] = np.abs(dist) < params.distance_m
    out &= cos_r > math.cos(math.radians(params.normal_deg))
    return out, int(np.count_nonzero(out))


def _fit_cylinder(pn: FloatArray, scored: FloatArray, rng: np.random.Generator, params: SurfaceParams, need: float = 0.0) -> _Model | None:
    """The best cylinder on the points and normals ``pn`` (2, N, 3), hypotheses scored on ``scored`` (2, M, 3); None when none qualifies.

    ``need``: the caller rejects a cylinder with fewer inliers, so one is dropped as soon as its
    refined inliers are known, before the (costly) arc and residual tests; the random draws are
    the same either way.
    """
    p, n = pn[0], pn[1]
    r_lo, r_hi = params.radius_range_m
    idx = rng.integers(0, len(p), size=(params.cylinder_iterations, 2))
    pair_n = n[idx]  # (K, 2, 3)
    cr = _cross_pairs(pair_n)
    length = np.sqrt((cr * cr).sum(axis=1))
    ok = length > math.sin(math.radians(params.min_normal_angle_deg))
    if not ok.any():
        return None
    pair_p = p[idx]
    if not ok.all():
        pair_p, pair_n, cr, length = pair_p[ok], pair_n[ok], cr[ok], length[ok]
    axes = cr / np.maximum(length, _EPS)[:, None]
    p1, p2, n1, n2 = pair_p[:, 0], pair_p[:, 1], pair_n[:, 0], pair_n[:, 1]
    # Closest points of the lines p1 + t n1 and p2 + s n2 (normals point out: t, s ~ -radius).
    d = p2 - p1
    c12 = (n1 * n2).sum(axis=1)
    det = np.maximum(1.0 - c12 * c12, _EPS)
    d1, d2 = (n1 * d).sum(axis=1), (n2 * d).sum(axis=1)
    t = (d1 - c12 * d2) / det
    s = (c12 * d1 - d2) / det
    radii = 0.5 * (-t - s)
    valid = (t < 0) & (s < 0) & (radii >= r_lo) & (radii <= r_hi)
    if not valid.any():
        return None
    if not valid.all():
        p1, p2, n1, n2, t, s, axes, radii = p1[valid], p2[valid], n1[valid], n2[valid], t[valid], s[valid], axes[valid], radii[valid]
    centres = 0.5 * ((p1 + t[:, None] * n1) + (p2 + s[:, None] * n2))
    ps, ns = scored[0], scored[1]
    # (M, K) matrices, M points by K hypotheses: v = ps - c, along = v.a, perp = v - along a;
    # dist = |perp|, cos_r = n.perp / dist. In place, in the same operation order as the plain
    # expressions, to spare a dozen (M, K) temporaries.
    along = ps @ axes.T
    along -= (centres * axes).sum(axis=1)
    dist = ps @ centres.T
    dist *= -2.0
    dist += (ps * ps).sum(axis=1)[:, None]
    dist += (centres * centres).sum(axis=1)  # |v|^2
    tmp = along * along
    dist -= tmp
    np.maximum(dist, 0.0, out=dist)
    np.sqrt(dist, out=dist)
    cos_r = ns @ centres.T
    np.subtract((ns * ps).sum(axis=1)[:, None], cos_r, out=cos_r)  # n.v
    np.multiply(along, ns @ axes.T, out=tmp)
    cos_r -= tmp
    np.maximum(dist, _EPS, out=tmp)
    cos_r /= tmp
    np.subtract(dist, radii, out=tmp)
    np.abs(tmp, out=tmp)
    hit = tmp < params.distance_m
    hit &= cos_r > math.cos(math.radians(params.normal_deg))
    best = int(np.argmax(np.count_nonzero(hit, axis=0)))
    axis, centre, radius = axes[best], centres[best], float(radii[best])
    inl, count = _cylinder_inliers(pn, axis, centre, radius, params)
    for _ in range(2):  # refine: axis from the normals, centre and radius from a circle fit
        if count < 6:
            break
        nn = n[inl]
        _, vecs = np.linalg.eigh(nn.T @ nn)
        new_axis = vecs[:, 0]
        u = _unit3(cross3(new_axis, _X_AXIS if abs(new_axis[0]) < 0.9 else _Y_AXIS))
        w = cross3(new_axis, u)
        q = p[inl]
        c2, new_radius = _circle_fit(q @ np.stack([u, w], axis=1))
        if not r_lo <= new_radius <= r_hi:
            break
        new_centre = c2[0] * u + c2[1] * w + float((q @ new_axis).mean()) * new_axis
        refined, refined_count = _cylinder_inliers(pn, new_axis, new_centre, new_radius, params)
        if refined_count < count:
            break
        inl, count, axis, centre, radius = refined, refined_count, new_axis, new_centre, new_radius
    if count < need:
        return None
    if _normal_arc_deg(n[inl], axis) < params.min_arc_deg or _normal_residual_deg(p[inl], n[inl], axis, centre) > params.max_normal_residual_deg:
        return None
    return _Model("cylinder", inl, axis.copy(), axis=axis, centre=centre, radius=radius, count=count)


def _quantile(values: FloatArray, q: float) -> float:
    """``np.percentile(values, 100 q)`` (linear interpolation) by a partial sort, without its ~0.1 ms overhead."""
    n = len(values)
    position = q * (n - 1)
    lo = math.floor(position)
    hi = min(lo + 1, n - 1)
    part = np.partition(values, (lo, hi))
    return float(part[lo] + (part[hi] - part[lo]) * (position - lo))


def _normal_residual_deg(points: FloatArray, normals: FloatArray, axis: FloatArray, centre: FloatArray) -> float:
    """75th percentile angle (deg) between normals (N, 3) and the cylinder's radial directions at the points (N, 3)."""
    v = points - centre
    radial = v - np.outer(v @ axis, axis)
    radial = radial / np.maximum(np.linalg.norm(radial, axis=1), _EPS)[:, None]
    cosines = np.clip(np.sum(normals * radial, axis=1), -1.0, 1.0)
    return float(np.degrees(np.arccos(_quantile(cosines, 0.25))))


def _normal_arc_deg(normals: FloatArray, axis: FloatArray) -> float:
    """How far normals (N, 3) turn about ``axis``: their 10th-90th percentile angle span, deg.

    Angles are measured from the normals' mean direction across the axis, so a visible arc (less
    than 180 degrees) never wraps.
    """
    if len(normals) < 3:
        return 0.0
    across = normals - np.outer(normals @ axis, axis)
    mean = across.mean(axis=0)
    if np.linalg.norm(mean) < _EPS:
        return 180.0
    e1 = mean / np.linalg.norm(mean)
    e2 = cross3(axis, e1)
    angles = np.degrees(np.arctan2(across @ e2, across @ e1))
    lo, hi = _quantile(angles, 0.10), _quantile(angles, 0.90)
    return float(hi - lo)


def _largest_region(rows: NDArray[np.int64], cols: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Which of the pixels (rows, cols) belong to their largest 8-connected region (in an image of their bounding box only)."""
    if len(rows) == 0:
        return np.zeros(0, dtype=bool)
    r0, c0 = int(rows.min()), int(cols.min())
    rows, cols = rows - r0, cols - c0
    image = np.zeros((int(rows.max()) + 1, int(cols.max()) + 1), dtype=np.uint8)
    image[rows, cols] = 1
    count, labels, stats, _ = cv2.connectedComponentsWithStats(image, connectivity=8)
    if count <= 1:
        return np.zeros(len(rows), dtype=bool)
    if count == 2:  # one region: all of them
        return np.ones(len(rows), dtype=bool)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    out: NDArray[np.bool_] = labels[rows, cols] == best
    return out


def _hull_2d(xy: FloatArray) -> NDArray[np.int64]:
    """Indices of the convex hull (ordered counter-clockwise in the given coordinates) of points (N, 2)."""
    if len(xy) < 3:
        return np.arange(len(xy), dtype=np.int64)
    scale = max(float(np.ptp(xy, axis=0).max()), _EPS)
    pts = ((xy - xy.min(axis=0)) / scale * 1e6).astype(np.float32)
    hull = cv2.convexHull(pts, returnPoints=False, clockwise=False)
    return np.asarray(hull, dtype=np.int64).reshape(-1)


def _basis(normal: FloatArray) -> tuple[FloatArray, FloatArray]:
    u = _unit3(cross3(normal, np.array([1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])))
    return u, cross3(normal, u)


def _surface(model: _Model, points_c: FloatArray, pixels: NDArray[np.int64], frame: RGBDFrame, colour: str, surface_id: int) -> DetectedSurface:
    """The :class:`DetectedSurface` (world frame) of a model's inlier points (N, 3, camera frame)."""
    rot, trans = frame.T_world_camera[:3, :3], frame.T_world_camera[:3, 3]
    world = points_c @ rot.T + trans
    centroid = world.mean(axis=0)
    camera = trans
    if model.kind == "plane":
        normal = rot @ model.normal
        if normal @ (camera - centroid) < 0:
            normal = -normal
        u, v = _basis(normal)
        rel = world - centroid
        xy = np.column_stack([rel @ u, rel @ v])
        hull = _hull_2d(xy)
        boundary = centroid + xy[hull, :1] * u + xy[hull, 1:] * v
        return DetectedSurface(surface_id, colour, "plane", world, pixels, centroid, normal, boundary=boundary)
    assert model.axis is not None
    assert model.centre is not None
    axis = rot @ model.axis
    centre = rot @ model.centre + trans
    rel = world - centre
    along = rel @ axis
    radial_c = centroid - centre - float((centroid - centre) @ axis) * axis
    e1 = _unit3(radial_c) if np.linalg.norm(radial_c) > _EPS else _basis(axis)[0]
    e2 = cross3(axis, e1)
    theta = np.arctan2(rel @ e2, rel @ e1)
    unrolled = np.column_stack([model.radius * theta, along])
    hull = _hull_2d(unrolled)
    th, t = theta[hull], along[hull]
    boundary = centre + t[:, None] * axis + model.radius * (np.cos(th)[:, None] * e1 + np.sin(th)[:, None] * e2)
    normal = e1
    return DetectedSurface(surface_id, colour, "cylinder", world, pixels, centroid, normal, axis=axis, radius=model.radius, boundary=boundary)


def detect_surfaces(
    frame: RGBDFrame,
    cluster: ColourCluster,
    params: SurfaceParams = DEFAULT_PARAMS,
    rng: np.random.Generator | None = None,
    first_id: int = 0,
) -> list[DetectedSurface]:
    """Planes and cylinders in one colour cluster (see the module docstring).

    Args:
        frame: the capture; ``frame.depth`` (H, W) metres, NaN invalid.
        cluster: the colour cluster; its ``mask`` must be (H, W).
        params: the thresholds.
        rng: the random generator (default: seeded from ``params.seed``).
        first_id: ``id`` of the first surface returned (the rest count up).

    Returns:
        The surfaces, world frame (m), in the order found; empty for an empty cluster or frame.
    """
    rng = rng if rng is not None else np.random.default_rng(params.seed)
    mask = np.asarray(cluster.mask, dtype=bool)
    if mask.shape != frame.depth.shape:
        raise ValueError(f"cluster mask is {mask.shape}, depth is {frame.depth.shape}")
    mask = mask & np.isfinite(frame.depth)
    if np.count_nonzero(mask) < params.min_points:
        return []
    # The mask's bounding box from its row and column projections (cheaper than np.nonzero).
    rows_any, cols_any = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    pad = params.smooth_px + params.normal_step_px
    r0, c0 = max(int(rows_any[0]) - pad, 0), max(int(cols_any[0]) - pad, 0)
    r1, c1 = min(int(rows_any[-1]) + pad + 1, mask.shape[0]), min(int(cols_any[-1]) + pad + 1, mask.shape[1])
    depth = frame.depth[r0:r1, c0:c1]
    crop = _depth_cut(depth, mask[r0:r1, c0:c1], params)
    k = frame.intrinsics
    uu, vv = np.meshgrid((np.arange(c0, c1) - k.cx) / k.fx, (np.arange(r0, r1) - k.cy) / k.fy)
    z = np.asarray(depth, dtype=np.float64)
    points = np.stack([uu * z, vv * z, z], axis=-1)  # the crop's points, optical frame, m
    count, labels, stats, _ = cv2.connectedComponentsWithStats(crop.astype(np.uint8), connectivity=8)
    surfaces: list[DetectedSurface] = []
    for label in range(1, count):
        # The component's area and bounding box from cv2's stats: no full-crop pass per label.
        x, y, width, height, area = (int(v) for v in stats[label])
        if area < params.min_points:
            continue
        box = (slice(y, y + height), slice(x, x + width))
        sub_mask = labels[box] == label
        normals = _normals(points[box], sub_mask, params)
        rr, ccs = np.nonzero(sub_mask & np.isfinite(normals[..., 0]))
        pn = np.stack([points[box][rr, ccs], normals[rr, ccs]])  # (2, N, 3): the live points and their normals
        home = np.arange(len(rr))  # each live point's index into rr, ccs
        for _ in range(params.max_surfaces):
            live = pn.shape[1]
            if live < params.min_points:
                break
            m = min(params.score_points, live)
            sub = rng.choice(live, size=m, replace=False)
            # Scored on the subsample; a subsample of every point is a permutation of them, whose
            # inlier counts are those of the points in their order (the draw still advances the stream).
            scored = pn[:, sub] if m < live else pn
            plane = _fit_plane(pn, scored, rng, params)
            n_plane = plane.count if plane is not None else 0
            # A cylinder must beat the plane by cylinder_gain: impossible when the plane explains enough.
            hopeless = live < params.cylinder_gain * n_plane
            need = max(params.min_points, params.cylinder_gain * n_plane)
            cylinder = None if hopeless else _fit_cylinder(pn, scored, rng, params, need)
            best = plane
            if cylinder is not None and cylinder.count >= params.min_points and cylinder.count >= params.cylinder_gain * n_plane:
                best = cylinder
            if best is None or best.count < params.min_points:
                break
            chosen = np.flatnonzero(best.inliers)
            taken = home[chosen]
            region = _largest_region(rr[taken], ccs[taken])
            if np.count_nonzero(region) < params.min_points:
                break
            chosen, taken = chosen[region], taken[region]
            pixels = np.column_stack([rr[taken] + (box[0].start + r0), ccs[taken] + (box[1].start + c0)])
            surfaces.append(_surface(best, pn[0, chosen], pixels, frame, cluster.colour, first_id + len(surfaces)))
            keep = np.ones(live, dtype=bool)
            keep[chosen] = False
            pn, home = pn[:, keep], home[keep]
    return surfaces


def detect_all_surfaces(
    frame: RGBDFrame,
    clusters: Sequence[ColourCluster],
    params: SurfaceParams = DEFAULT_PARAMS,
    rng: np.random.Generator | None = None,
) -> list[DetectedSurface]:
    """:func:`detect_surfaces` over several clusters with one generator, ids numbered 0.. across them."""
    rng = rng if rng is not None else np.random.default_rng(params.seed)
    out: list[DetectedSurface] = []
    for cluster in clusters:
        out.extend(detect_surfaces(frame, cluster, params, rng, first_id=len(out)))
    return out
