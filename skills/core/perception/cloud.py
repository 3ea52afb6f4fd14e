"""Point-cloud primitives both papers' pipelines can use: a pass-through box, a RANSAC plane, Euclidean clusters.

Pure functions of their arguments: points in, masks, planes and index arrays out; no input is
modified. Points are (N, 3) float64 in any one frame (the callers use the world frame, z up,
metres); every distance is in that frame's unit (metres).

- :func:`crop_box`: the pass-through filter, an axis-aligned box (PCL's ``PassThrough`` on x, y and z).
- :func:`fit_plane`: the dominant plane by 3-point RANSAC on a seeded subsample, refitted to every
  inlier by least squares; serial numpy, reproducible for a seed (open3d's parallel
  ``segment_plane`` is not, see the function).
- :func:`convex_hull_xy`: the x-y convex hull of points (a footprint), qhull.
- :func:`euclidean_clusters`: PCL's Euclidean cluster extraction: connected components of the
  graph joining points closer than a tolerance (a scipy ``cKDTree`` and
  ``scipy.sparse.csgraph.connected_components``; the same partition as DBSCAN with
  ``min_points=1``), optionally with the z axis scaled before measuring distances.

scipy's spatial and graph modules are imported inside :func:`euclidean_clusters`, so importing this
module stays light.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from clutterbt.backends.polygons import convex_hull
from numpy.typing import NDArray

__all__ = ["Plane", "convex_hull_xy", "crop_box", "euclidean_clusters", "fit_plane"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]


def crop_box(points: FloatArray, lower: tuple[float, float, float], upper: tuple[float, float, float]) -> BoolArray:
    """Which points (N, 3) lie in the closed axis-aligned box ``lower <= p <= upper`` (per axis, same frame and unit): (N,) bool."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    inside: BoolArray = np.all((pts >= np.asarray(lower)) & (pts <= np.asarray(upper)), axis=1)
    return inside


