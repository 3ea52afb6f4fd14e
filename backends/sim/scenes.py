"""Seeded scene generators of the two worlds: blocks dropped into the bin (A), objects on the table (B).

Same seed, same client history, same scene, bit for bit: every random number comes from a
``numpy.random.Generator`` made from the seed, bodies are created in a fixed order, and pybullet
steps deterministically (``deterministicOverlappingPairs``). Every pybullet call names its client.

Frames and units: the world frame of :mod:`clutterbt.backends.workspace` (z up, origin on the table
top, x away from the robot), metres, seconds. The static geometry (table, container, fixed obstacle
boxes) is the :class:`~clutterbt.backends.workspace.Workspace` the generator is given.

**Bin world** (:func:`build_bin_world`, paper A's "all objects in the container"):

- by default :data:`DEFAULT_COPIES` = 4 copies of each of the 7 real block models, 28 blocks, each
  copy of a model in a different one of its colours as far as it has them (a model's colours in a
  seeded order, cycled); ``n_blocks`` picks another count (models round-robin, in a seeded order,
  so any count >= 7 has every model);
- a block's body: mass from the database's density, friction :data:`BLOCK_FRICTION`, the visual
  mesh of :func:`block_visual_mesh` in its colour, and a collision shape that is exact and cheap:
  a box primitive for boxes (analytic box-box contacts), a cylinder primitive for columns and
  drums (the visual is the database's 32-sided mesh, within 0.1 mm), the convex hull of the
  mesh's vertices for prisms; all maximal-coordinate rigid bodies (cheaper contacts than
  pybullet's default multibodies);
- blocks fall in waves of :attr:`SettleSettings.wave_size` from random poses (uniform orientation,
  positions in a disc above the bowl, no two bounding spheres overlapping) every
  :attr:`SettleSettings.wave_interval_s`, then physics steps until every block moves slower than
  :attr:`SettleSettings.max_linear_speed` / :attr:`SettleSettings.max_angular_speed` or the time cap;
- a block whose centre of mass ended outside the bowl (``BinGeometry.contains``) is re-dropped from above
  the bowl's centre, up to :attr:`SettleSettings.redrop_rounds` rounds; one still outside after
  that is removed (named in :attr:`BinScene.removed`);
- finally every block is put to sleep (``ACTIVATION_STATE_SLEEP``): a settled pile costs almost
  nothing to step until something touches it.

**Table world** (:func:`build_table_world`, paper B): the target (default: a random one of apple,
banana, cup, bottle) near the middle of the robot's workspace, and ``obstacles`` (default 3-5) other
objects, ``interfering`` of them (default 1-2) placed so the gap between their footprint and the
target's is :data:`INTERFERING_GAP` (they stand in the way of the fingers) and taller than the target
(a top or side grasp would hit them); the others at least :data:`CLEAR_GAP` from the target. Any two
footprints are at least :data:`MIN_GAP` apart (no overlaps). Obstacles are table objects of another
class than the target's (the detector must not find two targets), recoloured from
``table_world.PALETTES``; where no class is taller than the target (a bottle), an interfering
obstacle is a box taller than it. The target stands in :data:`TARGET_REGION` (0.42-0.52 m in front
of the MICO2's base, beyond its home hand, which would hide it from the overhead camera), every
footprint in :data:`OBSTACLE_REGION`, upright at a random yaw; the objects start 1 mm above the
table, settle for a quarter second and are put to sleep. Footprints are the convex hulls of the
meshes projected on the table (:func:`object_outline`, :func:`clutterbt.backends.polygons.polygon_gap`).

Measured on a 2-CPU machine: a default bin scene takes ~0.5 s to generate and settle (the issue's
budget is 2 s; ``clutterbt bench sim`` reports ``scene_gen_s``), a table scene ~0.2 s.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, TypeAlias

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..objectdb import BoxSolid, CylinderSolid, ObjectDatabase, ObjectModel, load_blocks, mesh
from ..polygons import convex_hull, footprint, polygon_gap
from ..table_objects import TableObjectModel, load_table_objects
from ..workspace import BinGeometry, TableGeometry, Workspace
from . import table_world
from .bin_world import DEFAULT_TILING, BinTiling, build_bin

__all__ = [
    "CLEAR_GAP",
    "DEFAULT_COPIES",
    "DEFAULT_PHYSICS",
    "DEFAULT_SETTLE",
    "INTERFERING_GAP",
    "MIN_GAP",
    "TABLE_CLASSES",
    "BinScene",
    "PhysicsSettings",
    "SceneObject",
    "SettleSettings",
    "TableScene",
    "block_visual_mesh",
    "build_bin_world",
    "build_table_world",
    "configure_physics",
    "object_outline",
]

FloatArray: TypeAlias = NDArray[np.float64]
IntArray: TypeAlias = NDArray[np.int64]
RGB: TypeAlias = tuple[float, float, float]
ObjectKind: TypeAlias = Literal["block", "table_object", "box"]

DEFAULT_COPIES = 4
"""Copies of each of the 7 real block models in the default bin scene (28 blocks)."""

TABLE_CLASSES: tuple[str, ...] = ("apple", "banana", "cup", "bottle")
"""The table world's object classes (paper B's detector classes), in a fixed order."""

INTERFERING_GAP: tuple[float, float] = (0.01, 0.035)
"""Range (m) of the footprint gap between an interfering obstacle and the target: narrower than a
finger (the MICO2's finger is ~2 cm wide plus approach clearance), so the grasp is blocked."""

CLEAR_GAP = 0.10
"""Least footprint gap (m) between a non-interfering obstacle and the target."""

MIN_GAP = 0.015
"""Least footprint gap (m) between any two table objects (no overlaps, room to settle)."""

TARGET_REGION: tuple[tuple[float, float], tuple[float, float]] = ((0.42, 0.52), (-0.12, 0.12))
"""((x_min, x_max), (y_min, y_max)) of the target's position, m: in front of the MICO2 and in its
reach, beyond its home pose's hand (0.35 m out), which would hide it from the overhead camera."""

OBSTACLE_REGION: tuple[tuple[float, float], tuple[float, float]] = ((0.28, 0.70), (-0.32, 0.32))
"""((x_min, x_max), (y_min, y_max)) every footprint must lie in, m (on the table, in reach)."""

BLOCK_FRICTION = 0.6
"""Lateral friction of blocks (painted wood)."""

BLOCK_ROLLING_FRICTION = 0.001
"""Rolling and spinning friction of blocks: a drum or column stops rolling in the bowl."""

BLOCK_SLEEP_THRESHOLD = 0.02
"""Speed below which (m/s, rad/s) pybullet may put a block to sleep by itself after ~2 s at rest."""


@dataclass(frozen=True)
class PhysicsSettings:
    """The client-wide physics parameters a scene is generated with.

    Attributes:
        time_step: seconds per ``stepSimulation``.
        solver_iterations: constraint-solver iterations per step.
        gravity: world z acceleration, m/s^2.
    """

    time_step: float = 1.0 / 240.0
    solver_iterations: int = 20
    gravity: float = -9.81


DEFAULT_PHYSICS = PhysicsSettings()
"""1/240 s steps, 20 solver iterations, g = 9.81 m/s^2 down."""


@dataclass(frozen=True)
class SettleSettings:
    """How blocks are dropped and when a pile counts as settled.

    Attributes:
        wave_size: blocks created per wave.
        wave_interval_s: sim time between waves, s.
        max_linear_speed: settled when every block is slower than this, m/s ...
        max_angular_speed: ... and turns slower than this, rad/s.
        check_interval_s: sim time between settle checks, s.
        min_settle_s: sim time at least stepped after the last wave before checking, s.
        time_cap_s: most sim time one settling phase may take, s (the pile is then taken as it is).
        redrop_rounds: rounds of re-dropping blocks that ended outside the bowl.
        drop_height: height of the lowest drop position above the rim, m.
        drop_radius_margin: the drop disc's radius is the rim radius minus this, m.
    """

    wave_size: int = 6
    wave_interval_s: float = 0.2
    max_linear_speed: float = 0.01
    max_angular_speed: float = 0.1
    check_interval_s: float = 0.05
    min_settle_s: float = 0.2
    time_cap_s: float = 3.0
    redrop_rounds: int = 2
    drop_height: float = 0.04
    drop_radius_margin: float = 0.07


DEFAULT_SETTLE = SettleSettings()
"""Waves of 6 every 0.2 s; settled below 1 cm/s and 0.1 rad/s; at most 3 s per phase; 2 re-drop rounds."""


@dataclass(frozen=True)
class SceneObject:
    """One movable object of a scene, as the generator made it (ground truth: oracle and tests only).

    Attributes:
        body_id: pybullet body id.
        kind: ``block`` (paper A), ``table_object`` (one of the four classes) or ``box`` (an obstacle).
        model: a block's object model id (``objectdb``), a table object's class name, or ``box``.
        model_name: the model's name (``cube``, ``apple``, ``box``...).
        name: unique within the scene (``cube_0``, ``cup_1``...).
        colour: the colour's name (a key of the block database's colours or of ``table_world.PALETTES``).
        colour_rgb: the rendered colour, RGB in [0, 1].
        com_offset: (x, y, z) of the centre of mass in the object frame, m (pybullet reports the
            centre of mass; blocks: (0, 0, 0), their frame's origin is the centre of mass; table
            objects and boxes: their frame's origin is the bottom centre).
        size_m: extents (x, y, z) of the object's bounding box in its own frame, m.
    """

    body_id: int
    kind: ObjectKind
    model: int | str
    model_name: str
    name: str
    colour: str
    colour_rgb: RGB
    com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BinScene:
    """A generated bin world.

    Attributes:
        static_bodies: body ids of the table, then of the bin's parts (the one the camera sees as
            the bin first; see ``bin_world.build_bin``), then of the workspace's fixed boxes.
        objects: the blocks in the bin, in creation order.
        seed: the seed it was generated from.
        settle_time_s: sim time stepped while dropping and settling, s.
        settled: whether the last settling phase ended below the speed thresholds (not at the cap).
        redropped: names of blocks that were re-dropped (once per round).
        removed: names of blocks removed because they stayed outside the bin.
    """

    static_bodies: tuple[int, ...]
    objects: tuple[SceneObject, ...]
    seed: int
    settle_time_s: float = 0.0
    settled: bool = True
    redropped: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()

    def object(self, body_id: int) -> SceneObject:
        """The object of ``body_id`` (KeyError when it is not one of the scene's)."""
        return _find(self.objects, body_id)


@dataclass(frozen=True)
class TableScene:
    """A generated table world.

    Attributes:
        static_bodies: body ids of the table, then of the workspace's fixed boxes.
        objects: the target first, then the obstacles.
        target: the target's body id.
        interfering: body ids of the obstacles placed to interfere with the target's grasp.
        seed: the seed it was generated from.
    """

    static_bodies: tuple[int, ...]
    objects: tuple[SceneObject, ...]
    target: int
    interfering: tuple[int, ...]
    seed: int

    def object(self, body_id: int) -> SceneObject:
        """The object of ``body_id`` (KeyError when it is not one of the scene's)."""
        return _find(self.objects, body_id)

    @property
    def obstacles(self) -> tuple[SceneObject, ...]:
        """Every object but the target."""
        return tuple(o for o in self.objects if o.body_id != self.target)


def _find(objects: Sequence[SceneObject], body_id: int) -> SceneObject:
    for o in objects:
        if o.body_id == body_id:
            return o
    raise KeyError(f"body {body_id} is not an object of this scene")


def configure_physics(client_id: int, settings: PhysicsSettings = DEFAULT_PHYSICS) -> None:
    """Set gravity, time step, solver iterations and deterministic pair ordering of a client."""
    p.setGravity(0.0, 0.0, settings.gravity, physicsClientId=client_id)
    p.setPhysicsEngineParameter(
        fixedTimeStep=settings.time_step,
        numSolverIterations=settings.solver_iterations,
        deterministicOverlappingPairs=1,
        physicsClientId=client_id,
    )


# --------------------------------------------------------------------------------------------------
# Blocks


def block_visual_mesh(model: ObjectModel) -> tuple[FloatArray, IntArray, FloatArray]:
    """A block's render mesh in its object frame: smooth within each face, sharp across face edges.

    Returns:
        vertices (N, 3) m, triangles (M, 3) outward, unit normals (N, 3): each vertex of the solid's
        mesh is split per face; its normal is the area-weighted mean over that face's triangles
        (flat faces stay flat, a cylinder's side is smooth).
    """
    vertices, triangles, faces = mesh(model, label="face")
    out_v: list[FloatArray] = []
    out_t: list[IntArray] = []
    out_n: list[FloatArray] = []
    base = 0
    for face in np.unique(faces):
        tris = triangles[faces == face]
        used, local = np.unique(tris, return_inverse=True)
        local = local.reshape(-1, 3)
        v = vertices[used]
        out_v.append(v)
        out_t.append(local + base)
        out_n.append(table_world.smooth_normals(v, local))
        base += len(used)
    return np.concatenate(out_v), np.concatenate(out_t).astype(np.int64), np.concatenate(out_n)


@dataclass
class _BlockShapes:
    """Collision shapes per model and visual shapes per (model, colour) of one client and one build."""

    client_id: int
    db: ObjectDatabase
    mesh_dir: Path
    collision: dict[int, int] = field(default_factory=dict)
    visual: dict[tuple[int, str], int] = field(default_factory=dict)
    radius: dict[int, float] = field(default_factory=dict)

    def collision_shape(self, model: ObjectModel) -> int:
        if model.id not in self.collision:
            vertices, _, _ = mesh(model)
            self.radius[model.id] = float(np.linalg.norm(vertices, axis=1).max())
            if isinstance(model.solid, BoxSolid):  # exact and cheap: box-box contacts are analytic
                half = [s / 2000.0 for s in model.solid.size_mm]
                shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client_id)
            elif isinstance(model.solid, CylinderSolid):  # analytic support: 1.7x faster than the 64-vertex hull in a stirred pile
                radius, length = model.solid.diameter_mm / 2000.0, model.solid.length_mm / 1000.0
                shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=length, physicsClientId=self.client_id)
            else:  # a prism: vertices only, a dynamic body's mesh is its convex hull
                shape = p.createCollisionShape(p.GEOM_MESH, vertices=vertices.tolist(), physicsClientId=self.client_id)
            self.collision[model.id] = int(shape)
        return self.collision[model.id]

    def bounding_radius(self, model: ObjectModel) -> float:
        self.collision_shape(model)
        return self.radius[model.id]

    def visual_shape(self, model: ObjectModel, colour: str) -> int:
        key = (model.id, colour)
        if key not in self.visual:
            rgb = self.db.colour_rgb(colour)
            self.visual[key] = table_world.visual_mesh_shape(self.client_id, self.mesh_dir, *block_visual_mesh(model), [*rgb, 1.0])
        return self.visual[key]


