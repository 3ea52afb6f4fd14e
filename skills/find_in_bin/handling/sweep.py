"""Sweep-motion planning (paper A, Sec. IV-B, Figs. 13-15): candidates, the two criteria, the choice.

Pure numpy functions of the container's point cloud, the estimated objects and the known bin (the
workspace's container, a :class:`~clutterbt.backends.workspace.BinGeometry`, passed in by the
caller); nothing here reads the simulator. World frame: z up,
x away from the robot, y to its left; metres, cubic metres.

The motion model (Fig. 13), and how this module reads the paper where it is terse:

- **Sideways, in a vertical plane.** A sweep moves the left hand's plate along +y or -y in the
  plane x = x_c. Candidates are taken every :attr:`SweepParams.spacing` (20 mm) in x around the
  bowl's axis, each in both directions.
- **Aligned to the bottom of the sphere.** In the plane x = x_c the bowl's inner surface is a
  circle about the point (x_c, c_y, c_z) (c = the sphere's centre). The plate's lower edge follows
  a concentric arc of radius rho, so it keeps a constant clearance R - sqrt(dx² + rho²) to the
  sphere along the whole motion, where dx is the x-distance from the axis to the plate's far
  corner (|x_c - c_x| + w/2): that corner is the closest point of the edge to the bowl.
- **Height.** Heights are measured from the bowl along its normal, as the motion is aligned to
  the sphere: a point p is h(p) = R - |p - c| above the bowl (R the sphere's radius, c its centre;
  on the bowl's axis this is z - bottom_z). h_top, the top of the highest object, is read from a
  height map of the cloud (cells of :attr:`SweepParams.cell`, each cell's highest h): the height
  reached by at least :attr:`SweepParams.top_area` of the map, so a few stray pixels do not set it
  and the camera's denser sampling of near surfaces does not weigh in. The arc lies
  :attr:`SweepParams.depth_below_top` (the paper's 15 mm) below it: its points in the plane's
  middle are h_top - 15 mm above the bowl (at the bowl's centre line x_c = c_x its lowest point is
  at z = bottom_z + h_top - 15 mm). Plain world z would not do: in a full bin the objects resting
  on the steep wall near the rim are the "highest" in z in every scene (z_top = the rim in all ten
  seeds tried) though they lie flat on the wall. The plate never comes closer than
  :attr:`SweepParams.min_clearance` to the bowl: where 15 mm below the top would scrape the bin,
  the arc is raised to keep the clearance.
- **Extent.** The arc runs from the rim's height on one side to the rim's height on the other (the
  plate enters and leaves over the rim). Near the rim, where the level h_top - 15 mm would keep
  the arc above the rim, it is lowered to dip :attr:`SweepParams.min_depth_below_rim` below the rim
  (deeper than 15 mm below the top is still below it); an x_c whose arc cannot dip that far with
  the clearance is not a candidate.
- **The plate.** HIRO's sweep plate is 150 x 100 x 5 mm (frame ``sweep_plate_center``: +z along
  the 150 mm length away from the hand, +x the plate normal, y along the 100 mm edge). It is held
  edge down and radial: +z points from the arc's centre through the arc (down at the bottom, so the
  100 mm edge is the lower edge, along world x), +x along the motion. The contact width w is that
  100 mm edge (:attr:`SweepParams.plate_width`); the frame's origin is half the 150 mm length
  (:attr:`SweepParams.plate_length`) above the arc, inwards along -z.
- **Swept region.** The points with |x - x_c| < w/2, |y - c_y| below the arc's half-chord at the
  rim, above the arc. They are pushed to the side the motion goes to, up against the wall.

The criteria, each a volume in m³ per candidate (``+y`` and ``-y`` at one x_c sweep the same region,
so they score the same; the tie goes to the direction whose destination half of the strip holds
less of the cloud, where the pushed objects have room):

- Criterion 2, :func:`score_point_cloud_volume`: the point-cloud volume on the motion. The cloud is
  2.5-D (seen from the head camera), so each cell of the height map counts as solid up to its
  highest point: the volume is the sum over swept cells of (highest point - arc) x cell area. No
  recognition is needed; the map is binned once and each candidate is a slice of it.
- Criterion 1, :func:`score_occluded_volume`: the occluded volume made visible. Each estimated
  object's box (its pose, its extent centred at the pose origin: the estimate does not say where
  in the box its centroid lies) is sampled on a lattice; an object is removed by a sweep when a
  lattice point lies in the swept region. The region an object occludes is, per height-map cell of
  its footprint, the column from the box's lowest sample in that cell down to the bowl. Perception
  sees objects from above, so a box's bottom is about its visible top and the column holds the
  object's own unseen body too: that is occluded as well. A candidate's score is the volume of the
  union of its removed objects' columns (per cell the tallest), so a stack is not counted twice.

:func:`choose_sweep` scores every candidate and picks the best by the criterion asked for; an
empty cloud, no feasible candidate or nothing swept give ``chosen=None`` and a ``reason``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np
from clutterbt.backends.workspace import BinGeometry
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from numpy.typing import NDArray

__all__ = [
    "CRITERIA",
    "Criterion",
    "HeightMap",
    "SweepCandidate",
    "SweepChoice",
    "SweepParams",
    "SweptRegion",
    "choose_sweep",
    "height_map",
    "score_occluded_volume",
    "score_point_cloud_volume",
    "sweep_candidates",
    "sweep_candidates_at",
    "top_height",
]

FloatArray: TypeAlias = NDArray[np.float64]
Criterion: TypeAlias = Literal[1, 2]

CRITERIA: tuple[Criterion, ...] = (1, 2)
"""1: occluded volume made visible; 2: point-cloud volume on the motion."""


@dataclass(frozen=True)
class SweepParams:
    """Every threshold of sweep planning (m, m², m³). Defaults: the paper's value where it gives one.

    Attributes:
        depth_below_top: the arc's lowest point is this far below the highest object's top (paper: 15 mm).
        min_clearance: least distance from the plate's lower edge to the bowl's inner surface.
        spacing: distance in x between candidate planes (they are placed at c_x + k * spacing).
        min_depth_below_rim: a plane is a candidate only if its arc dips at least this far below the rim.
        plate_width: the plate's edge in contact, along world x (HIRO's plate: its 100 mm edge).
        plate_length: the plate's length along its frame's z (150 mm): the tool frame is half of it above the edge.
        cell: height-map cell size (square, in x and y).
        top_area: h_top is the height above the bowl reached by at least this much of the height map.
        n_poses: number of tool poses along a candidate's arc (>= 2).
        object_lattice: spacing of the samples of an object's box (criterion 1).
        min_volume: a candidate "sweeps something" when its score exceeds this.
    """

    depth_below_top: float = 0.015
    min_clearance: float = 0.010
    spacing: float = 0.020
    min_depth_below_rim: float = 0.010
    plate_width: float = 0.100
    plate_length: float = 0.150
    cell: float = 0.005
    top_area: float = 1.0e-4
    n_poses: int = 25
    object_lattice: float = 0.005
    min_volume: float = 1.0e-6

    def __post_init__(self) -> None:
        positive = ("spacing", "plate_width", "plate_length", "cell", "top_area", "object_lattice")
        bad = [name for name in positive if not getattr(self, name) > 0.0]
        if bad or self.n_poses < 2 or self.min_clearance < 0.0 or self.depth_below_top < 0.0:
            raise ValueError(f"bad sweep parameters: {', '.join(bad) or 'n_poses < 2 or a negative clearance/depth'}")


@dataclass(frozen=True)
class HeightMap:
    """The cloud binned into square cells in x-y: each cell's highest point.

    Attributes:
        x0, y0: world x, y of the grid's lower corner, m (cell (i, j) spans x0 + i*cell .. + cell).
        cell: cell size, m.
        top: (NX, NY) highest point's z per cell, m; NaN where no point falls.
        bowl: (NX, NY) the bowl's inner surface z at each cell centre, m; NaN outside the rim circle.
        above_bowl: (NX, NY) the highest height above the bowl along its normal, R - |p - c|, per
            cell, m; NaN where no point falls.
    """

    x0: float
    y0: float
    cell: float
    top: FloatArray
    bowl: FloatArray
    above_bowl: FloatArray

    @property
    def x(self) -> FloatArray:
        """(NX,) cell centres' world x, m."""
        return self.x0 + (np.arange(self.top.shape[0], dtype=np.float64) + 0.5) * self.cell

    @property
    def y(self) -> FloatArray:
        """(NY,) cell centres' world y, m."""
        return self.y0 + (np.arange(self.top.shape[1], dtype=np.float64) + 0.5) * self.cell

    @property
    def cell_area(self) -> float:
        """m²."""
        return self.cell * self.cell

    def flat_index(self, xy: FloatArray) -> NDArray[np.int64]:
        """(N,) flat cell index of points ``xy`` (N, 2), m; -1 for points off the grid."""
        ij = np.floor((np.asarray(xy, dtype=np.float64).reshape(-1, 2) - (self.x0, self.y0)) / self.cell).astype(np.int64)
        nx, ny = self.top.shape
        ok = (ij[:, 0] >= 0) & (ij[:, 0] < nx) & (ij[:, 1] >= 0) & (ij[:, 1] < ny)
        return np.where(ok, ij[:, 0] * ny + ij[:, 1], -1)


