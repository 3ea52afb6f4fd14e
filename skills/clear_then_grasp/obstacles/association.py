"""Which cluster a detection is: the detector's box in the colour image against the clusters' points (paper B, Sec. II).

The detector (SSD, Sec. II-A) gives boxes in the colour image; obstacle extraction (Sec. II-B)
gives clusters of world points. Colour and depth images differ (the Kinect V2's 960 x 540 colour
is not registered to its 512 x 424 depth) but share the optical frame ``T_world_camera``
(:class:`~clutterbt.backends.types.RGBDFrame`), so a cluster's points project into the colour
image through ``rgb_intrinsics`` and that pose (:func:`~clutterbt.skills.core.perception.projection.project_points`).

**The rule** (:func:`associate`): for each cluster, count its points that project inside the box;
its *share* is that count over its points. A cluster is a candidate when its share is at least
``min_share`` (0.5: most of it is inside the box, so a tall neighbour whose top leans into the
target's box, or a big cluster the box only grazes, is not the target however many points it
puts there) and, with a :class:`~.class_size.SizeCheck`, when its height fits the detection's
class (a bottle's box on a 9.5 cm cluster is not that cluster's label); the candidate with the
most points inside is the detection's cluster (equal counts: the larger share, then the lower id).
No candidate: the detection has no cluster (it is a false detection, its object was not
extracted, or nothing under its box stands as its class does).

:func:`estimate_table` runs extraction and the association for every detection, best score first,
each on the clusters not claimed by a better one, and names the target: the cluster of the
best-scoring detection of the target's class that has one.

Detections come from a :data:`DetectionSource` (the SSD when it is built; tests and ``clutterbt apf``
pass hand-made ones). Reads only the frame, the detections and the workspace's table.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import TableGeometry
from clutterbt.skills.clear_then_grasp.obstacles.class_size import SizeCheck
from clutterbt.skills.clear_then_grasp.obstacles.extract import DEFAULT_PARAMS, Exclude, ExtractionParams, extract_objects
from clutterbt.skills.clear_then_grasp.types import CLASSES, Detection, FloatArray, TableEstimate, TableObject
from clutterbt.skills.core.perception.projection import colour_model, in_box, project_points

__all__ = ["MIN_SHARE", "DetectionSource", "associate", "associate_all", "box_counts", "estimate_table"]

MIN_SHARE = 0.5
"""Least fraction of a cluster's points inside a detection's box for the cluster to be the detection's."""

DetectionSource = Callable[[RGBDFrame], Sequence[Detection]]
"""What gives the detections of a frame: the SSD detector, or a stand-in (hand-made boxes, boxes from the sim's ground truth)."""


def box_counts(frame: RGBDFrame, objects: Sequence[TableObject], box: tuple[float, float, float, float]) -> tuple[FloatArray, FloatArray]:
    """Per object, how many of its points project into ``box`` (colour-image pixels) and which share of its points that is.

    Returns:
        ``counts`` (M,) and ``shares`` (M,) in [0, 1] (0 for an object without points), float64.
    """
    model = colour_model(frame)
    counts = np.zeros(len(objects))
    shares = np.zeros(len(objects))
    for i, obj in enumerate(objects):
        if len(obj.points) == 0:
            continue
        uv, visible = project_points(obj.points, frame.T_world_camera, model)
        inside = int(np.count_nonzero(visible & in_box(uv, box)))
        counts[i] = inside
        shares[i] = inside / len(obj.points)
    return counts, shares


def associate(
    frame: RGBDFrame,
    objects: Sequence[TableObject],
    detection: Detection,
    *,
    min_share: float = MIN_SHARE,
    exclude: frozenset[int] = frozenset(),
    size_check: SizeCheck | None = None,
) -> int | None:
    """The index in ``objects`` of the detection's cluster (the module docstring's rule), or None.

    Args:
        frame: the frame the clusters and the detection come from.
        objects: the clusters.
        detection: its box in the frame's colour image.
        min_share: least share of a cluster's points inside the box.
        exclude: indices not to consider (claimed by better detections).
        size_check: when given, only clusters whose height fits the detection's class are candidates.
    """
    counts, shares = box_counts(frame, objects, detection.box)
    best: tuple[float, float, int] | None = None
    for i in range(len(objects)):
        if i in exclude or counts[i] == 0 or shares[i] < min_share:
            continue
        if size_check is not None and not size_check.fits(detection.label, objects[i].height):
            continue
        key = (counts[i], shares[i], -i)
        if best is None or key > best:
            best = key
    return None if best is None else -best[2]


def associate_all(
    frame: RGBDFrame,
    objects: Sequence[TableObject],
    detections: Sequence[Detection],
    *,
    min_share: float = MIN_SHARE,
    size_check: SizeCheck | None = None,
) -> list[int | None]:
    """Each detection's cluster (index in ``objects``, or None), in the order of ``detections``.

    Detections are associated best score first (equal scores: in the given order), each on the
    clusters no better detection has claimed (and, with ``size_check``, whose height fits its class).
    """
    order = sorted(range(len(detections)), key=lambda k: -detections[k].score)
    claimed: set[int] = set()
    result: list[int | None] = [None] * len(detections)
    for k in order:
        index = associate(frame, objects, detections[k], min_share=min_share, exclude=frozenset(claimed), size_check=size_check)
        if index is not None:
            claimed.add(index)
        result[k] = index
    return result


def estimate_table(
    frame: RGBDFrame,
    detections: Sequence[Detection],
    target_class: str,
    table: TableGeometry,
    *,
    params: ExtractionParams = DEFAULT_PARAMS,
    min_share: float = MIN_SHARE,
    exclude: Exclude | None = None,
    size_check: SizeCheck | None = None,
) -> TableEstimate:
    """Paper B's perception of one frame: the objects on the table, which are what, and which is the target.

    Args:
        frame: one RGB-D capture.
        detections: the detector's detections in the frame's colour image (any order).
        target_class: the class to grasp, one of :data:`~clutterbt.skills.clear_then_grasp.types.CLASSES`.
        table: the workspace's table top.
        params: obstacle extraction's thresholds.
        min_share: the association's least share.
        exclude: the robot self-filter (:func:`~.extract.extract_objects`).
        size_check: the class heights a cluster must fit to take a detection's label (None: any).

    Returns:
        A :class:`TableEstimate`: the detections best first; every cluster, labelled (``label``,
        ``score``) where a detection was associated with it; ``target`` the index of the cluster
        of the best-scoring target-class detection that has one (None when none has).

    Raises:
        ValueError: an unknown ``target_class``.
        ExtractionError: from :func:`~.extract.extract_objects`.
    """
    if target_class not in CLASSES:
        raise ValueError(f"unknown target class {target_class!r}; expected one of {', '.join(CLASSES)}")
    ranked = tuple(sorted(detections, key=lambda d: -d.score))
    extraction = extract_objects(frame, table, params, exclude=exclude)
    objects = list(extraction.objects)
    clusters = associate_all(frame, objects, ranked, min_share=min_share, size_check=size_check)
    target: int | None = None
    for detection, index in zip(ranked, clusters, strict=True):
        if index is None:
            continue
        objects[index] = dataclasses.replace(objects[index], label=detection.label, score=detection.score)
        if target is None and detection.label == target_class:
            target = index
    return TableEstimate(detections=ranked, objects=tuple(objects), target=target, table_z=extraction.table_z, stamp=frame.stamp, camera=frame.camera)
