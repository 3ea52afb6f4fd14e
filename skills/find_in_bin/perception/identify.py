"""Surface and object identification (paper A, Sec. III-B and III-C, Eq. 1-5).

Surface identity, P(S_m, S_d): the probability that detected surface S_d is surface model S_m.

- Un-occluded (Eq. 1-2, :func:`unoccluded_surface_probabilities`): every accepted generic shape
  fit (:mod:`.shapes`) proposes the surface models of its shape whose two size parameters both
  differ by less than ``max_size_diff_mm`` (10 mm); each scores M(E_m^1, E_d^1) M(E_m^2, E_d^2) with
  M = min(E_m / E_d, E_d / E_m), normalised over the candidates (alpha).
  *Several accepted fits* (a disc is accepted both as a circle and as a 30 x 30 rectangle): a model
  takes its best score over the fits of its shape (a model has one shape, so in practice the score
  from the one fit of that shape), and the union is normalised together. Virtual plane models
  (#13, #14) are rectangles in the database and are matched as such.
- Occluded (Eq. 3, :func:`occluded_surface_probabilities`): a uniform 1/N over the models *not
  inconsistent* with the visible part. Inconsistent = the visible part is larger than the model can
  be: its larger extent exceeds the model's larger dimension + tolerance, or its smaller extent
  exceeds the model's smaller dimension + tolerance (a model's dimensions are its size parameters:
  a rectangle's edges, a triangle's longest side and the altitude onto it = its least width, a
  circle's diameter twice, a cylinder's diameter and length). The shape of an occluded surface is
  unknown, so a planar surface is compared with every planar model (rectangles, triangles, circles
  and, by default, the virtual planes, which a partly seen cylinder can show), a curved one with
  the cylindrical models.

Object identity, P(O_m | S_d^1..S_d^n):

- n = 1 (Eq. 4, :func:`object_probabilities_one`): beta sum_i P(S_m^i, S_d) P(O_m, S_m^i).
- n = 2 (Eq. 5, :func:`object_probabilities_two`): gamma sum_i sum_j P(S_m^i, S_d^1) P(S_m^j, S_d^2)
  P(O_m, S_m^i, S_m^j), with the database's pair term over adjacent ordered face pairs.
- n >= 3 (:func:`object_probabilities_many`, the generalisation): gamma sum over surface tuples
  (i_1..i_n) of prod_k P(S_m^{i_k}, S_d^k) P(O_m, S_m^{i_1}..S_m^{i_n}), where the joint term counts
  the ordered n-tuples of *distinct, pairwise adjacent* faces of O_m showing those surface models
  (so face multiplicity is respected: a cube shows {1, 1, 1} at a corner, a plank cannot show three
  of surface 4), divided by the same count over all object models. Pairwise adjacency is what a
  single viewpoint of a convex solid shows (opposite faces, or a cylinder's two ends, are never
  seen together); for n = 2 this count is exactly the database's pair term and for n = 1 exactly
  P(O_m, S_m).
- Back-off: when the joint term is zero for every model (no model can show the combination, e.g.
  two surfaces mis-clustered into one object), the result backs off to the normalised product over
  surfaces of their single-surface (Eq. 4) distributions; if that is zero too, to their normalised
  sum. Surfaces with an empty distribution (nothing fits) are left out; with none left the result
  is empty.

Object models are counted real and virtual (as the database's probabilities are); results are
folded (:func:`~clutterbt.backends.priors.fold_virtual`) onto the 7 real objects unless
``fold=False``. Every returned distribution sums to 1, or is empty.

The ``no_occlusion_aware`` baseline of Sec. III-D treats every surface, occluded or not, with
Eq. 1-2 (:func:`surface_probabilities` with ``method="no_occlusion_aware"``).

Pure functions; sizes in millimetres; nothing mutates its inputs.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Literal, TypeVar, cast

from clutterbt.backends.objectdb import ObjectDatabase, face_adjacency
from clutterbt.skills.find_in_bin.perception.priors import fold_virtual, surface_object_probability, surface_pair_object_probability
from clutterbt.skills.find_in_bin.perception.types import ShapeFit, SurfaceKind

__all__ = [
    "MAX_SIZE_DIFF_MM",
    "Method",
    "joint_surface_object_probability",
    "no_occlusion_aware_surface_probabilities",
    "normalise",
    "object_probabilities",
    "object_probabilities_many",
    "object_probabilities_one",
    "object_probabilities_two",
    "occluded_surface_probabilities",
    "size_match",
    "surface_probabilities",
    "unoccluded_surface_probabilities",
]

MAX_SIZE_DIFF_MM = 10.0
"""Paper A's size threshold (Sec. III-B-1, Eq. 2): size parameters must differ by less than this."""

