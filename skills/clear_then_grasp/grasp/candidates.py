"""Two-finger grasp candidates of one table object, from its perceived points alone (pure numpy).

What the overhead camera sees of an object is its top: an apple's upper half, a cup's rim and inside,
a bottle's cap and shoulder. Below what it sees is object or unseen, so — the planning scene's
assumption too (:func:`~clutterbt.skills.core.planning.scene.height_map_boxes`) — the object is modelled
as **columns**: every point stands for a column from the table up to it (:func:`column_samples`
samples them every few millimetres). A bottle seen from above is then a 65 mm column up to its
shoulder, which is what a side grasp needs to know.

A candidate is a tool pose (:mod:`.hand`'s tool frame: x the closing axis, z the approach) found for
one **approach**, one **yaw** and one **position** along the object:

- approach: ``top-down`` (tool z = world -z), ``tilt T`` (leaning T deg from the vertical) or
  ``side`` (horizontal). A tilted or side approach comes from the robot's side: its horizontal part
  points away from the robot's base, within ``max_lean_deg`` of the base-to-object direction, and
  the tool leans about the closing axis (the fingers still close horizontally);
- yaw: the closing axis, horizontal, across the object's **narrow** horizontal extent first (the
  minor principal axis of the points' x-y), then turned in ``yaw_step_deg`` steps (6 yaws over
  180 deg by default: a round object has no narrow axis worth the name); its sign is chosen so that
  the wrist turns least from ``reference_x`` (the tool's x now);
- position: the object's centre, and for an elongated object (principal extents' ratio above
  ``elongation``) also ``offsets`` of its half length along its long axis.

For each, the grasp centre starts at the object's centre at half its height and moves back along the
approach to the **depth** s (along the approach, m; 0: the centre) that is the deepest of:

- not past the object's centre (s <= 0);
- the palm ``palm_clearance_m`` clear of every column sample in front of it;
- no column sample under a pad's tip (``pad_clearance_m``): an object wider than the open hand
  stops the pads at its top;
- the hand's lowest point (pads, palm, wrist: :meth:`.hand.HandGeometry.key_points`)
  ``table_clearance_m`` above the table (a side grasp is raised until it is).

Then the closing axis is centred on the column samples between the pads (twice: the depth depends on
it), and the candidate is kept when

- something is between the pads (``min_points`` samples), at least ``min_width_m`` across;
- the **width** across the fingers plus ``width_margin_m`` on each side fits the open hand
  (``max_opening_m``): the object must pass between the pads on the way in;
- the grip **reaches below** ``hold_below`` of the object's height (a top-down grasp of a 21 cm bottle
  holds only its top 8 cm — its shoulder, at the pads' tips — and is rejected; a cup's, 7 of its 9.5
  cm, is kept).

Candidates are ranked top-down first, then by tilt (side last), then the centre before offsets,
then the yaw nearest the narrow axis. Every rejection is kept with its reason, for the planner's
failure report.

Frames: world (z up; the table top at ``table_z``), metres; angles in the labels in degrees.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from clutterbt.skills.clear_then_grasp.grasp.hand import DEFAULT_HAND, HandGeometry, grasp_frame
from clutterbt.skills.clear_then_grasp.types import TableObject
from numpy.typing import NDArray

__all__ = ["CandidateSet", "GraspCandidate", "GraspParams", "column_samples", "grasp_candidates", "principal_axes"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class GraspParams:
    """Thresholds of :func:`grasp_candidates` (SI units; see the module docstring).

    Attributes:
        tilts_deg: the approaches' angles from the vertical, deg: 0 top-down, 90 side.
        yaw_step_deg: the yaws tried are the narrow axis and turns of this, over 180 deg.
        max_lean_deg: a tilted or side approach's horizontal direction is at most this from the
            base-to-object direction, deg.
        offsets: positions along an elongated object's long axis, fractions of its half length
            (0: the centre).
        elongation: an object whose principal extents' ratio exceeds this is elongated.
        width_margin_m: spare opening on each side of the object between the open pads, m: 2 mm
            (the cup, 80 mm, fits the 85 mm hand with 2.5 mm a side).
        min_width_m: less across the fingers is not an object to hold, m.
        palm_clearance_m: the palm stays this far from the object along the approach, m.
        pad_clearance_m: no column sample this close to a pad's tip or sides, m.
        table_clearance_m: the hand's lowest point stays this far above the table, m (the planning
            scene's margin, 5 mm, plus 3 mm).
        hold_below: the grip must reach down to this fraction of the object's height, unless the
            object between the pads is a prism (:func:`_flat_topped`): a high grip is unsafe where
            the pads close on a taper (a bottle's shoulder, an apple above its widest), which
            slides out between them, not on a box's flat faces, which hang plumb below a grip at
            their top.
        hold_tolerance_m: slack on that, m.
        straight_tolerance_m: how far the columns' tops between the pads may spread for a prism, m.
        cell_m: the column model's x-y cell (each cell keeps its highest point), m.
        step_m: the columns' sampling step in z, m.
        min_points: fewer column samples between the pads is nothing between them.
    """

    tilts_deg: tuple[float, ...] = (0.0, 30.0, 60.0, 90.0)
    yaw_step_deg: float = 30.0
    max_lean_deg: float = 45.0
    offsets: tuple[float, ...] = (0.0, -0.4, 0.4)
    elongation: float = 1.6
    width_margin_m: float = 0.002
    min_width_m: float = 0.01
    palm_clearance_m: float = 0.008
    pad_clearance_m: float = 0.004
    table_clearance_m: float = 0.008
    hold_below: float = 0.5
    hold_tolerance_m: float = 0.005
    straight_tolerance_m: float = 0.006
    cell_m: float = 0.004
    step_m: float = 0.004
    min_points: int = 8


@dataclass(frozen=True)
class GraspCandidate:
    """One two-finger grasp of an object.

    Attributes:
        label: how it grasps (``top-down yaw 30``, ``tilt 60 yaw 95``, ``side yaw 90``, ``... at +4.0 cm``), for reports.
        pose: ``world_T_tool`` (4, 4) at the grasp: the tool frame of :mod:`.hand` (x the closing
            axis, z the approach), its origin the grasp centre, m.
        width_m: the object's extent across the fingers there: where the closing pads should stall, m.
        opening_m: the opening it needs on the way in: ``width_m`` plus the margins, m.
        tilt_deg: the approach's angle from the vertical (0: top-down, 90: side), deg.
        yaw_deg: the closing axis' direction in the world x-y plane, deg in (-180, 180].
        depth_m: the grasp centre's depth along the approach from the object's centre (<= 0), m.
        grip_bottom_z: the lowest world z the pads hold the object at, m.
        rank: its place in the ranking, 0 best.
    """

    label: str
    pose: FloatArray
    width_m: float
    opening_m: float
    tilt_deg: float
    yaw_deg: float
    depth_m: float
    grip_bottom_z: float
    rank: int = 0

    @property
    def approach(self) -> FloatArray:
        """(3,) unit approach direction, world (the tool's +z)."""
        return np.asarray(self.pose[:3, 2], dtype=np.float64)

    @property
    def closing_axis(self) -> FloatArray:
        """(3,) unit closing axis, world (the tool's +x)."""
        return np.asarray(self.pose[:3, 0], dtype=np.float64)

    @property
    def centre(self) -> FloatArray:
        """(3,) the grasp centre, world, m."""
        return np.asarray(self.pose[:3, 3], dtype=np.float64)


@dataclass(frozen=True)
class CandidateSet:
    """The outcome of :func:`grasp_candidates`: the kept candidates, best first, and every rejection with its reason."""

    candidates: tuple[GraspCandidate, ...]
    rejected: tuple[str, ...] = field(default_factory=tuple)


def column_samples(points: FloatArray, floor_z: float, *, cell_m: float = 0.004, step_m: float = 0.004) -> FloatArray:
    """Samples (M, 3) of the columns under ``points`` (N, 3): world, m (see the module docstring).

    The points are binned into x-y cells of ``cell_m``; each cell's highest point (its own x-y, not the
    cell's centre, so the outline is not rounded) stands for a column from ``floor_z`` up to it, sampled
    every ``step_m`` from the top down (the top itself included). Points below ``floor_z`` are dropped.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1) & (pts[:, 2] > floor_z)]
    if len(pts) == 0:
        return np.zeros((0, 3))
    cells = np.floor(pts[:, :2] / cell_m).astype(np.int64)
    order = np.lexsort((-pts[:, 2], cells[:, 1], cells[:, 0]))  # by cell, highest first
    sorted_cells = cells[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = np.any(sorted_cells[1:] != sorted_cells[:-1], axis=1)
    tops = pts[order[first]]
    counts = np.floor((tops[:, 2] - floor_z) / step_m).astype(np.int64) + 1
    index = np.repeat(np.arange(len(tops)), counts)
    level = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    out: FloatArray = tops[index].copy()
    out[:, 2] = np.maximum(tops[index, 2] - level * step_m, floor_z)
    return out


def column_tops(samples: FloatArray) -> FloatArray:
    """Each column sample's column top (N,), m: the highest z among the samples at its x-y (:func:`column_samples` stacks a column's samples below its top)."""
    pts = np.asarray(samples, dtype=np.float64).reshape(-1, 3)
    if len(pts) == 0:
        return np.zeros(0)
    _, column = np.unique(np.round(pts[:, :2], 7), axis=0, return_inverse=True)
    column = column.reshape(-1)
    top = np.full(int(column.max()) + 1, -np.inf)
    np.maximum.at(top, column, pts[:, 2])
    out: FloatArray = top[column]
    return out


def principal_axes(xy: FloatArray) -> tuple[FloatArray, FloatArray, float, float]:
    """The major and minor principal axes (2,) of points ``xy`` (N, 2) and the extents (m) along them (max - min)."""
    pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    centred = pts - pts.mean(axis=0)
    _, vectors = np.linalg.eigh(centred.T @ centred / max(len(pts), 1))
    major, minor = vectors[:, 1], vectors[:, 0]
    along_major, along_minor = centred @ major, centred @ minor
    return major, minor, float(np.ptp(along_major)), float(np.ptp(along_minor))


def _horizontal(angle: float) -> FloatArray:
    return np.array([math.cos(angle), math.sin(angle), 0.0])


def _wrap_deg(angle: float) -> float:
    wrapped = (angle + 180.0) % 360.0 - 180.0
    return 180.0 if wrapped == -180.0 else wrapped


@dataclass(frozen=True)
class _Setup:
    samples: FloatArray
    table_z: float
    height: float
    hand: HandGeometry
    params: GraspParams
    key_points: FloatArray
    tops: FloatArray


def _evaluate(setup: _Setup, anchor: FloatArray, rotation: FloatArray, square: bool = False) -> tuple[FloatArray, float, float, float] | str:
    """Depth, centring and the checks of one (approach, yaw, position): (grasp centre, depth, width, grip bottom z), or why not.

    ``square``: a top-down grasp closing along one of the object's principal axes, so the pads lie
    flat on a prism's faces and may hold it high (:func:`_flat_topped`).
    """
    hand, params = setup.hand, setup.params
    oh, half_w = hand.open_half_m, hand.pad_width_m / 2.0
    approach = rotation[:, 2]
    p0 = np.array(anchor, dtype=np.float64)
    lowest = float(np.min(setup.key_points @ rotation.T, axis=0)[2])  # the hand's lowest offset in world z at depth 0
    if approach[2] > -1e-6:  # horizontal: depth does not change the height; raise the grasp until the hand clears the table
        p0[2] = max(p0[2], setup.table_z + params.table_clearance_m - lowest)
    depth, width, grip_bottom = 0.0, 0.0, 0.0
    for _ in range(3):
        local = (setup.samples - p0) @ rotation  # tool coordinates at depth 0
        x, y, z0 = local[:, 0], local[:, 1], local[:, 2]
        limits = [0.0]
        palm = (np.abs(x) <= hand.palm_half_x_m + params.palm_clearance_m) & (
            np.abs(y) <= max(hand.palm_half_y_m, hand.wrist_radius_m) + params.palm_clearance_m
        )
        if palm.any():
            limits.append(float(z0[palm].min()) - hand.pad_root_m - params.palm_clearance_m)
        under_pads = (
            (np.abs(x) >= oh) & (np.abs(x) <= oh + hand.pad_thickness_m + params.pad_clearance_m) & (np.abs(y) <= half_w + params.pad_clearance_m)
        )
        if under_pads.any():
            limits.append(float(z0[under_pads].min()) - hand.pad_tip_m - params.pad_clearance_m)
        if approach[2] < -1e-6:
            limits.append((p0[2] + lowest - setup.table_z - params.table_clearance_m) / -approach[2])
        depth = min(limits)
        z = z0 - depth
        between = (np.abs(x) < oh) & (np.abs(y) <= half_w) & (z >= hand.pad_root_m) & (z <= hand.pad_tip_m)
        if int(between.sum()) < params.min_points:
            if under_pads.any():
                across = x[np.abs(y) <= half_w + params.pad_clearance_m]
                return f"wider than the open hand ({float(np.ptp(across)) * 1e3:.0f} mm across): the pads stop on its top"
            return "nothing between the pads at the depth the palm and the table allow"
        lo, hi = float(x[between].min()), float(x[between].max())
        width = hi - lo
        grip_bottom = float(setup.samples[between, 2].min())
        shift = (lo + hi) / 2.0
        if abs(shift) < 1e-4:
            break
        p0 = p0 + shift * rotation[:, 0]
    if width < params.min_width_m:
        return f"only {width * 1e3:.0f} mm between the pads (< {params.min_width_m * 1e3:.0f} mm)"
    if width + 2.0 * params.width_margin_m > hand.max_opening_m:
        return f"too wide: {width * 1e3:.0f} mm + 2 x {params.width_margin_m * 1e3:.0f} mm margin > the {hand.max_opening_m * 1e3:.0f} mm opening"
    reach = setup.table_z + params.hold_below * setup.height + params.hold_tolerance_m
    if grip_bottom > reach and not (square and _flat_topped(setup.tops[between], params)):
        return (
            f"grips only above {(grip_bottom - setup.table_z) * 1e2:.1f} cm of a {setup.height * 1e2:.1f} cm object "
            f"(must reach {params.hold_below * 100:.0f} % of its height): it would lever out"
        )
    return (p0 + depth * approach, depth, width, grip_bottom)


def _flat_topped(tops: FloatArray, params: GraspParams) -> bool:
    """Whether the columns between the pads end at one height: a prism (a box, a straight cylinder) seen from above.

    ``tops`` (N,): the top z of each sample's column, m. Seen from above, an object is its columns;
    those of a prism all end at its top, those of a bottle at its cap and down its shoulder (21 to
    15 cm), those of a lying banana or an apple lower towards their sides. Only a prism has the
    same width all the way up, so only its pads may hold it high without closing on a taper
    (10th to 90th percentile, within ``straight_tolerance_m``; edge pixels stray). Only asked of
    top-down grasps closing along a principal axis: across a prism's corner, or tilted, the pads
    would hold its edges.
    """
    if len(tops) == 0:
        return False
    return float(np.percentile(tops, 90) - np.percentile(tops, 10)) <= params.straight_tolerance_m


def grasp_candidates(
    obj: TableObject,
    table_z: float,
    robot_xy: FloatArray,
    *,
    reference_x: FloatArray | None = None,
    hand: HandGeometry = DEFAULT_HAND,
    params: GraspParams = GraspParams(),
) -> CandidateSet:
    """The ranked two-finger grasp candidates of ``obj`` (module docstring).

    Args:
        obj: the object; its ``points`` (N, 3) world, m, are all that is used (and ``height``).
        table_z: the table top's height, m.
        robot_xy: (2,) the robot base's x-y, m: tilted and side approaches come from its side.
        reference_x: (3,) the tool's x axis now (world); each yaw's sign turns the wrist least from
            it. None: world +y (the MICO2's home).
        hand: the hand's geometry.
        params: thresholds.

    Returns:
        The candidates, best first (``rank`` 0, 1, ...), and the rejections with their reasons.
    """
    samples = column_samples(obj.points, table_z, cell_m=params.cell_m, step_m=params.step_m)
    if len(samples) == 0:
        return CandidateSet((), (f"object {obj.id}: no points above the table",))
    height = max(float(obj.height), float(samples[:, 2].max() - table_z))
    setup = _Setup(samples, table_z, height, hand, params, hand.key_points(), column_tops(samples))
    major, minor, long_extent, short_extent = principal_axes(samples[:, :2])
    centre_xy = 0.5 * (samples[:, :2].min(axis=0) + samples[:, :2].max(axis=0))
    centre_xy = centre_xy + float((samples[:, :2].mean(axis=0) - centre_xy) @ minor) * minor  # on the points' long axis
    towards = np.asarray(obj.position, dtype=np.float64) - np.asarray(robot_xy, dtype=np.float64)
    towards = towards / max(float(np.linalg.norm(towards)), 1e-9)
    ref = np.array([0.0, 1.0, 0.0]) if reference_x is None else np.asarray(reference_x, dtype=np.float64)
    narrow = math.atan2(float(minor[1]), float(minor[0]))
    steps = max(1, round(180.0 / params.yaw_step_deg))
    turns = sorted(range(steps), key=lambda k: (min(k, steps - k), k > steps - k))  # 0, +1, -1, +2, ...
    elongated = long_extent > params.elongation * max(short_extent, 1e-6)
    offsets = params.offsets if elongated else (0.0,)
    kept: list[tuple[tuple[int, int, int], GraspCandidate]] = []
    rejected: list[str] = []
    for tilt_rank, tilt in enumerate(params.tilts_deg):
        for offset_rank, offset in enumerate(offsets):
            anchor_xy = centre_xy + offset * 0.5 * long_extent * major
            anchor = np.array([anchor_xy[0], anchor_xy[1], table_z + 0.5 * height])
            where = "" if offset == 0.0 else f" at {offset * 0.5 * long_extent * 1e2:+.1f} cm"
            for yaw_rank, k in enumerate(turns):
                u = _horizontal(narrow + math.radians(k * params.yaw_step_deg))
                if float(u @ ref) < 0.0:
                    u = -u
                yaw = _wrap_deg(math.degrees(math.atan2(u[1], u[0])))
                if tilt == 0.0:
                    approach, kind = np.array([0.0, 0.0, -1.0]), "top-down"
                else:
                    lean = np.array([-u[1], u[0], 0.0])  # horizontal, across the closing axis
                    if float(lean[:2] @ towards) < 0.0:
                        lean = -lean
                    if math.degrees(math.acos(max(-1.0, min(1.0, float(lean[:2] @ towards))))) > params.max_lean_deg:
                        continue  # not from the robot's side
                    t = math.radians(tilt)
                    approach = math.cos(t) * np.array([0.0, 0.0, -1.0]) + math.sin(t) * lean
                    approach /= float(np.linalg.norm(approach))
                    kind = "side" if tilt >= 90.0 else f"tilt {tilt:g}"
                label = f"{kind} yaw {yaw:.0f}{where}"
                rotation = grasp_frame(u, approach)
                result = _evaluate(setup, anchor, rotation, square=tilt == 0.0 and k in (0, steps / 2))
                if isinstance(result, str):
                    rejected.append(f"{label}: {result}")
                    continue
                point, depth, width, grip_bottom = result
                pose = np.eye(4)
                pose[:3, :3], pose[:3, 3] = rotation, point
                candidate = GraspCandidate(label, pose, width, width + 2.0 * params.width_margin_m, float(tilt), yaw, depth, grip_bottom)
                kept.append(((tilt_rank, offset_rank, yaw_rank), candidate))
    kept.sort(key=lambda item: item[0])
    ranked = tuple(dataclasses.replace(c, rank=i) for i, (_, c) in enumerate(kept))
    return CandidateSet(ranked, tuple(rejected))
