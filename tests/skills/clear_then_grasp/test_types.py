"""Paper B's stage types: where a table object stands is its footprint's centroid, not its points' mean."""

from __future__ import annotations

import numpy as np
import pytest
from clutterbt.skills.clear_then_grasp.types import TableObject, polygon_centroid


def test_polygon_centroid_is_the_area_centroid() -> None:
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    assert polygon_centroid(square) == pytest.approx([1.0, 1.0])
    l_shape = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]])  # area 5: a 3x1 bar and a 1x2 stub
    assert polygon_centroid(l_shape) == pytest.approx([(3 * 1.5 + 2 * 0.5) / 5, (3 * 0.5 + 2 * 2.0) / 5])
    assert polygon_centroid(np.array([[0.0, 0.0], [2.0, 0.0]])) == pytest.approx([1.0, 0.0]), "a segment: its vertices' mean"


def test_a_table_objects_position_is_its_footprints_centroid_whatever_side_the_points_crowd() -> None:
    footprint = np.array([[0.0, -0.03], [0.06, -0.03], [0.06, 0.03], [0.0, 0.03]])
    side = np.column_stack([np.full(500, 0.0), np.linspace(-0.03, 0.03, 500), np.linspace(0.0, 0.2, 500)])  # a tall side seen at a slant
    top = np.array([[0.03, 0.0, 0.2]])
    obj = TableObject(id=0, points=np.vstack([side, top]), centroid=np.vstack([side, top]).mean(axis=0), footprint=footprint, height=0.2)
    assert obj.position == pytest.approx([0.03, 0.0])
    assert obj.centroid[0] < 0.001, "the points' mean leans to the seen side"
    bare = TableObject(id=1, points=np.zeros((0, 3)), centroid=np.array([0.1, 0.2, 0.0]), footprint=np.zeros((0, 2)), height=0.0)
    assert bare.position == pytest.approx([0.1, 0.2]), "no footprint: the centroid's x-y"