Method = Literal["proposed", "no_occlusion_aware"]


def normalise(scores: Mapping[int, float]) -> dict[int, float]:
    """Drop non-positive entries and scale the rest to sum to 1 (the paper's alpha / beta / gamma).

    Returns {} when nothing is positive. Keys sorted.
    """
    positive = {k: float(v) for k, v in sorted(scores.items()) if v > 0.0 and math.isfinite(v)}
    total = math.fsum(positive.values())
    if total <= 0.0:
        return {}
    return {k: v / total for k, v in positive.items()}


# --------------------------------------------------------------------------------------------------
# Surface identity (Eq. 1-3)


def size_match(model_mm: float, detected_mm: float, max_size_diff_mm: float = MAX_SIZE_DIFF_MM) -> float:
    """M(E_m, E_d) of Eq. 2: min(E_m / E_d, E_d / E_m) when |E_m - E_d| < max_size_diff_mm, else 0."""
    if model_mm <= 0.0 or detected_mm <= 0.0 or not abs(model_mm - detected_mm) < max_size_diff_mm:
        return 0.0
    return min(model_mm / detected_mm, detected_mm / model_mm)


def unoccluded_surface_probabilities(
    fits: Iterable[ShapeFit],
    db: ObjectDatabase,
    max_size_diff_mm: float = MAX_SIZE_DIFF_MM,
) -> dict[int, float]:
    """P(S_m, S_d) of Eq. 1 for an un-occluded surface from its accepted generic shape fits.

    Args:
        fits: the accepted fits (:func:`.shapes.fit_surface`); sizes in mm, database convention.
        db: the object database (real and virtual surface models; virtual planes are rectangles).
        max_size_diff_mm: Eq. 2's threshold (paper: 10 mm), on each of the two size parameters.

    Returns:
        {surface model id: P}, summing to 1; {} when no model of a fitted shape is within the
        threshold. With several fits, each model keeps its best M1 * M2 over the fits of its shape
        and all candidates are normalised together.
    """
    scores: dict[int, float] = {}
    for fit in fits:
        for model in db.surfaces.values():
            if model.shape != fit.shape:
                continue
            score = size_match(model.size_mm[0], fit.size_mm[0], max_size_diff_mm) * size_match(model.size_mm[1], fit.size_mm[1], max_size_diff_mm)
            if score > scores.get(model.id, 0.0):
                scores[model.id] = score
    return normalise(scores)


def occluded_surface_probabilities(
    visible_size_mm: tuple[float, float],
    kind: SurfaceKind,
    db: ObjectDatabase,
    tolerance_mm: float = MAX_SIZE_DIFF_MM,
    *,
    include_virtual: bool = True,
) -> dict[int, float]:
    """P(S_m, S_d) = 1 / N of Eq. 3 for an occluded surface, over the N models it is consistent with.

    Args:
        visible_size_mm: the visible part's two extents, mm, any order: for a plane e.g. the
            (long, short) edges of its minimum bounding rectangle (:func:`.shapes.visible_extent_mm`);
            for a cylinder (diameter, visible length) — compared the same way, as max and min.
        kind: ``plane`` (compared with all planar models) or ``cylinder`` (cylindrical models).
        db: the object database.
        tolerance_mm: how much larger than a model the visible part may measure (noise), mm;
            default the paper's size threshold.
        include_virtual: whether the virtual planes (#13, #14) are candidates for a planar surface.

    Returns:
        {surface model id: 1 / N}; {} when the visible part is larger than every model.
    """
    vmax, vmin = max(visible_size_mm), min(visible_size_mm)
    chosen: list[int] = []
    for model in db.surfaces.values():
        if (kind == "cylinder") != (model.shape == "cylinder"):
            continue
        if model.virtual and not include_virtual:
            continue
        if vmax > max(model.size_mm) + tolerance_mm or vmin > min(model.size_mm) + tolerance_mm:
            continue  # inconsistent: the visible part is larger than the model can be
        chosen.append(model.id)
    return {sid: 1.0 / len(chosen) for sid in chosen}


