"""Boxes: corner and centre forms, IoU, SSD's default boxes, matching, and the offset encoding.

Frame and units: pixels of the network's input image, ``u`` right, ``v`` down. Two forms of a box:

- *corners* ``(u0, v0, u1, v1)``: top-left and bottom-right pixel edges, ``u0 <= u1``, ``v0 <= v1``;
- *centres* ``(cu, cv, w, h)``: the centre and the width and height.

Default boxes ("priors", Liu et al. 2016, Sec. 2.2): every cell ``(i, j)`` (row, column) of a
feature map of stride ``s`` has its boxes centred at ``((j + 0.5) s, (i + 0.5) s)``, whatever the
image size (the network is fully convolutional, so a crop and the full image see the same grid).
A map with ``scale`` ``a``, ``next_scale`` ``b`` and aspect ratios ``r_1..r_n`` has ``2 + 2n`` boxes
per cell, in this order: ``a x a``, ``sqrt(ab) x sqrt(ab)``, then for each ``r``:
``a sqrt(r) x a / sqrt(r)`` and ``a / sqrt(r) x a sqrt(r)`` (widths x heights, pixels). Priors are
ordered map by map, then row by row, column by column, box by box: the order of the network's
flattened predictions (:mod:`.model`).

Encoding (SSD's, with the usual variances ``(0.1, 0.2)``): a box ``g`` against a prior ``d``, both
in centres form, is ``((g_cu - d_cu) / (d_w v0), (g_cv - d_cv) / (d_h v0), log(g_w / d_w) / v1,
log(g_h / d_h) / v1)``; :func:`decode` inverts it.

All functions are pure: they return new tensors and never modify their inputs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import Tensor

__all__ = [
    "VARIANCES",
    "FeatureMapSpec",
    "box_area",
    "box_iou",
    "boxes_per_cell",
    "centres_to_corners",
    "corners_to_centres",
    "decode",
    "default_boxes",
    "encode",
    "feature_map_size",
    "match",
]

VARIANCES: tuple[float, float] = (0.1, 0.2)
"""SSD's encoding variances: centre offsets are divided by 0.1 (of the prior's size), log size ratios by 0.2."""


@dataclass(frozen=True)
class FeatureMapSpec:
    """The default boxes of one feature map.

    Attributes:
        stride: input pixels per feature-map cell (8 for a map at 1/8 of the input's resolution).
        scale: side of the map's square default box, input pixels (SSD's ``s_k``).
        next_scale: the next map's scale; the second square box has side ``sqrt(scale * next_scale)``.
        aspect_ratios: the extra ratios ``r`` (width / height); each adds a box of ratio ``r`` and one of ``1 / r``.
    """

    stride: int
    scale: float
    next_scale: float
    aspect_ratios: tuple[float, ...] = (2.0,)

    def __post_init__(self) -> None:
        if self.stride < 1 or not 0.0 < self.scale <= self.next_scale or any(r <= 0.0 for r in self.aspect_ratios):
            raise ValueError(f"bad feature map spec {self}: need stride >= 1, 0 < scale <= next_scale and positive aspect ratios")

    @property
    def boxes_per_cell(self) -> int:
        """How many default boxes each cell has: ``2 + 2 * len(aspect_ratios)``."""
        return 2 + 2 * len(self.aspect_ratios)

    def box_sizes(self) -> list[tuple[float, float]]:
        """The ``(w, h)`` of each of a cell's default boxes, input pixels, in prior order."""
        a, b = self.scale, self.next_scale
        sizes = [(a, a), (math.sqrt(a * b), math.sqrt(a * b))]
        for r in self.aspect_ratios:
            sizes += [(a * math.sqrt(r), a / math.sqrt(r)), (a / math.sqrt(r), a * math.sqrt(r))]
        return sizes


def boxes_per_cell(specs: Sequence[FeatureMapSpec]) -> tuple[int, ...]:
    """Default boxes per cell of each map."""
    return tuple(s.boxes_per_cell for s in specs)


