"""Obstacle extraction (paper B, Sec. II-B): pass-through box, RANSAC table plane, Euclidean clusters -> table objects.

On the hand-placed Fig. 7 scene (conftest): an apple with a white and a pink cup 2 cm from it, a bottle,
a banana and a tall box farther off, the arm at home in view; the measured (noisy) depth of the
overhead Kinect V2-like camera, 1.1 m above the table.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pybullet")

from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD, KINECT_V2_DEPTH
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.clear_then_grasp.obstacles.extract import (
    DEFAULT_PARAMS,
    Extraction,
    ExtractionError,
    extract_objects,
    pass_through_box,
)

from tests.skills.clear_then_grasp.tablestage import Scene

POSITION_TOLERANCE_M = 0.01
"""Each object's position (its footprint's centroid) within 1 cm of the truth (measured: 0.5-7 mm, the bottle's the most)."""
HEIGHT_TOLERANCE_M = 0.005
"""Each object's height within 5 mm of the truth (measured: within 2 mm)."""


@pytest.fixture(scope="module")
def extraction(fig7: Scene) -> Extraction:
    return extract_objects(fig7.frame, fig7.stage.table, exclude=fig7.stage.exclude())


def _match(extraction: Extraction, fig7: Scene) -> dict[str, int]:
    """Each placed object's nearest cluster (by position)."""
    return {name: min(extraction.objects, key=lambda o: float(np.linalg.norm(o.position - t.position))).id for name, t in fig7.truth.items()}


def test_every_object_on_the_table_is_one_cluster_and_nothing_else_is(extraction: Extraction, fig7: Scene) -> None:
    assert len(extraction.objects) == len(fig7.truth) == 6
    matched = _match(extraction, fig7)
    assert sorted(matched.values()) == list(range(6)), "one cluster per object, none shared"


def test_positions_are_within_a_centimetre_of_the_truth(extraction: Extraction, fig7: Scene) -> None:
    matched = _match(extraction, fig7)
    for name, truth in fig7.truth.items():
        error = float(np.linalg.norm(extraction.objects[matched[name]].position - truth.position))
        assert error < POSITION_TOLERANCE_M, f"{name}: {error * 1e3:.1f} mm"


def test_heights_above_the_table_are_the_objects_heights(extraction: Extraction, fig7: Scene) -> None:
    matched = _match(extraction, fig7)
    for name, truth in fig7.truth.items():
        height = extraction.objects[matched[name]].height
        assert height == pytest.approx(truth.height, abs=HEIGHT_TOLERANCE_M), name


def test_footprints_are_counter_clockwise_hulls_around_the_true_position(extraction: Extraction, fig7: Scene) -> None:
    matched = _match(extraction, fig7)
    for name, truth in fig7.truth.items():
        hull = extraction.objects[matched[name]].footprint
        edges = np.roll(hull, -1, axis=0) - hull
        to_centre = truth.position - hull
        assert np.all(edges[:, 0] * to_centre[:, 1] - edges[:, 1] * to_centre[:, 0] > 0.0), f"{name}: the true centre is inside, left of every edge"
        true_area = 0.5 * abs(
            float(np.sum(truth.footprint[:, 0] * np.roll(truth.footprint[:, 1], -1) - np.roll(truth.footprint[:, 0], -1) * truth.footprint[:, 1]))
        )
        area = 0.5 * float(np.sum(hull[:, 0] * np.roll(hull[:, 1], -1) - np.roll(hull[:, 0], -1) * hull[:, 1]))
        assert 0.7 * true_area < area < 1.2 * true_area, name


def test_the_table_plane_is_found_and_removed(extraction: Extraction, fig7: Scene) -> None:
    assert extraction.table_z == pytest.approx(fig7.stage.table.top_z, abs=0.002)
    assert extraction.plane.tilt_deg() < 0.5
    assert extraction.counts["table"] > 0.9 * extraction.counts["box"], "the table is most of the pass-through box"
    for obj in extraction.objects:
        assert extraction.plane.signed_distance(obj.points).min() > DEFAULT_PARAMS.min_height_m, "no table point is left in an object"
    assert extraction.counts["clustered"] < 0.05 * extraction.counts["box"]


def test_the_pass_through_box_is_the_table_top_inside_its_edges_up_to_40_cm(fig7: Scene) -> None:
    table = fig7.stage.table
    (x0, y0, z0), (x1, y1, z1) = pass_through_box(table)
    assert (x0, x1) == pytest.approx((table.center_xy[0] - table.size_xy[0] / 2 + 0.01, table.center_xy[0] + table.size_xy[0] / 2 - 0.01))
    assert (y0, y1) == pytest.approx((table.center_xy[1] - table.size_xy[1] / 2 + 0.01, table.center_xy[1] + table.size_xy[1] / 2 - 0.01))
    assert (z0, z1) == pytest.approx((table.top_z - 0.03, table.top_z + 0.40))


def test_without_the_self_filter_the_arm_over_the_table_becomes_obstacles(fig7: Scene, extraction: Extraction) -> None:
    unfiltered = extract_objects(fig7.frame, fig7.stage.table)
    assert len(unfiltered.objects) > len(extraction.objects)
    assert max(o.height for o in unfiltered.objects) > 0.28, "the hand, higher than anything placed"
    assert extraction.counts["robot"] > 0


def test_extraction_is_a_function_of_the_frame_and_the_seed(fig7: Scene, extraction: Extraction) -> None:
    again = extract_objects(fig7.frame, fig7.stage.table, exclude=fig7.stage.exclude())
    assert [len(o.points) for o in again.objects] == [len(o.points) for o in extraction.objects]
    assert np.array_equal(again.plane.normal, extraction.plane.normal)
    assert all(np.array_equal(a.footprint, b.footprint) for a, b in zip(again.objects, extraction.objects, strict=True))


def test_plain_3d_clustering_breaks_tall_objects_where_table_plane_clustering_does_not(fig7: Scene, extraction: Extraction) -> None:
    """The module docstring's reason for ``z_scale = 0``: the bottle's cap and body are apart in 3-D at 1 cm."""
    plain = extract_objects(fig7.frame, fig7.stage.table, dataclasses.replace(DEFAULT_PARAMS, z_scale=1.0), exclude=fig7.stage.exclude())
    assert len(plain.objects) > len(extraction.objects)


# --- frames it refuses ----------------------------------------------------------------------------


def _flat_frame(depth_m: float) -> RGBDFrame:
    """The overhead camera (1.1 m above the table, looking down) seeing a flat surface ``depth_m`` away."""
    pose = np.array([[0.0, -1.0, 0.0, 0.45], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.10], [0.0, 0.0, 0.0, 1.0]])
    depth = np.full((KINECT_V2_DEPTH.height, KINECT_V2_DEPTH.width), depth_m, dtype=np.float32)
    rgb = np.zeros((KINECT_V2_COLOUR_QHD.height, KINECT_V2_COLOUR_QHD.width, 3), dtype=np.uint8)
    return RGBDFrame(rgb, depth, KINECT_V2_DEPTH, pose, 0.0, camera="overhead", rgb_intrinsics=KINECT_V2_COLOUR_QHD)


def test_an_empty_table_has_no_objects(fig7: Scene) -> None:
    empty = extract_objects(_flat_frame(1.10), fig7.stage.table)
    assert empty.objects == ()
    assert empty.table_z == pytest.approx(0.0, abs=1e-6)  # float32 depth


def test_a_frame_without_the_table_is_refused(fig7: Scene) -> None:
    with pytest.raises(ExtractionError, match="does not see the table"):
        extract_objects(_flat_frame(np.nan), fig7.stage.table)


def test_a_plane_far_from_the_table_top_is_not_taken_for_the_table(fig7: Scene) -> None:
    with pytest.raises(ExtractionError, match="it is not the table"):
        extract_objects(_flat_frame(1.05), fig7.stage.table)  # a board 5 cm over the table top fills the view
