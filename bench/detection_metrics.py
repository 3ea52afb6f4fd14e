"""Average precision of detections against ground-truth boxes (PASCAL VOC's measure, as paper B's Table I).

Per class, over a set of images: the detections of that class from every image, sorted by score
(highest first; ties keep image order); each is a true positive when its IoU with a ground-truth
box of its class in its image is at least ``iou`` (0.5) and that box is not matched yet (greedy
by score; :func:`match_image`), else a false positive. AP is the area under the precision-recall
curve with precision made monotone (VOC 2010 onwards, "all points"; :func:`average_precision`).
mAP is the mean over the classes. A class without ground truth has no AP (NaN) and is left out
of the mean.

Pure numpy; boxes are ``(u0, v0, u1, v1)`` pixel edges of each image.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from clutterbt.skills.clear_then_grasp.types import CLASSES, Detection
from numpy.typing import NDArray

__all__ = ["PAPER_TABLE_I", "DetectionScores", "average_precision", "box_iou", "evaluate", "match_image"]

PAPER_TABLE_I: dict[str, float] = {"apple": 83.21, "banana": 78.23, "cup": 82.02, "bottle": 79.91, "mAP": 80.84}
"""Paper B's Table I: SSD's average precision per class and mAP on its dataset, percent."""


def box_iou(a: NDArray[np.floating], b: NDArray[np.floating]) -> NDArray[np.float64]:
    """IoU (N, M) of corner boxes (N, 4) and (M, 4); 0 where the union is empty."""
    a = np.asarray(a, dtype=np.float64).reshape(-1, 4)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 4)
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.clip(rb - lt, 0.0, None).prod(axis=-1)
    area_a = np.clip(a[:, 2] - a[:, 0], 0, None) * np.clip(a[:, 3] - a[:, 1], 0, None)
    area_b = np.clip(b[:, 2] - b[:, 0], 0, None) * np.clip(b[:, 3] - b[:, 1], 0, None)
    union = area_a[:, None] + area_b[None, :] - inter
    out: NDArray[np.float64] = np.divide(inter, union, out=np.zeros_like(inter), where=union > 0)
    return out


def match_image(
    det_boxes: NDArray[np.floating], det_scores: NDArray[np.floating], gt_boxes: NDArray[np.floating], iou: float = 0.5
) -> NDArray[np.bool_]:
    """True-positive flags (D,) of one image's detections of one class, greedy by decreasing score.

    A detection takes the unmatched ground-truth box it overlaps most when that IoU is at least
    ``iou``; a detection whose best box is already taken is a false positive (VOC's rule: it does
    not fall back to its second-best box).
    """
    n = len(det_scores)
    tp = np.zeros(n, dtype=bool)
    if n == 0 or len(gt_boxes) == 0:
        return tp
    overlaps = box_iou(det_boxes, gt_boxes)
    taken = np.zeros(len(gt_boxes), dtype=bool)
    for d in np.argsort(-np.asarray(det_scores, dtype=np.float64), kind="stable"):
        g = int(np.argmax(overlaps[d]))
        if overlaps[d, g] >= iou and not taken[g]:
            taken[g] = True
            tp[d] = True
    return tp


def average_precision(scores: NDArray[np.floating], true_positive: NDArray[np.bool_], n_truth: int) -> float:
    """Area under the monotone precision-recall curve of ranked detections; NaN when ``n_truth`` is 0.

    Args:
        scores: (D,) detection scores.
        true_positive: (D,) whether each detection is a true positive.
        n_truth: ground-truth boxes (recall's denominator).
    """
    if n_truth == 0:
        return math.nan
    order = np.argsort(-np.asarray(scores, dtype=np.float64), kind="stable")
    tp = np.asarray(true_positive, dtype=np.float64)[order]
    if tp.size == 0:
        return 0.0
    cum_tp = np.cumsum(tp)
    recall = np.concatenate([[0.0], cum_tp / n_truth, [1.0]])
    precision = np.concatenate([[1.0], cum_tp / np.arange(1, len(tp) + 1), [0.0]])
    precision = np.maximum.accumulate(precision[::-1])[::-1]
    steps = np.flatnonzero(recall[1:] != recall[:-1])
    return float(np.sum((recall[steps + 1] - recall[steps]) * precision[steps + 1]))


@dataclass(frozen=True)
class DetectionScores:
    """Per-class AP (0-1, NaN without ground truth), mAP, and the counts behind them."""

    ap: dict[str, float]
    map: float
    truths: dict[str, int]
    detections: dict[str, int]
    iou: float


def evaluate(
    predictions: Sequence[Sequence[Detection]], truths: Sequence[tuple[NDArray[np.floating], Sequence[str]]], iou: float = 0.5
) -> DetectionScores:
    """AP per class and mAP (module docstring) of ``predictions[i]`` against ``truths[i] = (boxes (N, 4), class names (N,))``."""
    if len(predictions) != len(truths):
        raise ValueError(f"{len(predictions)} predictions for {len(truths)} images")
    ap: dict[str, float] = {}
    n_truth: dict[str, int] = {}
    n_det: dict[str, int] = {}
    for cls in CLASSES:
        scores: list[float] = []
        flags: list[NDArray[np.bool_]] = []
        total = 0
        for dets, (boxes, names) in zip(predictions, truths, strict=True):
            gt = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)[[n == cls for n in names]] if len(names) else np.zeros((0, 4))
            total += len(gt)
            mine = [d for d in dets if d.label == cls]
            s = np.array([d.score for d in mine], dtype=np.float64)
            b = np.array([d.box for d in mine], dtype=np.float64).reshape(-1, 4)
            flags.append(match_image(b, s, gt, iou))
            scores += s.tolist()
        ap[cls] = average_precision(np.array(scores), np.concatenate(flags) if flags else np.zeros(0, dtype=bool), total)
        n_truth[cls] = total
        n_det[cls] = len(scores)
    present = [v for v in ap.values() if not math.isnan(v)]
    return DetectionScores(ap, float(np.mean(present)) if present else math.nan, n_truth, n_det, iou)
