"""The sim oracle: poses, identities, in-bin, tools and visible fractions, on a hand-made world and the real backend."""

from __future__ import annotations

import dataclasses
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pybullet = pytest.importorskip("pybullet")

from clutterbt.backends.camera_model import KINECT_V2_DEPTH  # noqa: E402
from clutterbt.backends.frames import look_at  # noqa: E402
from clutterbt.backends.objectdb import load_blocks  # noqa: E402
from clutterbt.backends.protocols import Camera  # noqa: E402
from clutterbt.backends.sim import scenes, table_world  # noqa: E402
from clutterbt.backends.sim.camera import SimCamera  # noqa: E402
from clutterbt.backends.sim.oracle import SimOracle  # noqa: E402
from clutterbt.backends.sim.render import Renderer  # noqa: E402
from clutterbt.backends.sim.scenes import BinScene, SceneObject  # noqa: E402
from clutterbt.backends.table_objects import load_table_objects  # noqa: E402
from clutterbt.backends.workspace import Workspace, shipped_workspace  # noqa: E402

BIN_WORLD = shipped_workspace("bin")
BIN = BIN_WORLD.container
assert BIN is not None


@dataclass
class StandIn:
    """The part of a sim backend the oracle reads, around a hand-made world."""

    client_id: int
    scene: Any
    cameras: dict[str, Camera]
    attached: int | None = None
    held: int | None = None
    workspace: Workspace = BIN_WORLD  # the bin world's geometry (no bin body is built: in_bin is geometry only)

    def camera(self, name: str) -> Camera:
        return self.cameras[name]

    def suction_attached(self) -> int | None:
        return self.attached

    def gripper_held(self) -> int | None:
        return self.held


def _block(cid: int, model_id: int, position: list[float], colour: str) -> SceneObject:
    db = load_blocks()
    model = db.objects[model_id]
    half = [s / 2000.0 for s in model.solid.size_mm]  # type: ignore[union-attr]  # boxes only here
    body = pybullet.createMultiBody(
        model.mass_kg(db.density_kg_m3),
        pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=cid),
        pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[*db.colour_rgb(colour), 1.0], physicsClientId=cid),
        basePosition=position,
        physicsClientId=cid,
    )
    return SceneObject(int(body), "block", model.id, model.name, f"{model.name}_{body}", colour, db.colour_rgb(colour))


@pytest.fixture(scope="module")
def world() -> Iterator[tuple[StandIn, dict[str, SceneObject]]]:
    """A cube alone, a cube under a plank bridge, an apple, all on the table; a camera straight above."""
    cid = int(pybullet.connect(pybullet.DIRECT))
    renderer = Renderer.create(cid, prefer="tiny")
    try:
        scenes.configure_physics(cid)
        table = table_world.build_table(cid, BIN_WORLD.table)
        alone = _block(cid, 1, [0.45, 0.15, 0.025], "red")
        under = _block(cid, 1, [0.45, -0.12, 0.025], "blue")
        cover = _block(cid, 4, [0.45, -0.12, 0.060], "yellow")  # a 30 x 60 mm plank across its top: 60 % covered
        with tempfile.TemporaryDirectory() as tmp:
            apple = table_world.create_table_object(table_world.ShapeCache(cid, Path(tmp)), load_table_objects()["apple"], (0.35, 0.0), 0.3)
        apple_obj = SceneObject(apple.body_id, "table_object", "apple", "apple", "apple_0", "red", (0.78, 0.1, 0.1), apple.com_offset, apple.size_m)
        for _ in range(120):
            pybullet.stepSimulation(physicsClientId=cid)
        camera = SimCamera(
            cid, renderer, "top", KINECT_V2_DEPTH, lambda: look_at([0.45, 0.0, 0.8], [0.45, 0.0, 0.0], up=(1.0, 0.0, 0.0)), lambda: 0.0
        )
        scene = BinScene(static_bodies=(table,), objects=(alone, under, cover, apple_obj), seed=0)
        yield StandIn(cid, scene, {"top": camera}), {"alone": alone, "under": under, "cover": cover, "apple": apple_obj}
    finally:
        renderer.close()
        pybullet.disconnect(physicsClientId=cid)


def test_visible_fraction_is_one_when_nothing_hides_and_less_under_others(world: tuple[StandIn, dict[str, SceneObject]]) -> None:
    backend, objs = world
    with SimOracle(backend) as oracle:
        assert oracle.visible_fraction("top", objs["alone"].body_id) >= 0.97
        assert oracle.visible_fraction("top", objs["cover"].body_id) >= 0.97
        under = oracle.visible_fraction("top", objs["under"].body_id)
        assert under < 0.7
        everything = oracle.visibility("top")
        assert set(everything) == {o.body_id for o in objs.values()}
        assert everything[objs["under"].body_id] == pytest.approx(under)
        assert everything[objs["apple"].body_id] >= 0.97


def test_poses_and_identities(world: tuple[StandIn, dict[str, SceneObject]]) -> None:
    backend, objs = world
    oracle = SimOracle(backend)
    alone = oracle.pose(objs["alone"].body_id)
    assert alone.shape == (4, 4)
    assert alone[:3, 3] == pytest.approx([0.45, 0.15, 0.025], abs=2e-3)
    apple = oracle.pose(objs["apple"].body_id)  # the mesh frame: the bottom centre stands on the table
    assert apple[:3, 3] == pytest.approx([0.35, 0.0, 0.0], abs=3e-3)
    assert apple[2, 2] > 0.999
    identity = oracle.identity(objs["cover"].body_id)
    assert (identity.model, identity.model_name, identity.colour) == (4, "plank", "yellow")
    assert set(oracle.poses()) == {o.body_id for o in objs.values()}
    summary = oracle.summary()
    assert [s["name"] for s in summary] == [o.name for o in backend.scene.objects]
    with pytest.raises(KeyError, match="not an object"):
        oracle.pose(9999)
    assert not oracle.in_bin(objs["alone"].body_id)  # on the table, far from the bowl
    oracle.close()
    no_bin = SimOracle(dataclasses.replace(backend, workspace=shipped_workspace("table")))
    assert not any(no_bin.in_bin(o.body_id) for o in objs.values()), "without a container nothing is in a bin"
    no_bin.close()


def test_tools_pass_through(world: tuple[StandIn, dict[str, SceneObject]]) -> None:
    backend, objs = world
    oracle = SimOracle(backend)
    assert oracle.attached() is None
    assert oracle.held() is None
    backend.attached = objs["alone"].body_id
    try:
        assert oracle.attached() == objs["alone"].body_id
    finally:
        backend.attached = None


def test_on_the_real_backend_the_pile_is_in_the_bin_and_partly_hidden() -> None:
    from clutterbt.backends.sim.factory import create

    backend = create({"world": "bin", "seed": 2, "renderer": "tiny"})
    try:
        with SimOracle(backend) as oracle:
            assert all(oracle.in_bin(o.body_id) for o in oracle.objects)
            positions = np.array([oracle.pose(o.body_id)[:3, 3] for o in oracle.objects])
            assert BIN.contains(positions).all()
            seen = oracle.visibility("head")
            assert max(seen.values()) >= 0.95  # something lies on top
            assert min(seen.values()) < 0.5  # something is buried
            assert oracle.attached() is None
            assert oracle.held() is None
            with pytest.raises(KeyError):
                oracle.visible_fraction("nope", oracle.objects[0].body_id)
    finally:
        backend.close()
