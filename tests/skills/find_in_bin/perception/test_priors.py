"""The database terms of Eq. 4-5 (P(O_m, S_m), P(O_m, S_m^i, S_m^j)) and folding virtual models, on the shipped blocks."""

from __future__ import annotations

from collections import Counter

import pytest
from clutterbt.backends.objectdb import ObjectDatabase, load_blocks
from clutterbt.skills.find_in_bin.perception.priors import fold_virtual, surface_object_probability, surface_pair_object_probability


@pytest.fixture(scope="module")
def db() -> ObjectDatabase:
    return load_blocks()


def test_surface_object_probability_is_the_count_ratio_and_sums_to_one(db: ObjectDatabase) -> None:
    p = surface_object_probability(db)
    by_surface: dict[int, float] = {}
    for (_, sid), value in p.items():
        assert 0.0 < value <= 1.0
        by_surface[sid] = by_surface.get(sid, 0.0) + value
    assert set(by_surface) == set(db.surfaces)
    for total in by_surface.values():
        assert total == pytest.approx(1.0)
    # the paper's example: object 2 has two of surface 2, object 3 one
    assert Counter(db.objects[2].faces)[2] == 2
    assert Counter(db.objects[3].faces)[2] == 1
    assert p[(2, 2)] == pytest.approx(2 / 3)
    assert p[(3, 2)] == pytest.approx(1 / 3)
    # informative but not always decisive
    assert p[(1, 1)] == 1.0
    assert p[(2, 3)] == pytest.approx(4 / 8)
    assert p[(4, 3)] == pytest.approx(2 / 8)
    # virtual models take part: the circles are shared by the two cylinders and their virtual models
    assert {oid for (oid, sid) in p if sid == 12} == {6, 7, 8, 9}
    assert p[(8, 13)] == 1.0


def test_fold_virtual_adds_a_virtual_model_to_its_real_object(db: ObjectDatabase) -> None:
    p = surface_object_probability(db)
    circle = {oid: v for (oid, sid), v in p.items() if sid == 12}
    assert fold_virtual(db, circle) == pytest.approx({6: 0.5, 7: 0.5})
    assert fold_virtual(db, [(1, 0.25), (8, 0.5), (6, 0.25)]) == pytest.approx({1: 0.25, 6: 0.75})
    assert db.real_object_id(9) == 7
    assert db.real_object_id(3) == 3


def test_pair_probability_sums_to_one_and_is_symmetric(db: ObjectDatabase) -> None:
    p = surface_pair_object_probability(db)
    totals: dict[tuple[int, int], float] = {}
    for (oid, i, j), value in p.items():
        assert 0.0 < value <= 1.0
        assert p[(oid, j, i)] == value
        totals[(i, j)] = totals.get((i, j), 0.0) + value
    for total in totals.values():
        assert total == pytest.approx(1.0)
    # a circle next to a curved side can only be a cylinder; circle next to a plane, a virtual model
    assert {oid for (oid, i, j) in p if (i, j) == (12, 10)} == {6}
    assert {oid for (oid, i, j) in p if (i, j) == (12, 13)} == {8}
    # the bar end (2) next to a bar side (3): square bar has 8 such ordered pairs, the wedge 1
    assert p[(2, 2, 3)] == pytest.approx(8 / 9)
    assert p[(3, 2, 3)] == pytest.approx(1 / 9)
    # two of surface 2 are never adjacent; opposite faces never form a pair
    assert not any((i, j) == (2, 2) for (_, i, j) in p)