def surface_probabilities(
    fits: Sequence[ShapeFit],
    *,
    occluded: bool,
    visible_size_mm: tuple[float, float],
    kind: SurfaceKind,
    db: ObjectDatabase,
    method: Method = "proposed",
    max_size_diff_mm: float = MAX_SIZE_DIFF_MM,
    unfitted_by_extent: bool = True,
) -> dict[int, float]:
    """P(S_m, S_d) by the method: Eq. 3 for occluded surfaces when ``proposed``, else Eq. 1-2.

    ``no_occlusion_aware`` (the paper's baseline, Sec. III-D) applies Eq. 1-2 to every surface,
    using the fits of its visible part even when it is occluded.

    ``proposed`` with ``unfitted_by_extent``: an un-occluded surface whose Eq. 1-2 distribution is
    empty (no generic fit accepted, or no model within the size threshold) gets Eq. 3 over its
    visible extent instead, since what is seen of it still rules models out. The paper is silent
    on such surfaces; dropping them threw away about one un-occluded block in five, whose faces
    (seen obliquely, or ragged at the sensor's edges) fail the 0.7 area ratio. A surface no fit
    explains is likely a partial view, so this is occlusion-aware reasoning, and the baseline
    keeps the paper's behaviour: such a surface says nothing.
    """
    if occluded and method == "proposed":
        return occluded_surface_probabilities(visible_size_mm, kind, db, max_size_diff_mm)
    probabilities = unoccluded_surface_probabilities(fits, db, max_size_diff_mm)
    if not probabilities and method == "proposed" and unfitted_by_extent and max(visible_size_mm) > 0.0:
        return occluded_surface_probabilities(visible_size_mm, kind, db, max_size_diff_mm)
    return probabilities


def no_occlusion_aware_surface_probabilities(
    fits: Sequence[ShapeFit], db: ObjectDatabase, max_size_diff_mm: float = MAX_SIZE_DIFF_MM
) -> dict[int, float]:
    """The baseline's P(S_m, S_d): Eq. 1-2 whatever the occlusion status (same as un-occluded)."""
    return unoccluded_surface_probabilities(fits, db, max_size_diff_mm)


# --------------------------------------------------------------------------------------------------
# Object identity (Eq. 4-5)


def _finish(scores: Mapping[int, float], db: ObjectDatabase, fold: bool) -> dict[int, float]:
    p = normalise(scores)
    return normalise(fold_virtual(db, p)) if fold else p


def _eq4_raw(surface_probs: Mapping[int, float], db: ObjectDatabase) -> dict[int, float]:
    scores: dict[int, float] = {}
    for (oid, sid), p_os in _cached(db, "single", 1, lambda: surface_object_probability(db)).items():
        p_s = surface_probs.get(sid, 0.0)
        if p_s > 0.0:
            scores[oid] = scores.get(oid, 0.0) + p_s * p_os
    return scores


def object_probabilities_one(surface_probs: Mapping[int, float], db: ObjectDatabase, *, fold: bool = True) -> dict[int, float]:
    """P(O_m, S_d) of Eq. 4 = beta sum_i P(S_m^i, S_d) P(O_m, S_m^i), for a one-surface object.

    Args:
        surface_probs: {surface model id: P(S_m, S_d)} (Eq. 1-3).
        db: the object database (P(O_m, S_m) from :func:`priors.surface_object_probability`).
        fold: fold virtual object models into their real objects.

    Returns:
        {object id: P}, summing to 1; {} when ``surface_probs`` is empty.
    """
    return _finish(_eq4_raw(surface_probs, db), db, fold)


_T = TypeVar("_T")

_TABLE_CACHE: dict[tuple[int, str, int], tuple[ObjectDatabase, object]] = {}
_TABLE_CACHE_SIZE = 16


def _cached(db: ObjectDatabase, name: str, n: int, compute: Callable[[], _T]) -> _T:
    """``compute()``, memoised per database object (by identity; the database is immutable) and table.

    The database's probability tables (Eq. 4-5) depend on the database only, and computing them
    (face adjacency of every model) dominated the objects stage; a few databases are kept.
    """
    key = (id(db), name, n)
    hit = _TABLE_CACHE.get(key)
    if hit is not None and hit[0] is db:
        return cast(_T, hit[1])
    value = compute()
    if len(_TABLE_CACHE) >= _TABLE_CACHE_SIZE:
        _TABLE_CACHE.pop(next(iter(_TABLE_CACHE)))
    _TABLE_CACHE[key] = (db, value)  # holding db keeps its id from being reused
    return value


def _eq5_raw(p1: Mapping[int, float], p2: Mapping[int, float], db: ObjectDatabase) -> dict[int, float]:
    scores: dict[int, float] = {}
    for (oid, i, j), p_oij in _cached(db, "pair", 2, lambda: surface_pair_object_probability(db)).items():
        w = p1.get(i, 0.0) * p2.get(j, 0.0)
        if w > 0.0:
            scores[oid] = scores.get(oid, 0.0) + w * p_oij
    return scores