@dataclass(frozen=True)
class Plane:
    """A plane ``normal . p + offset = 0``.

    Attributes:
        normal: (3,) unit normal; :func:`fit_plane` orients it to the ``up`` it is given.
        offset: m (``-normal . p`` for any point ``p`` on the plane).
    """

    normal: FloatArray
    offset: float

    def signed_distance(self, points: FloatArray) -> FloatArray:
        """(N,) signed distance of points (N, 3) from the plane, positive on the normal's side, m."""
        distance: FloatArray = np.asarray(points, dtype=np.float64).reshape(-1, 3) @ self.normal + self.offset
        return distance

    def height_at(self, xy: tuple[float, float]) -> float:
        """The plane's z over the point ``xy`` (needs a normal with a z component), m."""
        a, b, c = (float(v) for v in self.normal)
        if abs(c) < 1e-9:
            raise ValueError("the plane is vertical: it has no height over a point")
        return -(a * xy[0] + b * xy[1] + self.offset) / c

    def tilt_deg(self, up: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> float:
        """Angle between the normal and ``up`` (a unit vector), degrees."""
        return float(np.degrees(np.arccos(np.clip(abs(float(self.normal @ np.asarray(up))), 0.0, 1.0))))


def _refit(points: FloatArray) -> tuple[FloatArray, float]:
    """Least-squares plane (unit normal, offset) through points (N >= 3, 3): the centroid and the scatter's least eigenvector.

    The eigenvector of the 3x3 scatter matrix is the SVD's least singular direction, at a
    fraction of the cost for a large N.
    """
    centroid = points.mean(axis=0)
    centred = points - centroid
    _, vectors = np.linalg.eigh(centred.T @ centred)
    normal = vectors[:, 0] / np.linalg.norm(vectors[:, 0])
    return normal, float(-normal @ centroid)


def fit_plane(
    points: FloatArray,
    *,
    distance_m: float,
    iterations: int = 100,
    max_points: int = 10000,
    seed: int = 0,
    up: tuple[float, float, float] = (0.0, 0.0, 1.0),
) -> tuple[Plane, BoolArray]:
    """The dominant plane of a cloud by RANSAC, and which points are its inliers.

    3-point RANSAC in numpy: ``iterations`` hypotheses (three distinct points each) drawn from a
    subsample of at most ``max_points`` points, both with ``numpy.random.default_rng(seed)``; the
    hypothesis with the most subsample points within ``distance_m`` wins (the first drawn among
    equals). Its model is then refitted by least squares to every point of the full cloud
    within ``distance_m`` of it, twice, and the inliers are counted on the full cloud.

    Why not open3d's ``segment_plane``: it runs its hypotheses on parallel threads and is not
    reproducible under a seed (``open3d.utility.random.seed``) on a multi-core machine: the
    same cloud and seed gave three different planes in eight calls (open3d 0.20, 2 cores), and
    the project's runs are deterministic for a seed. This is the same algorithm, serial.

    Args:
        points: (N, 3), N >= 3, m.
        distance_m: inlier distance, m.
        iterations: RANSAC hypotheses (>= 1).
        max_points: subsample size for the hypotheses' scoring (the refit uses every point).
        seed: seeds the subsample and the hypotheses.
        up: the normal is oriented to have a non-negative component along this direction.

    Returns:
        The plane (normal towards ``up``) and the (N,) inlier mask.

    Raises:
        ValueError: fewer than 3 points, a non-positive distance or no iterations.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(pts) < 3:
        raise ValueError(f"a plane needs at least 3 points, got {len(pts)}")
    if distance_m <= 0.0:
        raise ValueError(f"distance_m must be > 0, got {distance_m}")
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    rng = np.random.default_rng(seed)
    sample = pts if len(pts) <= max_points else pts[np.sort(rng.choice(len(pts), size=max_points, replace=False))]
    picks = np.stack([rng.choice(len(sample), size=3, replace=False) for _ in range(iterations)])
    a, b, c = sample[picks[:, 0]], sample[picks[:, 1]], sample[picks[:, 2]]
    normals = np.cross(b - a, c - a)
    lengths = np.linalg.norm(normals, axis=1)
    usable = lengths > 1e-12  # three collinear points make no plane
    best_normal, best_offset = np.array([0.0, 0.0, 1.0]), -float(np.median(pts[:, 2]))
    if np.any(usable):
        normals = normals[usable] / lengths[usable, None]
        offsets = -np.einsum("ij,ij->i", normals, a[usable])
        scores = np.count_nonzero(np.abs(sample @ normals.T + offsets) <= distance_m, axis=0)  # (max_points, iterations) at once
        winner = int(np.argmax(scores))
        best_normal, best_offset = normals[winner], float(offsets[winner])
    normal, offset = best_normal, best_offset
    inliers = np.abs(pts @ normal + offset) <= distance_m
    for _ in range(2):
        if int(inliers.sum()) < 3:
            break
        normal, offset = _refit(pts[inliers])
        inliers = np.abs(pts @ normal + offset) <= distance_m
    if float(normal @ np.asarray(up, dtype=np.float64)) < 0.0:
        normal, offset = -normal, -offset
    return Plane(normal, offset), inliers


def convex_hull_xy(points: FloatArray) -> FloatArray:
    """The convex hull (K, 2), counter-clockwise, of the x-y of points (N, >= 2), m: qhull (scipy).

    Degenerate inputs (fewer than 3 points, all collinear) fall back to
    :func:`clutterbt.backends.polygons.convex_hull`, which returns them sorted and deduplicated.
    """
    from scipy.spatial import ConvexHull, QhullError  # noqa: PLC0415 - loaded when first used

    xy = np.asarray(points, dtype=np.float64).reshape(len(points), -1)[:, :2]
    if len(xy) >= 3:
        try:
            hull = ConvexHull(xy)
        except QhullError:
            pass
        else:
            vertices: FloatArray = xy[hull.vertices]  # 2-D hulls come counter-clockwise
            return vertices
    return convex_hull(xy)


def euclidean_clusters(points: FloatArray, *, tolerance_m: float, min_points: int = 1, z_scale: float = 1.0) -> tuple[IntArray, ...]:
    """Euclidean cluster extraction: the connected components of points closer than ``tolerance_m``.

    Two points are neighbours when ``sqrt(dx^2 + dy^2 + (z_scale * dz)^2) <= tolerance_m``;
    ``z_scale = 1`` is plain Euclidean clustering (PCL's ``EuclideanClusterExtraction``), ``0``
    clusters the points' x-y projection (connectivity in the plane below them). A cluster is a
    connected component of the neighbour graph with at least ``min_points`` points.

    Args:
        points: (N, 3), m.
        tolerance_m: the neighbour distance, m (> 0).
        min_points: smallest cluster kept (>= 1).
        z_scale: factor on z before measuring distances (>= 0).

    Returns:
        One sorted index array into ``points`` per cluster, largest first (equal sizes: by their
        smallest index), so the result is a function of the points and their order alone.
    """
    from scipy.sparse import coo_matrix  # noqa: PLC0415 - scipy's submodules load in ~0.1 s: when clustering, not on import
    from scipy.sparse.csgraph import connected_components  # noqa: PLC0415
    from scipy.spatial import cKDTree  # noqa: PLC0415

    if tolerance_m <= 0.0:
        raise ValueError(f"tolerance_m must be > 0, got {tolerance_m}")
    if min_points < 1:
        raise ValueError(f"min_points must be >= 1, got {min_points}")
    if z_scale < 0.0:
        raise ValueError(f"z_scale must be >= 0, got {z_scale}")
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = len(pts)
    if n == 0:
        return ()
    scaled = pts[:, :2] if z_scale == 0.0 else pts * np.array([1.0, 1.0, z_scale])
    pairs = cKDTree(scaled).query_pairs(tolerance_m, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    order = np.argsort(labels, kind="stable")
    bounds = np.flatnonzero(np.diff(labels[order])) + 1
    groups = [np.asarray(g, dtype=np.intp) for g in np.split(order, bounds) if len(g) >= min_points]
    groups.sort(key=lambda g: (-len(g), int(g[0])))
    return tuple(groups)
