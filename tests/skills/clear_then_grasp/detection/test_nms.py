"""Non-maximum suppression on hand-made boxes."""

from __future__ import annotations

import torch
from clutterbt.skills.clear_then_grasp.detection.nms import batched_nms, nms


def t(rows: list[list[float]]) -> torch.Tensor:
    return torch.tensor(rows, dtype=torch.float32)


def test_nms_keeps_the_best_of_each_overlapping_group() -> None:
    boxes = t([[0, 0, 10, 10], [1, 0, 11, 10], [20, 20, 30, 30], [0, 0, 10, 10.5], [21, 20, 31, 30], [50, 50, 60, 60]])
    scores = torch.tensor([0.9, 0.8, 0.7, 0.95, 0.6, 0.1])
    assert nms(boxes, scores, 0.5).tolist() == [3, 2, 5]


def test_nms_threshold_is_strict() -> None:
    boxes = t([[0, 0, 10, 10], [5, 0, 15, 10]])  # IoU exactly 1/3
    scores = torch.tensor([0.9, 0.8])
    assert nms(boxes, scores, 1 / 3 + 1e-6).tolist() == [0, 1]
    assert nms(boxes, scores, 0.3).tolist() == [0]


def test_nms_chain_is_greedy_not_transitive() -> None:
    # a overlaps b, b overlaps c, a does not overlap c: a suppresses b, so c survives
    boxes = t([[0, 0, 10, 10], [4, 0, 14, 10], [8, 0, 18, 10]])
    scores = torch.tensor([0.9, 0.8, 0.7])
    assert nms(boxes, scores, 0.4).tolist() == [0, 2]


def test_equal_scores_keep_input_order_and_empty_input() -> None:
    boxes = t([[0, 0, 10, 10], [0, 0, 10, 10]])
    assert nms(boxes, torch.tensor([0.5, 0.5]), 0.5).tolist() == [0]
    assert nms(torch.zeros(0, 4), torch.zeros(0), 0.5).tolist() == []


def test_batched_nms_suppresses_within_a_class_only() -> None:
    boxes = t([[0, 0, 10, 10], [0, 0, 10, 10], [0, 0, 10, 10.5], [100, 100, 110, 110]])
    scores = torch.tensor([0.9, 0.8, 0.7, 0.6])
    labels = torch.tensor([0, 1, 0, 1])
    assert batched_nms(boxes, scores, labels, 0.5).tolist() == [0, 1, 3]
    assert batched_nms(torch.zeros(0, 4), torch.zeros(0), torch.zeros(0, dtype=torch.int64), 0.5).tolist() == []


def test_inputs_are_not_modified() -> None:
    boxes = t([[0, 0, 10, 10], [1, 0, 11, 10]])
    scores = torch.tensor([0.2, 0.9])
    before = boxes.clone(), scores.clone()
    batched_nms(boxes, scores, torch.tensor([0, 0]), 0.5)
    assert torch.equal(boxes, before[0])
    assert torch.equal(scores, before[1])
