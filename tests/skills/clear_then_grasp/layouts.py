"""Hand-made table layouts for the pure tests: table objects from a footprint and a height (no points)."""

from __future__ import annotations

import math

import numpy as np
from clutterbt.skills.clear_then_grasp.types import TableObject, polygon_centroid


def disc(centre: tuple[float, float], radius: float, n: int = 32) -> np.ndarray:
    """A counter-clockwise n-gon (n, 2) through a circle of ``radius`` about ``centre``, m."""
    angles = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    return np.stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles)], axis=1)


def standing(index: int, centre: tuple[float, float], radius: float, height: float, label: str | None = None) -> TableObject:
    """A round object of ``radius`` and ``height`` (m) standing at ``centre`` (world x-y, m), id ``index``."""
    footprint = disc(centre, radius)
    centroid = np.array([*polygon_centroid(footprint), height / 2.0])
    return TableObject(
        id=index, points=np.zeros((0, 3)), centroid=centroid, footprint=footprint, height=height, label=label, score=1.0 if label else 0.0
    )


APPLE_R, APPLE_H = 0.0375, 0.0615
CUP_R, CUP_H = 0.04, 0.095
BOTTLE_R, BOTTLE_H = 0.0325, 0.21
BANANA_H = 0.0305
"""The table classes' radii and heights, m (``backends/objects/table.yaml``)."""
