"""Hand-placed table scenes on the simulated MICO2, and their objects as perception would give them.

:func:`table_scene` launches the sim's table world with the target class alone, moves the target
where a test wants it and adds the test's obstacles (table objects or boxes) beside it; the backend's
``scene`` is replaced so that the oracle knows them too. Coasting is off: the coaster only knows the
objects the generator made, so the physics runs for every motion (the tests' obstacles are real).

:func:`perceive` turns one overhead frame into :class:`TableObject`s the way the detector and the
obstacle clusters will: points from the depth image, grouped by the sim's segmentation mask (the
test's stand-in for clustering), ids in the scene's order (0 the target).
"""

from __future__ import annotations

import dataclasses
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
from clutterbt.backends.frames import yaw_quaternion
from clutterbt.backends.sim import table_world
from clutterbt.backends.sim.factory import create
from clutterbt.backends.sim.oracle import SimOracle
from clutterbt.backends.sim.scenes import SceneObject
from clutterbt.backends.table_objects import load_table_objects
from clutterbt.skills.clear_then_grasp.types import TableEstimate, TableObject
from scipy.spatial import ConvexHull


@dataclass(frozen=True)
class Place:
    """One object of a hand-placed scene: a table class (or ``box`` with ``size``) at ``xy`` (m) turned by ``yaw`` (rad)."""

    cls: str
    xy: tuple[float, float]
    yaw: float = 0.0
    size: tuple[float, float, float] | None = None


def table_scene(target: Place, obstacles: tuple[Place, ...] = (), *, seed: int = 0) -> Any:
    """A sim backend (the caller closes it) with ``target`` and ``obstacles`` on the table, settled."""
    backend: Any = create({"world": "table", "seed": seed, "target": target.cls, "obstacles": 0, "coast": False, "renderer": "tiny"})
    client = backend.client_id
    target_obj = backend.scene.objects[0]
    com = np.asarray(target_obj.com_offset)
    rotation = np.reshape(p.getMatrixFromQuaternion(yaw_quaternion(target.yaw)), (3, 3))
    p.resetBasePositionAndOrientation(
        target_obj.body_id, (rotation @ com + [*target.xy, 0.001]).tolist(), yaw_quaternion(target.yaw), physicsClientId=client
    )
    models = load_table_objects()
    objects: list[SceneObject] = [target_obj]
    with tempfile.TemporaryDirectory() as tmp:
        cache = table_world.ShapeCache(client, Path(tmp))
        for k, place in enumerate(obstacles):
            if place.cls == "box":
                assert place.size is not None
                made = table_world.create_box(client, place.size, place.xy, place.yaw, (0.72, 0.56, 0.36), z=0.001)
            else:
                made = table_world.create_table_object(cache, models[place.cls], place.xy, place.yaw, z=0.001)
            kind = "box" if place.cls == "box" else "table_object"
            objects.append(
                SceneObject(made.body_id, kind, place.cls, place.cls, f"{place.cls}_{k}", "", (0.5, 0.5, 0.5), made.com_offset, made.size_m)
            )
    backend.scene = dataclasses.replace(backend.scene, objects=tuple(objects), interfering=())
    backend.advance(0.3)
    return backend


def perceive(backend: Any, *, min_points: int = 30) -> TableEstimate:
    """The scene's objects as :class:`TableObject` s from one overhead frame (module docstring); target 0."""
    frame = backend.cameras["overhead"].capture()
    points, valid = frame.points_world()
    table_z = backend.workspace.table.top_z
    with SimOracle(backend) as oracle:
        seg = oracle.segmentation("overhead")[valid]
    objects: list[TableObject] = []
    for k, obj in enumerate(backend.scene.objects):
        pts = points[(seg == obj.body_id) & (points[:, 2] > table_z + 0.003)]
        if len(pts) < min_points:
            continue
        hull = ConvexHull(pts[:, :2])
        objects.append(
            TableObject(
                id=k,
                points=pts,
                centroid=pts.mean(axis=0),
                footprint=pts[hull.vertices, :2],
                height=float(pts[:, 2].max() - table_z),
                label=obj.model_name,
                score=1.0,
            )
        )
    target = 0 if objects and objects[0].id == 0 else None
    return TableEstimate(detections=(), objects=tuple(objects), target=target, table_z=table_z, stamp=frame.stamp)


def body_height(backend: Any, body: int) -> float:
    """The world z of ``body``'s centre of mass now, m (the oracle's view)."""
    return float(p.getBasePositionAndOrientation(body, physicsClientId=backend.client_id)[0][2])


def body_xy(backend: Any, k: int) -> np.ndarray:
    """Where scene object ``k`` stands now: its object frame's origin (bottom centre) x-y, m."""
    with SimOracle(backend) as oracle:
        return np.asarray(oracle.pose(backend.scene.objects[k].body_id)[:2, 3])
