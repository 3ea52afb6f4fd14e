"""The block database of paper A: the shipped file, the derived probabilities, the meshes, pybullet."""

from __future__ import annotations

import colorsys
import itertools
import math
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from clutterbt.backends import objectdb
from clutterbt.backends.objectdb import (
    CylinderSolid,
    ObjectDatabase,
    ObjectDatabaseError,
    ObjectModel,
    face_adjacency,
    face_frames,
    load_blocks,
    mesh,
    mesh_volume_centroid,
)
from clutterbt.skills.find_in_bin.perception.priors import surface_object_probability

BLOCKS = Path(objectdb.__file__).parent / "objects" / "blocks.yaml"


@pytest.fixture(scope="module")
def db() -> ObjectDatabase:
    return load_blocks()


def real_objects() -> list[ObjectModel]:
    return list(load_blocks().real_objects)


def ids(model: ObjectModel) -> str:
    return model.name


# --- the database -----------------------------------------------------------------------------------


def test_default_and_explicit_path_load_the_same_database(db: ObjectDatabase) -> None:
    other = load_blocks(BLOCKS)
    assert other.surfaces == db.surfaces
    assert other.objects == db.objects


def test_seven_real_objects_twelve_real_surfaces_and_the_virtual_ones(db: ObjectDatabase) -> None:
    assert [o.id for o in db.real_objects] == list(range(1, 8))
    assert [s.id for s in db.real_surfaces] == list(range(1, 13))
    virtual_surfaces = {s.id: s.stands_for for s in db.surfaces.values() if s.virtual}
    assert virtual_surfaces == {13: 10, 14: 11}
    virtual_objects = [o for o in db.objects.values() if o.virtual]
    assert len(virtual_objects) == 2
    for o in virtual_objects:
        assert o.stands_for is not None
        real = db.objects[o.stands_for]
        assert not real.virtual
        assert o.solid == real.solid
        assert o.colours == real.colours
        assert any(db.surfaces[f].virtual for f in o.faces)


def test_surfaces_10_and_11_are_the_cylindrical_ones(db: ObjectDatabase) -> None:
    assert {s.id for s in db.surfaces.values() if s.shape == "cylinder"} == {10, 11}
    assert not db.surfaces[10].planar
    assert {s.shape for s in db.real_surfaces} == {"rectangle", "triangle", "circle", "cylinder"}


def test_every_face_references_a_known_surface_and_every_real_surface_is_used(db: ObjectDatabase) -> None:
    used = set()
    for o in db.objects.values():
        assert o.faces
        for f in o.faces:
            assert f in db.surfaces
            used.add(f)
        # a real object has only real faces, a virtual one at least one virtual face
        assert any(db.surfaces[f].virtual for f in o.faces) == o.virtual
    assert used == set(db.surfaces)


def test_size_parameters_follow_the_documented_conventions(db: ObjectDatabase) -> None:
    for s in db.surfaces.values():
        a, b = s.size_mm
        assert a > 0
        assert b > 0
        if s.shape == "rectangle":
            assert a >= b
        if s.shape == "circle":
            assert a == b
    wedge_end = db.surfaces[8]  # right triangle with legs 60, 30: (hypotenuse, altitude onto it)
    assert wedge_end.size_mm == pytest.approx((math.hypot(60, 30), 60 * 30 / math.hypot(60, 30)), abs=0.01)
    assert wedge_end.area_mm2() == pytest.approx(0.5 * 60 * 30, rel=1e-3)
    # a virtual plane spans 90 degrees of its cylinder: (length, diameter / sqrt 2)
    for vid, cid in ((13, 10), (14, 11)):
        d, length = db.surfaces[cid].size_mm
        assert sorted(db.surfaces[vid].size_mm, reverse=True) == pytest.approx(sorted((length, d / math.sqrt(2)), reverse=True), abs=0.01)


def test_block_sizes_are_toy_block_sizes(db: ObjectDatabase) -> None:
    for o in db.real_objects:
        v, _, _ = mesh(o)
        extent_mm = (v.max(axis=0) - v.min(axis=0)) * 1e3
        assert np.all(extent_mm >= 20.0 - 1e-6), (o.name, extent_mm)
        assert np.all(extent_mm <= 80.0 + 1e-6), (o.name, extent_mm)


