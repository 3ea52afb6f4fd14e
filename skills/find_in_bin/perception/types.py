"""What the perception stages hand to each other, and the SceneEstimate they produce.

Frames: points and normals in the world frame (metres) unless a name says otherwise; sizes of
surface models in millimetres, as in the object database. All frozen dataclasses; no stage
mutates its inputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np
from numpy.typing import NDArray

FloatArray: TypeAlias = NDArray[np.float64]
SurfaceKind: TypeAlias = Literal["plane", "cylinder"]


@dataclass(frozen=True)
class ColourCluster:
    """Pixels of one colour inside the container.

    Attributes:
        colour: the database colour name it matched (``red``, ``yellow``...).
        mask: (H, W) bool, the cluster's pixels (valid depth only).
        hue_deg: the cluster's median hue, degrees.
    """

    colour: str
    mask: NDArray[np.bool_]
    hue_deg: float


@dataclass(frozen=True)
class DetectedSurface:
    """One surface found by RANSAC in a colour cluster.

    Attributes:
        id: index within the frame's detections.
        colour: its cluster's colour.
        kind: ``plane`` or ``cylinder``.
        points: (N, 3) inlier points, world frame, m.
        pixels: (N, 2) their (row, col) pixel indices.
        centroid: (3,) mean of the inliers, m.
        normal: (3,) unit outward normal (towards the camera) for a plane; for a cylinder the
            normal at the centroid, pointing away from the axis.
        axis: (3,) unit axis direction for a cylinder, None for a plane.
        radius: cylinder radius, m (None for a plane).
        boundary: (K, 3) ordered boundary points of the inlier region (plane: its 2-D hull in
            the plane, lifted back to 3-D; cylinder: the hull in the unrolled surface), m.
    """

    id: int
    colour: str
    kind: SurfaceKind
    points: FloatArray
    pixels: NDArray[np.int64]
    centroid: FloatArray
    normal: FloatArray
    axis: FloatArray | None = None
    radius: float | None = None
    boundary: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))


@dataclass(frozen=True)
class ShapeFit:
    """A generic shape model fitted to an un-occluded surface (Sec. III-B-1).

    Attributes:
        shape: ``rectangle``, ``triangle``, ``circle`` or ``cylinder``.
        size_mm: its two size parameters, in the database's convention (see objectdb).
        area_ratio: detected area / fitted area (accepted when >= 0.7).
        outline: (K, 3) the fitted shape's outline in the world, m (for overlays).
    """

    shape: str
    size_mm: tuple[float, float]
    area_ratio: float
    outline: FloatArray


@dataclass(frozen=True)
class SurfaceIdentity:
    """A surface's occlusion status and its distribution over surface models (Eq. 1-3).

    Attributes:
        surface: the detected surface.
        occluded: whether something lies between the camera and its boundary region (Fig. 7).
        fit: the accepted generic shape fit (un-occluded surfaces), else None.
        probabilities: surface model id -> P(S_m, S_d), summing to 1 (empty: nothing fits).
    """

    surface: DetectedSurface
    occluded: bool
    fit: ShapeFit | None
    probabilities: dict[int, float]


@dataclass(frozen=True)
class ObjectEstimate:
    """One object: its surfaces and its ranked distribution over object models (Eq. 4-5).

    Attributes:
        id: index within the estimate.
        colour: the colour of its surfaces.
        surfaces: the identified surfaces clustered into it.
        probabilities: object model id -> P(O_m | surfaces), summing to 1, virtual models
            folded into the real object they stand for.
        pose: (4, 4) estimated pose in the world (origin at the centroid of its points,
            z along the best surface's normal), m.
        extent: (3,) estimated size along the pose's axes, m.
        pixels: (N, 2) (row, col) of all its surfaces' pixels.
    """

    id: int
    colour: str
    surfaces: tuple[SurfaceIdentity, ...]
    probabilities: dict[int, float]
    pose: FloatArray
    extent: FloatArray
    pixels: NDArray[np.int64]

    def ranked(self) -> list[tuple[int, float]]:
        """(object model id, probability), most probable first."""
        return sorted(self.probabilities.items(), key=lambda item: (-item[1], item[0]))


@dataclass(frozen=True)
class SceneEstimate:
    """Everything perception says about one frame.

    Attributes:
        objects: the estimated objects.
        cloud: (N, 3) the container's contents as a point cloud, world, m (for sweep
            planning and the planning scene).
        stamp: the frame's stamp, s.
        method: ``proposed`` (occlusion-aware) or ``no_occlusion_aware`` (every surface
            treated as un-occluded: the paper's baseline).
    """

    objects: tuple[ObjectEstimate, ...]
    cloud: FloatArray
    stamp: float
    method: str = "proposed"
