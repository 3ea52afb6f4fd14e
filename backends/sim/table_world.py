"""Paper B's world in pybullet: the table and the table objects (apple, banana, cup, bottle) on it.

Frames and units: the world frame of :mod:`clutterbt.backends.workspace` (z up, origin on the table
top, x away from the robot), metres, kilograms. Every pybullet call names its client.

Bodies:

- the table: a static box of the workspace's :class:`~clutterbt.backends.workspace.TableGeometry`,
  its top face at ``top_z`` (also used by the bin world), and the workspace's fixed obstacle boxes
  (:func:`build_fixed_boxes`);
- a table object (:func:`create_table_object`): the class's visual mesh (normals smooth but for
  creases, :func:`crease_normals`), its
  collision shape as ``table.yaml`` says (``convex_hull``: the hull of the visual mesh's vertices;
  ``compound``: one convex hull per piece, so the cup stays open at the top), its mass, its centre
  of mass (a uniform solid filling the visual mesh) as the inertial frame, and the friction of
  :data:`FRICTION`; placed upright, the mesh frame's origin (the bottom centre) on the table.
  pybullet keeps at most 16 children in a compound and silently drops the rest (the cup has 17
  pieces): the first 16 go on the base, the others on fixed child links of
  :data:`EXTRA_LINK_MASS` (such a body is a reduced-coordinate multibody; the others are maximal-
  coordinate rigid bodies, whose contacts are cheaper);
- a box obstacle (:func:`create_box`): something taller than any of the four classes, for scenes
  whose interfering obstacles must be taller than a bottle.

pybullet reports a body's position as its centre of mass; :attr:`PlacedObject.com_offset` is where
that is in the object (mesh) frame, so ``T_world_object = T_world_com @ translate(-com_offset)``.

Colours: :data:`PALETTES` names a few colours per class (the first is ``table.yaml``'s); scenes
recolour obstacles from these (paper B's obstacles are a white and a pink cup).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeAlias

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..frames import yaw_quaternion
from ..table_objects import TableObjectModel
from ..workspace import FixedBox, TableGeometry

__all__ = [
    "BOX_DENSITY",
    "FIXED_BOX_RGBA",
    "FRICTION",
    "PALETTES",
    "TABLE_RGBA",
    "PlacedObject",
    "ShapeCache",
    "box_mesh",
    "build_fixed_boxes",
    "build_table",
    "crease_normals",
    "create_box",
    "create_table_object",
    "hidden_visual_shape",
    "smooth_normals",
    "visual_mesh_shape",
    "write_obj_with_normals",
]

FloatArray: TypeAlias = NDArray[np.float64]
IntArray: TypeAlias = NDArray[np.int64]
RGB: TypeAlias = tuple[float, float, float]

TABLE_RGBA: tuple[float, float, float, float] = (0.62, 0.60, 0.57, 1.0)
"""The table top's colour: a low-saturation grey, so no object colour's hue is near it."""

FIXED_BOX_RGBA: tuple[float, float, float, float] = (0.45, 0.45, 0.48, 1.0)
"""The colour of the workspace's fixed obstacle boxes: a dark grey."""

TABLE_FRICTION = 0.6
"""Lateral friction of the table top."""

FRICTION: Mapping[str, float] = {"apple": 0.8, "banana": 0.7, "cup": 0.5, "bottle": 0.5, "box": 0.6}
"""Lateral friction per class (the contact's coefficient is the product of both bodies')."""

ROLLING_FRICTION = 0.002
"""Rolling and spinning friction of table objects (keeps an apple from rolling forever)."""

MAX_COMPOUND_CHILDREN = 16
"""pybullet's limit on the children of one compound collision shape; it drops the rest silently."""

EXTRA_LINK_MASS = 1e-3
"""Mass (kg) of each fixed link carrying collision pieces beyond the first 16 (negligible)."""

BOX_DENSITY = 250.0
"""Density of box obstacles, kg/m^3 (a filled cardboard carton)."""

PALETTES: Mapping[str, Mapping[str, RGB]] = {
    "apple": {"red": (0.78, 0.10, 0.10), "green": (0.45, 0.72, 0.18)},
    "banana": {"yellow": (0.95, 0.85, 0.20), "ripe": (0.85, 0.70, 0.15)},
    "cup": {"white": (0.92, 0.92, 0.90), "pink": (0.95, 0.55, 0.70), "blue": (0.25, 0.45, 0.85)},
    "bottle": {"light_blue": (0.55, 0.75, 0.95), "green": (0.20, 0.55, 0.30), "brown": (0.50, 0.30, 0.15)},
    "box": {"cardboard": (0.72, 0.56, 0.36), "teal": (0.10, 0.55, 0.55), "orange": (0.95, 0.50, 0.10)},
}
"""Named colours (RGB in [0, 1]) per class; the first of each table class is its ``table.yaml`` colour."""


