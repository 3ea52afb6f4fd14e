"""Where an interfering obstacle may go, and the three placement policies (paper B, Sec. III, and two baselines).

**Free cells** (:func:`free_cells`): a cell of the grid is free for the obstacle when

1. the caller allows it (``valid``: a boolean (ny, nx) grid, or a function of cell centres
   (N, 2) -> (N,) bool; the planner's veto: the arm cannot reach it, or cannot place there
   without collision);
2. the obstacle's *footprint disc* there (centred on the cell, radius the farthest footprint
   vertex from the obstacle's position: any yaw fits) lies on the grid (the table);
3. that disc keeps ``clearance_m`` from every other object's footprint (2 cm: room for the
   gripper's fingers beside it when letting go, and for the perception's few millimetres of
   footprint error), and ``target_clearance_m`` from the target's (5 cm, the paper rule's
   ``max_gap_m``: a moved obstacle must not interfere again).

**Policies** (:func:`relocate`, :data:`POLICIES`), all on the same grid and free cells:

- ``apf``: the minimum of the potential field's total (Eq. 3, :mod:`.apf`) over the free cells;
  cells within ``tie_tolerance`` of the minimum tie, and the one nearest the obstacle's position
  wins (the paper: "if there are multiple minimum points, we choose the closest point to this
  obstacle"); still equal: the lowest row, then column (smallest y, then x);
- ``nearest``: the free cell nearest the obstacle's position (the least motion that frees the
  target; equal distances: the lowest row, then column);
- ``random``: a free cell drawn uniformly with ``numpy.random.default_rng(seed)`` (Stilman et al.'s
  sampling, the paper's foil).

No free cell: the relocation has no spot (``spot is None``). Pure functions; the world frame
(x away from the robot, y to its left), metres.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal, TypeAlias

import numpy as np
from clutterbt.skills.clear_then_grasp.relocation.apf import PAPER_PARAMS, ApfParams, PlacementGrid, PotentialField, potential_field
from clutterbt.skills.clear_then_grasp.types import FloatArray, TableObject
from numpy.typing import NDArray

__all__ = [
    "DEFAULT_PLACEMENT",
    "POLICIES",
    "PlacementParams",
    "Policy",
    "ReachBounds",
    "Relocation",
    "Spot",
    "Validity",
    "apf_spot",
    "distance_to_polygon",
    "footprint_radius",
    "free_cells",
    "moved",
    "nearest_spot",
    "random_spot",
    "ranked_spots",
    "relocate",
]

BoolArray = NDArray[np.bool_]

Policy: TypeAlias = Literal["apf", "random", "nearest"]
POLICIES: tuple[Policy, ...] = ("apf", "random", "nearest")
"""The placement policies: the paper's potential field and the two comparison baselines."""

Validity: TypeAlias = Callable[[FloatArray], BoolArray] | BoolArray | None
"""The caller's veto: a (ny, nx) bool grid, a function of cell centres (N, 2) -> (N,) bool, or None (every cell allowed)."""


@dataclass(frozen=True)
class PlacementParams:
    """Thresholds of :func:`free_cells` and the ``apf`` policy's ties (see the module docstring).

    Attributes:
        clearance_m: least gap between the obstacle's footprint disc and another object's footprint, m: 2 cm.
        target_clearance_m: least gap between the disc and the target's footprint, m: 5 cm.
        tie_tolerance: ``apf`` cells whose total is within this of the minimum tie, m (F's unit): 1e-9.
    """

    clearance_m: float = 0.02
    target_clearance_m: float = 0.05
    tie_tolerance: float = 1e-9


DEFAULT_PLACEMENT = PlacementParams()


@dataclass(frozen=True)
class Spot:
    """A chosen cell.

    Attributes:
        xy: (2,) its centre, world, m: where the obstacle's position goes.
        cell: (row, column) in the grid.
        total: the potential field's total there (Eq. 3), m.
        distance_m: from the obstacle's position, m.
    """

    xy: FloatArray
    cell: tuple[int, int]
    total: float
    distance_m: float


