"""The database terms of paper A's object identification (Eq. 4-5), counted over the object models.

- :func:`surface_object_probability`: P(O_m, S_m) of Eq. 4;
- :func:`surface_pair_object_probability`: P(O_m, S_m^i, S_m^j) of Eq. 5, over adjacent face pairs;
- :func:`fold_virtual`: probabilities over object models (real and virtual) onto the real objects.

They are identification's (the paper's Sec. III-C), computed from the database's geometry
(:func:`~clutterbt.backends.objectdb.face_adjacency`); the database itself only describes the models.
Pure functions of an :class:`~clutterbt.backends.objectdb.ObjectDatabase`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping

from clutterbt.backends.objectdb import ObjectDatabase, face_adjacency

__all__ = ["fold_virtual", "surface_object_probability", "surface_pair_object_probability"]


def surface_object_probability(db: ObjectDatabase) -> dict[tuple[int, int], float]:
    """P(O_m, S_m) of Eq. 4: the probability that model surface S_m belongs to model object O_m.

    "The number of that surface in the model object divided by the number of that surface over all
    model objects", counted over every object model, real and virtual (a virtual model is a way the
    scene can look, so it competes for the surfaces it has, e.g. the circles of a cylinder).

    Returns:
        {(object_id, surface_id): probability}, only non-zero entries; for every surface id that
        occurs on some model the probabilities sum to 1 over objects.
    """
    counts = Counter((o.id, f) for o in db.objects.values() for f in o.faces)
    totals = Counter(f for o in db.objects.values() for f in o.faces)
    return {(oid, sid): n / totals[sid] for (oid, sid), n in sorted(counts.items())}


def surface_pair_object_probability(db: ObjectDatabase) -> dict[tuple[int, int, int], float]:
    """P(O_m, S_m^i, S_m^j) of Eq. 5, for ordered pairs of adjacent faces.

    For object O_m, count the ordered pairs (a, b) of distinct adjacent faces (:func:`face_adjacency`)
    with surface(a) = S^i and surface(b) = S^j; divide by the same count over all object models (real
    and virtual). Ordered: (i, j) and (j, i) are both present with the same value; i = j occurs when
    two adjacent faces share a surface model (two sides of a cube).

    Returns:
        {(object_id, surface_i, surface_j): probability}, only non-zero entries; for every (i, j)
        that occurs the probabilities sum to 1 over objects.
    """
    counts: Counter[tuple[int, int, int]] = Counter()
    for o in db.objects.values():
        for a, b in face_adjacency(db, o.id):
            counts[(o.id, o.faces[a], o.faces[b])] += 1
            counts[(o.id, o.faces[b], o.faces[a])] += 1
    totals: Counter[tuple[int, int]] = Counter()
    for (_, i, j), n in counts.items():
        totals[(i, j)] += n
    return {key: n / totals[key[1:]] for key, n in sorted(counts.items())}


def fold_virtual(db: ObjectDatabase, probabilities: Mapping[int, float] | Iterable[tuple[int, float]]) -> dict[int, float]:
    """Turn probabilities over object models into probabilities over real objects.

    A virtual model's probability is added to the real object it stands for (both describe the same
    physical block). Input: {object_id: p} (or (object_id, p) pairs); output {real object_id: p}.
    """
    items = probabilities.items() if isinstance(probabilities, Mapping) else probabilities
    folded: dict[int, float] = {}
    for oid, p in items:
        real = db.real_object_id(oid)
        folded[real] = folded.get(real, 0.0) + p
    return folded