@dataclass(frozen=True)
class PlacedObject:
    """A body created by this module.

    Attributes:
        body_id: the pybullet body id.
        com_offset: (x, y, z) of the centre of mass in the object (mesh) frame, m.
        size_m: bounding-box extents (x, y, z) of the object in its own frame, m.
    """

    body_id: int
    com_offset: tuple[float, float, float]
    size_m: tuple[float, float, float]


@dataclass
class ShapeCache:
    """Collision and visual shapes already created in one client, reused across bodies of a scene.

    Shapes are per client: one cache belongs to one client (``client_id``) and one scene build.
    ``mesh_dir`` is where visual meshes are written (a temporary directory of the build).
    """

    client_id: int
    mesh_dir: Path
    collision: dict[str, list[int]] = field(default_factory=dict)
    visual: dict[tuple[str, RGB], int] = field(default_factory=dict)
    meshes: dict[str, tuple[FloatArray, IntArray]] = field(default_factory=dict)

    def mesh(self, model: TableObjectModel) -> tuple[FloatArray, IntArray]:
        """The class's visual mesh (vertices (N, 3) m, triangles (M, 3)), read once."""
        if model.name not in self.meshes:
            self.meshes[model.name] = model.load_mesh()
        return self.meshes[model.name]


def smooth_normals(vertices: FloatArray, triangles: IntArray) -> FloatArray:
    """Unit vertex normals (N, 3): the area-weighted mean of the normals of the triangles at each vertex."""
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    face = np.cross(b - a, c - a)  # length = 2 * area: area weighting for free
    normals = np.zeros_like(vertices)
    for i in range(3):
        np.add.at(normals, triangles[:, i], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    unit: FloatArray = np.divide(normals, length, out=np.tile([0.0, 0.0, 1.0], (len(vertices), 1)), where=length > 0)
    return unit


def crease_normals(vertices: FloatArray, triangles: IntArray, crease_deg: float = 40.0) -> tuple[FloatArray, IntArray, FloatArray]:
    """Render normals that are smooth across gentle bends and sharp across creases.

    Each triangle corner gets the area-weighted mean normal of the triangles at its vertex whose
    normals lie within ``crease_deg`` of its own; corners of one vertex with equal normals share a
    vertex again. A cup's rim and bottom edge stay sharp, an apple stays round.

    Returns:
        vertices (K, 3) m, triangles (M, 3) (same order and winding), unit normals (K, 3).
    """
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    face = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    unit = face / np.maximum(np.linalg.norm(face, axis=1, keepdims=True), 1e-30)
    cos_crease = math.cos(math.radians(crease_deg))
    around: list[list[int]] = [[] for _ in range(len(v))]
    for tri, corners in enumerate(t.tolist()):
        for corner in corners:
            around[corner].append(tri)
    out_v: list[FloatArray] = []
    out_n: list[FloatArray] = []
    index: dict[tuple[int, bytes], int] = {}
    new_t = np.empty_like(t)
    for tri, corners in enumerate(t.tolist()):
        for k, corner in enumerate(corners):
            near = [j for j in around[corner] if float(unit[j] @ unit[tri]) >= cos_crease]
            n = face[near].sum(axis=0)
            n = n / max(float(np.linalg.norm(n)), 1e-30)
            key = (corner, np.round(n, 6).tobytes())
            if key not in index:
                index[key] = len(out_v)
                out_v.append(v[corner])
                out_n.append(n)
            new_t[tri, k] = index[key]
    return np.array(out_v), new_t, np.array(out_n)


def write_obj_with_normals(path: Path, vertices: FloatArray, triangles: IntArray, normals: FloatArray) -> Path:
    """Write a triangle mesh with per-vertex normals as a Wavefront OBJ file (``f a/1/a b/1/b c/1/c``); returns ``path``."""
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in normals]
    lines.append("vt 0.5 0.5")  # one texture coordinate for all: without it the EGL plugin samples garbage
    lines += [f"f {a}/1/{a} {b}/1/{b} {c}/1/{c}" for a, b, c in (np.asarray(triangles, dtype=np.int64) + 1)]
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    return path


