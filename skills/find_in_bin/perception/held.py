"""Identify the object held on the suction nozzle, for paper A's verification after a lift (Sec. IV-A, Fig. 12).

After a suction lift "the robot verifies the object by observing two different surfaces to see if
they correspond to those of the model of the target object". The robot presents the held object
to the head camera (typically twice, wrist turned 90 degrees between the captures, so that each
view shows a different face); this module is the perception half:

- :func:`held_mask`: the pixels that may see the held object — valid depth whose world points lie
  within a ball around where the object should be (the tool pose plus half the object's size along
  the nozzle axis, :func:`held_object_centre`). It replaces the bin pipeline's container mask.
- :func:`identify_held`: one frame -> a :class:`HeldView`: colour clusters in that mask, RANSAC
  surfaces, the dominant colour's surfaces kept, generic shape fits and Eq. 1-2 per surface, Eq. 4-5
  over the view's surfaces.
- :func:`verify_held`: several views -> a :class:`Verification`: the views combined as independent
  evidence, and the decision (enough surfaces, right colour, target ranked first and probable).

Differences from the bin pipeline (:func:`.pipeline.estimate_scene`), and why:

- No container: the object is in the air, so the mask is a ball around the expected centre. The
  robot's own links (nozzle, wrist, forearm) fall inside it, but they are grey / unsaturated, so
  :func:`.colour.colour_clusters` (saturation >= ``PerceptionParams.min_saturation``) already drops
  them: they never reach surface detection.
- No occlusion check: the nozzle covers the contact face, which is simply not seen; nothing else
  stands between the camera and a presented object. Every surface is identified as un-occluded
  (Eq. 1-2); one whose generic fits all fail gets Eq. 3 over its visible extent
  (``surface_probabilities(..., unfitted_by_extent=True)``), since what is seen still rules models out.
- No surface clustering into objects: only one object is held. The dominant colour cluster (most
  pixels) is taken as that object and its surfaces form the view; a neighbour in the background is
  far outside the mask anyway, and a second colour inside it (a block stuck to the held one) is
  ignored rather than mixed in.

Pure functions; points in the world frame (m), surface sizes in mm; nothing reads the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from clutterbt.backends.objectdb import ObjectDatabase
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.find_in_bin.perception.colour import colour_clusters, valid_world_points
from clutterbt.skills.find_in_bin.perception.identify import normalise, object_probabilities, surface_probabilities
from clutterbt.skills.find_in_bin.perception.pipeline import PerceptionError, PerceptionParams, default_db, identification_db, visible_size_mm
from clutterbt.skills.find_in_bin.perception.shapes import fit_surface
from clutterbt.skills.find_in_bin.perception.surfaces import detect_all_surfaces
from clutterbt.skills.find_in_bin.perception.types import ColourCluster, SurfaceIdentity
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "DEFAULT_PARAMS",
    "DEFAULT_RADIUS_M",
    "HeldView",
    "Verification",
    "held_mask",
    "held_object_centre",
    "identify_held",
    "verify_held",
]

TOOL_LIP_M = 0.003
"""Points up to this far behind the nozzle tip's plane still count as the held object, m."""

DEFAULT_RADIUS_M = 0.07
"""Radius of the ball around the expected object centre, m. The largest block's half-diagonal is
~37 mm (the 60 x 30 x 30 bar; the 67 mm wedge slope is ~38 mm from its centre), so 70 mm leaves
~30 mm for the uncertainty of the grasp point on the object (suction may take a face off-centre)."""


DEFAULT_PARAMS = PerceptionParams()
"""The bin pipeline's defaults (immutable), the default of :func:`identify_held`."""


