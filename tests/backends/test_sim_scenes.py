"""The sim's worlds and scene generators: the bin's tiling, settled block piles, table layouts."""

from __future__ import annotations

import dataclasses
import math
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pybullet = pytest.importorskip("pybullet")

from clutterbt.backends.frames import quaternion_to_matrix  # noqa: E402
from clutterbt.backends.objectdb import load_blocks  # noqa: E402
from clutterbt.backends.polygons import footprint, polygon_gap  # noqa: E402
from clutterbt.backends.sim import bin_world, scenes, table_world  # noqa: E402
from clutterbt.backends.sim.scenes import BinScene, TableScene  # noqa: E402
from clutterbt.backends.table_objects import load_table_objects  # noqa: E402
from clutterbt.backends.workspace import FixedBox, shipped_workspace  # noqa: E402

BIN_WORLD = shipped_workspace("bin")
TABLE_WORLD = shipped_workspace("table")
BIN = BIN_WORLD.container
TABLE = TABLE_WORLD.table
assert BIN is not None

GEN_TIMES: list[float] = []


@pytest.fixture
def new_client() -> Iterator[Callable[[], int]]:
    """Makes fresh DIRECT clients, disconnected at the end of the test."""
    clients: list[int] = []

    def make() -> int:
        cid = int(pybullet.connect(pybullet.DIRECT))
        clients.append(cid)
        return cid

    yield make
    for cid in clients:
        pybullet.disconnect(physicsClientId=cid)


def _timed_bin(client: int, **kwargs: Any) -> BinScene:
    start = time.perf_counter()
    scene = scenes.build_bin_world(client, workspace=kwargs.pop("workspace", BIN_WORLD), **kwargs)
    if kwargs.get("n_blocks") is None:
        GEN_TIMES.append(time.perf_counter() - start)
    return scene


def _state(client: int, scene: BinScene | TableScene) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
    return [tuple(map(tuple, pybullet.getBasePositionAndOrientation(o.body_id, physicsClientId=client))) for o in scene.objects]  # type: ignore[misc]


@pytest.fixture(scope="module")
def default_bin() -> Iterator[tuple[int, BinScene]]:
    cid = int(pybullet.connect(pybullet.DIRECT))
    try:
        yield cid, _timed_bin(cid, seed=0)
    finally:
        pybullet.disconnect(physicsClientId=cid)


# --- the bin's geometry -------------------------------------------------------------------------


def test_tiles_are_tangent_to_the_inner_sphere_and_bounded_in_number() -> None:
    tiling = bin_world.DEFAULT_TILING
    tiles = bin_world.bin_tiles(BIN, tiling)
    rim = tiles[-tiling.rim_tiles :]
    wall = tiles[: -tiling.rim_tiles]
    assert len(tiles) <= 200
    centre = BIN.sphere_center
    for tile in wall:
        rotation = quaternion_to_matrix(tile.quaternion)
        inward = rotation[:, 2]
        inner_face = np.asarray(tile.position) + inward * tile.half_extents[2]
        # The inner face touches the sphere at its centre, its normal pointing at the sphere's centre.
        assert np.linalg.norm(inner_face - centre) == pytest.approx(BIN.radius, abs=1e-9)
        assert np.dot(inward, (centre - inner_face) / BIN.radius) == pytest.approx(1.0, abs=1e-9)
    for tile in rim:
        assert tile.position[2] + tile.half_extents[2] == pytest.approx(BIN.rim_z, abs=1e-9)


def test_the_visual_mesh_is_a_bowl_of_the_right_size() -> None:
    vertices, triangles, normals = bin_world.bin_visual_mesh(BIN)
    assert triangles.min() >= 0
    assert triangles.max() < len(vertices)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    radial = np.linalg.norm(vertices[:, :2], axis=1)
    assert radial.max() == pytest.approx(math.sqrt((BIN.radius + BIN.wall) ** 2 - (BIN.radius - BIN.depth) ** 2), abs=1e-9)
    assert vertices[:, 2].max() == pytest.approx(BIN.rim_z)
    assert vertices[:, 2].min() == pytest.approx(BIN.bottom_z - BIN.wall, abs=1e-9)  # stands on the table