def visual_mesh_shape(client_id: int, directory: Path, vertices: FloatArray, triangles: IntArray, normals: FloatArray, rgba: Sequence[float]) -> int:
    """A visual shape of a triangle mesh (object frame, m), loaded from an OBJ file written into ``directory``.

    pybullet's EGL plugin renders only file meshes (not ``vertices=``/``indices=`` ones), so the mesh
    is written as OBJ, named by a hash of its content (a mesh used in several colours is written
    once; a path never names two different meshes, whatever pybullet caches by path). The file is
    read during the call: ``directory`` may be removed afterwards.

    Raises:
        RuntimeError: pybullet could not load the mesh.
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    t = np.ascontiguousarray(triangles, dtype=np.int64)
    digest = hashlib.sha1(v.tobytes() + t.tobytes(), usedforsecurity=False).hexdigest()[:20]
    path = directory / f"mesh-{digest}.obj"
    if not path.exists():
        write_obj_with_normals(path, v, t, np.asarray(normals, dtype=np.float64))
    shape = int(p.createVisualShape(p.GEOM_MESH, fileName=str(path), rgbaColor=list(rgba), physicsClientId=client_id))
    if shape < 0:
        raise RuntimeError(f"pybullet could not load the visual mesh {path}")
    return shape


def hidden_visual_shape(client_id: int) -> int:
    """A visual shape that renders as nothing: a 0.1 mm sphere (sub-pixel; put it inside a body).

    pybullet's renderers draw a link's *collision* shape when it has no visual shape, so the
    collision-only links of a body (bin tiles, a cup's extra pieces) get this one instead.
    """
    return int(p.createVisualShape(p.GEOM_SPHERE, radius=1e-4, rgbaColor=[0.0, 0.0, 0.0, 1.0], physicsClientId=client_id))


def build_table(client_id: int, geometry: TableGeometry, rgba: tuple[float, float, float, float] = TABLE_RGBA) -> int:
    """Create the table top in client ``client_id``: a static box whose top face is at ``geometry.top_z``.

    Returns:
        The table's body id.
    """
    half = [geometry.size_xy[0] / 2.0, geometry.size_xy[1] / 2.0, geometry.thickness / 2.0]
    collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
    visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba), physicsClientId=client_id)
    body = p.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=collision,
        baseVisualShapeIndex=visual,
        basePosition=[geometry.center_xy[0], geometry.center_xy[1], geometry.center_z],
        useMaximalCoordinates=True,
        flags=p.URDF_ENABLE_SLEEPING,
        physicsClientId=client_id,
    )
    p.changeDynamics(body, -1, lateralFriction=TABLE_FRICTION, physicsClientId=client_id)
    return int(body)


def build_fixed_boxes(client_id: int, boxes: Sequence[FixedBox], rgba: tuple[float, float, float, float] = FIXED_BOX_RGBA) -> tuple[int, ...]:
    """Create the workspace's fixed obstacle boxes in client ``client_id``: static, in order; their body ids (empty for none)."""
    bodies: list[int] = []
    for box in boxes:
        half = list(box.half_extents)
        collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(rgba), physicsClientId=client_id)
        body = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visual,
            basePosition=list(box.position),
            baseOrientation=list(box.quaternion),
            useMaximalCoordinates=True,
            flags=p.URDF_ENABLE_SLEEPING,
            physicsClientId=client_id,
        )
        p.changeDynamics(body, -1, lateralFriction=TABLE_FRICTION, physicsClientId=client_id)
        bodies.append(int(body))
    return tuple(bodies)


def _collision_shapes(model: TableObjectModel, cache: ShapeCache) -> list[int]:
    """The class's collision shape(s): one, or compounds of at most 16 pieces when it has more."""
    if model.name in cache.collision:
        return cache.collision[model.name]
    cid = cache.client_id
    if model.collision.kind == "convex_hull":
        vertices, _ = cache.mesh(model)
        shapes = [p.createCollisionShape(p.GEOM_MESH, vertices=vertices.tolist(), physicsClientId=cid)]
    else:
        # One convex hull per piece (a dynamic body's mesh is its hull), 16 to a compound.
        pieces = [str(path) for path in model.collision.pieces]
        chunks = [pieces[i : i + MAX_COMPOUND_CHILDREN] for i in range(0, len(pieces), MAX_COMPOUND_CHILDREN)]
        shapes = [p.createCollisionShapeArray(shapeTypes=[p.GEOM_MESH] * len(c), fileNames=c, physicsClientId=cid) for c in chunks]
    if min(shapes) < 0:
        raise RuntimeError(f"pybullet could not create the collision shape of {model.name!r}")
    cache.collision[model.name] = [int(s) for s in shapes]
    return cache.collision[model.name]