@dataclass(frozen=True)
class HeldView:
    """What one presentation of the held object shows.

    Attributes:
        colour: the dominant colour cluster's database colour (the held object's), None when no
            coloured pixels were seen.
        surfaces: that colour's detected surfaces, each identified as un-occluded (Eq. 1-2, or
            Eq. 3 on its visible extent when no generic fit is accepted); a surface none of whose
            models fits keeps an empty distribution.
        probabilities: object model id -> P(O_m | the view's surfaces) (Eq. 4 / 5 / generalised,
            virtual models folded onto the real ones), summing to 1; empty when nothing identified.
    """

    colour: str | None
    surfaces: tuple[SurfaceIdentity, ...] = ()
    probabilities: dict[int, float] = field(default_factory=dict)

    @property
    def identified(self) -> int:
        """The number of surfaces with a non-empty distribution (the ones that are evidence)."""
        return sum(1 for s in self.surfaces if s.probabilities)


@dataclass(frozen=True)
class Verification:
    """The outcome of :func:`verify_held`.

    Attributes:
        verified: whether the held object is the target (every condition met).
        probability: the target model's combined probability, in [0, 1].
        reason: one line: ``verified: ...`` or the first failed condition (surfaces, colour, rank,
            probability).
        combined: object model id -> combined probability over the views, summing to 1 (empty
            when no view identified anything, or when no model explains every view).
        surfaces_seen: identified surfaces summed over the views.
    """

    verified: bool
    probability: float
    reason: str
    combined: dict[int, float]
    surfaces_seen: int


def held_object_centre(tool_pose: ArrayLike, offset_m: float, axis_tool: ArrayLike = (0.0, 0.0, 1.0)) -> NDArray[np.float64]:
    """Where the held object's centre should be: the tool point moved ``offset_m`` along the nozzle axis.

    Args:
        tool_pose: (4, 4) ``T_world_tool``, the pose of the suction tool point (the nozzle tip) in the world, m.
        offset_m: half the object's size along the nozzle axis (the distance from the sucked face to
            the object's centre), m; e.g. 0.025 for a cube.
        axis_tool: (3,) the direction from the nozzle tip into the held object, in the tool frame
            (default: the tool's +z, the approach direction).

    Returns:
        (3,) the expected centre, world, m.
    """
    t = np.asarray(tool_pose, dtype=np.float64)
    axis = np.asarray(axis_tool, dtype=np.float64)
    axis = axis / np.linalg.norm(axis)
    out: NDArray[np.float64] = t[:3, 3] + offset_m * (t[:3, :3] @ axis)
    return out


def held_mask(
    frame: RGBDFrame,
    object_centre: ArrayLike,
    radius_m: float = DEFAULT_RADIUS_M,
    *,
    exclude_below_z: float | None = None,
    tool_pose: ArrayLike | None = None,
    axis_tool: ArrayLike = (0.0, 0.0, 1.0),
    lip_m: float = TOOL_LIP_M,
) -> NDArray[np.bool_]:
    """The (H, W) bool mask of valid-depth pixels whose world points lie within ``radius_m`` of ``object_centre``.

    Replaces the bin pipeline's container mask. With ``tool_pose``, points on the tool's side of the
    nozzle tip's plane are left out: the held object hangs entirely beyond the tip, along the
    nozzle axis, and the nozzle itself may be any colour (the simulated HIRO's is blue, as
    saturated as a blue block, and it out-voted a small red roof once). Other robot links inside
    the ball are grey / unsaturated, so :func:`.colour.colour_clusters` drops them.

    Args:
        frame: the capture (depth in m, NaN where invalid).
        object_centre: (3,) where the held object's centre should be, world, m
            (:func:`held_object_centre`).
        radius_m: the ball's radius, m (> 0).
        exclude_below_z: when given, points at or below this world height (m) are left out too —
            e.g. the bin's rim, when the object is presented just above the clutter.
        tool_pose: (4, 4) ``T_world_tool`` of the nozzle tip, or None (keep the tool's side).
        axis_tool: (3,) the direction from the tip into the held object, in the tool frame.
        lip_m: how far behind the tip plane points still count as the object, m (the seal's
            compliant lip and depth noise).

    Returns:
        (H, W) bool; all False when no depth is valid.

    Raises:
        ValueError: a non-positive or non-finite radius, or a non-finite (3,) centre.
    """
    centre = np.asarray(object_centre, dtype=np.float64).reshape(-1)
    if centre.shape != (3,) or not np.all(np.isfinite(centre)):
        raise ValueError(f"object_centre must be a finite (3,) point in metres, got {np.asarray(object_centre).tolist()}")
    if not (math.isfinite(radius_m) and radius_m > 0.0):
        raise ValueError(f"radius_m must be positive and finite, got {radius_m}")
    points, valid = valid_world_points(frame)
    out = np.zeros(valid.shape, dtype=bool)
    if points.shape[0] == 0:
        return out
    keep = np.sum((points - centre[None, :]) ** 2, axis=1) <= radius_m * radius_m
    if exclude_below_z is not None:
        keep &= points[:, 2] > exclude_below_z
    if tool_pose is not None:
        tool = np.asarray(tool_pose, dtype=np.float64)
        axis = tool[:3, :3] @ np.asarray(axis_tool, dtype=np.float64)
        axis = axis / np.linalg.norm(axis)
        keep &= (points - tool[None, :3, 3]) @ axis > -lip_m
    out[valid] = keep
    return out