def test_rays_hit_the_collision_bowl_on_its_inner_surface(new_client: Callable[[], int]) -> None:
    cid = new_client()
    bodies = bin_world.build_bin_statics(cid, BIN, BIN_WORLD.table)
    rng = np.random.default_rng(0)
    for _ in range(40):
        rho, phi = BIN.rim_radius * 0.97 * math.sqrt(rng.random()), 2 * math.pi * rng.random()
        x, y = BIN.center_xy[0] + rho * math.cos(phi), BIN.center_xy[1] + rho * math.sin(phi)
        hit = pybullet.rayTest([x, y, 0.5], [x, y, -0.1], physicsClientId=cid)[0]
        assert hit[0] in bodies.bin_parts
        expected = float(BIN.inner_surface_z(np.array([[x, y]]))[0])
        assert hit[3][2] == pytest.approx(expected, abs=2e-3)  # flat tiles: within a tile's sagitta


# --- the bin scene -----------------------------------------------------------------------------


def test_the_default_scene_has_every_model_in_several_colours_all_inside_the_bin(default_bin: tuple[int, BinScene]) -> None:
    cid, scene = default_bin
    db = load_blocks()
    assert len(scene.objects) == scenes.DEFAULT_COPIES * len(db.real_objects) == 28
    assert scene.removed == ()
    assert scene.settled
    assert len(scene.static_bodies) == 1 + math.ceil(len(bin_world.bin_tiles(BIN)) / 16)
    models = Counter(o.model for o in scene.objects)
    assert set(models) == {m.id for m in db.real_objects}
    assert set(models.values()) == {scenes.DEFAULT_COPIES}
    for m in db.real_objects:
        colours = {o.colour for o in scene.objects if o.model == m.id}
        assert colours <= set(m.colours)
        assert len(colours) == min(len(m.colours), scenes.DEFAULT_COPIES)
        assert all(o.colour_rgb == db.colour_rgb(o.colour) for o in scene.objects if o.model == m.id)
    assert len({o.name for o in scene.objects}) == len(scene.objects)
    positions = np.array([pybullet.getBasePositionAndOrientation(o.body_id, physicsClientId=cid)[0] for o in scene.objects])
    assert BIN.contains(positions).all()


def test_the_settled_pile_is_at_rest_and_asleep(default_bin: tuple[int, BinScene]) -> None:
    cid, scene = default_bin
    before = _state(cid, scene)
    for _ in range(120):
        pybullet.stepSimulation(physicsClientId=cid)
    assert _state(cid, scene) == before  # asleep: not even a rounding error moves


def test_same_seed_same_scene_bit_for_bit_and_other_seeds_differ(new_client: Callable[[], int], default_bin: tuple[int, BinScene]) -> None:
    cid0, scene0 = default_bin
    a, b = new_client(), new_client()
    again = _timed_bin(a, seed=0)
    other = _timed_bin(b, seed=1)
    assert [(o.name, o.model, o.colour) for o in again.objects] == [(o.name, o.model, o.colour) for o in scene0.objects]
    assert _state(a, again) == _state(cid0, scene0)
    assert _state(b, other) != _state(cid0, scene0)


def test_scene_generation_and_settling_takes_at_most_two_seconds(default_bin: tuple[int, BinScene], new_client: Callable[[], int]) -> None:
    if len(GEN_TIMES) < 3:  # run alone: measure a few more
        for seed in (5, 6):
            _timed_bin(new_client(), seed=seed)
    assert min(GEN_TIMES) <= 2.0, GEN_TIMES  # the best of several builds: robust to a busy machine


def test_n_blocks_picks_the_count_and_keeps_every_model(new_client: Callable[[], int]) -> None:
    cid = new_client()
    scene = scenes.build_bin_world(cid, workspace=BIN_WORLD, seed=3, n_blocks=9)
    assert len(scene.objects) == 9
    assert len({o.model for o in scene.objects}) == 7
    positions = np.array([pybullet.getBasePositionAndOrientation(o.body_id, physicsClientId=cid)[0] for o in scene.objects])
    assert BIN.contains(positions).all()
    with pytest.raises(ValueError, match="n_blocks"):
        scenes.build_bin_world(new_client(), workspace=BIN_WORLD, seed=0, n_blocks=0)


