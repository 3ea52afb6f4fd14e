"""Specification of the 2-D convex polygon helpers shared by scene generation and skills."""

from __future__ import annotations

import math

import numpy as np
import pytest
from clutterbt.backends.polygons import convex_hull, footprint, polygon_gap, separated

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_polygon_gap() -> None:
    assert polygon_gap(SQUARE, SQUARE + np.array([3.0, 0.0])) == pytest.approx(2.0)
    assert polygon_gap(SQUARE, SQUARE + np.array([2.0, 2.0])) == pytest.approx(math.sqrt(2.0))
    assert polygon_gap(SQUARE, SQUARE + np.array([0.5, 0.5])) == 0.0
    assert polygon_gap(SQUARE, SQUARE * 0.2 + 0.4) == 0.0  # one inside the other


def test_touching_polygons_are_not_separated() -> None:
    assert not separated(SQUARE, SQUARE + np.array([1.0, 0.0]))
    assert separated(SQUARE, SQUARE + np.array([1.001, 0.0]))


def test_the_convex_hull_is_counter_clockwise_and_drops_inner_points() -> None:
    rng = np.random.default_rng(0)
    inner = rng.uniform(0.1, 0.9, size=(50, 2))
    hull = convex_hull(np.vstack([inner, SQUARE[::-1]]))
    assert sorted(map(tuple, hull)) == sorted(map(tuple, SQUARE))
    edges = np.roll(hull, -1, axis=0) - hull
    assert np.all(edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0] > 0)  # left turns only
    assert len(convex_hull(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]))) == 2  # fewer than three distinct points


def test_a_footprint_is_the_outline_turned_then_moved() -> None:
    placed = footprint(SQUARE - 0.5, (2.0, 3.0), math.pi / 2)
    assert placed[0] == pytest.approx([2.5, 2.5])  # (-0.5, -0.5) turned a quarter: (0.5, -0.5), then moved
    assert placed.mean(axis=0) == pytest.approx([2.0, 3.0])
