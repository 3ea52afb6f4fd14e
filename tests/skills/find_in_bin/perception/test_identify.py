"""Surface and object identification (paper A, Eq. 1-5), with known answers from the database itself."""

from __future__ import annotations

import math

import numpy as np
import pytest
from clutterbt.backends.objectdb import ObjectDatabase, load_blocks
from clutterbt.skills.find_in_bin.perception.identify import (
    joint_surface_object_probability,
    no_occlusion_aware_surface_probabilities,
    object_probabilities,
    object_probabilities_many,
    object_probabilities_one,
    object_probabilities_two,
    occluded_surface_probabilities,
    size_match,
    surface_probabilities,
    unoccluded_surface_probabilities,
)
from clutterbt.skills.find_in_bin.perception.priors import surface_object_probability, surface_pair_object_probability
from clutterbt.skills.find_in_bin.perception.types import ShapeFit


@pytest.fixture(scope="module")
def db() -> ObjectDatabase:
    return load_blocks()


def fit(shape: str, a: float, b: float) -> ShapeFit:
    return ShapeFit(shape=shape, size_mm=(a, b), area_ratio=1.0, outline=np.zeros((0, 3)))


def top(p: dict[int, float]) -> int:
    return max(p, key=lambda k: (p[k], -k))


# --- Eq. 1-2 ----------------------------------------------------------------------------------------


def test_size_match_is_eq2() -> None:
    assert size_match(30.0, 30.0) == 1.0
    assert size_match(30.0, 33.0) == pytest.approx(30.0 / 33.0)
    assert size_match(33.0, 30.0) == pytest.approx(30.0 / 33.0)
    assert size_match(30.0, 40.0) == 0.0  # |diff| = 10 is not < 10
    assert size_match(30.0, 39.9) > 0.0
    assert size_match(30.0, 45.0, max_size_diff_mm=20.0) == pytest.approx(30.0 / 45.0)


def test_every_model_size_ranks_its_own_model_first(db: ObjectDatabase) -> None:
    for model in db.surfaces.values():
        p = unoccluded_surface_probabilities([fit(model.shape, *model.size_mm)], db)
        assert top(p) == model.id or p[top(p)] == pytest.approx(p[model.id]), model
        assert p[model.id] == max(p.values())


def test_unique_sizes_get_probability_one(db: ObjectDatabase) -> None:
    assert unoccluded_surface_probabilities([fit("rectangle", 50.0, 50.0)], db) == {1: 1.0}
    assert unoccluded_surface_probabilities([fit("circle", 30.0, 30.0)], db) == {12: 1.0}
    # The roof end (60, 30) is within 10 mm of the wedge end (67.08, 26.83): not unique.
    assert set(unoccluded_surface_probabilities([fit("triangle", 60.0, 30.0)], db)) == {6, 8}
    assert unoccluded_surface_probabilities([fit("cylinder", 30.0, 60.0)], db) == {10: 1.0}


def test_exact_value_of_eq1(db: ObjectDatabase) -> None:
    # 30 x 25 rectangle: surface 2 (30, 30) -> 25/30; surface 5 (30, 20) -> 20/25; 14 (30, 21.21) -> 21.21/25.
    p = unoccluded_surface_probabilities([fit("rectangle", 30.0, 25.0)], db)
    raw = {2: 25 / 30, 5: 20 / 25, 14: 21.21 / 25}
    total = sum(raw.values())
    assert p == pytest.approx({k: v / total for k, v in raw.items()})


def test_virtual_planes_are_matched_as_rectangles(db: ObjectDatabase) -> None:
    p = unoccluded_surface_probabilities([fit("rectangle", 60.0, 21.21)], db)
    assert top(p) == 13
    assert set(p) == {3, 4, 9, 13}


def test_far_from_everything_is_empty(db: ObjectDatabase) -> None:
    assert unoccluded_surface_probabilities([fit("rectangle", 100.0, 80.0)], db) == {}
    assert unoccluded_surface_probabilities([fit("circle", 45.0, 45.0)], db) == {}
    assert unoccluded_surface_probabilities([], db) == {}


def test_several_fits_take_the_best_per_model_and_normalise_together(db: ObjectDatabase) -> None:
    # A 30 mm disc is accepted as a circle and as its 30 x 30 bounding square.
    p = unoccluded_surface_probabilities([fit("circle", 30.0, 30.0), fit("rectangle", 30.0, 30.0)], db)
    assert p[12] == pytest.approx(p[2])
    assert p[12] == max(p.values())
    assert sum(p.values()) == pytest.approx(1.0)


