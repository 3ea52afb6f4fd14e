"""Target association: a detection's box in the colour image -> the cluster whose points project into it.

On the hand-placed Fig. 7 scene; the detections are boxes around each object's depth pixels,
carried into the 960 x 540 colour image (what a labeller, or the SSD, would draw).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pybullet")

from clutterbt.skills.clear_then_grasp.obstacles.association import associate, associate_all, box_counts, estimate_table
from clutterbt.skills.clear_then_grasp.obstacles.class_size import SizeCheck
from clutterbt.skills.clear_then_grasp.obstacles.extract import extract_objects
from clutterbt.skills.clear_then_grasp.obstacles.interference import paper_interfering
from clutterbt.skills.clear_then_grasp.types import Detection, TableEstimate, TableObject

from tests.skills.clear_then_grasp.tablestage import Scene


@pytest.fixture(scope="module")
def objects(fig7: Scene) -> tuple[TableObject, ...]:
    return extract_objects(fig7.frame, fig7.stage.table, exclude=fig7.stage.exclude()).objects


@pytest.fixture(scope="module")
def detections(fig7: Scene) -> tuple[Detection, ...]:
    return fig7.stage.detections(fig7.frame)


@pytest.fixture(scope="module")
def estimate(fig7: Scene, detections: tuple[Detection, ...]) -> TableEstimate:
    return estimate_table(fig7.frame, detections, "apple", fig7.stage.table, exclude=fig7.stage.exclude())


def _nearest(objects: tuple[TableObject, ...], xy: np.ndarray) -> int:
    return min(objects, key=lambda o: float(np.linalg.norm(o.position - xy))).id


def test_the_apples_box_picks_the_apples_cluster(fig7: Scene, objects: tuple[TableObject, ...], detections: tuple[Detection, ...]) -> None:
    apple = next(d for d in detections if d.label == "apple")
    assert associate(fig7.frame, objects, apple) == _nearest(objects, fig7.truth["apple"].position)


def test_the_estimate_names_the_target_and_labels_every_detected_object(fig7: Scene, estimate: TableEstimate) -> None:
    assert estimate.target == _nearest(estimate.objects, fig7.truth["apple"].position)
    target = estimate.target_object
    assert target is not None
    assert target.label == "apple"
    assert target.score == 1.0
    for name in ("white cup", "pink cup", "bottle", "banana"):
        assert estimate.objects[_nearest(estimate.objects, fig7.truth[name].position)].label == fig7.truth[name].label, name
    box = estimate.objects[_nearest(estimate.objects, fig7.truth["box"].position)]
    assert box.label is None, "no detector class, no detection: an unlabelled obstacle"
    assert len(estimate.obstacles) == 5
    assert estimate.table_z == pytest.approx(0.0, abs=0.002)
    assert estimate.stamp == fig7.frame.stamp
    assert estimate.camera == "overhead"


def test_detections_come_best_first_and_each_claims_its_own_cluster(
    fig7: Scene, objects: tuple[TableObject, ...], detections: tuple[Detection, ...]
) -> None:
    clusters = associate_all(fig7.frame, objects, detections)
    assert None not in clusters
    assert len(set(clusters)) == len(detections)
    apple = next(d for d in detections if d.label == "apple")
    shadow = dataclasses.replace(apple, label="cup", score=0.4)  # a second, worse detection on the apple's box
    again = associate_all(fig7.frame, objects, [shadow, *detections])
    assert again[0] is None, "the apple's cluster is the better detection's"
    assert again[1:] == clusters


def test_a_box_over_bare_table_has_no_cluster(fig7: Scene, objects: tuple[TableObject, ...]) -> None:
    assert associate(fig7.frame, objects, Detection("apple", 0.9, (10.0, 10.0, 60.0, 60.0))) is None


def test_a_neighbour_leaning_into_the_box_is_not_the_target_however_many_points_it_puts_there(
    fig7: Scene, objects: tuple[TableObject, ...], detections: tuple[Detection, ...]
) -> None:
    apple_box = next(d for d in detections if d.label == "apple").box
    apple = _nearest(objects, fig7.truth["apple"].position)
    white_cup = _nearest(objects, fig7.truth["white cup"].position)
    u0, v0, u1, v1 = apple_box
    wide = (u0 - 0.6 * (u1 - u0), v0, u1, v1)  # stretched over a part of the white cup
    counts, shares = box_counts(fig7.frame, objects, wide)
    assert counts[white_cup] > 0
    assert shares[white_cup] < 0.5
    assert associate(fig7.frame, objects, Detection("apple", 0.9, wide)) == apple


def test_the_minimum_share_rejects_a_box_on_a_small_part_of_a_cluster(
    fig7: Scene, objects: tuple[TableObject, ...], detections: tuple[Detection, ...]
) -> None:
    u0, v0, u1, v1 = next(d for d in detections if d.label == "apple").box
    corner = Detection("apple", 0.9, (u0, v0, (u0 + u1) / 2, (v0 + v1) / 2))  # the top-left quarter of the apple
    apple = _nearest(objects, fig7.truth["apple"].position)
    _, shares = box_counts(fig7.frame, objects, corner.box)
    assert 0.1 < shares[apple] < 0.5
    assert associate(fig7.frame, objects, corner) is None
    assert associate(fig7.frame, objects, corner, min_share=0.1) == apple


def test_without_a_detection_of_the_target_class_there_is_no_target(fig7: Scene, detections: tuple[Detection, ...]) -> None:
    others = [d for d in detections if d.label != "apple"]
    estimate = estimate_table(fig7.frame, others, "apple", fig7.stage.table, exclude=fig7.stage.exclude())
    assert estimate.target is None
    assert estimate.target_object is None
    assert len(estimate.obstacles) == 6


def test_an_unknown_target_class_is_refused(fig7: Scene) -> None:
    with pytest.raises(ValueError, match="unknown target class 'pear'"):
        estimate_table(fig7.frame, [], "pear", fig7.stage.table)


def test_on_the_perceived_fig7_scene_the_paper_rule_moves_the_two_cups(fig7: Scene, estimate: TableEstimate) -> None:
    cups = {_nearest(estimate.objects, fig7.truth[name].position) for name in ("white cup", "pink cup")}
    assert set(paper_interfering(estimate)) == cups


def test_with_the_size_check_a_box_labels_only_a_cluster_as_tall_as_its_class(
    fig7: Scene, objects: tuple[TableObject, ...], detections: tuple[Detection, ...]
) -> None:
    check = SizeCheck.for_table()
    apple_box = next(d for d in detections if d.label == "apple").box
    apple = _nearest(objects, fig7.truth["apple"].position)
    called_bottle = Detection("bottle", 0.9, apple_box)
    assert associate(fig7.frame, objects, called_bottle) == apple, "the detector's word alone"
    assert associate(fig7.frame, objects, called_bottle, size_check=check) is None, "a 6 cm cluster is no standing bottle"
    assert associate_all(fig7.frame, objects, detections, size_check=check) == associate_all(fig7.frame, objects, detections)


def test_a_confident_wrong_box_does_not_hide_the_target_behind_a_weaker_right_one(
    fig7: Scene, objects: tuple[TableObject, ...], detections: tuple[Detection, ...]
) -> None:
    """The bench's seed 2: the cup's best box lay on a 21 cm bottle; the cup itself scored 0.33."""
    bottle_box = _box_of(fig7, objects, detections, "bottle")
    cup_box = _box_of(fig7, objects, detections, "white cup")
    cup = _nearest(objects, fig7.truth["white cup"].position)
    boxes = [Detection("cup", 0.6, bottle_box), Detection("cup", 0.3, cup_box)]
    plain = estimate_table(fig7.frame, boxes, "cup", fig7.stage.table, exclude=fig7.stage.exclude())
    checked = estimate_table(fig7.frame, boxes, "cup", fig7.stage.table, exclude=fig7.stage.exclude(), size_check=SizeCheck.for_table())
    assert plain.target == _nearest(objects, fig7.truth["bottle"].position), "without the check the bottle is taken for the cup"
    assert checked.target == cup


def _box_of(fig7: Scene, objects: tuple[TableObject, ...], detections: tuple[Detection, ...], name: str) -> tuple[float, float, float, float]:
    """The box of the detection whose cluster is ``name``'s (the one nearest its true position)."""
    index = _nearest(objects, fig7.truth[name].position)
    clusters = associate_all(fig7.frame, objects, detections)
    return next(d.box for d, c in zip(detections, clusters, strict=True) if c == index)
