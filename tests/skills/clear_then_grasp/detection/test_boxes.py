"""Boxes on known answers: IoU of hand-made boxes, the encode/decode round trip, default boxes, matching."""

from __future__ import annotations

import math

import pytest
import torch
from clutterbt.skills.clear_then_grasp.detection.boxes import (
    FeatureMapSpec,
    box_iou,
    centres_to_corners,
    corners_to_centres,
    decode,
    default_boxes,
    encode,
    feature_map_size,
    match,
)


def t(rows: list[list[float]]) -> torch.Tensor:
    return torch.tensor(rows, dtype=torch.float32)


def test_iou_of_hand_made_boxes() -> None:
    a = t([[0, 0, 10, 10], [0, 0, 10, 10], [0, 0, 10, 10], [0, 0, 2, 2]])
    b = t([[0, 0, 10, 10], [5, 0, 15, 10], [20, 20, 30, 30], [1, 1, 3, 3]])
    iou = box_iou(a, b)
    assert iou.shape == (4, 4)
    assert iou.diagonal().tolist() == pytest.approx([1.0, 50 / 150, 0.0, 1 / 7])
    assert box_iou(t([[0, 0, 10, 10]]), t([[10, 0, 20, 10]])).item() == 0.0  # touching edges
    assert box_iou(t([[0, 0, 10, 10]]), t([[2, 2, 4, 4]])).item() == pytest.approx(4 / 100)  # contained
    assert box_iou(t([[3, 3, 3, 3]]), t([[3, 3, 3, 3]])).item() == 0.0  # empty boxes


def test_iou_is_symmetric() -> None:
    g = torch.Generator().manual_seed(0)
    corner = torch.rand(20, 2, generator=g) * 100
    boxes = torch.cat([corner, corner + torch.rand(20, 2, generator=g) * 50 + 1], dim=1)
    iou = box_iou(boxes, boxes)
    assert torch.allclose(iou, iou.T)
    assert torch.allclose(iou.diagonal(), torch.ones(20))


def test_corner_centre_conversions_invert_each_other() -> None:
    boxes = t([[10, 20, 30, 60], [0, 0, 1, 1]])
    assert corners_to_centres(boxes).tolist() == [[20, 40, 20, 40], [0.5, 0.5, 1, 1]]
    assert torch.allclose(centres_to_corners(corners_to_centres(boxes)), boxes)


def test_encode_decode_round_trip_and_known_offsets() -> None:
    priors = t([[50, 50, 20, 20], [100, 40, 40, 10]])
    boxes = t([[42, 45, 62, 65], [70, 30, 150, 60]])
    offsets = encode(boxes, priors)
    # box 0: centre (52, 55), 20 x 20 against (50, 50) 20 x 20: (2/(20*0.1), 5/(20*0.1), 0, 0)
    assert offsets[0].tolist() == pytest.approx([1.0, 2.5, 0.0, 0.0])
    # box 1: centre (110, 45), 80 x 30 against (100, 40) 40 x 10
    assert offsets[1].tolist() == pytest.approx([10 / 4, 5 / 1, math.log(2) / 0.2, math.log(3) / 0.2])
    assert torch.allclose(decode(offsets, priors), boxes, atol=1e-4)
    assert torch.allclose(decode(torch.zeros(2, 4), priors), centres_to_corners(priors))
    # batched decode
    assert decode(offsets[None].expand(3, 2, 4), priors).shape == (3, 2, 4)


def test_feature_map_sizes_round_up() -> None:
    assert feature_map_size((512, 288), 8) == (64, 36)
    assert feature_map_size((512, 288), 64) == (8, 5)
    assert feature_map_size((320, 192), 32) == (10, 6)
    with pytest.raises(ValueError, match="power of two"):
        feature_map_size((100, 100), 12)


