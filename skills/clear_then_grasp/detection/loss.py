"""SSD's multibox loss: smooth L1 on the matched boxes' offsets, softmax cross-entropy with hard negative mining.

For one batch, with ``N`` the number of positive default boxes (matched to an object,
:func:`~.boxes.match`) over the batch:

``L = (L_conf + alpha L_loc) / N``

- ``L_loc``: smooth L1 (``beta = 1``) between predicted and target offsets (:func:`~.boxes.encode`),
  summed over the positives' four coordinates;
- ``L_conf``: softmax cross-entropy summed over the positives and the *hard negatives*: per image,
  the ``neg_pos_ratio`` (3) times as many background boxes as it has positives (at least
  ``neg_pos_ratio`` when it has none, so an empty image still teaches background), those with
  the highest background loss ``-log p(background)`` (:func:`hard_negative_mask`).

``N`` is at least 1 (a batch without objects is normalised by 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F  # noqa: N812 - torch's own convention
from torch import Tensor

__all__ = ["LossParts", "hard_negative_mask", "multibox_loss"]


@dataclass(frozen=True)
class LossParts:
    """One batch's loss: ``total`` (what is back-propagated) and its parts, each already divided by ``max(positives, 1)``."""

    total: Tensor
    loc: Tensor
    conf: Tensor
    positives: int


def hard_negative_mask(background_loss: Tensor, positive: Tensor, neg_pos_ratio: int = 3) -> Tensor:
    """Which background boxes each image's confidence loss counts: its hardest negatives.

    Args:
        background_loss: (B, P) ``-log p(background)`` of every default box (any order-preserving
            loss of the background class will do).
        positive: (B, P) bool, the boxes matched to an object.
        neg_pos_ratio: negatives kept per positive.

    Returns:
        bool (B, P): for each image, the ``min(neg_pos_ratio * max(n_pos, 1), P - n_pos)`` non-positive
        boxes of highest ``background_loss`` (ties: the lower index first).
    """
    n_pos = positive.sum(dim=1, keepdim=True)
    n_neg = torch.clamp(neg_pos_ratio * n_pos.clamp(min=1), max=positive.shape[1] - n_pos)
    loss = background_loss.detach().masked_fill(positive, float("-inf"))
    order = torch.sort(loss, dim=1, descending=True, stable=True).indices
    rank = torch.empty_like(order)
    rank.scatter_(1, order, torch.arange(order.shape[1], device=order.device).expand_as(order))
    return (rank < n_neg) & ~positive


def multibox_loss(
    loc_pred: Tensor, conf_pred: Tensor, loc_target: Tensor, labels: Tensor, *, neg_pos_ratio: int = 3, alpha: float = 1.0
) -> LossParts:
    """The module docstring's loss.

    Args:
        loc_pred: (B, P, 4) predicted offsets.
        conf_pred: (B, P, C + 1) class logits (index 0 background).
        loc_target: (B, P, 4) target offsets (only the positives' are read).
        labels: (B, P) int64 target classes, 0 background.
        neg_pos_ratio: hard negatives per positive.
        alpha: weight of the localisation term.
    """
    positive = labels > 0
    count = int(positive.sum().item())
    n = max(count, 1)
    loc = F.smooth_l1_loss(loc_pred[positive], loc_target[positive], reduction="sum", beta=1.0)
    log_p = F.log_softmax(conf_pred, dim=-1)
    negative = hard_negative_mask(-log_p[..., 0], positive, neg_pos_ratio)
    counted = positive | negative
    conf = F.nll_loss(log_p[counted], labels[counted], reduction="sum")
    return LossParts(total=(conf + alpha * loc) / n, loc=loc / n, conf=conf / n, positives=count)