def _block_list(db: ObjectDatabase, rng: np.random.Generator, n_blocks: int | None) -> list[tuple[ObjectModel, str, str]]:
    """(model, colour, name) of every block, in drop order."""
    models = list(db.real_objects)
    if n_blocks is None:
        counts = {m.id: DEFAULT_COPIES for m in models}
    else:
        if n_blocks < 1:
            raise ValueError(f"n_blocks must be at least 1, got {n_blocks}")
        order = [models[i] for i in rng.permutation(len(models))]
        counts = {m.id: 0 for m in models}
        for i in range(n_blocks):
            counts[order[i % len(order)].id] += 1
    blocks: list[tuple[ObjectModel, str, str]] = []
    for m in models:
        colours = [m.colours[i] for i in rng.permutation(len(m.colours))] if m.colours else sorted(db.colours)
        blocks.extend((m, colours[k % len(colours)], f"{m.name}_{k}") for k in range(counts[m.id]))
    return [blocks[i] for i in rng.permutation(len(blocks))]


def _random_quaternion(rng: np.random.Generator) -> list[float]:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return [float(x) for x in q]


def _drop_positions(radii: Sequence[float], rng: np.random.Generator, geometry: BinGeometry, settle: SettleSettings) -> list[list[float]]:
    """Positions (m) above the bowl for bodies of bounding radii ``radii``, no two spheres overlapping."""
    disc = geometry.rim_radius - settle.drop_radius_margin
    placed: list[tuple[FloatArray, float]] = []
    out: list[list[float]] = []
    for r in radii:
        z0 = geometry.rim_z + settle.drop_height + r
        for attempt in range(200):
            rho, phi = disc * math.sqrt(rng.random()), 2.0 * math.pi * rng.random()
            z = z0 + (attempt // 20) * 0.05  # crowded: go higher
            c = np.array([geometry.center_xy[0] + rho * math.cos(phi), geometry.center_xy[1] + rho * math.sin(phi), z])
            if all(np.linalg.norm(c - q) > r + rq for q, rq in placed):
                break
        placed.append((c, r))
        out.append(c.tolist())
    return out


class _Dropper:
    """Creates blocks, steps and checks a pile in one client (one build's mutable state)."""

    def __init__(
        self,
        client_id: int,
        db: ObjectDatabase,
        rng: np.random.Generator,
        geometry: BinGeometry,
        settle: SettleSettings,
        time_step: float,
        mesh_dir: Path,
    ) -> None:
        self.client_id = client_id
        self.rng = rng
        self.geometry = geometry
        self.settle = settle
        self.time_step = time_step
        self.shapes = _BlockShapes(client_id, db, mesh_dir)
        self.bodies: dict[str, int] = {}
        self.steps = 0

    def drop(self, blocks: Sequence[tuple[ObjectModel, str, str]], positions: Sequence[Sequence[float]] | None = None) -> None:
        radii = [self.shapes.bounding_radius(m) for m, _, _ in blocks]
        if positions is None:
            positions = _drop_positions(radii, self.rng, self.geometry, self.settle)
        density = self.shapes.db.density_kg_m3
        for (model, colour, name), pos in zip(blocks, positions, strict=True):
            body = p.createMultiBody(
                baseMass=model.mass_kg(density),
                baseCollisionShapeIndex=self.shapes.collision_shape(model),
                baseVisualShapeIndex=self.shapes.visual_shape(model, colour),
                basePosition=list(pos),
                baseOrientation=_random_quaternion(self.rng),
                useMaximalCoordinates=True,
                flags=p.URDF_ENABLE_SLEEPING,
                physicsClientId=self.client_id,
            )
            p.changeDynamics(
                body,
                -1,
                lateralFriction=BLOCK_FRICTION,
                rollingFriction=BLOCK_ROLLING_FRICTION,
                spinningFriction=BLOCK_ROLLING_FRICTION,
                sleepThreshold=BLOCK_SLEEP_THRESHOLD,
                activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,
                physicsClientId=self.client_id,
            )
            self.bodies[name] = int(body)

    def step(self, seconds: float) -> None:
        n = max(1, round(seconds / self.time_step))
        for _ in range(n):
            p.stepSimulation(physicsClientId=self.client_id)
        self.steps += n

    def at_rest(self) -> bool:
        for body in self.bodies.values():
            linear, angular = p.getBaseVelocity(body, physicsClientId=self.client_id)
            if math.hypot(*linear) > self.settle.max_linear_speed or math.hypot(*angular) > self.settle.max_angular_speed:
                return False
        return True

    def settle_pile(self) -> bool:
        """Step until at rest or the time cap; whether it came to rest."""
        s = self.settle
        self.step(s.min_settle_s)
        elapsed = s.min_settle_s
        while elapsed < s.time_cap_s:
            if self.at_rest():
                return True
            self.step(s.check_interval_s)
            elapsed += s.check_interval_s
        return self.at_rest()

    def outside(self) -> list[str]:
        names = list(self.bodies)
        if not names:
            return []
        positions = np.array([p.getBasePositionAndOrientation(self.bodies[n], physicsClientId=self.client_id)[0] for n in names])
        inside = self.geometry.contains(positions)
        return [n for n, ok in zip(names, inside, strict=True) if not ok]

    def remove(self, name: str) -> None:
        p.removeBody(self.bodies.pop(name), physicsClientId=self.client_id)


def build_bin_world(
    client_id: int,
    *,
    seed: int,
    workspace: Workspace,
    n_blocks: int | None = None,
    physics: PhysicsSettings | None = DEFAULT_PHYSICS,
    settle: SettleSettings = DEFAULT_SETTLE,
    tiling: BinTiling = DEFAULT_TILING,
    db: ObjectDatabase | None = None,
) -> BinScene:
    """Build paper A's world in ``client_id``: the workspace's table, bin and fixed boxes, and a settled pile of blocks in the bin.

    Args:
        client_id: the pybullet client (its EGL renderer, if any, must be loaded already).
        seed: seeds every random choice (models' colours and order, drop poses).
        workspace: the static geometry; its container is the bin the blocks are dropped into.
        n_blocks: number of blocks (default: 4 of each real model, 28; see the module docstring).
        physics: applied to the client first (:func:`configure_physics`); None: keep the client's.
        settle: dropping and settling parameters.
        tiling: the bin's collision resolution.
        db: the block database (default: the shipped one).

    Returns:
        The scene: static bodies (table, bin parts, fixed boxes) and the blocks, asleep.

    Raises:
        ValueError: ``n_blocks`` < 1, or a workspace without a container.
    """
    container = workspace.container
    if container is None:
        raise ValueError("the bin world needs a workspace with a container to drop the blocks into; this one has none")
    if physics is not None:
        configure_physics(client_id, physics)
    time_step = float(p.getPhysicsEngineParameters(physicsClientId=client_id)["fixedTimeStep"])
    db = db or load_blocks()
    rng = np.random.default_rng(seed)
    table = table_world.build_table(client_id, workspace.table)
    bin_parts = build_bin(client_id, container, tiling)
    fixed = table_world.build_fixed_boxes(client_id, workspace.obstacles)
    blocks = _block_list(db, rng, n_blocks)
    with tempfile.TemporaryDirectory(prefix="clutterbt-blocks-") as tmp:
        dropper = _Dropper(client_id, db, rng, container, settle, time_step, Path(tmp))
        settled, redropped, removed = _drop_and_settle(dropper, blocks, settle, rng)
    objects: list[SceneObject] = []
    for model, colour, name in blocks:
        if name not in dropper.bodies:
            continue
        body = dropper.bodies[name]
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=client_id)
        size = _block_size(model)
        objects.append(SceneObject(body, "block", model.id, model.name, name, colour, db.colour_rgb(colour), (0.0, 0.0, 0.0), size))
    return BinScene(
        static_bodies=(table, *bin_parts, *fixed),
        objects=tuple(objects),
        seed=seed,
        settle_time_s=dropper.steps * time_step,
        settled=settled,
        redropped=tuple(redropped),
        removed=tuple(removed),
    )


