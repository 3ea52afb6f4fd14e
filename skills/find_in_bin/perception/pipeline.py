"""Paper A's object placement estimation end to end (Sec. III): one RGB-D frame -> a SceneEstimate.

:func:`estimate_scene` chains the stages, each a pure function of its own module:

1. ``mask``: :func:`.colour.container_cloud`, the valid-depth pixels that see the container's
   contents (their world points are the estimate's ``cloud``).
2. ``colour``: :func:`.colour.colour_clusters`, those pixels split by database colour (HSV).
3. ``surfaces``: :func:`.surfaces.detect_all_surfaces`, RANSAC planes and cylinders per cluster.
4. ``occlusion``: per surface, :func:`.occlusion.is_occluded` (Fig. 7; all at once, :func:`.occlusion.occluded_surfaces`), with the container mask
   as the region where an occluder may be (the bin's wall and the table are not objects). The
   ``no_occlusion_aware`` baseline (Sec. III-D) skips the check: every surface is un-occluded.
5. ``identify``: un-occluded surfaces get their generic shape fits (:func:`.shapes.fit_surface`)
   and Eq. 1-2; occluded ones their visible extent (plane: the minimum bounding rectangle of the
   points in their plane, :func:`.shapes.visible_extent_mm`; cylinder: (diameter, visible length
   along the axis)) and the uniform set of Eq. 3 (:func:`.identify.surface_probabilities`).
6. ``objects``: :func:`.objects.cluster_surfaces` (< 10 mm, < 90 deg + tolerance, convex corner),
   then per object :func:`.identify.object_probabilities` (Eq. 4 for one surface, Eq. 5 for two,
   its generalisation beyond; virtual models folded onto real objects) and
   :func:`.objects.object_pose_extent`.

An object none of whose surfaces matches any surface model (empty distribution: say an
un-occluded surface whose shape fits all fail) is left out of ``SceneEstimate.objects``, so every
reported object's probabilities sum to 1; its points stay in the ``cloud`` (sweep planning sees it).

Bad frames: a frame with no valid depth, or whose container holds nothing, gives an empty estimate
(no objects, an empty (0, 3) cloud or the container's few points). Problems with the frame itself
that the pipeline detects (a non-finite or non-rigid ``T_world_camera``, non-finite intrinsics,
negative or infinite depth) raise :class:`PerceptionError` with a one-line message, as does a
stage that refuses its input (its ``ValueError`` is wrapped, naming the stage).

Reads only the frame, its camera model, the workspace's container and table, and the object
database; never the simulator.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
from clutterbt.backends.objectdb import ObjectDatabase, load_blocks
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import Workspace
from clutterbt.skills.find_in_bin.perception.colour import colour_clusters, container_cloud
from clutterbt.skills.find_in_bin.perception.identify import (
    MAX_SIZE_DIFF_MM,
    object_probabilities,
    occluded_surface_probabilities,
    surface_probabilities,
)
from clutterbt.skills.find_in_bin.perception.objects import (
    DEFAULT_ANGLE_TOL_DEG,
    DEFAULT_CONVEX_TOL_MM,
    DEFAULT_MAX_ANGLE_DEG,
    DEFAULT_MAX_GAP_MM,
    cluster_surfaces,
    object_pose_extent,
)
from clutterbt.skills.find_in_bin.perception.occlusion import (
    DEFAULT_DEPTH_MARGIN_MM,
    DEFAULT_MIN_FRACTION,
    DEFAULT_RING_MM,
    DEFAULT_SPACING_MM,
    cylinder_axis_point,
    occluded_surfaces,
)
from clutterbt.skills.find_in_bin.perception.shapes import (
    MIN_AREA_RATIO,
    MIN_SOLIDITY,
    fit_surface,
    plane_frame,
    project_to_plane_mm,
    unroll_cylinder_mm,
    visible_extent_mm,
)
from clutterbt.skills.find_in_bin.perception.surfaces import SurfaceParams, detect_all_surfaces
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface, ObjectEstimate, SceneEstimate, SurfaceIdentity

__all__ = ["METHODS", "STAGES", "PerceptionError", "PerceptionParams", "default_db", "estimate_scene", "identification_db", "visible_size_mm"]

METHODS: tuple[str, ...] = ("proposed", "no_occlusion_aware")
"""The identification methods of Sec. III-D."""

STAGES: tuple[str, ...] = ("mask", "colour", "surfaces", "occlusion", "identify", "objects")
"""The keys :func:`estimate_scene` fills in its ``timings`` dict, in pipeline order."""


class PerceptionError(ValueError):
    """A frame (or a parameter) the pipeline cannot estimate a scene from; the message says why."""


@dataclass(frozen=True)
class PerceptionParams:
    """Every stage's thresholds in one place; defaults are the paper's (or the stage's documented ones).

    Attributes:
        mask_margin_m: slack of the container volume test, m: 5 mm.
        surface_clearance_m: points this close above the bowl's inner surface are the bowl, m: 4 mm.
        table_clearance_m: points below this height are the table, m: 5 mm.
        min_saturation: less saturated pixels are grey, in [0, 1]: 0.35.
        min_value: darker pixels are shadows, in [0, 1]: 0.15.
        max_hue_distance_deg: largest hue distance to a database colour, deg: 25.
        opening_px: morphological opening of each colour mask, px: 3.
        min_cluster_pixels: smallest colour cluster kept, px: 20.
        surfaces: the RANSAC surface fitting's thresholds (:class:`.surfaces.SurfaceParams`).
        ring_mm: offset of the occlusion ring outside a surface's boundary, mm: 6.
        depth_margin_mm: a ring point is obstructed when something is this much in front, mm: 10.
        min_occluded_fraction: occluded when more than this fraction of the ring is obstructed: 0.1.
        ring_spacing_mm: spacing of the ring's points, mm: 2.
        min_area_ratio: a generic shape fit is accepted at detected / fitted area >= this (paper: 0.7).
        raster_cell_mm: raster cell of the detected-area measure, mm: 1.
        raster_gap_mm: sampling gaps closed in the detected area, mm: 5.
        min_solidity: a region whose raster area is this much of its hull's is measured by the hull: 0.8.
        unfitted_by_extent: an un-occluded surface no generic fit accepts gets Eq. 3 over its
            visible extent instead of nothing: True.
        max_size_diff_mm: Eq. 2's size threshold, and Eq. 3's tolerance (paper: 10 mm).
        max_gap_mm: surfaces closer than this may form one object (paper: 10 mm).
        max_angle_deg: nominal bound on the angle between joined surfaces' normals (paper: 90 deg).
        angle_tol_deg: tolerance on that angle for normal noise, deg: 10.
        convex_tol_mm: how far a joined surface may lie in front of the other's plane, mm: 5.
        fold_virtual: fold virtual object models into the real objects they stand for: True.
        colour_prior: identify an object among the models that come in its colour (the database's
            ``colours`` lists; :meth:`~clutterbt.backends.objectdb.ObjectDatabase.in_colour`): True.
            False counts over every model, as paper A's one-colour scenes did (Table I's setting).
    """

    mask_margin_m: float = 0.005
    surface_clearance_m: float = 0.004
    table_clearance_m: float = 0.005
    min_saturation: float = 0.35
    min_value: float = 0.15
    max_hue_distance_deg: float = 25.0
    opening_px: int = 3
    min_cluster_pixels: int = 20
    surfaces: SurfaceParams = field(default_factory=SurfaceParams)
    ring_mm: float = DEFAULT_RING_MM
    depth_margin_mm: float = DEFAULT_DEPTH_MARGIN_MM
    min_occluded_fraction: float = DEFAULT_MIN_FRACTION
    ring_spacing_mm: float = DEFAULT_SPACING_MM
    min_area_ratio: float = MIN_AREA_RATIO
    raster_cell_mm: float = 1.0
    raster_gap_mm: float = 5.0
    min_solidity: float = MIN_SOLIDITY
    unfitted_by_extent: bool = True
    max_size_diff_mm: float = MAX_SIZE_DIFF_MM
    max_gap_mm: float = DEFAULT_MAX_GAP_MM
    max_angle_deg: float = DEFAULT_MAX_ANGLE_DEG
    angle_tol_deg: float = DEFAULT_ANGLE_TOL_DEG
    convex_tol_mm: float = DEFAULT_CONVEX_TOL_MM
    fold_virtual: bool = True
    colour_prior: bool = True


def identification_db(database: ObjectDatabase, colour: str, params: PerceptionParams) -> ObjectDatabase:
    """The database Eq. 4-5 count over for an object of ``colour``: its colour's models with the colour prior, else all."""
    return database.in_colour(colour) if params.colour_prior else database


