"""Greedy non-maximum suppression in plain torch (torchvision's ``nms`` operator does not load beside this torch).

Boxes are corner boxes ``(u0, v0, u1, v1)`` in any one pixel frame. Greedy NMS: take the
highest-scoring box left, drop every remaining box whose IoU with it exceeds the threshold, repeat.
Equal scores keep their input order (a stable sort). Pure functions: inputs are not modified.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor

from .boxes import box_iou

__all__ = ["batched_nms", "nms"]


def nms(boxes: Tensor, scores: Tensor, iou_threshold: float) -> Tensor:
    """Indices of the boxes greedy NMS keeps, by decreasing score.

    Args:
        boxes: (N, 4) corner boxes.
        scores: (N,) their scores.
        iou_threshold: a box is dropped when its IoU with a kept, higher-scoring box is *greater* than this.

    Returns:
        int64 (K,) indices into ``boxes``, K <= N, highest score first.
    """
    if boxes.shape[0] == 0:
        return torch.zeros(0, dtype=torch.int64)
    order = torch.sort(scores, descending=True, stable=True).indices
    ordered = boxes[order]
    overlaps = (box_iou(ordered, ordered) > iou_threshold).numpy()
    n = overlaps.shape[0]
    suppressed = np.zeros(n, dtype=bool)
    keep: list[int] = []
    for i in range(n):
        if suppressed[i]:
            continue
        keep.append(i)
        suppressed |= overlaps[i]  # row i marks i itself and the lower-scoring boxes it suppresses
    return order[torch.tensor(keep, dtype=torch.int64)]


def batched_nms(boxes: Tensor, scores: Tensor, labels: Tensor, iou_threshold: float) -> Tensor:
    """:func:`nms` within each label separately (boxes of different labels never suppress each other).

    Args:
        boxes: (N, 4) corner boxes.
        scores: (N,) scores.
        labels: (N,) int64 class of each box.
        iou_threshold: as for :func:`nms`.

    Returns:
        int64 (K,) indices into ``boxes``, highest score first over all labels.
    """
    if boxes.shape[0] == 0:
        return torch.zeros(0, dtype=torch.int64)
    # Shift each label's boxes to a region of its own: boxes of different labels then never overlap.
    span = float((boxes.max() - boxes.min()).item()) + 1.0
    shifted = boxes + (labels.to(boxes.dtype) * span)[:, None]
    return nms(shifted, scores, iou_threshold)