@dataclass(frozen=True)
class SweptRegion:
    """The region a sweep clears: the strip x_min < x < x_max, y_min < y < y_max, above the arc.

    Attributes:
        x_min, x_max: the plate's edge in contact spans these world x, m.
        y_min, y_max: the arc's ends (at the rim's height), world y, m.
        arc_center: (y, z) of the arc's centre in the plane (the bowl's cross-section centre), m.
        arc_radius: m.
    """

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    arc_center: tuple[float, float]
    arc_radius: float

    def arc_z(self, y: FloatArray) -> FloatArray:
        """The arc's height (N,) at world ``y`` (N,), m; NaN beyond the arc's radius."""
        dy = np.asarray(y, dtype=np.float64) - self.arc_center[0]
        with np.errstate(invalid="ignore"):
            out: FloatArray = self.arc_center[1] - np.sqrt(self.arc_radius**2 - dy * dy)
        return out

    def contains(self, points: FloatArray) -> NDArray[np.bool_]:
        """Which world points (N, 3), m, lie in the swept region."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        in_strip = (pts[:, 0] > self.x_min) & (pts[:, 0] < self.x_max) & (pts[:, 1] > self.y_min) & (pts[:, 1] < self.y_max)
        with np.errstate(invalid="ignore"):
            inside: NDArray[np.bool_] = in_strip & (pts[:, 2] > self.arc_z(pts[:, 1]))
        return inside


@dataclass(frozen=True, eq=False)
class SweepCandidate:
    """One sweep motion: the plate's lower edge along an arc in the plane x = x_c, towards ``direction`` * y.

    Attributes:
        x_c: the plane's world x, m.
        direction: +1 (towards +y, the robot's left) or -1.
        arc_center: (3,) world centre of the arc, m: (x_c, c_y, c_z), c the bowl's sphere centre.
        arc_radius: m.
        clearance: the plate edge's least distance to the bowl along the arc, m.
        start, end: (3,) world points of the edge's middle where the motion starts and ends, m.
        edge_path: (K, 3) the edge's middle along the motion, start to end, m.
        poses: (K, 4, 4) world poses of ``sweep_plate_center`` along the motion (+x the plate normal
            along the motion, +z radially out through the edge, origin half the plate's length inside).
        region: what the motion sweeps.
    """

    x_c: float
    direction: int
    arc_center: FloatArray
    arc_radius: float
    clearance: float
    start: FloatArray
    end: FloatArray
    edge_path: FloatArray
    poses: FloatArray
    region: SweptRegion

    @property
    def label(self) -> str:
        """E.g. ``x=0.470 +y``."""
        return f"x={self.x_c:.3f} {'+' if self.direction > 0 else '-'}y"


@dataclass(frozen=True, eq=False)
class SweepChoice:
    """Every candidate with both criteria's scores, and the one chosen.

    Attributes:
        candidates: the candidates, in :func:`sweep_candidates` order.
        occluded_volume: (M,) criterion 1 per candidate, m³ (NaN when not computed).
        cloud_volume: (M,) criterion 2 per candidate, m³ (NaN when not computed).
        destination_volume: (M,) cloud volume above the bowl in the strip's half the motion goes
            to, m³ (the direction tie-break: less is better).
        criterion: the criterion the choice was made by.
        chosen: index into ``candidates``, or None (see ``reason``).
        reason: one line: why this one, or why none.
        h_top: the highest object's top above the bowl (along its normal) the arc is set by, m
            (NaN for an empty cloud).
        heights: the height map of the cloud (None for an empty cloud).
    """

    candidates: tuple[SweepCandidate, ...]
    occluded_volume: FloatArray
    cloud_volume: FloatArray
    destination_volume: FloatArray
    criterion: Criterion
    chosen: int | None
    reason: str
    h_top: float = math.nan
    heights: HeightMap | None = field(default=None)

    @property
    def scores(self) -> FloatArray:
        """(M,) the deciding criterion's scores, m³."""
        return self.occluded_volume if self.criterion == 1 else self.cloud_volume

    @property
    def best(self) -> SweepCandidate | None:
        """The chosen candidate, if any."""
        return None if self.chosen is None else self.candidates[self.chosen]


def _clean_cloud(cloud: FloatArray) -> FloatArray:
    pts = np.asarray(cloud, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"cloud must be (N, 3), got shape {pts.shape}")
    finite: FloatArray = pts[np.all(np.isfinite(pts), axis=1)]
    return finite


def height_map(cloud: FloatArray, *, container: BinGeometry, cell: float = SweepParams.cell) -> HeightMap:
    """Bin the cloud (N, 3), world, m, over the rim's bounding square into cells of ``cell`` m: each cell's highest z and h.

    Raises:
        ValueError: ``cloud`` is not (N, 3).
    """
    pts = _clean_cloud(cloud)
    n = math.ceil(2.0 * container.rim_radius / cell)
    x0 = container.center_xy[0] - n * cell / 2.0
    y0 = container.center_xy[1] - n * cell / 2.0
    empty = np.full((n, n), np.nan)
    hm = HeightMap(x0=x0, y0=y0, cell=cell, top=empty, bowl=empty, above_bowl=empty)
    xs, ys = np.meshgrid(hm.x, hm.y, indexing="ij")
    bowl = container.inner_surface_z(np.stack([xs.ravel(), ys.ravel()], axis=1)).reshape(n, n)
    flat = np.full(n * n, -np.inf)
    idx = hm.flat_index(pts[:, :2])
    on = idx >= 0
    np.maximum.at(flat, idx[on], pts[on, 2])
    top = np.where(np.isfinite(flat), flat, np.nan).reshape(n, n)
    radial = np.full(n * n, -np.inf)
    np.maximum.at(radial, idx[on], container.radius - np.linalg.norm(pts[on] - container.sphere_center, axis=1))
    above = np.where(np.isfinite(radial), radial, np.nan).reshape(n, n)
    return HeightMap(x0=x0, y0=y0, cell=cell, top=top, bowl=bowl, above_bowl=above)


def top_height(heights: HeightMap, *, top_area: float = SweepParams.top_area) -> float:
    """h_top, m: the height above the bowl that at least ``top_area`` m² of the map reaches (NaN for an empty map)."""
    tops = heights.above_bowl[np.isfinite(heights.above_bowl)]
    if tops.size == 0:
        return math.nan
    k = min(max(math.ceil(top_area / heights.cell_area - 1e-9), 1), tops.size)
    return float(np.partition(tops, tops.size - k)[tops.size - k])


def _arc_radius(x_c: float, h_top: float, container: BinGeometry, params: SweepParams) -> tuple[float, float] | None:
    """(rho, clearance) for the plane x = x_c, or None when the plate cannot dip far enough below the rim."""
    centre = container.sphere_center
    mid = abs(x_c - centre[0])
    far = mid + params.plate_width / 2.0
    reach = container.radius - params.min_clearance
    if far >= reach:
        return None
    rho_max = math.sqrt(reach**2 - far**2)  # the far corner keeps min_clearance to the sphere
    # the plate's middle h_top - depth_below_top above the bowl: |(mid, rho)| = R - that height
    level = container.radius - max(h_top - params.depth_below_top, 0.0)
    dip = centre[2] - container.rim_z + params.min_depth_below_rim  # the least radius that still enters the bowl
    if rho_max < dip:
        return None
    rho = min(max(math.sqrt(max(level**2 - mid**2, 0.0)), dip), rho_max)
    return rho, container.radius - math.sqrt(far**2 + rho**2)


def _candidate(x_c: float, direction: int, rho: float, clearance: float, container: BinGeometry, params: SweepParams) -> SweepCandidate:
    cy, cz = float(container.sphere_center[1]), float(container.sphere_center[2])
    theta_end = math.acos((cz - container.rim_z) / rho)  # angle from straight down where the arc reaches the rim's height
    theta = direction * np.linspace(-theta_end, theta_end, params.n_poses)
    s, c = np.sin(theta), np.cos(theta)
    zeros, ones = np.zeros_like(theta), np.ones_like(theta)
    edge = np.stack([np.full_like(theta, x_c), cy + rho * s, cz - rho * c], axis=1)
    out = np.stack([zeros, s, -c], axis=1)  # plate +z: radially out, through the edge
    normal = direction * np.stack([zeros, c, s], axis=1)  # plate +x: the arc's tangent along the motion
    side = np.stack([direction * ones, zeros, zeros], axis=1)  # plate +y = z cross x
    poses = np.tile(np.eye(4), (params.n_poses, 1, 1))
    poses[:, :3, 0], poses[:, :3, 1], poses[:, :3, 2] = normal, side, out
    poses[:, :3, 3] = edge - params.plate_length / 2.0 * out
    half_chord = rho * math.sin(theta_end)
    region = SweptRegion(
        x_min=x_c - params.plate_width / 2.0,
        x_max=x_c + params.plate_width / 2.0,
        y_min=cy - half_chord,
        y_max=cy + half_chord,
        arc_center=(cy, cz),
        arc_radius=rho,
    )
    return SweepCandidate(
        x_c=x_c,
        direction=direction,
        arc_center=np.array([x_c, cy, cz]),
        arc_radius=rho,
        clearance=clearance,
        start=edge[0].copy(),
        end=edge[-1].copy(),
        edge_path=edge,
        poses=poses,
        region=region,
    )


def sweep_candidates_at(h_top: float, *, container: BinGeometry, params: SweepParams = SweepParams()) -> list[SweepCandidate]:
    """The candidates for the highest top ``h_top`` m above the bowl: every feasible x_c = c_x + k * spacing, +y then -y, x ascending."""
    if not math.isfinite(h_top):
        return []
    k_max = math.floor(container.radius / params.spacing)
    out: list[SweepCandidate] = []
    for k in range(-k_max, k_max + 1):
        x_c = container.center_xy[0] + k * params.spacing
        arc = _arc_radius(x_c, h_top, container, params)
        if arc is not None:
            out.extend(_candidate(x_c, d, arc[0], arc[1], container, params) for d in (1, -1))
    return out


def sweep_candidates(cloud: FloatArray, *, container: BinGeometry, params: SweepParams = SweepParams()) -> list[SweepCandidate]:
    """The sweep candidates for the container's cloud (N, 3), world, m; empty for an empty cloud (module docstring)."""
    heights = height_map(cloud, container=container, cell=params.cell)
    return sweep_candidates_at(top_height(heights, top_area=params.top_area), container=container, params=params)


def _strip(heights: HeightMap, region: SweptRegion) -> tuple[slice, NDArray[np.bool_], FloatArray]:
    """The height map's rows (x) in the strip, which columns (y) are between the arc's ends, the arc's z per column."""
    x = heights.x
    rows = np.flatnonzero((x > region.x_min) & (x < region.x_max))
    cols = (heights.y > region.y_min) & (heights.y < region.y_max)
    if rows.size == 0:
        return slice(0, 0), cols, region.arc_z(heights.y)
    return slice(int(rows[0]), int(rows[-1]) + 1), cols, region.arc_z(heights.y)


def score_point_cloud_volume(candidates: Sequence[SweepCandidate], heights: HeightMap) -> FloatArray:
    """Criterion 2 (M,), m³: per candidate, the sum over swept cells of (highest point - arc) x cell area."""
    out = np.zeros(len(candidates))
    for m, candidate in enumerate(candidates):
        rows, cols, arc = _strip(heights, candidate.region)
        above = heights.top[rows][:, cols] - arc[cols]
        out[m] = float(np.sum(np.clip(np.nan_to_num(above, nan=0.0), 0.0, None))) * heights.cell_area
    return out


def _destination_volume(candidates: Sequence[SweepCandidate], heights: HeightMap, container: BinGeometry) -> FloatArray:
    """(M,) m³: the cloud above the bowl in the strip's half each motion pushes towards."""
    fill = np.clip(np.nan_to_num(heights.top - heights.bowl, nan=0.0), 0.0, None)
    side = np.sign(heights.y - container.center_xy[1])
    out = np.zeros(len(candidates))
    for m, candidate in enumerate(candidates):
        rows, cols, _ = _strip(heights, candidate.region)
        out[m] = float(np.sum(fill[rows][:, cols & (side == candidate.direction)])) * heights.cell_area
    return out


@dataclass(frozen=True)
class _ObjectColumns:
    """An object's box samples (M, 3), world, m, and the occluded column per footprint cell (flat index, height m)."""

    samples: FloatArray
    cells: NDArray[np.int64]
    column: FloatArray


def _box_samples(obj: ObjectEstimate, spacing: float) -> FloatArray:
    """A lattice over the object's box (extent centred at the pose origin), world (M, 3), m.

    The samples are the centres of a split of each side into steps of at most ``spacing``, so a box
    aligned with the height map covers exactly its own cells, not a ring of its neighbours too.
    """
    extent = np.maximum(np.asarray(obj.extent, dtype=np.float64).reshape(3), 0.0)
    axes = [(np.arange(n) + 0.5) * e / n - e / 2.0 for e in extent for n in (max(1, math.ceil(e / spacing - 1e-9)),)]
    local = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    pose = np.asarray(obj.pose, dtype=np.float64)
    world: FloatArray = local @ pose[:3, :3].T + pose[:3, 3]
    return world


def _object_columns(obj: ObjectEstimate, heights: HeightMap, spacing: float) -> _ObjectColumns:
    samples = _box_samples(obj, spacing)
    idx = heights.flat_index(samples[:, :2])
    on = idx >= 0
    cells, inverse = np.unique(idx[on], return_inverse=True)
    bottom = np.full(cells.size, np.inf)
    np.minimum.at(bottom, inverse, samples[on, 2])
    column = np.clip(np.nan_to_num(bottom - heights.bowl.ravel()[cells], nan=0.0), 0.0, None)
    return _ObjectColumns(samples=samples, cells=cells.astype(np.int64), column=column)


def score_occluded_volume(
    candidates: Sequence[SweepCandidate],
    objects: Sequence[ObjectEstimate],
    heights: HeightMap,
    *,
    params: SweepParams = SweepParams(),
) -> FloatArray:
    """Criterion 1 (M,), m³: per candidate, the union of the occluded columns under the objects it removes.

    ``heights`` gives the grid and the bowl under it (its cloud is not used; module docstring).
    """
    columns = [_object_columns(obj, heights, params.object_lattice) for obj in objects]
    out = np.zeros(len(candidates))
    memo: dict[tuple[float, float], float] = {}  # +y and -y at one x_c sweep the same region
    for m, candidate in enumerate(candidates):
        key = (candidate.x_c, candidate.arc_radius)
        if key not in memo:
            union = np.zeros(heights.top.size)
            for col in columns:
                if col.cells.size and bool(np.any(candidate.region.contains(col.samples))):
                    np.maximum.at(union, col.cells, col.column)
            memo[key] = float(np.sum(union)) * heights.cell_area
        out[m] = memo[key]
    return out


def _split(scene: SceneEstimate | tuple[FloatArray, Sequence[ObjectEstimate]]) -> tuple[FloatArray, Sequence[ObjectEstimate]]:
    if isinstance(scene, SceneEstimate):
        return scene.cloud, scene.objects
    cloud, objects = scene
    return cloud, objects


def choose_sweep(
    scene: SceneEstimate | tuple[FloatArray, Sequence[ObjectEstimate]],
    criterion: Criterion,
    *,
    container: BinGeometry,
    params: SweepParams = SweepParams(),
    score_both: bool = True,
) -> SweepChoice:
    """Score every sweep candidate of the scene and choose the best by ``criterion`` (1 or 2; module docstring).

    Args:
        scene: a :class:`SceneEstimate`, or (cloud (N, 3) world m, objects).
        criterion: 1 (occluded volume made visible) or 2 (point-cloud volume on the motion).
        container: the container (the workspace's bowl).
        params: the thresholds.
        score_both: also compute the other criterion's scores (else they are NaN; criterion 2
            alone never looks at the objects).

    Returns:
        The :class:`SweepChoice`; ``chosen`` is None, with the reason, for an empty cloud, no
        feasible candidate, or no candidate scoring above ``params.min_volume``. Ties are broken by
        the emptier destination, then by order.

    Raises:
        ValueError: a criterion other than 1 or 2, or a cloud not (N, 3).
    """
    if criterion not in CRITERIA:
        raise ValueError(f"unknown sweep criterion {criterion!r}: use 1 or 2")
    cloud, objects = _split(scene)
    pts = _clean_cloud(cloud)
    nothing = np.zeros(0)
    if len(pts) == 0:
        return SweepChoice((), nothing, nothing, nothing, criterion, None, "empty cloud: nothing to sweep")
    heights = height_map(pts, container=container, cell=params.cell)
    h_top = top_height(heights, top_area=params.top_area)
    candidates = tuple(sweep_candidates_at(h_top, container=container, params=params))
    if not candidates:
        return SweepChoice(
            (), nothing, nothing, nothing, criterion, None, "no feasible sweep: the plate cannot dip below the rim with the clearance", h_top, heights
        )
    nan = np.full(len(candidates), np.nan)
    cloud_volume = score_point_cloud_volume(candidates, heights) if criterion == 2 or score_both else nan
    occluded = score_occluded_volume(candidates, objects, heights, params=params) if criterion == 1 or score_both else nan
    destination = _destination_volume(candidates, heights, container)
    scores = occluded if criterion == 1 else cloud_volume
    what = "occluded volume made visible" if criterion == 1 else "point-cloud volume swept"
    if not np.any(scores > params.min_volume):
        why = f"no candidate sweeps anything: criterion {criterion} ({what}) <= {params.min_volume * 1e6:g} cm³ for all {len(candidates)}"
        if criterion == 1 and not objects:
            why += " (no estimated objects)"
        return SweepChoice(candidates, occluded, cloud_volume, destination, criterion, None, why, h_top, heights)
    order = np.lexsort((np.arange(len(candidates)), destination, -scores))
    chosen = int(order[0])
    best = candidates[chosen]
    reason = f"criterion {criterion}: {best.label} has the most {what}, {scores[chosen] * 1e6:.1f} cm³"
    return SweepChoice(candidates, occluded, cloud_volume, destination, criterion, chosen, reason, h_top, heights)