def _match(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Eq. 2's test: both size parameters within 10 mm."""
    return all(abs(x - y) < 10.0 for x, y in zip(a, b, strict=True))


def test_some_surfaces_are_unique_by_size_and_some_are_ambiguous(db: ObjectDatabase) -> None:
    real = db.real_surfaces
    matches = {s.id: {t.id for t in real if t.id != s.id and t.shape == s.shape and _match(s.size_mm, t.size_mm)} for s in real}
    assert matches[1] == set()  # the cube face is unique
    assert matches[3] == {9}  # a wedge slope looks like a bar side
    assert matches[6] == {8}  # the two triangles are confusable
    assert sum(1 for m in matches.values() if not m) >= 6


def test_face_adjacency_follows_the_solids(db: ObjectDatabase) -> None:
    cube = face_adjacency(db, 1)
    assert len(cube) == 12  # a box's 12 edges
    for a, b in itertools.combinations(range(6), 2):
        assert ((a, b) in cube) == (a // 2 != b // 2)  # all but opposite faces
    assert len(face_adjacency(db, 3)) == 9  # a triangular prism's 9 edges
    assert face_adjacency(db, 6) == {(0, 2), (1, 2)}  # circles touch the side, not each other
    # column seen as planes: faces (12, 12, 13, 13); planes touch each other and both circles
    assert db.objects[8].faces == (12, 12, 13, 13)
    assert face_adjacency(db, 8) == {(0, 2), (0, 3), (1, 2), (1, 3), (2, 3)}


def test_colours_are_well_separated_hues_and_every_model_has_some(db: ObjectDatabase) -> None:
    assert len(db.colours) >= 5
    hsv = {name: colorsys.rgb_to_hsv(*rgb) for name, rgb in db.colours.items()}
    for _h, s, v in hsv.values():
        assert s >= 0.7
        assert v >= 0.6
    for (_, (h1, _, _)), (_, (h2, _, _)) in itertools.combinations(hsv.items(), 2):
        d = abs(h1 - h2) * 360.0
        assert min(d, 360.0 - d) >= 45.0
    for o in db.objects.values():
        assert o.colours
        assert set(o.colours) <= set(db.colours)
    assert len({c for o in db.real_objects for c in o.colours}) == len(db.colours)


def test_masses_from_the_density(db: ObjectDatabase) -> None:
    cube = db.objects[1]
    assert cube.mass_kg(db.density_kg_m3) == pytest.approx(0.05**3 * db.density_kg_m3)
    assert all(0.005 < o.mass_kg(db.density_kg_m3) < 0.2 for o in db.real_objects)


# --- validation ---------------------------------------------------------------------------------------


def _raw() -> dict[str, Any]:
    data = yaml.safe_load(BLOCKS.read_text(encoding="utf-8"))
    assert isinstance(data, dict)
    return data


def _load_modified(tmp_path: Path, data: dict[str, Any]) -> ObjectDatabase:
    path = tmp_path / "blocks.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return load_blocks(path)


def _object(data: dict[str, Any], oid: int) -> dict[str, Any]:
    found: dict[str, Any] = next(o for o in data["objects"] if o["id"] == oid)
    return found


def _surface(data: dict[str, Any], sid: int) -> dict[str, Any]:
    found: dict[str, Any] = next(s for s in data["surfaces"] if s["id"] == sid)
    return found


def test_unknown_surface_id_is_a_clear_error(tmp_path: Path) -> None:
    data = _raw()
    _object(data, 2)["faces"][0] = 99
    with pytest.raises(ObjectDatabaseError, match=r"blocks\.yaml: object 2 \(square_bar\): face 0 references unknown surface 99"):
        _load_modified(tmp_path, data)


@pytest.mark.parametrize(
    ("sid", "size", "message"),
    [
        (1, [50.0, -1.0], "size_mm must be two positive numbers"),
        (3, [30.0, 60.0], r"a rectangle's size_mm is \[long edge, short edge\]"),
        (12, [30.0, 31.0], r"a circle's size_mm is \[diameter, diameter\]"),
        (6, [30.0, 60.0], "the altitude cannot exceed"),
        (2, [30.0], "expected 2 numbers"),
    ],
)
def test_bad_sizes_are_clear_errors(tmp_path: Path, sid: int, size: list[float], message: str) -> None:
    data = _raw()
    _surface(data, sid)["size_mm"] = size
    with pytest.raises(ObjectDatabaseError, match=f"surface {sid}: .*{message}"):
        _load_modified(tmp_path, data)


def test_a_face_must_match_its_surface_model(tmp_path: Path) -> None:
    data = _raw()
    _object(data, 1)["solid"]["size_mm"] = [50.0, 50.0, 45.0]  # the cube no longer fits surface 1
    with pytest.raises(
        ObjectDatabaseError, match=r"object 1 \(cube\): face 0 \(\+x\) is a rectangle 50\.00x45\.00 mm but surface 1 is a rectangle 50\.00x50\.00 mm"
    ):
        _load_modified(tmp_path, data)
    data = _raw()
    _object(data, 3)["faces"] = [8, 8, 3, 9]
    with pytest.raises(ObjectDatabaseError, match="a prism has 5 faces but 4 are listed"):
        _load_modified(tmp_path, data)
    data = _raw()
    _object(data, 5)["solid"]["profile_mm"] = [[-30.0, 0.0], [0.0, 30.0], [30.0, 0.0]]
    with pytest.raises(ObjectDatabaseError, match="counter-clockwise"):
        _load_modified(tmp_path, data)


def test_virtual_models_must_fit_their_real_ones(tmp_path: Path) -> None:
    data = _raw()
    _object(data, 8)["faces"] = [12, 12, 13]
    with pytest.raises(ObjectDatabaseError, match=r"object 8 .*faces must be those of object 6 .*\[12, 12, 13, 13\]"):
        _load_modified(tmp_path, data)
    data = _raw()
    _surface(data, 13)["size_mm"] = [60.0, 30.0]
    with pytest.raises(ObjectDatabaseError, match=r"surface 13: a plane spanning 90 degrees of cylinder 10 is 60\.00x21\.21 mm"):
        _load_modified(tmp_path, data)
    data = _raw()
    _surface(data, 13)["stands_for"] = 3
    with pytest.raises(ObjectDatabaseError, match="must be a real cylindrical surface"):
        _load_modified(tmp_path, data)


def test_other_malformed_entries(tmp_path: Path) -> None:
    data = _raw()
    _object(data, 4)["colours"] = ["red", "teal"]
    with pytest.raises(ObjectDatabaseError, match="unknown colour 'teal'"):
        _load_modified(tmp_path, data)
    data = _raw()
    _surface(data, 2)["shape"] = "hexagon"
    with pytest.raises(ObjectDatabaseError, match="unknown shape 'hexagon'"):
        _load_modified(tmp_path, data)
    data = _raw()
    data["surfaces"].append(dict(_surface(data, 2)))
    with pytest.raises(ObjectDatabaseError, match="surface 2: duplicate id"):
        _load_modified(tmp_path, data)
    data = _raw()
    del _object(data, 1)["faces"]
    with pytest.raises(ObjectDatabaseError, match="missing key 'faces'"):
        _load_modified(tmp_path, data)
    path = tmp_path / "broken.yaml"
    path.write_text("surfaces: [", encoding="utf-8")
    with pytest.raises(ObjectDatabaseError, match="not valid YAML"):
        load_blocks(path)


# --- meshes and face frames ----------------------------------------------------------------------------


def _edges(triangles: np.ndarray[Any, Any]) -> Counter[tuple[int, int]]:
    return Counter((int(t[i]), int(t[(i + 1) % 3])) for t in triangles for i in range(3))


def _triangle_normals_areas(v: np.ndarray[Any, Any], t: np.ndarray[Any, Any]) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    cross = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    norm = np.linalg.norm(cross, axis=1)
    return cross / norm[:, None], 0.5 * norm


@pytest.mark.parametrize("model", real_objects(), ids=ids)
def test_mesh_is_closed_outward_and_has_the_analytic_volume(model: ObjectModel) -> None:
    v, t, labels = mesh(model)
    assert v.shape[1] == 3
    assert t.shape[1] == 3
    assert labels.shape == (len(t),)
    assert v.dtype == np.float64
    assert t.dtype == np.int64
    directed = _edges(t)
    assert all(n == 1 for n in directed.values())  # consistently oriented ...
    assert all(directed[(b, a)] == 1 for (a, b) in directed)  # ... and each edge in exactly two triangles
    volume, centroid = mesh_volume_centroid(v, t)
    assert volume > 0
    assert volume == pytest.approx(model.volume_m3(), rel=0.02)
    assert np.allclose(centroid, 0.0, atol=1e-9)  # the object frame's origin is the centre of mass
    assert set(labels.tolist()) == set(model.faces)


@pytest.mark.parametrize("model", real_objects(), ids=ids)
def test_each_face_has_its_normal_and_area(model: ObjectModel, db: ObjectDatabase) -> None:
    v, t, face_of = mesh(model, label="face")
    _, _, surface_of = mesh(model)
    normals, areas = _triangle_normals_areas(v, t)
    frames = face_frames(model)
    assert [f.index for f in frames] == list(range(len(model.faces)))
    for frame in frames:
        mine = face_of == frame.index
        assert frame.surface_id == model.faces[frame.index]
        assert np.all(surface_of[mine] == frame.surface_id)
        surface = db.surfaces[frame.surface_id]
        assert frame.shape == surface.shape
        area_mm2 = areas[mine].sum() * 1e6
        assert area_mm2 == pytest.approx(surface.area_mm2(), rel=0.02)
        if surface.planar:
            assert np.allclose(normals[mine], frame.normal, atol=1e-9)
        else:  # the curved face: normals perpendicular to the axis, pointing away from it
            centres = v[t[mine]].mean(axis=1)
            radial = centres - np.outer(centres @ frame.u, frame.u)
            assert np.allclose(normals[mine] @ frame.u, 0.0, atol=1e-9)
            assert np.all(np.einsum("ij,ij->i", normals[mine], radial) > 0)


@pytest.mark.parametrize("model", real_objects(), ids=ids)
def test_face_frames_are_right_handed_and_span_the_size_parameters(model: ObjectModel, db: ObjectDatabase) -> None:
    v, t, face_of = mesh(model, label="face")
    for frame in face_frames(model):
        basis = np.column_stack([frame.u, frame.v, frame.normal])
        assert np.allclose(basis.T @ basis, np.eye(3), atol=1e-12)
        assert np.linalg.det(basis) == pytest.approx(1.0)
        points = v[np.unique(t[face_of == frame.index])] - frame.centre
        size_m = np.asarray(db.surfaces[frame.surface_id].size_mm) * 1e-3
        if frame.shape == "cylinder":
            assert frame.radius_m is not None
            axis_offset = frame.centre - frame.radius_m * frame.normal  # the axis point
            rel = v[np.unique(t[face_of == frame.index])] - axis_offset
            radial = rel - np.outer(rel @ frame.u, frame.u)
            assert np.allclose(np.linalg.norm(radial, axis=1), size_m[0] / 2)
            assert np.ptp(rel @ frame.u) == pytest.approx(size_m[1])
            continue
        assert frame.radius_m is None
        assert np.allclose(points @ frame.normal, 0.0, atol=1e-12)  # the centre is on the face
        if frame.shape == "circle":
            assert np.linalg.norm(points, axis=1).max() == pytest.approx(size_m[0] / 2)
        else:
            assert np.ptp(points @ frame.u) == pytest.approx(size_m[0], abs=5e-4)
            assert np.ptp(points @ frame.v) == pytest.approx(size_m[1], abs=5e-4)
        # the face is on the solid's boundary, facing out: every vertex is behind its plane
        assert np.all((v - frame.centre) @ frame.normal <= 1e-12)


def test_virtual_models_have_no_mesh_of_their_own(db: ObjectDatabase) -> None:
    with pytest.raises(ValueError, match=r"object model 8 .* is virtual .*mesh its real object 6"):
        mesh(db.objects[8])
    with pytest.raises(ValueError, match="is virtual"):
        face_frames(db.objects[9])


def test_cylinder_segments_control_the_faceting(db: ObjectDatabase) -> None:
    column = db.objects[6]
    assert isinstance(column.solid, CylinderSolid)
    assert column.solid.segments == 32
    v, t, _labels = mesh(column)
    assert len(v) == 2 * 32 + 2
    assert len(t) == 4 * 32
    assert np.allclose(np.linalg.norm(v[:64, :2], axis=1), 0.015)


# --- pybullet -------------------------------------------------------------------------------------------


@pytest.fixture
def client() -> Iterator[int]:
    pybullet = pytest.importorskip("pybullet")
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        yield cid
    finally:
        pybullet.disconnect(physicsClientId=cid)


@pytest.mark.parametrize("model", real_objects(), ids=ids)
def test_pybullet_builds_the_block_and_it_rests_stably_on_a_plane(model: ObjectModel, db: ObjectDatabase, client: int) -> None:
    import pybullet as p

    v, t, _ = mesh(model)
    # A dynamic body's mesh collision shape is the convex hull of the vertices (every block is
    # convex). With indices, pybullet builds a concave triangle mesh, which is for static bodies only.
    collision = p.createCollisionShape(p.GEOM_MESH, vertices=v.tolist(), physicsClientId=client)
    visual = p.createVisualShape(
        p.GEOM_MESH, vertices=v.tolist(), indices=t.ravel().tolist(), rgbaColor=[*db.colour_rgb(model.colours[0]), 1.0], physicsClientId=client
    )
    assert collision >= 0
    assert visual >= 0
    p.createMultiBody(0.0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client), physicsClientId=client)
    start_z = -float(v[:, 2].min()) + 0.005
    body = p.createMultiBody(model.mass_kg(db.density_kg_m3), collision, visual, basePosition=[0.0, 0.0, start_z], physicsClientId=client)
    for _ in range(480):
        p.stepSimulation(physicsClientId=client)
    pos, _orn = p.getBasePositionAndOrientation(body, physicsClientId=client)
    for _ in range(240):
        p.stepSimulation(physicsClientId=client)
    pos2, orn2 = p.getBasePositionAndOrientation(body, physicsClientId=client)
    lin, ang = p.getBaseVelocity(body, physicsClientId=client)
    assert np.linalg.norm(lin) < 1e-2
    assert np.linalg.norm(ang) < 1e-1
    assert np.linalg.norm(np.subtract(pos2, pos)) < 1e-3
    rot = np.asarray(p.getMatrixFromQuaternion(orn2)).reshape(3, 3)
    world = np.asarray(pos2) + v @ rot.T
    assert world[:, 2].min() == pytest.approx(0.0, abs=3e-3)  # on the plane (pybullet's margin ~1 mm)
    # resting on one of its planar faces
    down = [float((rot @ f.normal)[2]) for f in face_frames(model) if f.shape != "cylinder"]
    assert min(down) < -0.999


def test_pybullet_concave_mesh_with_indices_works_as_a_static_body(db: ObjectDatabase, client: int) -> None:
    import pybullet as p

    v, t, _ = mesh(db.objects[1])
    collision = p.createCollisionShape(p.GEOM_MESH, vertices=v.tolist(), indices=t.ravel().tolist(), physicsClientId=client)
    assert collision >= 0
    p.createMultiBody(0.0, collision, basePosition=[0.0, 0.0, 0.025], physicsClientId=client)
    ball = p.createMultiBody(
        0.01, p.createCollisionShape(p.GEOM_SPHERE, radius=0.005, physicsClientId=client), basePosition=[0.0, 0.0, 0.1], physicsClientId=client
    )
    for _ in range(480):
        p.stepSimulation(physicsClientId=client)
    z = p.getBasePositionAndOrientation(ball, physicsClientId=client)[0][2]
    assert z == pytest.approx(0.05 + 0.005, abs=2e-3)  # on top of the cube


def test_in_colour_keeps_the_models_made_in_that_colour_and_every_surface(db: ObjectDatabase) -> None:
    red = db.in_colour("red")
    assert sorted(red.objects) == [1, 2, 4, 5, 7, 9]  # cube, bar, plank, roof, drum and the drum seen as planes
    assert dict(red.surfaces) == dict(db.surfaces)
    assert red is db.in_colour("red")  # one object per colour: perception's tables are memoised per database
    # Eq. 4's P(O_m, S_m) counted over the red models: no red wedge, so the 60x30 triangle is the roof's
    p_os = surface_object_probability(red)
    assert p_os[(5, 6)] == 1.0
    with pytest.raises(KeyError, match="unknown colour 'pink'"):
        db.in_colour("pink")