def _visual_shape(model: TableObjectModel, rgb: RGB, cache: ShapeCache) -> int:
    key = (model.name, rgb)
    if key not in cache.visual:
        vertices, triangles = cache.mesh(model)
        cache.visual[key] = visual_mesh_shape(cache.client_id, cache.mesh_dir, *crease_normals(vertices, triangles), [*rgb, 1.0])
    return cache.visual[key]


def create_table_object(
    cache: ShapeCache,
    model: TableObjectModel,
    xy: tuple[float, float],
    yaw: float,
    *,
    rgb: RGB | None = None,
    z: float = 0.0,
) -> PlacedObject:
    """Create one table object upright in ``cache.client_id``.

    Args:
        cache: the shapes of this client (filled as needed).
        model: the class.
        xy: world (x, y) of the mesh frame's origin (the bottom centre of its bounding box), m.
        yaw: rotation about the world z axis, rad.
        rgb: colour (default: the class's).
        z: world height of the mesh frame's origin (0: standing on the table), m.

    Returns:
        The body and its centre-of-mass offset in the object frame.
    """
    com = model.centre_of_mass_m()
    shapes = _collision_shapes(model, cache)
    extra = len(shapes) - 1
    body = p.createMultiBody(
        baseMass=model.mass_kg,
        baseCollisionShapeIndex=shapes[0],
        baseVisualShapeIndex=_visual_shape(model, rgb or model.colour_rgb, cache),
        basePosition=[xy[0], xy[1], z],
        baseOrientation=yaw_quaternion(yaw),
        baseInertialFramePosition=com.tolist(),
        linkMasses=[EXTRA_LINK_MASS] * extra,
        linkCollisionShapeIndices=shapes[1:],
        linkVisualShapeIndices=[hidden_visual_shape(cache.client_id)] * extra,
        linkPositions=[[0.0, 0.0, 0.0]] * extra,
        linkOrientations=[[0.0, 0.0, 0.0, 1.0]] * extra,
        linkInertialFramePositions=[[0.0, 0.0, 0.0]] * extra,
        linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * extra,
        linkParentIndices=[0] * extra,
        linkJointTypes=[p.JOINT_FIXED] * extra,
        linkJointAxis=[[0.0, 0.0, 1.0]] * extra,
        useMaximalCoordinates=extra == 0,
        flags=p.URDF_ENABLE_SLEEPING,
        physicsClientId=cache.client_id,
    )
    for link in range(-1, extra):
        p.changeDynamics(
            body,
            link,
            lateralFriction=FRICTION.get(model.name, 0.6),
            rollingFriction=ROLLING_FRICTION,
            spinningFriction=ROLLING_FRICTION,
            physicsClientId=cache.client_id,
        )
    p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=cache.client_id)
    return PlacedObject(int(body), (float(com[0]), float(com[1]), float(com[2])), model.size_m)


def box_mesh(size: tuple[float, float, float]) -> tuple[FloatArray, IntArray]:
    """A box's mesh in its object frame (origin at the bottom centre, z up): vertices (8, 3) m, triangles (12, 3), outward."""
    hx, hy, h = size[0] / 2.0, size[1] / 2.0, size[2]
    v = np.array([[x, y, z] for z in (0.0, h) for y in (-hy, hy) for x in (-hx, hx)], dtype=np.float64)
    t = np.array(
        [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]],
        dtype=np.int64,
    )
    return v, t


def create_box(client_id: int, size: tuple[float, float, float], xy: tuple[float, float], yaw: float, rgb: RGB, *, z: float = 0.0) -> PlacedObject:
    """Create a box obstacle standing on the table (object frame: bottom centre, z up).

    Args:
        client_id: the pybullet client.
        size: extents (x, y, z), m.
        xy: world (x, y) of the bottom centre, m.
        yaw: rotation about the world z axis, rad.
        rgb: colour.
        z: world height of the bottom, m.
    """
    half = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0]
    centre = [0.0, 0.0, half[2]]
    collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=centre, physicsClientId=client_id)
    visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=centre, rgbaColor=[*rgb, 1.0], physicsClientId=client_id)
    mass = BOX_DENSITY * size[0] * size[1] * size[2]
    body = p.createMultiBody(
        baseMass=mass,
        baseCollisionShapeIndex=collision,
        baseVisualShapeIndex=visual,
        basePosition=[xy[0], xy[1], z],
        baseOrientation=yaw_quaternion(yaw),
        baseInertialFramePosition=centre,
        useMaximalCoordinates=True,
        flags=p.URDF_ENABLE_SLEEPING,
        physicsClientId=client_id,
    )
    p.changeDynamics(body, -1, lateralFriction=FRICTION["box"], activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client_id)
    return PlacedObject(int(body), (0.0, 0.0, half[2]), size)
