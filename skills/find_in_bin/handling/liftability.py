"""Which object the one-by-one removal baseline lifts next (paper A, Sec. IV-C, the "simple" strategy).

The paper's simple strategy removes objects one after another; the most liftable is the one a
suction cup reaches best: a flat upward face nothing covers, on top of the pile. Pure: reads only
the :class:`~clutterbt.skills.find_in_bin.perception.types.SceneEstimate`.
"""

from __future__ import annotations

import math

import numpy as np
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate

__all__ = ["FLAT_WITHIN_DEG", "liftability_order"]

FLAT_WITHIN_DEG = 60.0
"""A plane whose normal is within this of world +z is a face the nozzle can come down on, deg."""


def liftability_order(scene: SceneEstimate) -> list[ObjectEstimate]:
    """The objects, most liftable first: un-occluded flat faces first, then the highest, then the largest.

    The key, compared in order: whether the object has an upward flat face (+1) and one of them is
    un-occluded (+1); the height of its highest point (world z, m); its pixel count.
    """

    def key(obj: ObjectEstimate) -> tuple[int, float, int]:
        flat = [s for s in obj.surfaces if s.surface.kind == "plane" and float(s.surface.normal[2]) > math.cos(math.radians(FLAT_WITHIN_DEG))]
        clear = any(not s.occluded for s in flat)
        top = max((float(np.max(s.surface.points[:, 2])) for s in obj.surfaces), default=-math.inf)
        return (int(clear) + int(bool(flat)), top, len(obj.pixels))

    return sorted(scene.objects, key=key, reverse=True)
