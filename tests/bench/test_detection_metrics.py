"""AP at IoU 0.5 on hand-made detections (VOC's all-point measure)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from clutterbt.bench.detection_metrics import average_precision, box_iou, evaluate, match_image
from clutterbt.skills.clear_then_grasp.types import Detection


def test_iou() -> None:
    iou = box_iou(np.array([[0, 0, 10, 10]]), np.array([[0, 0, 10, 10], [5, 0, 15, 10], [20, 20, 30, 30]]))
    assert iou[0].tolist() == pytest.approx([1.0, 1 / 3, 0.0])


def test_perfect_ranking_gives_ap_one_and_a_miss_lowers_recall() -> None:
    assert average_precision(np.array([0.9, 0.8]), np.array([True, True]), 2) == pytest.approx(1.0)
    assert average_precision(np.array([0.9]), np.array([True]), 2) == pytest.approx(0.5)
    assert average_precision(np.zeros(0), np.zeros(0, dtype=bool), 3) == 0.0
    assert math.isnan(average_precision(np.array([0.5]), np.array([False]), 0))


def test_ap_with_a_false_positive_in_between() -> None:
    # ranks: TP, FP, TP over 2 truths: precision 1, 1/2, 2/3; made monotone: 1 at recall 0.5, 2/3 at recall 1
    ap = average_precision(np.array([0.9, 0.8, 0.7]), np.array([True, False, True]), 2)
    assert ap == pytest.approx(0.5 * 1.0 + 0.5 * 2 / 3)
    # a false positive ranked last costs nothing
    assert average_precision(np.array([0.9, 0.8, 0.1]), np.array([True, True, False]), 2) == pytest.approx(1.0)


def test_matching_is_greedy_by_score_and_a_box_is_matched_once() -> None:
    gt = np.array([[0, 0, 10, 10], [100, 100, 110, 110]], dtype=float)
    dets = np.array([[0, 0, 10, 10], [1, 0, 11, 10], [100, 100, 110, 111], [50, 50, 60, 60]], dtype=float)
    scores = np.array([0.6, 0.9, 0.5, 0.99])
    # det 1 (0.9) takes gt 0; det 0 (0.6) finds it taken: false positive; det 2 takes gt 1; det 3 hits nothing
    assert match_image(dets, scores, gt).tolist() == [False, True, True, False]
    assert match_image(dets, scores, np.zeros((0, 4))).tolist() == [False] * 4


def test_evaluate_per_class_and_map() -> None:
    truths = [(np.array([[0, 0, 10, 10], [20, 20, 40, 40]], dtype=float), ["apple", "cup"]), (np.array([[0, 0, 30, 10]], dtype=float), ["banana"])]
    predictions = [
        [Detection("apple", 0.9, (0, 0, 10, 10)), Detection("cup", 0.8, (20, 20, 40, 41)), Detection("bottle", 0.7, (0, 0, 5, 5))],
        [Detection("banana", 0.3, (0, 0, 30, 10)), Detection("apple", 0.95, (0, 0, 30, 10))],
    ]
    scores = evaluate(predictions, truths)
    assert scores.ap["apple"] == pytest.approx(0.5)  # the 0.95 false positive ranks above the true one
    assert scores.ap["cup"] == pytest.approx(1.0)
    assert scores.ap["banana"] == pytest.approx(1.0)
    assert math.isnan(scores.ap["bottle"])  # no ground truth: left out of the mean
    assert scores.map == pytest.approx((0.5 + 1.0 + 1.0) / 3)
    assert scores.truths == {"apple": 1, "banana": 1, "cup": 1, "bottle": 0}
    assert scores.detections["apple"] == 2
    with pytest.raises(ValueError, match="predictions"):
        evaluate(predictions[:1], truths)