def _clique_counts(db: ObjectDatabase, n: int) -> tuple[dict[tuple[int, tuple[int, ...]], int], dict[tuple[int, ...], int]]:
    counts: Counter[tuple[int, tuple[int, ...]]] = Counter()
    for o in db.objects.values():
        adjacent = face_adjacency(db, o.id)
        for faces in itertools.permutations(range(len(o.faces)), n):
            if all((min(a, b), max(a, b)) in adjacent for a, b in itertools.combinations(faces, 2)):
                counts[(o.id, tuple(o.faces[a] for a in faces))] += 1
    totals: Counter[tuple[int, ...]] = Counter()
    for (_, surfaces), c in counts.items():
        totals[surfaces] += c
    return dict(counts), dict(totals)


def joint_surface_object_probability(db: ObjectDatabase, n: int) -> dict[tuple[int, tuple[int, ...]], float]:
    """P(O_m, S_m^1..S_m^n), the joint term of the generalised Eq. 5.

    The number of ordered n-tuples of distinct, pairwise adjacent faces of O_m whose surface models
    are (S^1..S^n), divided by the same number over all object models (real and virtual). Equals
    :func:`priors.surface_object_probability` for n = 1 and
    :func:`priors.surface_pair_object_probability` for n = 2.

    Returns:
        {(object id, surface tuple): P}, non-zero entries only.
    """
    counts, totals = _clique_counts(db, n)
    return {key: c / totals[key[1]] for key, c in sorted(counts.items())}


def _many_raw(probs: Sequence[Mapping[int, float]], db: ObjectDatabase) -> dict[int, float]:
    scores: dict[int, float] = {}
    for (oid, surfaces), p_joint in _cached(db, "joint", len(probs), lambda: joint_surface_object_probability(db, len(probs))).items():
        w = math.prod(p.get(s, 0.0) for p, s in zip(probs, surfaces, strict=True))
        if w > 0.0:
            scores[oid] = scores.get(oid, 0.0) + w * p_joint
    return scores


def _back_off(probs: Sequence[Mapping[int, float]], db: ObjectDatabase) -> dict[int, float]:
    singles = [normalise(_eq4_raw(p, db)) for p in probs]
    ids = sorted(set().union(*singles))
    product = {oid: math.prod(s.get(oid, 0.0) for s in singles) for oid in ids}
    if any(v > 0.0 for v in product.values()):
        return product
    return {oid: math.fsum(s.get(oid, 0.0) for s in singles) for oid in ids}


def object_probabilities_two(p1: Mapping[int, float], p2: Mapping[int, float], db: ObjectDatabase, *, fold: bool = True) -> dict[int, float]:
    """P(O_m, S_d^1, S_d^2) of Eq. 5 = gamma sum_i sum_j P(S_m^i, S_d^1) P(S_m^j, S_d^2) P(O_m, S_m^i, S_m^j).

    The pair term is :func:`priors.surface_pair_object_probability` (adjacent ordered face pairs).
    When it is zero for every model, backs off to the product of the two Eq. 4 distributions
    (module docstring). Returns {object id: P} summing to 1, or {}.
    """
    return object_probabilities([p1, p2], db, fold=fold)


def object_probabilities_many(probs: Sequence[Mapping[int, float]], db: ObjectDatabase, *, fold: bool = True) -> dict[int, float]:
    """The generalised Eq. 5 for n >= 1 surfaces (module docstring); same as :func:`object_probabilities`."""
    return object_probabilities(probs, db, fold=fold)


def object_probabilities(probs: Sequence[Mapping[int, float]], db: ObjectDatabase, *, fold: bool = True) -> dict[int, float]:
    """P(O_m | S_d^1..S_d^n): Eq. 4 for one surface, Eq. 5 for two, the generalisation beyond.

    Args:
        probs: per detected surface of the object, {surface model id: P(S_m, S_d)}; empty ones
            (nothing fits) are left out.
        db: the object database.
        fold: fold virtual object models into their real objects (:func:`priors.fold_virtual`).

    Returns:
        {object id: P}, summing to 1; {} when no surface has a distribution. Falls back to the
        product (then the sum) of single-surface distributions when no model can show the
        combination.
    """
    used = [p for p in probs if p]
    if not used:
        return {}
    if len(used) == 1:
        raw = _eq4_raw(used[0], db)
    elif len(used) == 2:
        raw = _eq5_raw(used[0], used[1], db)
    else:
        raw = _many_raw(used, db)
    if not any(v > 0.0 for v in raw.values()):
        raw = _back_off(used, db)
    return _finish(raw, db, fold)
