"""The paper's interference rule (paper B, Sec. I and IV-C): an obstacle is in the way when it is close to the target and higher.

Paper B decides which obstacles to move "according to the Euclidean distances between the target
object and obstacles" (Sec. IV-C), the ones "close to the target object and higher than the target
object" (Sec. I); it gives no threshold. This module is that geometric rule, kept as the ``paper``
option to compare with the planning-scene check (which asks whether the grasp itself collides):

- **close**: the gap between the obstacle's and the target's footprints (the convex hulls of their
  points' x-y, :func:`clutterbt.backends.polygons.polygon_gap`; 0 when they touch) is at most
  ``max_gap_m``. Footprints, not centres: what blocks a two-finger grasp is the room left beside
  the target, and a bottle's centre 10 cm away leaves less room than an apple's. 5 cm: the MICO2's
  finger is ~2 cm wide and needs ~2 cm of approach clearance beside the target's side, so a gap
  below ~4-5 cm blocks that side; the table scenes place interfering obstacles 1-3.5 cm from the
  target and the others at least 10 cm away, on either side of this threshold.
- **higher**: its height exceeds the target's by more than ``min_taller_m`` (1 cm: above the
  height estimate's error, < 3 mm for objects in full view). A lower neighbour leaves a top grasp
  free; the paper moves only higher ones.

Both must hold. Pure functions of the objects' footprints and heights (world frame, metres).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from clutterbt.backends.polygons import polygon_gap
from clutterbt.skills.clear_then_grasp.types import TableEstimate, TableObject

__all__ = ["PAPER_RULE", "Interference", "PaperRule", "paper_interference", "paper_interfering"]


@dataclass(frozen=True)
class PaperRule:
    """The thresholds of the paper's rule (see the module docstring).

    Attributes:
        max_gap_m: an obstacle is close when its footprint is at most this far from the target's, m: 5 cm.
        min_taller_m: it is higher when taller than the target by more than this, m: 1 cm.
    """

    max_gap_m: float = 0.05
    min_taller_m: float = 0.01


PAPER_RULE = PaperRule()


@dataclass(frozen=True)
class Interference:
    """The rule's verdict on one obstacle.

    Attributes:
        obstacle: the obstacle's ``TableObject.id``.
        gap_m: the gap between its footprint and the target's, m (0 when they touch or overlap).
        distance_m: the distance between their positions (footprint centroids), m.
        height_excess_m: its height minus the target's, m.
        close: ``gap_m <= max_gap_m``.
        higher: ``height_excess_m > min_taller_m``.
    """

    obstacle: int
    gap_m: float
    distance_m: float
    height_excess_m: float
    close: bool
    higher: bool

    @property
    def interferes(self) -> bool:
        """Close and higher: the paper moves it before grasping."""
        return self.close and self.higher


def _gap(a: TableObject, b: TableObject) -> float:
    """Footprint gap, m; positions' distance when either footprint is not a polygon (fewer than 3 vertices)."""
    if len(a.footprint) >= 3 and len(b.footprint) >= 3:
        return polygon_gap(a.footprint, b.footprint)
    return float(np.linalg.norm(a.position - b.position))


def paper_interference(target: TableObject, obstacles: Sequence[TableObject], rule: PaperRule = PAPER_RULE) -> tuple[Interference, ...]:
    """The rule's verdict on every obstacle, nearest to the target first (equal gaps: by distance, then id).

    Args:
        target: the object to grasp.
        obstacles: the others (the target itself, if among them, is skipped by id).
        rule: the thresholds.
    """
    verdicts = []
    for obstacle in obstacles:
        if obstacle.id == target.id:
            continue
        gap = _gap(obstacle, target)
        excess = obstacle.height - target.height
        verdicts.append(
            Interference(
                obstacle=obstacle.id,
                gap_m=gap,
                distance_m=float(np.linalg.norm(obstacle.position - target.position)),
                height_excess_m=excess,
                close=gap <= rule.max_gap_m,
                higher=excess > rule.min_taller_m,
            )
        )
    verdicts.sort(key=lambda v: (v.gap_m, v.distance_m, v.obstacle))
    return tuple(verdicts)


def paper_interfering(estimate: TableEstimate, rule: PaperRule = PAPER_RULE) -> tuple[int, ...]:
    """The ids of the estimate's obstacles the paper's rule says to move, nearest to the target first; () without a target."""
    target = estimate.target_object
    if target is None:
        return ()
    return tuple(v.obstacle for v in paper_interference(target, estimate.obstacles, rule) if v.interferes)