def _drop_and_settle(
    dropper: _Dropper, blocks: Sequence[tuple[ObjectModel, str, str]], settle: SettleSettings, rng: np.random.Generator
) -> tuple[bool, list[str], list[str]]:
    """Drop ``blocks`` in waves, settle, re-drop the ones outside, remove the rest; (settled, redropped, removed)."""
    by_name = {name: (m, c, name) for m, c, name in blocks}
    for start in range(0, len(blocks), settle.wave_size):
        dropper.drop(blocks[start : start + settle.wave_size])
        dropper.step(settle.wave_interval_s)
    settled = dropper.settle_pile()
    redropped: list[str] = []
    for _ in range(settle.redrop_rounds):
        out = dropper.outside()
        if not out:
            break
        for name in out:
            dropper.remove(name)
        redropped += out
        for start in range(0, len(out), settle.wave_size):
            wave = [by_name[n] for n in out[start : start + settle.wave_size]]
            dropper.drop(
                wave,
                _drop_positions(
                    [dropper.shapes.bounding_radius(m) for m, _, _ in wave], rng, dropper.geometry, _centre_drop(settle, dropper.geometry)
                ),
            )
            dropper.step(settle.wave_interval_s)
        settled = dropper.settle_pile()
    removed = dropper.outside()
    for name in removed:
        dropper.remove(name)
    return settled, redropped, removed


