"""The known static geometry of the two worlds, shared by the simulator, perception and planning.

World frame: z up, origin on the table top below the robot's base; x points away from
the robot, y to its left. Paper A measures its container "in advance"; these are those
measurements.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class BinGeometry:
    """A part-sphere bowl standing on the table.

    Attributes:
        center_xy: (x, y) of the bowl's axis in the world, m.
        bottom_z: height of the inner surface's lowest point, m.
        radius: radius of the sphere the inner surface is part of, m.
        depth: from the inner bottom to the rim, m.
        wall: wall thickness, m.
    """

    center_xy: tuple[float, float] = (0.45, 0.0)
    bottom_z: float = 0.005
    radius: float = 0.25
    depth: float = 0.10
    wall: float = 0.005

    @property
    def sphere_center(self) -> NDArray[np.float64]:
        """Centre of the inner sphere, world, m."""
        return np.array([self.center_xy[0], self.center_xy[1], self.bottom_z + self.radius])

    @property
    def rim_z(self) -> float:
        """Height of the rim, m."""
        return self.bottom_z + self.depth

    @property
    def rim_radius(self) -> float:
        """Radius of the rim circle, m."""
        return math.sqrt(self.radius**2 - (self.radius - self.depth) ** 2)

    def inner_surface_z(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """Height (N,) of the inner surface below points ``xy`` (N, 2); NaN outside the rim circle."""
        pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        r2 = np.sum((pts - np.asarray(self.center_xy)) ** 2, axis=1)
        z = self.sphere_center[2] - np.sqrt(np.maximum(self.radius**2 - r2, 0.0))
        return np.where(r2 <= self.rim_radius**2, z, np.nan)

    def contains(self, points: NDArray[np.float64], margin: float = 0.0) -> NDArray[np.bool_]:
        """Which points (N, 3) lie inside the bowl's volume (inside the sphere, below the rim + ``margin``)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        inside_sphere = np.linalg.norm(pts - self.sphere_center, axis=1) <= self.radius + margin
        inside: NDArray[np.bool_] = inside_sphere & (pts[:, 2] <= self.rim_z + margin) & (pts[:, 2] >= self.bottom_z - margin)
        return inside


@dataclass(frozen=True)
class TableGeometry:
    """The table top: a box whose top face is at z = 0.

    Attributes:
        center_xy: (x, y) of the top face's centre, m.
        size_xy: (length along x, width along y), m.
        thickness: m.
    """

    center_xy: tuple[float, float] = (0.45, 0.0)
    size_xy: tuple[float, float] = (0.9, 1.2)
    thickness: float = 0.04

    def on_top(self, xy: NDArray[np.float64], margin: float = 0.0) -> NDArray[np.bool_]:
        """Which points ``xy`` (N, 2) lie over the table top, at least ``margin`` m inside its edges."""
        pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2) - np.asarray(self.center_xy)
        half = np.asarray(self.size_xy) / 2.0 - margin
        over: NDArray[np.bool_] = np.all(np.abs(pts) <= half, axis=1)
        return over


BIN = BinGeometry()
"""The bin world's container (paper A)."""

TABLE = TableGeometry()
"""The table both worlds stand on."""