def feature_map_size(image_size: tuple[int, int], stride: int) -> tuple[int, int]:
    """``(width, height)`` in cells of the map of ``stride`` for an input of ``image_size = (width, height)`` pixels.

    ``ceil(n / stride)``: what ``log2(stride)`` 3x3 convolutions of stride 2 and padding 1 make of ``n``
    (each maps ``n`` to ``ceil(n / 2)``; ``stride`` must be a power of two).
    """
    if stride & (stride - 1):
        raise ValueError(f"stride must be a power of two, got {stride}")
    return (-(-image_size[0] // stride), -(-image_size[1] // stride))


def default_boxes(image_size: tuple[int, int], specs: Sequence[FeatureMapSpec]) -> Tensor:
    """Every default box of an input of ``image_size = (width, height)`` pixels, centres form.

    Returns:
        float32 (P, 4) ``(cu, cv, w, h)``, input pixels, in prior order (module docstring);
        ``P = sum_k W_k H_k K_k``.
    """
    out: list[Tensor] = []
    for spec in specs:
        cols, rows = feature_map_size(image_size, spec.stride)
        cv, cu = torch.meshgrid(
            (torch.arange(rows, dtype=torch.float32) + 0.5) * spec.stride,
            (torch.arange(cols, dtype=torch.float32) + 0.5) * spec.stride,
            indexing="ij",
        )
        sizes = torch.tensor(spec.box_sizes(), dtype=torch.float32)  # (K, 2)
        k = len(sizes)
        centres = torch.stack([cu, cv], dim=-1).reshape(rows * cols, 1, 2).expand(rows * cols, k, 2)
        wh = sizes.reshape(1, k, 2).expand(rows * cols, k, 2)
        out.append(torch.cat([centres, wh], dim=-1).reshape(-1, 4))
    return torch.cat(out, dim=0)


def corners_to_centres(boxes: Tensor) -> Tensor:
    """(..., 4) ``(u0, v0, u1, v1)`` -> (..., 4) ``(cu, cv, w, h)``."""
    u0, v0, u1, v1 = boxes.unbind(-1)
    return torch.stack([(u0 + u1) / 2, (v0 + v1) / 2, u1 - u0, v1 - v0], dim=-1)


def centres_to_corners(boxes: Tensor) -> Tensor:
    """(..., 4) ``(cu, cv, w, h)`` -> (..., 4) ``(u0, v0, u1, v1)``."""
    cu, cv, w, h = boxes.unbind(-1)
    return torch.stack([cu - w / 2, cv - h / 2, cu + w / 2, cv + h / 2], dim=-1)


def box_area(boxes: Tensor) -> Tensor:
    """(...,) areas of (..., 4) corner boxes, pixels^2 (0 for an inverted box)."""
    return (boxes[..., 2] - boxes[..., 0]).clamp(min=0) * (boxes[..., 3] - boxes[..., 1]).clamp(min=0)


def box_iou(a: Tensor, b: Tensor) -> Tensor:
    """Intersection over union of every pair: (N, 4) and (M, 4) corner boxes -> (N, M) in [0, 1].

    Two empty boxes (zero area) have IoU 0.
    """
    top_left = torch.maximum(a[:, None, :2], b[None, :, :2])
    bottom_right = torch.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = (bottom_right - top_left).clamp(min=0).prod(dim=-1)
    union = box_area(a)[:, None] + box_area(b)[None, :] - inter
    return torch.where(union > 0, inter / union.clamp(min=1e-12), torch.zeros_like(inter))


def encode(boxes: Tensor, priors: Tensor, variances: tuple[float, float] = VARIANCES) -> Tensor:
    """Offsets (P, 4) of corner boxes (P, 4) against priors (P, 4, centres form): the module docstring's encoding."""
    g = corners_to_centres(boxes)
    centre = (g[:, :2] - priors[:, :2]) / (priors[:, 2:] * variances[0])
    size = torch.log(g[:, 2:].clamp(min=1e-6) / priors[:, 2:]) / variances[1]
    return torch.cat([centre, size], dim=1)


def decode(offsets: Tensor, priors: Tensor, variances: tuple[float, float] = VARIANCES) -> Tensor:
    """Corner boxes (..., P, 4) of offsets (..., P, 4) against priors (P, 4, centres form): :func:`encode`'s inverse."""
    centre = priors[:, :2] + offsets[..., :2] * variances[0] * priors[:, 2:]
    size = priors[:, 2:] * torch.exp(offsets[..., 2:] * variances[1])
    return centres_to_corners(torch.cat([centre, size], dim=-1))


def match(gt_boxes: Tensor, gt_labels: Tensor, priors: Tensor, iou_threshold: float = 0.5) -> tuple[Tensor, Tensor]:
    """Assign ground truth to default boxes (SSD's matching strategy).

    Rules, in order:

    1. every prior whose best IoU with any ground-truth box is at least ``iou_threshold`` takes
       that box (ties: the first box);
    2. every ground-truth box takes the prior it overlaps most (ties: the first prior), whatever
       the IoU, so no object goes unmatched; where two boxes claim the same prior, the later
       box wins;
    3. every other prior is background.

    Args:
        gt_boxes: (G, 4) corner boxes, input pixels (G may be 0).
        gt_labels: (G,) int64 class indices, 1..C (0 is background).
        priors: (P, 4) default boxes, centres form.
        iou_threshold: rule 1's threshold.

    Returns:
        labels (P,) int64 (0 background, else the matched box's label) and boxes (P, 4) corners
        (the matched box; zeros for background).
    """
    p = priors.shape[0]
    if gt_boxes.shape[0] == 0:
        return torch.zeros(p, dtype=torch.int64), torch.zeros(p, 4, dtype=priors.dtype)
    iou = box_iou(gt_boxes.to(priors.dtype), centres_to_corners(priors))  # (G, P)
    best_iou, best_gt = iou.max(dim=0)  # per prior
    best_prior = iou.argmax(dim=1)  # per box
    for g, prior in enumerate(best_prior.tolist()):
        best_gt[prior] = g
        best_iou[prior] = 1.0  # forced: above any threshold
    labels = torch.where(best_iou >= iou_threshold, gt_labels[best_gt], torch.zeros_like(best_gt))
    boxes = torch.where((labels > 0)[:, None], gt_boxes.to(priors.dtype)[best_gt], torch.zeros(p, 4, dtype=priors.dtype))
    return labels, boxes