def _centre_drop(settle: SettleSettings, geometry: BinGeometry) -> SettleSettings:
    """Re-drops fall near the bowl's axis: a disc of 6 cm radius."""
    return dataclasses.replace(settle, drop_radius_margin=geometry.rim_radius - 0.06)


def _block_size(model: ObjectModel) -> tuple[float, float, float]:
    vertices, _, _ = mesh(model)
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    return (float(extent[0]), float(extent[1]), float(extent[2]))


# --------------------------------------------------------------------------------------------------
# Table objects


def object_outline(obj: SceneObject) -> FloatArray:
    """The convex outline (K, 2), counter-clockwise, of a table object's or box's footprint in its object frame, m.

    The convex hull of the mesh's vertices projected on the object frame's x-y plane (the table
    plane when the object stands upright). Blocks are not table objects: ValueError.
    """
    if obj.kind == "box":
        sx, sy = obj.size_m[0] / 2.0, obj.size_m[1] / 2.0
        return np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]])
    if obj.kind == "table_object":
        return convex_hull(load_table_objects()[str(obj.model)].load_mesh()[0][:, :2])
    raise ValueError(f"{obj.name} is a {obj.kind}, not a table object: it has no footprint outline")


@dataclass(frozen=True)
class _Spec:
    """One table object to place: its class (or ``box``), colour, outline and height."""

    kind: ObjectKind
    cls: str
    colour: str
    rgb: RGB
    outline: FloatArray
    height: float
    box_size: tuple[float, float, float] | None = None


