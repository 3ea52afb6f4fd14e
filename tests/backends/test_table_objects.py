"""Paper B's table objects: the shipped meshes, their sizes, the generator, and pybullet bodies."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from clutterbt.backends import table_objects
from clutterbt.backends.objectdb import mesh_volume_centroid
from clutterbt.backends.table_objects import TableObjectError, TableObjectModel, load_obj, load_table_objects

OBJECTS = Path(table_objects.__file__).parent / "objects"
NAMES = ["apple", "banana", "cup", "bottle"]


@pytest.fixture(scope="module")
def models() -> dict[str, TableObjectModel]:
    return load_table_objects()


def test_the_four_classes_load_with_existing_files(models: dict[str, TableObjectModel]) -> None:
    assert sorted(models) == sorted(NAMES)
    for name, m in models.items():
        assert m.name == name
        assert m.mesh_path.is_file()
        assert m.mesh_path.suffix == ".obj"
        assert m.mass_kg > 0
        assert m.grasp_width_m > 0
        assert all(0.0 <= c <= 1.0 for c in m.colour_rgb)
        assert all(p.is_file() for p in m.collision.pieces)
    assert models["cup"].collision.kind == "compound"
    assert len(models["cup"].collision.pieces) > 4
    assert models["apple"].collision.kind == "convex_hull"
    assert models["apple"].collision.pieces == ()
    assert load_table_objects(OBJECTS / "table.yaml") == models


def _check_closed_outward(v: np.ndarray[Any, Any], t: np.ndarray[Any, Any]) -> None:
    directed = Counter((int(tri[i]), int(tri[(i + 1) % 3])) for tri in t for i in range(3))
    assert all(n == 1 for n in directed.values())
    assert all(directed[(b, a)] == 1 for (a, b) in directed)  # every edge in exactly two triangles
    assert mesh_volume_centroid(v, t)[0] > 0


@pytest.mark.parametrize("name", NAMES)
def test_meshes_are_closed_small_and_the_documented_size(models: dict[str, TableObjectModel], name: str) -> None:
    m = models[name]
    v, t = m.load_mesh()
    assert 200 <= len(t) <= 1000  # a few hundred triangles
    _check_closed_outward(v, t)
    lo, hi = v.min(axis=0), v.max(axis=0)
    assert hi - lo == pytest.approx(m.size_m, abs=1e-3)
    assert lo[2] == pytest.approx(0.0, abs=1e-6)  # stands on z = 0
    assert (lo[:2] + hi[:2]) / 2 == pytest.approx([0.0, 0.0], abs=1e-6)  # centred in x, y
    assert m.grasp_width_m <= max(m.size_m[:2])  # a horizontal width across the object
    if name != "banana":  # round objects: the diameter
        assert m.grasp_width_m == pytest.approx(m.size_m[0], abs=1e-3)
    assert 0.0 < m.grasp_height_m < m.size_m[2]
    com = m.centre_of_mass_m()
    assert np.all(com >= lo)
    assert np.all(com <= hi)


def test_real_world_sizes_are_plausible(models: dict[str, TableObjectModel]) -> None:
    apple, banana, cup, bottle = (models[n] for n in NAMES)
    assert 0.06 <= apple.size_m[0] <= 0.09
    assert apple.size_m[2] < apple.size_m[0]
    assert 0.15 <= banana.size_m[0] <= 0.22
    assert banana.size_m[2] < 0.04
    assert 0.07 <= cup.size_m[0] <= 0.09
    assert 0.08 <= cup.size_m[2] <= 0.12
    assert 0.18 <= bottle.size_m[2] <= 0.26
    assert bottle.size_m[0] < 0.08


@pytest.mark.parametrize("name", NAMES)
def test_collision_pieces_are_closed_convex_and_inside_the_object(models: dict[str, TableObjectModel], name: str) -> None:
    m = models[name]
    visual, _ = m.load_mesh()
    pieces = m.collision_meshes()
    for v, t in pieces:
        _check_closed_outward(v, t)
        if m.collision.kind == "convex_hull":
            continue  # the visual mesh itself (pybullet takes its hull)
        normals = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        offsets = np.einsum("ij,ij->i", normals, v[t[:, 0]])
        assert np.all(v @ normals.T - offsets <= 1e-5)  # convex (up to the files' 1 um rounding)
    lo = np.min([v.min(axis=0) for v, _ in pieces], axis=0)
    hi = np.max([v.max(axis=0) for v, _ in pieces], axis=0)
    assert lo == pytest.approx(visual.min(axis=0), abs=3e-3)
    assert hi == pytest.approx(visual.max(axis=0), abs=3e-3)


def test_the_generator_is_deterministic_and_made_the_committed_files(tmp_path: Path) -> None:
    script = OBJECTS / "make_table_meshes.py"
    done = subprocess.run([sys.executable, str(script), "--out", str(tmp_path)], capture_output=True, text=True, check=False, timeout=120)
    assert done.returncode == 0, done.stderr
    made = {p.name for p in tmp_path.glob("*.obj")}
    assert made == {p.name for p in (OBJECTS / "table").glob("*.obj")}
    for name in sorted(made):
        assert (tmp_path / name).read_bytes() == (OBJECTS / "table" / name).read_bytes(), name


def test_load_obj_reads_polygons_and_rejects_bad_lines(tmp_path: Path) -> None:
    path = tmp_path / "quad.obj"
    path.write_text("# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n", encoding="utf-8")
    v, t = load_obj(path)
    assert v.shape == (4, 3)
    assert t.tolist() == [[0, 1, 2], [0, 2, 3]]
    path.write_text("v 0 0 0\nf 1 2 3\n", encoding="utf-8")
    with pytest.raises(TableObjectError, match="references a vertex that does not exist"):
        load_obj(path)
    path.write_text("v 0 zero 0\n", encoding="utf-8")
    with pytest.raises(TableObjectError, match=r"quad\.obj:1: cannot parse"):
        load_obj(path)


def test_bad_table_files_are_clear_errors(tmp_path: Path) -> None:
    text = (OBJECTS / "table.yaml").read_text(encoding="utf-8")
    mesh_dir = tmp_path / "table"
    mesh_dir.mkdir()
    for p in (OBJECTS / "table").glob("*.obj"):
        (mesh_dir / p.name).write_bytes(p.read_bytes())
    bad = tmp_path / "table.yaml"
    bad.write_text(text.replace("mass_kg: 0.18", "mass_kg: -1"), encoding="utf-8")
    with pytest.raises(TableObjectError, match="apple: mass_kg must be a positive number"):
        load_table_objects(bad)
    bad.write_text(text.replace("table/bottle.obj", "table/flask.obj"), encoding="utf-8")
    with pytest.raises(TableObjectError, match=r"bottle: file table/flask\.obj not found"):
        load_table_objects(bad)
    bad.write_text(text.replace("{kind: convex_hull}", "{kind: vhacd}", 1), encoding="utf-8")
    with pytest.raises(TableObjectError, match="apple: collision must be"):
        load_table_objects(bad)
    bad.write_text(text, encoding="utf-8")  # the unmodified copy loads, with paths next to it
    copied = load_table_objects(bad)
    assert sorted(copied) == sorted(NAMES)
    assert copied["cup"].mesh_path == (mesh_dir / "cup.obj").resolve()


# --- pybullet -------------------------------------------------------------------------------------------


@pytest.fixture
def client() -> Iterator[int]:
    pybullet = pytest.importorskip("pybullet")
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        pybullet.createMultiBody(0.0, pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid)
        yield cid
    finally:
        pybullet.disconnect(physicsClientId=cid)


def _collision_shape(m: TableObjectModel, client: int) -> int:
    import pybullet as p

    if m.collision.kind == "convex_hull":
        shape = p.createCollisionShape(p.GEOM_MESH, fileName=str(m.mesh_path), physicsClientId=client)
    else:
        pieces = [str(path) for path in m.collision.pieces]
        shape = p.createCollisionShapeArray([p.GEOM_MESH] * len(pieces), fileNames=pieces, physicsClientId=client)
    assert shape >= 0
    return int(shape)


def _body(m: TableObjectModel, client: int, position: tuple[float, float, float]) -> int:
    import pybullet as p

    visual = p.createVisualShape(p.GEOM_MESH, fileName=str(m.mesh_path), rgbaColor=[*m.colour_rgb, 1.0], physicsClientId=client)
    assert visual >= 0
    com = m.centre_of_mass_m().tolist()
    return int(
        p.createMultiBody(
            m.mass_kg, _collision_shape(m, client), visual, basePosition=list(position), baseInertialFramePosition=com, physicsClientId=client
        )
    )


def _step(client: int, n: int) -> None:
    import pybullet as p

    for _ in range(n):
        p.stepSimulation(physicsClientId=client)


@pytest.mark.parametrize("name", NAMES)
def test_each_object_stands_on_the_table_in_its_resting_pose(models: dict[str, TableObjectModel], name: str, client: int) -> None:
    import pybullet as p

    body = _body(models[name], client, (0.0, 0.0, 0.003))
    _step(client, 720)
    com_world, orn = p.getBasePositionAndOrientation(body, physicsClientId=client)  # of the inertial frame
    lin, _ = p.getBaseVelocity(body, physicsClientId=client)
    assert np.linalg.norm(lin) < 1e-2
    rot = np.asarray(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
    origin = np.asarray(com_world) - rot @ models[name].centre_of_mass_m()
    assert origin[2] == pytest.approx(0.0, abs=3e-3)  # the mesh frame's origin is the bottom
    assert rot[2, 2] > 0.999  # still upright: the documented pose is a resting pose


def test_the_cup_is_open_at_the_top_a_ball_dropped_in_stays_inside(models: dict[str, TableObjectModel], client: int) -> None:
    import pybullet as p

    cup = models["cup"]
    _body(cup, client, (0.0, 0.0, 0.0))
    radius = 0.01
    ball_shape = p.createCollisionShape(p.GEOM_SPHERE, radius=radius, physicsClientId=client)
    ball = p.createMultiBody(0.01, ball_shape, basePosition=[0.005, 0.0, cup.size_m[2] + 0.05], physicsClientId=client)
    _step(client, 960)
    x, y, z = p.getBasePositionAndOrientation(ball, physicsClientId=client)[0]
    inner_radius = cup.size_m[0] / 2 - 0.004
    assert np.hypot(x, y) < inner_radius - radius + 1e-3
    assert z < 0.5 * cup.size_m[2]  # at the bottom, not on a lid
    assert z > 0.006  # above the bottom slab, not through it


def test_a_convex_hull_cup_would_not_hold_the_ball(models: dict[str, TableObjectModel], client: int) -> None:
    """The contrast that makes the compound necessary: pybullet's hull of the visual mesh is closed."""
    import pybullet as p

    cup = models["cup"]
    hull = p.createCollisionShape(p.GEOM_MESH, fileName=str(cup.mesh_path), physicsClientId=client)
    p.createMultiBody(0.0, hull, physicsClientId=client)
    ball = p.createMultiBody(
        0.01,
        p.createCollisionShape(p.GEOM_SPHERE, radius=0.01, physicsClientId=client),
        basePosition=[0.005, 0.0, cup.size_m[2] + 0.05],
        physicsClientId=client,
    )
    _step(client, 480)
    assert p.getBasePositionAndOrientation(ball, physicsClientId=client)[0][2] > cup.size_m[2]