def identify_held(
    frame: RGBDFrame,
    object_centre: ArrayLike,
    *,
    db: ObjectDatabase | None = None,
    params: PerceptionParams = DEFAULT_PARAMS,
    radius_m: float = DEFAULT_RADIUS_M,
    exclude_below_z: float | None = None,
    tool_pose: ArrayLike | None = None,
) -> HeldView:
    """Identify the object held on the nozzle from one frame in which it is presented to the camera.

    Stages (module docstring): :func:`held_mask` -> :func:`.colour.colour_clusters` ->
    :func:`.surfaces.detect_all_surfaces` on the dominant colour's cluster -> per surface
    :func:`.shapes.fit_surface` and :func:`.identify.surface_probabilities` (``proposed``,
    un-occluded, Eq. 3 on the visible extent when no fit is accepted) -> object distribution by
    :func:`.identify.object_probabilities` over the view's identified surfaces.

    Args:
        frame: the capture (depth in m, NaN where invalid; ``T_world_camera`` 4x4).
        object_centre: (3,) the expected centre of the held object, world, m.
        db: the object database (default: the shipped ``blocks.yaml``, loaded per call; pass one
            in when calling repeatedly, since the identification tables are cached per database).
        params: the bin pipeline's thresholds (default its defaults); the container, occlusion and
            object-clustering ones are unused.
        radius_m: the held mask's radius, m.
        exclude_below_z: passed to :func:`held_mask`.
        tool_pose: (4, 4) ``T_world_tool`` of the nozzle tip, passed to :func:`held_mask` (the
            tool's side of the tip is not the object); None keeps it.

    Returns:
        The :class:`HeldView`; one with no colour, no surfaces and empty probabilities when
        nothing coloured is seen (no object held, all-NaN depth).

    Raises:
        PerceptionError: a bad centre or radius, or a stage that refuses the frame (its message
            names the stage).
    """
    database = db if db is not None else default_db()
    try:
        mask = held_mask(frame, object_centre, radius_m, exclude_below_z=exclude_below_z, tool_pose=tool_pose)
    except ValueError as error:
        raise PerceptionError(f"held mask on the frame from camera '{frame.camera}': {error}") from error
    empty = HeldView(colour=None)
    if not mask.any():
        return empty
    try:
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
        if not clusters:
            return empty
        dominant = _dominant(clusters)
        # Surfaces of the dominant cluster only: detecting the others would cost time for
        # surfaces that are dropped anyway.
        surfaces = detect_all_surfaces(frame, [dominant], params.surfaces)
        identities: list[SurfaceIdentity] = []
        for surface in surfaces:
            fits = fit_surface(
                surface,
                min_area_ratio=params.min_area_ratio,
                cell_mm=params.raster_cell_mm,
                gap_mm=params.raster_gap_mm,
                min_solidity=params.min_solidity,
            )
            # occluded=False: the nozzle hides the contact face entirely, it does not cut into the
            # faces that are seen, so no visible face is partial because of an occluder.
            probabilities = surface_probabilities(
                fits,
                occluded=False,
                visible_size_mm=visible_size_mm(surface),
                kind=surface.kind,
                db=database,
                method="proposed",
                max_size_diff_mm=params.max_size_diff_mm,
                unfitted_by_extent=True,
            )
            best_fit = max(fits, key=lambda f: f.area_ratio) if fits else None
            identities.append(SurfaceIdentity(surface=surface, occluded=False, fit=best_fit, probabilities=probabilities))
        models = identification_db(database, dominant.colour, params)
        objects = object_probabilities([s.probabilities for s in identities], models, fold=params.fold_virtual)
    except (ValueError, np.linalg.LinAlgError) as error:
        raise PerceptionError(f"held-object identification failed on the frame from camera '{frame.camera}': {error}") from error
    return HeldView(colour=dominant.colour, surfaces=tuple(identities), probabilities=objects)