def _class_spec(model: TableObjectModel, colour: str, rgb: RGB, outlines: dict[str, FloatArray]) -> _Spec:
    if model.name not in outlines:
        outlines[model.name] = convex_hull(model.load_mesh()[0][:, :2])
    return _Spec("table_object", model.name, colour, rgb, outlines[model.name], model.size_m[2])


def _box_spec(rng: np.random.Generator, height: float) -> _Spec:
    palette = table_world.PALETTES["box"]
    colour = sorted(palette)[int(rng.integers(len(palette)))]
    sx, sy = float(rng.uniform(0.05, 0.07)), float(rng.uniform(0.06, 0.10))
    outline = np.array([[-sx / 2, -sy / 2], [sx / 2, -sy / 2], [sx / 2, sy / 2], [-sx / 2, sy / 2]])
    return _Spec("box", "box", colour, palette[colour], outline, height, (sx, sy, height))


def _in_region(poly: FloatArray, table: TableGeometry) -> bool:
    (x0, x1), (y0, y1) = OBSTACLE_REGION
    return bool(np.all((poly[:, 0] >= x0) & (poly[:, 0] <= x1) & (poly[:, 1] >= y0) & (poly[:, 1] <= y1)) and np.all(table.on_top(poly, margin=0.02)))


def _place_near(
    spec: _Spec, target: FloatArray, placed: list[FloatArray], rng: np.random.Generator, table: TableGeometry
) -> tuple[tuple[float, float], float] | None:
    """A pose of ``spec`` whose footprint gap to ``target`` is in INTERFERING_GAP, clear of ``placed``."""
    centre = target.mean(axis=0)
    for _ in range(200):
        yaw = float(rng.uniform(-math.pi, math.pi))
        phi = float(rng.uniform(-math.pi, math.pi))
        gap = float(rng.uniform(*INTERFERING_GAP))
        direction = np.array([math.cos(phi), math.sin(phi)])
        lo, hi = 0.0, 0.5  # bisection on the distance along `direction` (the gap grows with it)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            probe = centre + mid * direction
            g = polygon_gap(footprint(spec.outline, (float(probe[0]), float(probe[1])), yaw), target)
            lo, hi = (mid, hi) if g < gap else (lo, mid)
        xy = centre + hi * direction
        poly = footprint(spec.outline, (float(xy[0]), float(xy[1])), yaw)
        if _in_region(poly, table) and all(polygon_gap(poly, q) >= MIN_GAP for q in placed):
            return (float(xy[0]), float(xy[1])), yaw
    return None


