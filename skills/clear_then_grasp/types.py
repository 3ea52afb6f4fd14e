"""What paper B's stages hand to each other: detections, table objects from the cloud, and the table estimate.

Frames: image boxes in the colour image's pixels (u right, v down, the frame's
``rgb_intrinsics``); points, positions and footprints in the world frame (z up, metres), which for
the MICO2 table is the robot's base frame shifted to the table top (paper B's "robot coordinate
system", reached through the eye-to-hand calibration, Eq. 4-5). All frozen dataclasses; no stage
mutates its inputs.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass
from typing import Literal, TypeAlias

import numpy as np
from numpy.typing import NDArray

__all__ = ["CLASSES", "Detection", "FloatArray", "TableEstimate", "TableObject", "polygon_centroid"]

FloatArray = NDArray[np.float64]

TargetClass: TypeAlias = Literal["apple", "banana", "cup", "bottle"]
"""A class the detector knows: the type of a tree's target port, so an unknown class is a load-time error."""

CLASSES: tuple[str, ...] = typing.get_args(TargetClass)
"""The detector's object classes (paper B, Sec. IV-A), in its output order (index 0 is background in the network)."""


def polygon_centroid(polygon: FloatArray) -> FloatArray:
    """The area centroid (2,) of a simple polygon (K, 2), m; the mean of its vertices when K < 3 or its area is ~0."""
    poly = np.asarray(polygon, dtype=np.float64).reshape(-1, 2)
    if len(poly) < 3:
        return np.asarray(poly.mean(axis=0), dtype=np.float64)
    x, y = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    area = float(cross.sum()) / 2.0
    if abs(area) < 1e-12:
        return np.asarray(poly.mean(axis=0), dtype=np.float64)
    return np.array([float(((x + x1) * cross).sum()) / (6.0 * area), float(((y + y1) * cross).sum()) / (6.0 * area)])


@dataclass(frozen=True)
class Detection:
    """One SSD detection in a colour image.

    Attributes:
        label: the class, one of :data:`CLASSES`.
        score: the class's confidence after the softmax, 0 to 1.
        box: ``(u0, v0, u1, v1)``, colour-image pixels, u0 < u1 and v0 < v1 (top-left, bottom-right).
    """

    label: str
    score: float
    box: tuple[float, float, float, float]

    @property
    def centre(self) -> tuple[float, float]:
        """The box's centre ``(u, v)``, pixels."""
        u0, v0, u1, v1 = self.box
        return ((u0 + u1) / 2.0, (v0 + v1) / 2.0)


@dataclass(frozen=True)
class TableObject:
    """One object standing on the table, as a Euclidean cluster of the cloud shows it (Sec. II-B).

    Attributes:
        id: index within the estimate.
        points: (N, 3) its points, world frame, m.
        centroid: (3,) the points' mean, m.
        footprint: (K, 2) the convex hull of the points' x-y, counter-clockwise, m.
        height: its top above the table top (the highest point's z minus the table's), m: paper B's O_h.
        label: the detected class when a detection was associated with the cluster, else None.
        score: that detection's score (0 without one).
    """

    id: int
    points: FloatArray
    centroid: FloatArray
    footprint: FloatArray
    height: float
    label: str | None = None
    score: float = 0.0

    @property
    def position(self) -> FloatArray:
        """(2,) where it stands on the table: the footprint's centroid ``(x, y)``, m.

        The area centroid of the footprint polygon (the mean of its vertices when it has fewer
        than 3, or zero area; the points' mean without one). Not the points' mean: an overhead
        camera sees a tall object's top and the side facing it, so the mean of its points leans
        towards the camera (up to 18 mm for a bottle 0.3 m off the optical axis), while the x-y hull
        of those points is the object's whole cross-section.
        """
        return polygon_centroid(self.footprint) if len(self.footprint) else np.asarray(self.centroid[:2], dtype=np.float64)


@dataclass(frozen=True)
class TableEstimate:
    """Everything paper B's perception says about one frame.

    Attributes:
        detections: every detection above the detector's score threshold, best first.
        objects: the clusters on the table (the target among them).
        target: the index in ``objects`` of the target, or None when it was not detected or no
            cluster holds its detection.
        table_z: the fitted table plane's height, m (world z).
        stamp: the frame's stamp, s.
        camera: the camera's name.
    """

    detections: tuple[Detection, ...]
    objects: tuple[TableObject, ...]
    target: int | None
    table_z: float
    stamp: float
    camera: str = "overhead"

    @property
    def target_object(self) -> TableObject | None:
        """The target's cluster, if any."""
        return None if self.target is None else self.objects[self.target]

    @property
    def obstacles(self) -> tuple[TableObject, ...]:
        """Every object but the target."""
        return tuple(o for o in self.objects if o.id != self.target)