def test_blocks_outside_the_bowl_are_redropped_or_removed(new_client: Callable[[], int]) -> None:
    # A drop disc wider than the rim throws blocks onto the table; they come back or go.
    settle = scenes.SettleSettings(drop_radius_margin=-0.12, drop_height=0.0)
    cid = new_client()
    scene = scenes.build_bin_world(cid, workspace=BIN_WORLD, seed=2, n_blocks=12, settle=settle)
    assert scene.redropped
    assert len(scene.objects) + len(scene.removed) == 12
    positions = np.array([pybullet.getBasePositionAndOrientation(o.body_id, physicsClientId=cid)[0] for o in scene.objects])
    assert BIN.contains(positions).all()


def test_block_visual_mesh_keeps_faces_flat() -> None:
    db = load_blocks()
    cube = db.objects[1]
    vertices, triangles, normals = scenes.block_visual_mesh(cube)
    assert len(vertices) == 24  # 8 corners x 3 faces each
    face_normals = np.cross(vertices[triangles[:, 1]] - vertices[triangles[:, 0]], vertices[triangles[:, 2]] - vertices[triangles[:, 0]])
    face_normals /= np.linalg.norm(face_normals, axis=1, keepdims=True)
    for k in range(3):
        assert np.allclose(normals[triangles[:, k]], face_normals)


# --- the table scene ---------------------------------------------------------------------------


def _placed_outline(cid: int, obj: scenes.SceneObject) -> tuple[np.ndarray, float]:
    """World footprint of an object now, and how upright it is (z of its z axis)."""
    position, quaternion = pybullet.getBasePositionAndOrientation(obj.body_id, physicsClientId=cid)
    rotation = quaternion_to_matrix(quaternion)
    origin = np.asarray(position) - rotation @ np.asarray(obj.com_offset)
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return footprint(scenes.object_outline(obj), (float(origin[0]), float(origin[1])), yaw), float(rotation[2, 2])


def _check_layout(cid: int, scene: TableScene) -> None:
    target = scene.object(scene.target)
    assert scene.objects[0].body_id == scene.target
    assert target.kind == "table_object"
    outlines = {o.body_id: _placed_outline(cid, o) for o in scene.objects}
    for o in scene.objects:
        assert outlines[o.body_id][1] > 0.999, f"{o.name} fell over"
        assert TABLE.on_top(outlines[o.body_id][0]).all()
    target_outline = outlines[scene.target][0]
    for o in scene.obstacles:
        assert o.model != target.model  # never a second target
        gap = polygon_gap(outlines[o.body_id][0], target_outline)
        if o.body_id in scene.interfering:
            assert scenes.INTERFERING_GAP[0] - 2e-3 <= gap <= scenes.INTERFERING_GAP[1] + 2e-3, (o.name, gap)
            assert o.size_m[2] > target.size_m[2], (o.name, o.size_m, target.size_m)
        else:
            assert gap >= scenes.CLEAR_GAP - 2e-3, (o.name, gap)
    bodies = list(outlines)
    for i, a in enumerate(bodies):
        for b in bodies[i + 1 :]:
            assert polygon_gap(outlines[a][0], outlines[b][0]) >= scenes.MIN_GAP - 2e-3


@pytest.mark.parametrize("target", scenes.TABLE_CLASSES)
def test_the_table_scene_has_the_target_and_interfering_taller_obstacles_near_it(target: str, new_client: Callable[[], int]) -> None:
    cid = new_client()
    scene = scenes.build_table_world(cid, workspace=TABLE_WORLD, seed=11, target=target, obstacles=4, interfering=2)
    assert scene.object(scene.target).model == target
    assert len(scene.obstacles) == 4
    assert len(scene.interfering) == 2
    _check_layout(cid, scene)
    if target == "bottle":  # nothing of the four classes is taller: boxes stand in the way
        assert all(scene.object(b).kind == "box" for b in scene.interfering)


def test_table_scene_defaults_are_in_range_and_seeded(new_client: Callable[[], int]) -> None:
    seen_targets = set()
    for seed in range(6):
        cid = new_client()
        scene = scenes.build_table_world(cid, workspace=TABLE_WORLD, seed=seed)
        assert 3 <= len(scene.obstacles) <= 5
        assert 1 <= len(scene.interfering) <= 2
        seen_targets.add(scene.object(scene.target).model)
        _check_layout(cid, scene)
    assert len(seen_targets) >= 2
    a, b = new_client(), new_client()
    first, second = scenes.build_table_world(a, workspace=TABLE_WORLD, seed=4), scenes.build_table_world(b, workspace=TABLE_WORLD, seed=4)
    assert [(o.name, o.colour) for o in first.objects] == [(o.name, o.colour) for o in second.objects]
    assert _state(a, first) == _state(b, second)


