"""Obstacle extraction from one RGB-D frame's point cloud (paper B, Sec. II-B): the objects standing on the table.

:func:`extract_objects` runs the paper's three steps on the frame's world points (Eq. 4-5:
:meth:`~clutterbt.backends.types.RGBDFrame.points_world`, pixel -> camera -> world through
``T_world_camera``, the eye-to-hand calibration):

1. **Pass-through filter** (:func:`pass_through_box`): keep the points in a box over the
   workspace's table top: x-y inside the top by ``edge_margin_m`` (the table's edge, where depth
   is mixed with the floor's, is left out), z from ``below_m`` under the top (so the table itself
   is in, for the plane fit) to ``above_m`` over it (anything taller than the tallest graspable
   thing is the room, not an obstacle).
2. **RANSAC table-plane removal** (:func:`~clutterbt.skills.core.perception.cloud.fit_plane`,
   3-point RANSAC, seeded; serial numpy because open3d's ``segment_plane`` is not reproducible
   under a seed): the dominant plane of those points is the table; it must
   be within ``max_tilt_deg`` of horizontal and ``max_table_offset_m`` of the workspace's
   ``top_z`` (else :class:`ExtractionError`: something else filled the view). A point belongs to
   an object when it is more than ``min_height_m`` above the fitted plane; points below that, and
   under the plane, are the table (the plane's inliers and its noise).
3. **Euclidean cluster extraction** (:func:`~clutterbt.skills.core.perception.cloud.euclidean_clusters`)
   of the remaining points, after the robot's own points are dropped (``exclude``: the caller's
   robot self-filter, :func:`~clutterbt.skills.core.perception.self_filter.self_filter`, since the
   arm reaches over the table in the camera's view): neighbours closer than
   ``cluster_tolerance_m``, clusters of at least ``min_cluster_points`` points.

Each cluster becomes a :class:`~clutterbt.skills.clear_then_grasp.types.TableObject`: its points,
their mean, its footprint (the convex hull of their x-y, counter-clockwise) and its height above
the fitted plane (paper B's O_h). Objects are numbered largest cluster first.

**Why the clusters are measured in the table plane** (``z_scale = 0``): the overhead camera sees a
tall object's side at a slant, one depth pixel spanning ~1 cm of height there, and a cup's thin
rim is decimated by the sensor's flying-pixel dropout. Plain 3-D Euclidean clustering at a
tolerance no larger than the 1 cm gaps the scenes leave between objects broke objects into 72 extra
clusters over seeds 0-29 (153 objects; most bottles' caps come apart from their bodies, cups'
rims from their insides); measuring only x-y distances kept all but one whole (a cup's rim seen
as two arcs) and merged none. Objects stand side by side on the table, never on one another, so
nothing is lost; ``z_scale = 1`` gives the paper's plain 3-D clustering.

**Why** ``min_height_m`` **is 6 mm, not 1 cm**: the cup's inner bottom is 6-7 mm above the table;
cut at 1 cm, only its rim is left, which the sensor decimates into arcs (6 cups of 34 in two
pieces over seeds 0-29, against 1 at 6 mm). The table's depth noise (sigma 2.4 mm at 1.1 m) puts
0.6 % of its points above 6 mm, scattered: they form no cluster of ``min_cluster_points``, and the
few next to an object widen its footprint by a few millimetres.

**Measured** against the simulator's truth on seeds 0-89 (460 objects; ``clutterbt apf``'s
scenes, the arm at home): 458 found, the two lost 85 % and 100 % hidden under the arm's hand; no
two objects merged; 6 of 113 cups, 0.2-0.35 m off the camera's axis, came as two clusters (the far
rim apart). For the 446 objects at least 90 % in view, the position (the footprint's centroid) is
2.4 mm off on average (~8 mm at the 95th percentile, 12 mm at most: a bottle's far side is at
grazing incidence and missing, so its hull leans towards the camera by 4-10 mm) and the height
0.8 mm (3 mm at most). Objects the hand half hides are off by up to 3.5 cm, as their visible part is.

Reads only the frame, the workspace's table and what the caller excludes; never the simulator.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import TableGeometry
from clutterbt.skills.clear_then_grasp.types import FloatArray, TableObject
from clutterbt.skills.core.perception.cloud import Plane, convex_hull_xy, crop_box, euclidean_clusters, fit_plane
from numpy.typing import NDArray

__all__ = ["DEFAULT_PARAMS", "Exclude", "Extraction", "ExtractionError", "ExtractionParams", "extract_objects", "pass_through_box", "table_object"]

BoolArray = NDArray[np.bool_]

Exclude = Callable[[FloatArray], BoolArray]
"""A filter of points (N, 3), world frame, m -> (N,) bool, True for points to drop (the robot's own)."""


class ExtractionError(ValueError):
    """A frame the table's objects cannot be extracted from (no table in view, a plane that is not the table); the message says why."""


@dataclass(frozen=True)
class ExtractionParams:
    """The thresholds of :func:`extract_objects` (defaults for the table world's overhead Kinect V2, 1.1 m above the table).

    Attributes:
        edge_margin_m: pass-through: x-y at least this far inside the table top's edges, m: 1 cm.
        below_m: pass-through: from this far under the table top, m: 3 cm (the table's depth
            noise is 2.4 mm; the plane fit needs the table in).
        above_m: pass-through: up to this far over the table top, m: 40 cm (the tallest class, the
            bottle, is 21 cm; the scenes' boxes at most 29 cm).
        plane_distance_m: RANSAC inlier distance, m: 6 mm (2.5 sigma of the depth noise at 1.1 m).
        plane_iterations: RANSAC hypotheses: 100 (the table is > 90 % of the points: 3 random
            points are all on it with probability > 0.7, so 100 tries all miss it with p < 1e-50).
        plane_max_points: RANSAC scores its hypotheses on a seeded subsample of this many points:
            10000 (of the ~108k in the box; the refit uses them all).
        max_tilt_deg: the plane's normal must be within this of the world's z, deg: 10.
        max_table_offset_m: the plane must pass within this of the table's ``top_z`` at the top's
            centre, m: 3 cm.
        min_height_m: a point is an object's when more than this above the plane, m: 6 mm (see the
            module docstring).
        cluster_tolerance_m: Euclidean clustering's neighbour distance, m: 1 cm (the depth pixels
            are ~3 mm apart on the table; the scenes leave at least 1 cm between footprints).
        z_scale: weight of z in the clustering distance: 0, distances in the table plane (see the
            module docstring); 1 is plain 3-D Euclidean clustering.
        min_cluster_points: smallest cluster that is an object: 30 points (the least an object
            gave is ~100, a bottle seen from above; table-noise specks give a few).
        height_quantile: an object's height is this quantile of its points' heights above the
            plane: 0.9. The highest point rides the depth noise's tail (+6 mm on average over seeds
            0-29); the 0.9 quantile is within 0.8 mm of the true top on average (2.6 mm at most,
            objects at least 90 % visible). It would miss a top feature with fewer than a tenth
            of the object's points (a bottle's cap has a quarter).
        seed: seeds RANSAC.
    """

    edge_margin_m: float = 0.01
    below_m: float = 0.03
    above_m: float = 0.40
    plane_distance_m: float = 0.006
    plane_iterations: int = 100
    plane_max_points: int = 10000
    max_tilt_deg: float = 10.0
    max_table_offset_m: float = 0.03
    min_height_m: float = 0.006
    cluster_tolerance_m: float = 0.01
    z_scale: float = 0.0
    min_cluster_points: int = 30
    height_quantile: float = 0.9
    seed: int = 0


DEFAULT_PARAMS = ExtractionParams()


@dataclass(frozen=True)
class Extraction:
    """What :func:`extract_objects` found in a frame.

    Attributes:
        objects: the clusters on the table as objects, largest first (``id`` = index); unlabelled.
        plane: the fitted table plane (world frame, normal up).
        table_z: the plane's height at the table top's centre, m (world z).
        box: the pass-through box ``(lower, upper)``, world frame, m.
        counts: points at each step: ``valid`` (finite depth), ``box`` (pass-through), ``table``
            (at or under ``min_height_m``), ``robot`` (excluded), ``clustered`` (in an object).
    """

    objects: tuple[TableObject, ...]
    plane: Plane
    table_z: float
    box: tuple[tuple[float, float, float], tuple[float, float, float]]
    counts: dict[str, int]


def pass_through_box(
    table: TableGeometry, params: ExtractionParams = DEFAULT_PARAMS
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The pass-through box ``(lower, upper)`` over the table top (world frame, m; see :class:`ExtractionParams`)."""
    (cx, cy), (sx, sy) = table.center_xy, table.size_xy
    hx, hy = sx / 2.0 - params.edge_margin_m, sy / 2.0 - params.edge_margin_m
    if hx <= 0.0 or hy <= 0.0:
        raise ExtractionError(f"edge_margin_m {params.edge_margin_m} leaves nothing of a {sx} x {sy} m table top")
    return (cx - hx, cy - hy, table.top_z - params.below_m), (cx + hx, cy + hy, table.top_z + params.above_m)


def table_object(index: int, points: FloatArray, plane: Plane, height_quantile: float = DEFAULT_PARAMS.height_quantile) -> TableObject:
    """A :class:`TableObject` of one cluster's points (N >= 1, 3), world frame, m: mean, x-y hull, height above ``plane``."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    heights = plane.signed_distance(pts)
    return TableObject(
        id=index,
        points=pts,
        centroid=pts.mean(axis=0),
        footprint=convex_hull_xy(pts),
        height=float(np.quantile(heights, height_quantile)),
    )


def extract_objects(
    frame: RGBDFrame, table: TableGeometry, params: ExtractionParams = DEFAULT_PARAMS, *, exclude: Exclude | None = None
) -> Extraction:
    """The objects standing on ``table`` in ``frame`` (the module docstring gives the steps).

    Args:
        frame: one RGB-D capture (its depth, ``intrinsics`` and ``T_world_camera`` are used).
        table: the workspace's table top (the pass-through box and the plane check).
        params: the thresholds.
        exclude: drops points (N, 3) -> (N,) True, world frame; applied to the points above the
            table only (the robot self-filter). None keeps them all.

    Returns:
        The objects, the plane and the step counts.

    Raises:
        ExtractionError: fewer than 3 points in the pass-through box, or a fitted plane too tilted
            or too far from ``table.top_z`` to be the table.
    """
    points, _ = frame.points_world()
    lower, upper = pass_through_box(table, params)
    boxed = points[crop_box(points, lower, upper)]
    counts = {"valid": len(points), "box": len(boxed)}
    if len(boxed) < 3:
        raise ExtractionError(f"only {len(boxed)} points over the table top: the camera does not see the table")
    plane, _ = fit_plane(
        boxed, distance_m=params.plane_distance_m, iterations=params.plane_iterations, max_points=params.plane_max_points, seed=params.seed
    )
    tilt = plane.tilt_deg()
    if tilt > params.max_tilt_deg:
        raise ExtractionError(f"the dominant plane is tilted {tilt:.1f} deg from horizontal (at most {params.max_tilt_deg:g}): it is not the table")
    table_z = plane.height_at(table.center_xy)
    if abs(table_z - table.top_z) > params.max_table_offset_m:
        raise ExtractionError(
            f"the dominant plane is at z = {table_z:.3f} m, the table top at {table.top_z:.3f} m (at most {params.max_table_offset_m:g} m apart): it is not the table"
        )
    above = boxed[plane.signed_distance(boxed) > params.min_height_m]
    counts["table"] = len(boxed) - len(above)
    if exclude is not None and len(above):
        dropped = np.asarray(exclude(above), dtype=bool)
        counts["robot"] = int(dropped.sum())
        above = above[~dropped]
    else:
        counts["robot"] = 0
    clusters = euclidean_clusters(above, tolerance_m=params.cluster_tolerance_m, min_points=params.min_cluster_points, z_scale=params.z_scale)
    objects = tuple(table_object(i, above[idx], plane, params.height_quantile) for i, idx in enumerate(clusters))
    counts["clustered"] = int(sum(len(idx) for idx in clusters))
    return Extraction(objects=objects, plane=plane, table_z=table_z, box=(lower, upper), counts=counts)
