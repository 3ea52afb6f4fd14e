"""The multibox loss: hard negative mining at 3:1, the normalisation, and its two parts on known inputs."""

from __future__ import annotations

import math

import pytest
import torch
from clutterbt.skills.clear_then_grasp.detection.loss import hard_negative_mask, multibox_loss


def test_hard_negatives_are_three_per_positive_and_the_hardest() -> None:
    background_loss = torch.tensor([[0.1, 5.0, 0.2, 4.0, 0.3, 3.0, 2.0, 0.05, 1.0, 0.0]])
    positive = torch.zeros(1, 10, dtype=torch.bool)
    positive[0, 1] = True  # the hardest box is a positive: never a negative
    negative = hard_negative_mask(background_loss, positive, 3)
    assert negative.sum().item() == 3
    assert torch.nonzero(negative[0]).flatten().tolist() == [3, 5, 6]


def test_hard_negative_ratio_per_image_capped_by_the_boxes_there_are() -> None:
    g = torch.Generator().manual_seed(1)
    loss = torch.rand(3, 100, generator=g)
    positive = torch.zeros(3, 100, dtype=torch.bool)
    positive[0, :5] = True  # 5 positives -> 15 negatives
    positive[1, :40] = True  # 40 positives -> 60 left, not 120
    # image 2 has none -> 3 (at least neg_pos_ratio)
    negative = hard_negative_mask(loss, positive, 3)
    assert negative.sum(dim=1).tolist() == [15, 60, 3]
    assert not (negative & positive).any()
    # the chosen ones are the hardest of the non-positives
    chosen = loss[0][negative[0]]
    rest = loss[0][~negative[0] & ~positive[0]]
    assert chosen.min() >= rest.max()


def test_multibox_loss_known_values() -> None:
    # one image, 4 priors, 2 classes + background; prior 0 positive (class 1), the rest background
    conf = torch.zeros(1, 4, 3)  # uniform logits: every cross-entropy is log 3
    conf[0, 3, 0] = 10.0  # prior 3 is confidently background: an easy negative
    loc_pred = torch.zeros(1, 4, 4)
    loc_pred[0, 0] = torch.tensor([0.5, -2.0, 0.0, 0.0])
    loc_target = torch.zeros(1, 4, 4)
    labels = torch.tensor([[1, 0, 0, 0]])
    parts = multibox_loss(loc_pred, conf, loc_target, labels)
    # smooth L1: 0.5 * 0.5^2 + (2 - 0.5) = 1.625; one positive
    assert parts.loc.item() == pytest.approx(1.625)
    # 1 positive + 3 negatives (all three background priors: min(3, 3)), two at log 3, one easy
    easy = -torch.log_softmax(torch.tensor([10.0, 0.0, 0.0]), 0)[0].item()
    assert parts.conf.item() == pytest.approx(3 * math.log(3) + easy)
    assert parts.total.item() == pytest.approx(parts.conf.item() + parts.loc.item())
    assert parts.positives == 1


def test_multibox_loss_without_objects_is_normalised_by_one_and_has_no_loc_term() -> None:
    conf = torch.zeros(2, 5, 3)
    parts = multibox_loss(torch.randn(2, 5, 4), conf, torch.zeros(2, 5, 4), torch.zeros(2, 5, dtype=torch.int64))
    assert parts.loc.item() == 0.0
    assert parts.conf.item() == pytest.approx(6 * math.log(3))  # 3 negatives per image
    assert parts.positives == 0


def test_multibox_loss_gradient_flows_to_both_heads() -> None:
    conf = torch.zeros(1, 6, 3, requires_grad=True)
    loc = torch.zeros(1, 6, 4, requires_grad=True)
    labels = torch.tensor([[2, 0, 0, 0, 0, 1]])
    multibox_loss(loc, conf, torch.ones(1, 6, 4), labels).total.backward()
    assert loc.grad is not None
    assert conf.grad is not None
    assert loc.grad[0, 0].abs().sum() > 0
    assert loc.grad[0, 1].abs().sum() == 0
    assert conf.grad[0, 1].abs().sum() > 0