def _dominant(clusters: Sequence[ColourCluster]) -> ColourCluster:
    """The cluster with the most pixels (ties: the first, in database colour order)."""
    return max(clusters, key=lambda c: int(np.count_nonzero(c.mask)))


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def verify_held(
    views: Sequence[HeldView],
    target_model: int,
    target_colour: str | None,
    *,
    min_surfaces: int = 2,
    threshold: float = 0.5,
) -> Verification:
    """Decide whether the held object is the target, from one or more presentations (Fig. 12).

    Combination: the views are independent evidence about one object, so the combined distribution
    is the normalised product of the per-view object distributions; a view that identified nothing
    contributes nothing (it is left out of the product, not a zero factor).

    Surfaces seen: the identified surfaces summed over the views. Views from wrist angles 90 degrees
    apart show different faces (the contact face is never seen), so the sum counts distinct faces;
    a caller presenting the same side twice would overcount.

    Decision, in this order (the reason names the first that fails):

    1. at least ``min_surfaces`` surfaces identified: ``saw 1 surface, need 2``;
    2. every view's colour is ``target_colour`` (when given): ``colour red, target yellow``;
    3. some model explains every view: ``no model explains every view``;
    4. the target model ranks first: ``best model 3 (0.61), target 4 (0.22)``;
    5. its combined probability >= ``threshold``: ``target 4 ranks first but P 0.42 < 0.50``.

    Args:
        views: the :class:`HeldView` of each presentation.
        target_model: the object model id the robot meant to pick (1..7 in ``blocks.yaml``).
        target_colour: its colour name, or None to skip the colour test.
        min_surfaces: the fewest identified surfaces that verify (paper: two).
        threshold: the least combined probability of the target, in [0, 1].

    Returns:
        The :class:`Verification`.
    """
    seen = sum(v.identified for v in views)
    used = [v for v in views if v.probabilities]
    combined: dict[int, float] = {}
    if used:
        ids = set(used[0].probabilities)
        for v in used[1:]:
            ids &= set(v.probabilities)
        combined = normalise({m: math.prod(v.probabilities[m] for v in used) for m in ids})
    p_target = combined.get(target_model, 0.0)

    def fail(reason: str) -> Verification:
        return Verification(verified=False, probability=p_target, reason=reason, combined=combined, surfaces_seen=seen)

    if seen < min_surfaces:
        return fail(f"saw {_plural(seen, 'surface')}, need {min_surfaces}")
    if target_colour is not None:
        wrong = next((v.colour for v in views if v.colour is not None and v.colour != target_colour), None)
        if wrong is not None:
            return fail(f"colour {wrong}, target {target_colour}")
    if not combined:
        return fail("no model explains every view")
    best, p_best = min(combined.items(), key=lambda item: (-item[1], item[0]))
    if best != target_model:
        return fail(f"best model {best} ({p_best:.2f}), target {target_model} ({p_target:.2f})")
    if p_target < threshold:
        return fail(f"target {target_model} ranks first but P {p_target:.2f} < {threshold:.2f}")
    return Verification(
        verified=True,
        probability=p_target,
        reason=f"verified: model {target_model} ({p_target:.2f}) from {_plural(seen, 'surface')} in {_plural(len(used), 'view')}",
        combined=combined,
        surfaces_seen=seen,
    )