@dataclass(frozen=True)
class Relocation:
    """Where one policy puts one obstacle.

    Attributes:
        policy: ``apf``, ``random`` or ``nearest``.
        obstacle: the obstacle's ``TableObject.id``.
        spot: the chosen cell, or None when no cell is free.
        free: (ny, nx) the free cells it chose among.
        field: the potential field of the obstacle (every policy's, for comparison).
    """

    policy: Policy
    obstacle: int
    spot: Spot | None
    free: BoolArray
    field: PotentialField


def footprint_radius(obj: TableObject) -> float:
    """The farthest footprint vertex from the object's position, m (0 without a footprint): its disc fits any yaw."""
    if len(obj.footprint) == 0:
        return 0.0
    return float(np.max(np.linalg.norm(np.asarray(obj.footprint) - obj.position, axis=1)))


def distance_to_polygon(points: FloatArray, polygon: FloatArray) -> FloatArray:
    """(N,) distance from points (N, 2) to a convex counter-clockwise polygon (K, 2), m: 0 inside.

    A polygon of one vertex is a point, of two a segment.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    poly = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    if len(poly) == 1:
        out: FloatArray = np.linalg.norm(pts - poly[0], axis=1)
        return out
    a = poly if len(poly) > 2 else poly[:1]
    b = np.roll(poly, -1, axis=0) if len(poly) > 2 else poly[1:2]
    ab = b - a  # (E, 2) edges
    ap = pts[:, None, :] - a[None, :, :]  # (N, E, 2)
    t = np.clip(np.einsum("nei,ei->ne", ap, ab) / np.maximum(np.einsum("ei,ei->e", ab, ab), 1e-18), 0.0, 1.0)
    nearest = np.sqrt(np.min(np.sum((ap - t[..., None] * ab[None, :, :]) ** 2, axis=-1), axis=1))
    if len(poly) > 2:
        cross = ab[None, :, 0] * ap[..., 1] - ab[None, :, 1] * ap[..., 0]  # >= 0 on the inner side of every edge
        nearest = np.where(np.all(cross >= 0.0, axis=1), 0.0, nearest)
    return np.asarray(nearest, dtype=np.float64)


def _allowed(grid: PlacementGrid, valid: Validity) -> BoolArray:
    if valid is None:
        return np.ones(grid.shape, dtype=bool)
    if callable(valid):
        centres = grid.xy().reshape(-1, 2)
        verdict = np.asarray(valid(centres), dtype=bool)
        if verdict.shape != (len(centres),):
            raise ValueError(f"the validity function must return ({len(centres)},) bools for ({len(centres)}, 2) cells, got {verdict.shape}")
        return verdict.reshape(grid.shape)
    mask = np.asarray(valid, dtype=bool)
    if mask.shape != grid.shape:
        raise ValueError(f"the validity grid is {mask.shape}, the placement grid {grid.shape}")
    return mask.copy()


def free_cells(
    grid: PlacementGrid,
    obstacle: TableObject,
    objects: Sequence[TableObject],
    *,
    target: int | None = None,
    valid: Validity = None,
    params: PlacementParams = DEFAULT_PLACEMENT,
) -> BoolArray:
    """(ny, nx) the cells the obstacle may be put at (the module docstring's three tests).

    Args:
        grid: the cells.
        obstacle: the object to move (its footprint disc; it is no obstacle to itself).
        objects: every object on the table; ``obstacle`` itself, if there, is skipped by id.
        target: the id of the target (kept ``target_clearance_m`` away), or None.
        valid: the caller's veto.
        params: the clearances.
    """
    free = _allowed(grid, valid)
    radius = footprint_radius(obstacle)
    x0, x1, y0, y1 = grid.bounds
    free &= ((grid.x - radius >= x0 - 1e-12) & (grid.x + radius <= x1 + 1e-12))[None, :]
    free &= ((grid.y - radius >= y0 - 1e-12) & (grid.y + radius <= y1 + 1e-12))[:, None]
    centres = grid.xy().reshape(-1, 2)
    for obj in objects:
        if obj.id == obstacle.id:
            continue
        keep = radius + (params.target_clearance_m if obj.id == target else params.clearance_m)
        distance = distance_to_polygon(centres, obj.footprint) if len(obj.footprint) else np.linalg.norm(centres - obj.position, axis=1)
        free &= (distance > keep).reshape(grid.shape)
    return free


def _spot(field: PotentialField, index: int) -> Spot:
    row, col = np.unravel_index(index, field.grid.shape)
    xy = np.array([field.grid.x[col], field.grid.y[row]])
    return Spot(xy=xy, cell=(int(row), int(col)), total=float(field.total[row, col]), distance_m=float(np.linalg.norm(xy - field.origin)))


def apf_spot(field: PotentialField, free: BoolArray, tie_tolerance: float = DEFAULT_PLACEMENT.tie_tolerance) -> Spot | None:
    """The ``apf`` policy: the free cell of least total (ties: nearest the obstacle, then the lowest flat index); None when none is free."""
    candidates = np.flatnonzero(free.ravel())
    if len(candidates) == 0:
        return None
    totals = field.total.ravel()[candidates]
    tied = candidates[totals <= float(totals.min()) + tie_tolerance]
    distance = field.grid.distance_to(field.origin).ravel()[tied]
    return _spot(field, int(tied[np.lexsort((tied, distance))[0]]))


def nearest_spot(field: PotentialField, free: BoolArray) -> Spot | None:
    """The ``nearest`` policy: the free cell nearest the obstacle's position (ties: the lowest flat index); None when none is free."""
    candidates = np.flatnonzero(free.ravel())
    if len(candidates) == 0:
        return None
    distance = field.grid.distance_to(field.origin).ravel()[candidates]
    return _spot(field, int(candidates[np.lexsort((candidates, distance))[0]]))


def random_spot(field: PotentialField, free: BoolArray, rng: np.random.Generator) -> Spot | None:
    """The ``random`` policy: a free cell drawn uniformly with ``rng`` (one draw); None when none is free."""
    candidates = np.flatnonzero(free.ravel())
    if len(candidates) == 0:
        return None
    return _spot(field, int(candidates[int(rng.integers(len(candidates)))]))


def ranked_spots(relocation: Relocation, limit: int, seed: int = 0) -> list[Spot]:
    """The free cells in the order the relocation's policy prefers them, at most ``limit``: what a planner tries in turn.

    The policy's choice is the minimum over the cells the arm can reach and place on: the caller
    tries these until one plans (the planner's veto, applied lazily, so only the cells it needs are
    planned). ``apf``: by total (Eq. 3), then distance to the obstacle, then flat index (the first
    is :func:`apf_spot`'s); ``nearest``: by distance, then flat index (the first is
    :func:`nearest_spot`'s); ``random``: a uniform random order drawn with ``default_rng(seed)``.
    """
    field, free = relocation.field, relocation.free
    candidates = np.flatnonzero(free.ravel())
    if len(candidates) == 0 or limit <= 0:
        return []
    distance = field.grid.distance_to(field.origin).ravel()[candidates]
    if relocation.policy == "apf":
        order = candidates[np.lexsort((candidates, distance, field.total.ravel()[candidates]))]
    elif relocation.policy == "nearest":
        order = candidates[np.lexsort((candidates, distance))]
    else:
        order = np.random.default_rng(seed).permutation(candidates)
    return [_spot(field, int(index)) for index in order[:limit]]


@dataclass(frozen=True)
class ReachBounds:
    """The distances from the robot's base, m, at which placing the held object is still worth planning.

    The arm's reach is an annulus about its base whose outer edge comes in as the hand must be
    higher (a tall obstacle is held at its top, and placed with the hand that high plus the
    lowering), so a place the inverse kinematics cannot reach rules out every cell at least as
    far out, and one nearer than the annulus's middle every cell at least as near
    (:meth:`narrowed`), and ``step_m`` more: the policy's next cells lie around the same minimum,
    and without the step a search at the reach's edge would give up a few millimetres at a time.
    The policy's order among the cells left is unchanged: the spot is its best cell the arm can reach.
    """

    inner_m: float
    outer_m: float
    middle_m: float
    step_m: float = 0.02

    @classmethod
    def annulus(cls, inner_m: float, outer_m: float, step_m: float = 0.02) -> ReachBounds:
        """Bounds from the arm's nominal reach; each out-of-reach place narrows them by ``step_m`` beyond it."""
        return cls(inner_m, outer_m, 0.5 * (inner_m + outer_m), step_m)

    def admits(self, radius_m: float) -> bool:
        """Whether a cell ``radius_m`` from the base may still be reachable."""
        return self.inner_m < radius_m < self.outer_m

    def narrowed(self, radius_m: float) -> ReachBounds:
        """The bounds after a place ``radius_m`` from the base was out of reach: that side of the annulus ends ``step_m`` short of it."""
        if radius_m >= self.middle_m:
            return dataclasses.replace(self, outer_m=min(self.outer_m, radius_m - self.step_m))
        return dataclasses.replace(self, inner_m=max(self.inner_m, radius_m + self.step_m))


def relocate(
    policy: Policy,
    grid: PlacementGrid,
    obstacle: TableObject,
    objects: Sequence[TableObject],
    *,
    target: int | None = None,
    valid: Validity = None,
    params: ApfParams = PAPER_PARAMS,
    placement: PlacementParams = DEFAULT_PLACEMENT,
    seed: int = 0,
) -> Relocation:
    """Where ``policy`` puts ``obstacle``: its field, the free cells and the chosen spot.

    Args:
        policy: ``apf``, ``random`` or ``nearest``.
        grid: the cells (the table the arm can reach: :meth:`PlacementGrid.over_table`).
        obstacle: the object to move.
        objects: every object on the table, the target among them (``obstacle`` is skipped by id).
        target: the target's id (its larger clearance), or None.
        valid: the caller's veto (:data:`Validity`).
        params: the potential field's parameters.
        placement: the clearances and the ties' tolerance.
        seed: seeds the ``random`` policy.

    Raises:
        ValueError: an unknown policy, or a validity grid of the wrong shape.
    """
    if policy not in POLICIES:
        raise ValueError(f"unknown placement policy {policy!r}; expected one of {', '.join(POLICIES)}")
    field = potential_field(grid, obstacle, objects, params)
    free = free_cells(grid, obstacle, objects, target=target, valid=valid, params=placement)
    if policy == "apf":
        spot = apf_spot(field, free, placement.tie_tolerance)
    elif policy == "nearest":
        spot = nearest_spot(field, free)
    else:
        spot = random_spot(field, free, np.random.default_rng(seed))
    return Relocation(policy=policy, obstacle=obstacle.id, spot=spot, free=free, field=field)


def moved(obj: TableObject, xy: FloatArray) -> TableObject:
    """A copy of ``obj`` translated in x-y so its position is ``xy`` (2,), m: points, centroid and footprint shifted alike."""
    shift = np.asarray(xy, dtype=np.float64) - obj.position
    shift3 = np.array([shift[0], shift[1], 0.0])
    return dataclasses.replace(
        obj,
        points=np.asarray(obj.points, dtype=np.float64) + shift3 if len(obj.points) else np.asarray(obj.points, dtype=np.float64),
        centroid=np.asarray(obj.centroid, dtype=np.float64) + shift3,
        footprint=np.asarray(obj.footprint, dtype=np.float64) + shift if len(obj.footprint) else np.asarray(obj.footprint, dtype=np.float64),
    )
