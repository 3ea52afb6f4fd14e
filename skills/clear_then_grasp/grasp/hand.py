"""The two-finger hand's geometry in its tool frame, and the tool frame of a grasp.

Tool frame (the arm group's tool frame, MICO2: ``mico_end_effector``): origin at the grasp centre
between the finger pads, +z along the approach (out of the palm, towards the finger tips), +x
towards finger 1 (the closing axis: the pads move along x), +y = z x x (across the pads' width).
Metres.

:class:`HandGeometry`'s defaults are the MICO2's (``backends/robots/mico2.urdf``, the collision
boxes of ``mico_link_6`` and the fingers, fully open); ``tests/skills/clear_then_grasp`` checks them
against the URDF. The hand's parts, along the tool's z (the approach):

- the pads: ``x`` from ``max_opening_m / 2`` to ``max_opening_m / 2 + pad_thickness_m`` on each side
  when open, ``|y| <= pad_width_m / 2``, ``z`` from ``pad_root_m`` (where they leave the palm) to
  ``pad_tip_m`` (their tips, past the grasp centre);
- the palm: ``|x| <= palm_half_x_m``, ``|y| <= palm_half_y_m``, ``z`` from ``palm_back_m`` to ``pad_root_m``;
- the wrist: a cylinder of ``wrist_radius_m`` about the z axis, ``z`` from ``wrist_back_m`` to ``palm_back_m``.

Pure numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["DEFAULT_HAND", "HandGeometry", "grasp_frame"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class HandGeometry:
    """A parallel two-finger hand in its tool frame (module docstring), m.

    Attributes:
        max_opening_m: the opening between the pads when fully open (MICO2: 85 mm).
        pad_thickness_m: each pad's thickness along x.
        pad_width_m: each pad's width along y.
        pad_root_m: z where the pads leave the palm (negative: behind the grasp centre).
        pad_tip_m: z of the pads' tips.
        palm_half_x_m: the palm's half size along x.
        palm_half_y_m: the palm's half size along y.
        palm_back_m: z of the palm's back face (where the wrist starts).
        wrist_radius_m: the wrist cylinder's radius.
        wrist_back_m: z of the wrist cylinder's far end.
    """

    max_opening_m: float = 0.085
    pad_thickness_m: float = 0.010
    pad_width_m: float = 0.022
    pad_root_m: float = -0.045
    pad_tip_m: float = 0.035
    palm_half_x_m: float = 0.045
    palm_half_y_m: float = 0.025
    palm_back_m: float = -0.065
    wrist_radius_m: float = 0.040
    wrist_back_m: float = -0.150

    @property
    def open_half_m(self) -> float:
        """Half the full opening: the pads' inner faces are at ``x = +-open_half_m`` when open."""
        return self.max_opening_m / 2.0

    def key_points(self, samples: int = 16) -> FloatArray:
        """(K, 3) points in the tool frame bounding the hand: the pads' and the palm's box corners, the wrist's end circles.

        Their lowest world z over a pose is the hand's lowest point (for the table clearance).
        """
        oh, t, hw = self.open_half_m, self.pad_thickness_m, self.pad_width_m / 2.0
        corners: list[tuple[float, float, float]] = []
        for sx in (-1.0, 1.0):
            for x in (oh, oh + t):
                for y in (-hw, hw):
                    for z in (self.pad_root_m, self.pad_tip_m):
                        corners.append((sx * x, y, z))
        for x in (-self.palm_half_x_m, self.palm_half_x_m):
            for y in (-self.palm_half_y_m, self.palm_half_y_m):
                for z in (self.palm_back_m, self.pad_root_m):
                    corners.append((x, y, z))
        angles = 2.0 * math.pi * np.arange(samples) / samples
        circle = np.column_stack([self.wrist_radius_m * np.cos(angles), self.wrist_radius_m * np.sin(angles)])
        rings = [np.column_stack([circle, np.full(samples, z)]) for z in (self.palm_back_m, self.wrist_back_m)]
        return np.vstack([np.array(corners), *rings])

    def closing_box(self, shrink_m: float = 0.0015) -> tuple[FloatArray, FloatArray]:
        """The volume between the open pads, from their roots to their tips: (half extents (3,), centre (3,)) in the tool frame.

        Shrunk by ``shrink_m`` on every side so that, attached to the tool in the planning scene, it
        does not touch the pads and the palm it lies between (they bound it exactly).
        """
        half = np.array([self.open_half_m, self.pad_width_m / 2.0, (self.pad_tip_m - self.pad_root_m) / 2.0]) - shrink_m
        centre = np.array([0.0, 0.0, (self.pad_tip_m + self.pad_root_m) / 2.0])
        return half, centre


DEFAULT_HAND = HandGeometry()
"""The MICO2's hand, fully open."""


def grasp_frame(closing_axis: FloatArray, approach: FloatArray) -> FloatArray:
    """The tool's rotation (3, 3) in the world: columns x = ``closing_axis``, y = z x x, z = ``approach`` (unit (3,) each, orthogonal)."""
    x = np.asarray(closing_axis, dtype=np.float64)
    z = np.asarray(approach, dtype=np.float64)
    y = np.array([z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]])
    return np.column_stack([x, y, z])