def test_default_box_count_order_and_centres() -> None:
    specs = (FeatureMapSpec(8, 16.0, 30.0, (2.0,)), FeatureMapSpec(16, 30.0, 56.0, (2.0, 3.0)))
    assert [s.boxes_per_cell for s in specs] == [4, 6]
    priors = default_boxes((64, 32), specs)
    assert priors.shape == (8 * 4 * 4 + 4 * 2 * 6, 4)
    # first map, first cell: centre (4, 4), boxes 16, sqrt(16*30), 16*sqrt2 x 16/sqrt2, transposed
    first = priors[:4]
    assert first[:, :2].tolist() == [[4.0, 4.0]] * 4
    r = math.sqrt(2.0)
    assert first[:, 2:].flatten().tolist() == pytest.approx([16, 16, math.sqrt(480), math.sqrt(480), 16 * r, 16 / r, 16 / r, 16 * r])
    # cells go along a row first: the second cell is one stride to the right
    assert priors[4, :2].tolist() == [12.0, 4.0]
    assert priors[8 * 4, :2].tolist() == [4.0, 12.0]  # second row
    # the second map starts after the first's 128 boxes, centred at (8, 8), with stride 16
    second = priors[128:]
    assert second[0, :2].tolist() == [8.0, 8.0]
    assert second[6, :2].tolist() == [24.0, 8.0]
    assert sorted({tuple(c) for c in second[:, :2].tolist()}) == [
        (8.0, 8.0),
        (8.0, 24.0),
        (24.0, 8.0),
        (24.0, 24.0),
        (40.0, 8.0),
        (40.0, 24.0),
        (56.0, 8.0),
        (56.0, 24.0),
    ]


def test_default_boxes_of_the_detector_input() -> None:
    from clutterbt.skills.clear_then_grasp.detection.model import DEFAULT_SPECS

    priors = default_boxes((512, 288), DEFAULT_SPECS)
    assert priors.shape[0] == 64 * 36 * 4 + 32 * 18 * 6 + 16 * 9 * 6 + 8 * 5 * 6


def test_spec_is_checked() -> None:
    with pytest.raises(ValueError, match="bad feature map spec"):
        FeatureMapSpec(8, 30.0, 16.0)


def test_matching_rules() -> None:
    priors = corners_to_centres(t([[0, 0, 10, 10], [0, 0, 12, 10], [50, 50, 60, 60], [100, 100, 110, 110], [200, 200, 210, 210]]))
    gt = t([[0, 0, 11, 10], [52, 52, 70, 70]])
    labels, boxes = match(gt, torch.tensor([1, 3]), priors, 0.5)
    # prior 0 (IoU 10/11) and prior 1 (IoU 11/12) pass the threshold for gt 0
    # prior 2 overlaps gt 1 by 64/(100+324-64) = 0.18 < 0.5 but is its best prior: forced
    assert labels.tolist() == [1, 1, 3, 0, 0]
    assert boxes[2].tolist() == [52, 52, 70, 70]
    assert boxes[3].tolist() == [0, 0, 0, 0]


def test_matching_forced_prior_wins_over_threshold_match_and_later_box_wins_a_shared_prior() -> None:
    priors = corners_to_centres(t([[0, 0, 10, 10], [30, 0, 40, 10]]))
    # gt 0 covers prior 0 well; gt 1 is a small box whose best prior is also prior 0
    gt = t([[0, 0, 10, 9], [0, 0, 2, 2]])
    labels, boxes = match(gt, torch.tensor([2, 4]), priors, 0.5)
    assert labels.tolist() == [4, 0]
    assert boxes[0].tolist() == [0, 0, 2, 2]


def test_matching_without_ground_truth_is_all_background() -> None:
    priors = corners_to_centres(t([[0, 0, 10, 10]]))
    labels, boxes = match(torch.zeros(0, 4), torch.zeros(0, dtype=torch.int64), priors)
    assert labels.tolist() == [0]
    assert boxes.shape == (1, 4)