@pytest.mark.parametrize("seed", range(5))
def test_probabilities_sum_to_one_over_random_sizes(db: ObjectDatabase, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(200):
        shape = str(rng.choice(["rectangle", "triangle", "circle", "cylinder"]))
        a, b = sorted(rng.uniform(5.0, 90.0, 2), reverse=True)
        fits = [fit(shape, a, a if shape == "circle" else b)]
        if rng.random() < 0.3:
            fits.append(fit("rectangle", a, b))
        p = unoccluded_surface_probabilities(fits, db)
        assert not p or math.isclose(sum(p.values()), 1.0)
        assert all(v > 0 for v in p.values())
        q = occluded_surface_probabilities((a, b), "cylinder" if shape == "cylinder" else "plane", db)
        assert not q or math.isclose(sum(q.values()), 1.0)
        for probs in (p, q):
            o = object_probabilities_one(probs, db)
            assert not o or math.isclose(sum(o.values()), 1.0)
            assert set(o) <= {obj.id for obj in db.real_objects}
        two = object_probabilities([p, q], db)
        assert not two or math.isclose(sum(two.values()), 1.0)


# --- Eq. 3 ------------------------------------------------------------------------------------------


def test_small_occluded_extent_is_uniform_over_every_planar_model(db: ObjectDatabase) -> None:
    p = occluded_surface_probabilities((15.0, 10.0), "plane", db)
    planar = [s.id for s in db.surfaces.values() if s.planar]
    assert sorted(p) == planar
    assert all(v == pytest.approx(1.0 / len(planar)) for v in p.values())
    assert sorted(occluded_surface_probabilities((15.0, 10.0), "plane", db, include_virtual=False)) == [s.id for s in db.real_surfaces if s.planar]


def test_larger_visible_extent_rules_out_smaller_models(db: ObjectDatabase) -> None:
    p = occluded_surface_probabilities((55.0, 35.0), "plane", db)
    # long side <= max + 10 and short <= min + 10: 50x50, 60x30, 60 triangle (h 30), 67.08x26.83, 67.08x30.
    assert sorted(p) == [1, 3, 6, 8, 9]
    assert all(v == pytest.approx(0.2) for v in p.values())
    assert 2 not in p  # 30 mm models cannot show a 55 mm extent
    assert 12 not in p


def test_occluded_cylinder_compares_with_cylinders_only(db: ObjectDatabase) -> None:
    assert occluded_surface_probabilities((30.0, 20.0), "cylinder", db) == {10: 0.5, 11: 0.5}
    assert occluded_surface_probabilities((30.0, 50.0), "cylinder", db) == {10: 1.0}
    assert occluded_surface_probabilities((30.0, 90.0), "cylinder", db) == {}


def test_method_switch_and_baseline(db: ObjectDatabase) -> None:
    fits = [fit("rectangle", 30.0, 20.0)]
    proposed = surface_probabilities(fits, occluded=True, visible_size_mm=(30.0, 20.0), kind="plane", db=db)
    baseline = surface_probabilities(fits, occluded=True, visible_size_mm=(30.0, 20.0), kind="plane", db=db, method="no_occlusion_aware")
    assert proposed == occluded_surface_probabilities((30.0, 20.0), "plane", db)
    assert baseline == unoccluded_surface_probabilities(fits, db) == no_occlusion_aware_surface_probabilities(fits, db)
    unoccluded = surface_probabilities(fits, occluded=False, visible_size_mm=(30.0, 20.0), kind="plane", db=db)
    assert unoccluded == baseline


# --- Eq. 4 ------------------------------------------------------------------------------------------


def test_surface_2_favours_object_2_over_object_3(db: ObjectDatabase) -> None:
    p = object_probabilities_one({2: 1.0}, db)
    assert p == pytest.approx({2: 2 / 3, 3: 1 / 3})
    assert p[2] > p[3]


def test_eq4_is_the_weighted_sum(db: ObjectDatabase) -> None:
    surface_probs = {2: 0.5, 12: 0.5}
    pos = surface_object_probability(db)
    expected: dict[int, float] = {}
    for (oid, sid), v in pos.items():
        expected[oid] = expected.get(oid, 0.0) + surface_probs.get(sid, 0.0) * v
    unfolded = object_probabilities_one(surface_probs, db, fold=False)
    assert unfolded == pytest.approx({k: v for k, v in expected.items() if v > 0})
    folded = object_probabilities_one(surface_probs, db)
    assert folded[6] == pytest.approx(unfolded[6] + unfolded[8])
    assert set(folded) == {2, 3, 6, 7}


def test_virtual_planes_fold_into_the_cylinders(db: ObjectDatabase) -> None:
    assert object_probabilities_one({13: 1.0}, db) == {6: 1.0}
    assert object_probabilities_one({14: 1.0}, db) == {7: 1.0}


def test_empty_surface_distribution_gives_empty_object_distribution(db: ObjectDatabase) -> None:
    assert object_probabilities_one({}, db) == {}
    assert object_probabilities([{}, {}], db) == {}


# --- Eq. 5 and its generalisation -------------------------------------------------------------------


# Pairs where Eq. 1-2 with the paper's 10 mm threshold leaves the pair ambiguous and Eq. 5 ranks the
# model second: a bar end + side (2, 3) is also the wedge's back + bottom, and surface 3 (60 x 30)
# also matches the wedge slope 9 (67.08 x 30); the roof end 6 also matches the wedge end 8.
AMBIGUOUS_PAIRS = {(2, (2, 3)), (2, (3, 3)), (5, (6, 3))}


def test_two_adjacent_faces_rank_their_model_first(db: ObjectDatabase) -> None:
    from clutterbt.backends.objectdb import face_adjacency

    for obj in db.real_objects:
        for a, b in sorted(face_adjacency(db, obj.id)):
            si, sj = db.surfaces[obj.faces[a]], db.surfaces[obj.faces[b]]
            p1 = unoccluded_surface_probabilities([fit(si.shape, *si.size_mm)], db)
            p2 = unoccluded_surface_probabilities([fit(sj.shape, *sj.size_mm)], db)
            p = object_probabilities_two(p1, p2, db)
            ranking = sorted(p, key=lambda k: (-p[k], k))
            if (obj.id, (si.id, sj.id)) in AMBIGUOUS_PAIRS:
                assert ranking.index(obj.id) == 1, (obj.name, a, b, p)
            else:
                assert ranking[0] == obj.id, (obj.name, a, b, p)


def test_exact_sizes_of_every_pair_put_their_model_in_the_top_two(db: ObjectDatabase) -> None:
    from clutterbt.backends.objectdb import face_adjacency

    for obj in db.real_objects:
        for a, b in face_adjacency(db, obj.id):
            p = object_probabilities_two({obj.faces[a]: 1.0}, {obj.faces[b]: 1.0}, db)
            assert obj.id in sorted(p, key=lambda k: -p[k])[:2]


def test_eq5_exact_for_surfaces_2_and_3(db: ObjectDatabase) -> None:
    # Surfaces 2 and 3 adjacent: the square bar (2 ends x 4 sides = 8 pairs each way) and the wedge (1 x 1).
    p = object_probabilities_two({2: 1.0}, {3: 1.0}, db)
    pair = surface_pair_object_probability(db)
    assert p == pytest.approx({2: pair[(2, 2, 3)], 3: pair[(3, 2, 3)]})
    assert p == pytest.approx({2: 8 / 9, 3: 1 / 9})


def test_generalised_joint_term_reduces_to_the_database_terms(db: ObjectDatabase) -> None:
    one = {(o, s[0]): v for (o, s), v in joint_surface_object_probability(db, 1).items()}
    two = {(o, *s): v for (o, s), v in joint_surface_object_probability(db, 2).items()}
    assert one == pytest.approx(surface_object_probability(db))
    assert two == pytest.approx(surface_pair_object_probability(db))


def test_three_faces_respect_face_multiplicity(db: ObjectDatabase) -> None:
    # A cube corner shows 1, 1, 1; the plank shows 4, 5, 3 at a corner but never three of surface 4.
    assert object_probabilities_many([{1: 1.0}] * 3, db) == {1: 1.0}
    assert object_probabilities([{4: 1.0}, {5: 1.0}, {3: 1.0}], db) == {4: 1.0}
    joint = joint_surface_object_probability(db, 3)
    assert (4, (4, 4, 4)) not in joint
    # Wedge: slope 9, back 2, end 8 are pairwise adjacent.
    p = object_probabilities([{9: 1.0}, {2: 0.5, 5: 0.5}, {8: 1.0}], db)
    assert top(p) == 3


def test_impossible_combination_backs_off_to_the_product(db: ObjectDatabase) -> None:
    # Two cube faces that are opposite cannot be told from adjacent ones, but a cube face next to a
    # circle is no model's pair: back off to the product of Eq. 4, then (zero here) to the sum.
    p = object_probabilities_two({1: 1.0}, {12: 1.0}, db)
    assert sum(p.values()) == pytest.approx(1.0)
    assert top(p) == 1
    q = object_probabilities_two({2: 1.0}, {3: 0.5, 12: 0.5}, db)  # joint non-zero via (2, 3)
    assert set(q) == {2, 3}
    r = object_probabilities_two({1: 1.0}, {3: 0.5, 1: 0.5}, db)
    assert r == {1: 1.0}


def test_empty_surfaces_are_left_out(db: ObjectDatabase) -> None:
    assert object_probabilities([{2: 1.0}, {}], db) == object_probabilities_one({2: 1.0}, db)


def test_inputs_are_not_mutated(db: ObjectDatabase) -> None:
    p1, p2 = {2: 0.5, 3: 0.5}, {3: 1.0}
    before = (dict(p1), dict(p2))
    object_probabilities_two(p1, p2, db)
    object_probabilities_many([p1, p2, p2], db)
    assert (p1, p2) == before