def test_table_scene_rejects_bad_requests(new_client: Callable[[], int]) -> None:
    with pytest.raises(ValueError, match="unknown target"):
        scenes.build_table_world(new_client(), workspace=TABLE_WORLD, seed=0, target="pear")
    with pytest.raises(ValueError, match="cannot exceed"):
        scenes.build_table_world(new_client(), workspace=TABLE_WORLD, seed=0, obstacles=1, interfering=2)
    with pytest.raises(ValueError, match="obstacles must be"):
        scenes.build_table_world(new_client(), workspace=TABLE_WORLD, seed=0, obstacles=-1)


def test_table_objects_stand_upright_with_their_mass_and_the_cup_keeps_every_piece(new_client: Callable[[], int]) -> None:
    cid = new_client()
    scenes.configure_physics(cid)
    table_world.build_table(cid, TABLE)
    models = load_table_objects()
    with tempfile.TemporaryDirectory() as tmp:
        cache = table_world.ShapeCache(cid, Path(tmp))
        placed = {name: table_world.create_table_object(cache, m, (0.3, -0.3 + 0.2 * i), 0.5) for i, (name, m) in enumerate(models.items())}
    for _ in range(240):
        pybullet.stepSimulation(physicsClientId=cid)
    for name, made in placed.items():
        assert pybullet.getDynamicsInfo(made.body_id, -1, physicsClientId=cid)[0] == pytest.approx(models[name].mass_kg)
        position, quaternion = pybullet.getBasePositionAndOrientation(made.body_id, physicsClientId=cid)
        assert quaternion_to_matrix(quaternion)[2, 2] > 0.999
        assert position[2] == pytest.approx(made.com_offset[2], abs=3e-3)
    # pybullet keeps 16 children per compound: the cup's 17th piece is on a fixed link, and the wall is closed.
    cup = placed["cup"].body_id
    assert pybullet.getNumJoints(cup, physicsClientId=cid) == math.ceil(len(models["cup"].collision.pieces) / 16) - 1 == 1
    x0, y0 = pybullet.getBasePositionAndOrientation(cup, physicsClientId=cid)[0][:2]
    for k in range(48):
        a = 2 * math.pi * k / 48
        hit = pybullet.rayTest([x0 + 0.1 * math.cos(a), y0 + 0.1 * math.sin(a), 0.05], [x0, y0, 0.05], physicsClientId=cid)[0]
        assert hit[0] == cup, f"a gap in the cup's wall at {math.degrees(a):.0f} deg"


# --- the workspace's part --------------------------------------------------------------------------


def test_the_scenes_build_the_workspaces_table_and_fixed_boxes(new_client: Callable[[], int]) -> None:
    pillar = FixedBox("pillar", (0.1, 0.1, 0.3), (0.85, 0.5, 0.15))
    cell = dataclasses.replace(TABLE_WORLD, obstacles=(pillar,))
    cid = new_client()
    scene = scenes.build_table_world(cid, workspace=cell, seed=0, obstacles=1, interfering=0)
    table, box = scene.static_bodies
    assert pybullet.getBasePositionAndOrientation(table, physicsClientId=cid)[0][2] == pytest.approx(TABLE.center_z)
    assert pybullet.getBasePositionAndOrientation(box, physicsClientId=cid)[0] == pytest.approx(pillar.position)
    hit = pybullet.rayTest([0.85, 0.5, 1.0], [0.85, 0.5, -0.1], physicsClientId=cid)[0]
    assert hit[0] == box
    assert hit[3][2] == pytest.approx(0.30, abs=1e-3)  # the pillar's top


def test_the_bin_scene_needs_a_container_and_the_table_scene_an_open_table(new_client: Callable[[], int]) -> None:
    with pytest.raises(ValueError, match="needs a workspace with a container"):
        scenes.build_bin_world(new_client(), workspace=TABLE_WORLD, seed=0)
    with pytest.raises(ValueError, match="open table; this workspace has a container"):
        scenes.build_table_world(new_client(), workspace=BIN_WORLD, seed=0)