@functools.lru_cache(maxsize=1)
def default_db() -> ObjectDatabase:
    """The shipped object database, loaded once (it is immutable)."""
    return load_blocks()


def visible_size_mm(surface: DetectedSurface) -> tuple[float, float]:
    """The visible part's two extents (mm), as Eq. 3 compares them with the models (larger first).

    Plane: the (long, short) edges of the minimum bounding rectangle of its points in its plane.
    Cylinder: (diameter = 2 x the fitted radius, visible length along the axis), sorted.
    """
    if surface.kind == "cylinder" and surface.axis is not None and surface.radius is not None:
        uv = unroll_cylinder_mm(surface.points, cylinder_axis_point(surface), surface.axis, surface.radius)
        length = float(np.ptp(uv[:, 1])) if len(uv) else 0.0
        diameter = 2000.0 * float(surface.radius)
        return (max(diameter, length), min(diameter, length))
    frame = plane_frame(surface.centroid, surface.normal)
    return visible_extent_mm(project_to_plane_mm(surface.points, frame))


def _check_frame(frame: RGBDFrame) -> None:
    t = np.asarray(frame.T_world_camera, dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise PerceptionError(f"frame from camera '{frame.camera}': T_world_camera is not finite")
    r = t[:3, :3]
    if not np.allclose(t[3], [0.0, 0.0, 0.0, 1.0], atol=1e-6) or not np.allclose(r.T @ r, np.eye(3), atol=1e-4) or np.linalg.det(r) < 0:
        raise PerceptionError(f"frame from camera '{frame.camera}': T_world_camera is not a rigid transform")
    if not np.all(np.isfinite(np.asarray(frame.K, dtype=np.float64))):
        raise PerceptionError(f"frame from camera '{frame.camera}': the intrinsics are not finite")
    depth = frame.depth
    if np.isinf(depth).any():
        raise PerceptionError(f"frame from camera '{frame.camera}': depth has infinite values (invalid pixels must be NaN)")
    with np.errstate(invalid="ignore"):
        if (depth < 0.0).any():
            raise PerceptionError(f"frame from camera '{frame.camera}': depth has negative values")


def estimate_scene(
    frame: RGBDFrame,
    *,
    workspace: Workspace,
    db: ObjectDatabase | None = None,
    method: str = "proposed",
    params: PerceptionParams = PerceptionParams(),
    timings: dict[str, float] | None = None,
) -> SceneEstimate:
    """Estimate the objects in the container from one RGB-D frame (paper A, Sec. III; module docstring).

    Args:
        frame: the capture (depth in m, NaN where invalid; ``T_world_camera`` 4x4).
        workspace: the backend's workspace: its container (world frame, m) holds the objects, its
            table is not one; it must have a container.
        db: the object database (default: the shipped ``blocks.yaml``).
        method: ``proposed`` (occlusion-aware) or ``no_occlusion_aware`` (the baseline: every
            surface identified by Eq. 1-2 as if un-occluded).
        params: every stage's thresholds.
        timings: when given, filled with each stage's wall time in ms (keys :data:`STAGES`).

    Returns:
        The :class:`SceneEstimate`: objects (ids 0.. in order of their first surface), the
        container's cloud (N, 3) in the world (m), the frame's stamp and the method.

    Raises:
        PerceptionError: an unknown method, a workspace without a container, or a frame the pipeline
            cannot use (module docstring).
    """
    container = workspace.container
    if container is None:
        raise PerceptionError("the workspace has no container: paper A's perception finds the objects inside one")
    if method not in METHODS:
        raise PerceptionError(f"unknown perception method '{method}': use one of {', '.join(METHODS)}")
    _check_frame(frame)
    database = db if db is not None else default_db()
    clock: dict[str, float] = {stage: 0.0 for stage in STAGES}

    @contextmanager
    def stage(name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        except PerceptionError:
            raise
        except (ValueError, np.linalg.LinAlgError) as error:
            raise PerceptionError(f"perception stage '{name}' failed on the frame from camera '{frame.camera}': {error}") from error
        finally:
            clock[name] += (time.perf_counter() - start) * 1000.0

    def finish(objects: tuple[ObjectEstimate, ...], cloud: np.ndarray) -> SceneEstimate:
        if timings is not None:
            timings.update(clock)
        return SceneEstimate(objects=objects, cloud=cloud, stamp=float(frame.stamp), method=method)

    with stage("mask"):
        mask, cloud = container_cloud(
            frame,
            container,
            workspace.table,
            margin_m=params.mask_margin_m,
            surface_clearance_m=params.surface_clearance_m,
            table_clearance_m=params.table_clearance_m,
        )
    if len(cloud) == 0:
        return finish((), cloud)

    with stage("colour"):
        clusters = colour_clusters(
            frame,
            mask,
            database.colours,
            min_saturation=params.min_saturation,
            min_value=params.min_value,
            max_hue_distance_deg=params.max_hue_distance_deg,
            opening_px=params.opening_px,
            min_pixels=params.min_cluster_pixels,
        )
    with stage("surfaces"):
        surfaces = detect_all_surfaces(frame, clusters, params.surfaces)

    with stage("occlusion"):
        if method == "proposed":
            occluded = occluded_surfaces(
                surfaces,
                frame,
                params.ring_mm,
                params.depth_margin_mm,
                params.min_occluded_fraction,
                spacing_mm=params.ring_spacing_mm,
                mask=mask,
            )
        else:
            occluded = [False] * len(surfaces)

    identities: list[SurfaceIdentity] = []
    with stage("identify"):
        for surface, hidden in zip(surfaces, occluded, strict=True):
            fits = (
                ()
                if hidden
                else fit_surface(
                    surface,
                    min_area_ratio=params.min_area_ratio,
                    cell_mm=params.raster_cell_mm,
                    gap_mm=params.raster_gap_mm,
                    min_solidity=params.min_solidity,
                )
            )
            size = visible_size_mm(surface) if hidden or not fits else (0.0, 0.0)
            probabilities = surface_probabilities(
                fits,
                occluded=hidden,
                visible_size_mm=size,
                kind=surface.kind,
                db=database,
                method="proposed" if method == "proposed" else "no_occlusion_aware",
                max_size_diff_mm=params.max_size_diff_mm,
                unfitted_by_extent=params.unfitted_by_extent,
            )
            if not probabilities and fits and not hidden and method == "proposed" and params.unfitted_by_extent:
                # Fits, but no model within the size threshold: the extent fallback (identify's), measured only now.
                probabilities = occluded_surface_probabilities(visible_size_mm(surface), surface.kind, database, params.max_size_diff_mm)
            best_fit = max(fits, key=lambda f: f.area_ratio) if fits else None
            identities.append(SurfaceIdentity(surface=surface, occluded=hidden, fit=best_fit, probabilities=probabilities))

    objects: list[ObjectEstimate] = []
    with stage("objects"):
        groups = cluster_surfaces(
            identities,
            params.max_gap_mm,
            params.max_angle_deg,
            angle_tol_deg=params.angle_tol_deg,
            convex_tol_mm=params.convex_tol_mm,
        )
        for group in groups:
            models = identification_db(database, group[0].surface.colour, params)
            probabilities = object_probabilities([g.probabilities for g in group], models, fold=params.fold_virtual)
            if not probabilities:
                continue
            pose, extent = object_pose_extent(group)
            pixels = np.concatenate([g.surface.pixels for g in group], axis=0).astype(np.int64)
            objects.append(
                ObjectEstimate(
                    id=len(objects),
                    colour=group[0].surface.colour,
                    surfaces=tuple(group),
                    probabilities=probabilities,
                    pose=pose,
                    extent=extent,
                    pixels=pixels,
                )
            )
    return finish(tuple(objects), cloud)
