"""Stand-in detection sources for paper B until its SSD detector is built: boxes from the simulator's ground truth.

Bench-only: they read the sim camera's segmentation (which body each depth pixel sees), the
oracle's knowledge, so no skill may use them. They give what a labeller would draw around each
object in the colour image (the paper's data set was labelled with LabelImg), with a score of 1,
as detections (:class:`~clutterbt.skills.clear_then_grasp.types.Detection`); bound to one capture's
segmentation they are a :data:`~clutterbt.skills.clear_then_grasp.obstacles.association.DetectionSource`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.clear_then_grasp.types import Detection
from clutterbt.skills.core.perception.projection import colour_model, project_points
from numpy.typing import NDArray

__all__ = ["MIN_BOX_PIXELS", "segmentation_detections"]

MIN_BOX_PIXELS = 20
"""Least valid depth pixels of an object for :func:`segmentation_detections` to give it a box."""


def segmentation_detections(
    frame: RGBDFrame, segmentation: NDArray[np.integer], labels: Mapping[int, str], *, score: float = 1.0, pad_px: float = 2.0
) -> tuple[Detection, ...]:
    """Stand-in detections: per labelled body, the colour-image box around its depth pixels.

    Each body's valid depth pixels (at least :data:`MIN_BOX_PIXELS`) are taken to the world
    (:meth:`RGBDFrame.points_world`) and projected into the colour image (``rgb_intrinsics``, the
    shared ``T_world_camera``); the box is their extent plus ``pad_px``, clipped to the image.

    Args:
        frame: the capture.
        segmentation: (H, W) body ids of the depth pixels (the sim camera's ``last_segmentation``).
        labels: body id -> class; bodies not named get no box (a box obstacle is no detector class).
        score: every detection's score.
        pad_px: margin around the points' extent, colour pixels.
    """
    points, valid = frame.points_world()
    ids = np.asarray(segmentation)[valid]
    model = colour_model(frame)
    found: list[Detection] = []
    for body, label in sorted(labels.items()):
        mine = points[ids == body]
        if len(mine) < MIN_BOX_PIXELS:
            continue
        uv, visible = project_points(mine, frame.T_world_camera, model)
        if not np.any(visible):
            continue
        lo, hi = uv[visible].min(axis=0) - pad_px, uv[visible].max(axis=0) + pad_px
        box = (max(float(lo[0]), 0.0), max(float(lo[1]), 0.0), min(float(hi[0]), model.width - 1.0), min(float(hi[1]), model.height - 1.0))
        found.append(Detection(label=label, score=score, box=box))
    return tuple(found)