def _place_clear(
    spec: _Spec, target: FloatArray, placed: list[FloatArray], rng: np.random.Generator, table: TableGeometry
) -> tuple[tuple[float, float], float] | None:
    """A pose of ``spec`` at least CLEAR_GAP from ``target`` and MIN_GAP from everything ``placed``."""
    (x0, x1), (y0, y1) = OBSTACLE_REGION
    for _ in range(400):
        xy = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        yaw = float(rng.uniform(-math.pi, math.pi))
        poly = footprint(spec.outline, xy, yaw)
        if _in_region(poly, table) and polygon_gap(poly, target) >= CLEAR_GAP and all(polygon_gap(poly, q) >= MIN_GAP for q in placed):
            return xy, yaw
    return None


def build_table_world(
    client_id: int,
    *,
    seed: int,
    workspace: Workspace,
    target: str | None = None,
    obstacles: int | None = None,
    interfering: int | None = None,
    physics: PhysicsSettings | None = DEFAULT_PHYSICS,
    settle_s: float = 0.25,
) -> TableScene:
    """Build paper B's world in ``client_id``: the workspace's table and fixed boxes, the target and the obstacles, settled and asleep.

    Args:
        client_id: the pybullet client (its EGL renderer, if any, must be loaded already).
        seed: seeds every random choice.
        workspace: the static geometry: its table and fixed boxes (objects are not kept clear of the
            boxes); it must have no container (objects are placed on the open table).
        target: the target class (default: a random one of :data:`TABLE_CLASSES`).
        obstacles: number of obstacles (default: 3 to 5).
        interfering: how many of them interfere with the target's grasp (default: 1 or 2, at
            most ``obstacles``).
        physics: applied to the client first; None: keep the client's.
        settle_s: sim time stepped after placing (the objects start 1 mm above the table), s.

    Returns:
        The scene; ``objects[0]`` is the target.

    Raises:
        ValueError: an unknown target class, negative counts, more interfering than obstacles,
            a layout that does not fit (too many obstacles for the workspace), or a workspace with
            a container.
    """
    if workspace.container is not None:
        raise ValueError("the table world places its objects on an open table; this workspace has a container")
    if target is not None and target not in TABLE_CLASSES:
        raise ValueError(f"unknown target class {target!r}; expected one of {', '.join(TABLE_CLASSES)}")
    if obstacles is not None and obstacles < 0:
        raise ValueError(f"obstacles must be >= 0, got {obstacles}")
    if interfering is not None and interfering < 0:
        raise ValueError(f"interfering must be >= 0, got {interfering}")
    if obstacles is not None and interfering is not None and interfering > obstacles:
        raise ValueError(f"interfering ({interfering}) cannot exceed obstacles ({obstacles})")
    if physics is not None:
        configure_physics(client_id, physics)
    time_step = float(p.getPhysicsEngineParameters(physicsClientId=client_id)["fixedTimeStep"])
    rng = np.random.default_rng(seed)
    models = load_table_objects()
    target_cls = target or TABLE_CLASSES[int(rng.integers(len(TABLE_CLASSES)))]
    n_obstacles = obstacles if obstacles is not None else int(rng.integers(3, 6))
    n_interfering = min(n_obstacles, int(rng.integers(1, 3))) if interfering is None else interfering
    if n_interfering > n_obstacles:
        raise ValueError(f"interfering ({n_interfering}) cannot exceed obstacles ({n_obstacles})")

    outlines: dict[str, FloatArray] = {}
    target_model = models[target_cls]
    target_colour = next(iter(table_world.PALETTES[target_cls]))
    target_spec = _class_spec(target_model, target_colour, target_model.colour_rgb, outlines)
    others = [c for c in TABLE_CLASSES if c != target_cls]
    taller = [c for c in others if models[c].size_m[2] > target_model.size_m[2] + 0.01]

    def recoloured(cls: str) -> _Spec:
        palette = table_world.PALETTES[cls]
        colour = sorted(palette)[int(rng.integers(len(palette)))]
        return _class_spec(models[cls], colour, palette[colour], outlines)

    specs: list[tuple[_Spec, bool]] = []
    for _ in range(n_interfering):
        if taller:
            specs.append((recoloured(taller[int(rng.integers(len(taller)))]), True))
        else:
            specs.append((_box_spec(rng, target_model.size_m[2] + float(rng.uniform(0.03, 0.08))), True))
    specs += [(recoloured(others[int(rng.integers(len(others)))]), False) for _ in range(n_obstacles - n_interfering)]

    (tx0, tx1), (ty0, ty1) = TARGET_REGION
    target_xy = (float(rng.uniform(tx0, tx1)), float(rng.uniform(ty0, ty1)))
    target_yaw = float(rng.uniform(-math.pi, math.pi))
    target_poly = footprint(target_spec.outline, target_xy, target_yaw)
    placed = [target_poly]
    poses: list[tuple[tuple[float, float], float]] = [(target_xy, target_yaw)]
    for spec, near in specs:
        pose = (_place_near if near else _place_clear)(spec, target_poly, placed, rng, workspace.table)
        if pose is None:
            raise ValueError(
                f"cannot place {len(specs)} obstacles ({n_interfering} interfering) around a {target_cls} without overlaps; ask for fewer"
            )
        poses.append(pose)
        placed.append(footprint(spec.outline, *pose))

    table = table_world.build_table(client_id, workspace.table)
    fixed = table_world.build_fixed_boxes(client_id, workspace.obstacles)
    above = workspace.table.top_z + 0.001  # the objects start 1 mm above the table
    objects: list[SceneObject] = []
    interfering_ids: list[int] = []
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory(prefix="clutterbt-table-") as tmp:
        cache = table_world.ShapeCache(client_id, Path(tmp))
        for (spec, near), (xy, yaw) in zip([(target_spec, False), *specs], poses, strict=True):
            if spec.box_size is not None:
                made = table_world.create_box(client_id, spec.box_size, xy, yaw, spec.rgb, z=above)
            else:
                made = table_world.create_table_object(cache, models[spec.cls], xy, yaw, rgb=spec.rgb, z=above)
            k = counts.get(spec.cls, 0)
            counts[spec.cls] = k + 1
            objects.append(
                SceneObject(made.body_id, spec.kind, spec.cls, spec.cls, f"{spec.cls}_{k}", spec.colour, spec.rgb, made.com_offset, made.size_m)
            )
            if near:
                interfering_ids.append(made.body_id)
    for _ in range(max(1, round(settle_s / time_step))):
        p.stepSimulation(physicsClientId=client_id)
    for o in objects:
        p.changeDynamics(o.body_id, -1, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=client_id)
    return TableScene(static_bodies=(table, *fixed), objects=tuple(objects), target=objects[0].body_id, interfering=tuple(interfering_ids), seed=seed)
