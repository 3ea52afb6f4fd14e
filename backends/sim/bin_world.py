"""The static geometry of paper A's world in pybullet: the table and the part-sphere bin on it.

Frames and units: the world frame of :mod:`clutterbt.backends.workspace` (z up, origin on the table
top, x away from the robot), metres. Every pybullet call names its client (``physicsClientId``).

Collision: the bowl is a set of thin boxes ("tiles"), each tangent to the inner sphere at its
centre, so block-bowl contacts are cheap box-box (or box-hull, box-cylinder) pairs and the inner
surface is exact at every tile centre:

- a square cap tile at the bottom (polar angle ``theta < theta_0``, measured at the sphere centre
  from straight down);
- ``BinTiling.rings`` latitude rings of equal polar angle ``d_theta`` between ``theta_0 = d_theta / 2``
  and the rim's ``theta_max = acos((radius - depth) / radius)`` (53.1 degrees for the shipped bin),
  each ring cut into as many tiles as make them at most ``BinTiling.tile_width`` wide at the ring's
  upper edge (at least 6), neighbouring rings staggered by half a tile;
- a ring of ``BinTiling.rim_tiles`` flat tiles capping the wall's top edge, their top face at ``rim_z``.

Every tile is enlarged by ``BinTiling.overlap`` so neighbours overlap and no seam opens between
them; a flat tile of size ``s`` departs from the sphere by at most ``s**2 / (8 R)`` (the sagitta:
0.8 mm for 4 cm tiles on the 0.25 m sphere; rays from above hit the collision surface within
2 mm of the true sphere). Tiles are ``BinTiling.thickness`` thick, extending outwards from the inner
surface (thicker than the 5 mm visual wall, so a falling block cannot tunnel through in one
1/240 s step). **Resolution shipped** (:data:`DEFAULT_TILING`): 8 rings of tiles at most 4 cm
wide (2.9 cm along the meridian), 1 cap + 162 ring + 32 rim tiles = 195 boxes. A coarser tiling
barely changes the physics cost (measured: 62 boxes step a stirred 30-block pile as fast as 195),
so the finer, truer surface is kept.

pybullet keeps at most 16 children per compound (and silently drops the rest), so the tiles are
split among 13 static bodies (:func:`build_bin`), created with ``URDF_ENABLE_SLEEPING`` so that
resting blocks against them cost nothing per step.

Visual: one smooth triangle mesh of revolution (inner sphere, flat rim annulus, outer sphere of
radius ``radius + wall``; 64 segments around, 16 steps per spherical arc, 4096 triangles), with
per-vertex normals, loaded from an OBJ file (the EGL plugin renders only file meshes).
"""

from __future__ import annotations

import itertools
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TypeAlias

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..frames import matrix_to_quaternion
from ..workspace import BinGeometry, TableGeometry
from .table_world import TABLE_RGBA, build_table, hidden_visual_shape, visual_mesh_shape

__all__ = [
    "BIN_RGBA",
    "DEFAULT_TILING",
    "TABLE_RGBA",
    "BinTiling",
    "BinWorldBodies",
    "Tile",
    "bin_tiles",
    "bin_visual_mesh",
    "build_bin",
    "build_bin_statics",
    "build_table",
]

FloatArray: TypeAlias = NDArray[np.float64]
IntArray: TypeAlias = NDArray[np.int64]

BIN_RGBA: tuple[float, float, float, float] = (0.86, 0.86, 0.84, 1.0)
"""The bin's colour: off-white, like the paper's container."""

MAX_COMPOUND_CHILDREN = 16
"""pybullet's limit on the children of one compound collision shape (``createCollisionShapeArray``)."""

STATIC_FRICTION = 0.6
"""Lateral friction of the table and the bin (painted wood / plastic)."""


@dataclass(frozen=True)
class BinTiling:
    """The resolution of the bin's collision tiling (see the module docstring).

    Attributes:
        rings: number of latitude rings between the bottom cap and the rim.
        tile_width: largest tangential width of a ring tile at its ring's upper edge, m.
        overlap: factor every tile is enlarged by so neighbours overlap (> 1).
        thickness: collision thickness of a tile, outwards from the inner surface, m.
        rim_tiles: number of tiles of the rim ring.
    """

    rings: int = 8
    tile_width: float = 0.04
    overlap: float = 1.08
    thickness: float = 0.012
    rim_tiles: int = 32


DEFAULT_TILING = BinTiling()
"""The shipped resolution: 8 rings, tiles at most 4 cm wide, 32 rim tiles (195 boxes)."""


@dataclass(frozen=True)
class Tile:
    """One collision box of the bin.

    Attributes:
        half_extents: (3,) half sizes along the tile's own x (tangential), y (meridional or radial
            for rim tiles) and z (thickness), m.
        position: (3,) centre of the box in the world, m.
        quaternion: (4,) orientation ``(x, y, z, w)`` of the box in the world; its +z axis points
            into the bowl (towards the sphere centre) for wall tiles, up for rim tiles.
    """

    half_extents: tuple[float, float, float]
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]


@dataclass(frozen=True)
class BinWorldBodies:
    """Body ids of the static bodies of the bin world (in one pybullet client).

    Attributes:
        table: the table top (a static box, its top face at the workspace's ``top_z``).
        bin: the bowl's body with the visual mesh (its id in segmentation masks), the first of ``bin_parts``.
        bin_parts: every body of the bowl (static compounds of tiles, see :func:`build_bin`).
    """

    table: int
    bin: int
    bin_parts: tuple[int, ...]

    @property
    def static_bodies(self) -> tuple[int, ...]:
        """All static body ids: the table, then the bowl's parts (the visual one first)."""
        return (self.table, *self.bin_parts)


def _frame_quaternion(x: FloatArray, y: FloatArray, z: FloatArray) -> tuple[float, float, float, float]:
    rotation = np.stack([x, y, z], axis=1)
    q = matrix_to_quaternion(rotation)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def bin_tiles(geometry: BinGeometry, tiling: BinTiling = DEFAULT_TILING) -> list[Tile]:
    """The collision boxes approximating ``geometry``'s inner surface and rim (world frame).

    Pure function (no pybullet). Order: the bottom cap, the rings from the bottom up, the rim.
    """
    centre = geometry.sphere_center
    radius = geometry.radius
    half_t = tiling.thickness / 2.0
    theta_max = math.acos((geometry.radius - geometry.depth) / geometry.radius)
    d_theta = theta_max / (tiling.rings + 0.5)
    theta_0 = d_theta / 2.0
    tiles: list[Tile] = []

    # Bottom cap: a square tangent at the lowest point; half size R tan(theta_0) covers the cap's circle.
    half_cap = radius * math.tan(theta_0) * tiling.overlap
    bottom = centre + np.array([0.0, 0.0, -(radius + half_t)])
    tiles.append(Tile((half_cap, half_cap, half_t), (float(bottom[0]), float(bottom[1]), float(bottom[2])), (0.0, 0.0, 0.0, 1.0)))

    for i in range(tiling.rings):
        theta_lo = theta_0 + i * d_theta
        theta_hi = theta_lo + d_theta
        theta_c = 0.5 * (theta_lo + theta_hi)
        n = max(6, math.ceil(2.0 * math.pi * radius * math.sin(theta_hi) / tiling.tile_width))
        half_length = radius * math.tan(d_theta / 2.0) * tiling.overlap
        # Horizontal distance from the axis of the tile's upper corners (on the tangent plane).
        rho = radius * math.sin(theta_c) + half_length * math.cos(theta_c)
        half_width = rho * math.tan(math.pi / n) * tiling.overlap
        for j in range(n):
            phi = 2.0 * math.pi * (j + 0.5 * (i % 2)) / n
            d = np.array([math.sin(theta_c) * math.cos(phi), math.sin(theta_c) * math.sin(phi), -math.cos(theta_c)])
            z_axis = -d
            x_axis = np.array([-math.sin(phi), math.cos(phi), 0.0])
            y_axis = np.cross(z_axis, x_axis)
            pos = centre + d * (radius + half_t)
            tiles.append(
                Tile(
                    (half_width, half_length, half_t),
                    (float(pos[0]), float(pos[1]), float(pos[2])),
                    _frame_quaternion(x_axis, y_axis, z_axis),
                )
            )

    # Rim: flat boxes whose top face is the rim plane, spanning the wall's top edge radially.
    r_in = geometry.rim_radius
    r_out = math.sqrt((radius + geometry.wall) ** 2 - (radius - geometry.depth) ** 2)
    half_radial = max(r_out - r_in, geometry.wall) / 2.0 * tiling.overlap
    half_height = geometry.wall / 2.0
    r_mid = 0.5 * (r_in + r_out)
    n_rim = tiling.rim_tiles
    half_width = (r_mid + half_radial) * math.tan(math.pi / n_rim) * tiling.overlap
    for j in range(n_rim):
        phi = 2.0 * math.pi * (j + 0.5) / n_rim
        radial = np.array([math.cos(phi), math.sin(phi), 0.0])
        x_axis = np.array([-math.sin(phi), math.cos(phi), 0.0])
        pos = np.array([geometry.center_xy[0], geometry.center_xy[1], geometry.rim_z - half_height]) + radial * r_mid
        tiles.append(
            Tile(
                (half_width, half_radial, half_height),
                (float(pos[0]), float(pos[1]), float(pos[2])),
                _frame_quaternion(x_axis, np.cross(np.array([0.0, 0.0, 1.0]), x_axis), np.array([0.0, 0.0, 1.0])),
            )
        )
    return tiles


def bin_visual_mesh(geometry: BinGeometry, segments: int = 64, arc_steps: int = 16) -> tuple[FloatArray, IntArray, FloatArray]:
    """A smooth closed triangle mesh of the bowl, in the bowl's frame (origin at ``(center_xy, 0)``: heights are world z).

    The profile runs from the inner bottom (pole) up the inner sphere to the rim, across the flat
    rim annulus and down the outer sphere (radius + wall) to the outer bottom (pole); it is revolved
    ``segments`` times about z, each spherical arc in ``arc_steps`` steps.

    Returns:
        vertices: float64 (N, 3), m.
        triangles: int64 (M, 3), counter-clockwise seen from the side the normals point to.
        normals: float64 (N, 3) unit vertex normals (into the bowl on the inner surface, outwards on
            the outer one, up on the rim; rim-edge vertices are duplicated so the rim stays flat).
    """
    r_in, r_out = geometry.radius, geometry.radius + geometry.wall
    cz = geometry.bottom_z + geometry.radius  # sphere centre height in the bowl frame (world z)
    theta_in = math.acos((geometry.radius - geometry.depth) / r_in)
    theta_out = math.acos((geometry.radius - geometry.depth) / r_out)
    # Profile points (r, z) with normals (nr, nz), as separate strips so the rim edges stay sharp.
    strips: list[list[tuple[float, float, float, float]]] = []
    inner = []
    for k in range(arc_steps + 1):
        t = theta_in * k / arc_steps
        inner.append((r_in * math.sin(t), cz - r_in * math.cos(t), -math.sin(t), math.cos(t)))
    strips.append(inner)
    rim_z = geometry.rim_z
    strips.append([(r_in * math.sin(theta_in), rim_z, 0.0, 1.0), (r_out * math.sin(theta_out), rim_z, 0.0, 1.0)])
    outer = []
    for k in range(arc_steps, -1, -1):
        t = theta_out * k / arc_steps
        outer.append((r_out * math.sin(t), cz - r_out * math.cos(t), math.sin(t), -math.cos(t)))
    strips.append(outer)

    vertices: list[tuple[float, float, float]] = []
    normals: list[tuple[float, float, float]] = []
    triangles: list[tuple[int, int, int]] = []
    phis = [2.0 * math.pi * s / segments for s in range(segments)]
    for strip in strips:
        rows: list[list[int]] = []
        for r, z, nr, nz in strip:
            if r < 1e-12:  # a pole: one vertex
                vertices.append((0.0, 0.0, z))
                normals.append((0.0, 0.0, nz))
                rows.append([len(vertices) - 1] * segments)
                continue
            row = []
            for phi in phis:
                vertices.append((r * math.cos(phi), r * math.sin(phi), z))
                normals.append((nr * math.cos(phi), nr * math.sin(phi), nz))
                row.append(len(vertices) - 1)
            rows.append(row)
        for a, b in itertools.pairwise(rows):
            for s in range(segments):
                s1 = (s + 1) % segments
                for tri in ((a[s], b[s], b[s1]), (a[s], b[s1], a[s1])):
                    if len(set(tri)) == 3:
                        triangles.append(tri)
    v = np.asarray(vertices, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    tris: IntArray = np.asarray(triangles, dtype=np.int64)
    # Orient every triangle so its right-hand normal agrees with its vertices' normals.
    face_n = np.cross(v[tris[:, 1]] - v[tris[:, 0]], v[tris[:, 2]] - v[tris[:, 0]])
    flip = np.einsum("ij,ij->i", face_n, n[tris].sum(axis=1)) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    return v, tris, n


def build_bin(
    client_id: int,
    geometry: BinGeometry,
    tiling: BinTiling = DEFAULT_TILING,
    rgba: tuple[float, float, float, float] = BIN_RGBA,
) -> tuple[int, ...]:
    """Create the bowl in client ``client_id``: static bodies of tiles, the first with the smooth visual mesh.

    A compound shape holds at most :data:`MAX_COMPOUND_CHILDREN` boxes, so the tiles are split into
    compounds of 16, each the collision shape of one static body (the shipped tiling: 13 bodies).
    Separate bodies, not links of one: pybullet reports contacts and ray hits on the links of a
    maximal-coordinate body with body id -1, and reduced-coordinate (multibody) contacts cost ~3x
    more. The first body carries the visual mesh, the others a hidden visual (pybullet would draw
    their tiles otherwise): segmentation masks show the bowl as the first id. Every body's frame is
    at ``(center_xy, 0)`` (on the bowl's axis, at world z = 0: the mesh's heights are world heights), unrotated; all may sleep, so resting
    blocks cost nothing (``URDF_ENABLE_SLEEPING``: without it a static body is always active and
    every resting block's contacts with it are recomputed each step).

    Returns:
        The bin's body ids, the one with the visual mesh first.
    """
    origin = np.array([geometry.center_xy[0], geometry.center_xy[1], 0.0])
    tiles = bin_tiles(geometry, tiling)
    chunks = [tiles[i : i + MAX_COMPOUND_CHILDREN] for i in range(0, len(tiles), MAX_COMPOUND_CHILDREN)]
    with tempfile.TemporaryDirectory(prefix="clutterbt-bin-") as tmp:
        visual = visual_mesh_shape(client_id, Path(tmp), *bin_visual_mesh(geometry), rgba)
    hidden = hidden_visual_shape(client_id)
    bodies: list[int] = []
    for k, chunk in enumerate(chunks):
        shape = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_BOX] * len(chunk),
            halfExtents=[list(t.half_extents) for t in chunk],
            collisionFramePositions=[(np.asarray(t.position) - origin).tolist() for t in chunk],
            collisionFrameOrientations=[list(t.quaternion) for t in chunk],
            physicsClientId=client_id,
        )
        body = p.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=shape,
            baseVisualShapeIndex=visual if k == 0 else hidden,
            basePosition=origin.tolist(),
            useMaximalCoordinates=True,
            flags=p.URDF_ENABLE_SLEEPING,
            physicsClientId=client_id,
        )
        p.changeDynamics(body, -1, lateralFriction=STATIC_FRICTION, physicsClientId=client_id)
        bodies.append(int(body))
    return tuple(bodies)


def build_bin_statics(client_id: int, geometry: BinGeometry, table: TableGeometry, tiling: BinTiling = DEFAULT_TILING) -> BinWorldBodies:
    """Create the table and the bin in client ``client_id``; returns their body ids."""
    table_id = build_table(client_id, table)
    parts = build_bin(client_id, geometry, tiling)
    return BinWorldBodies(table=table_id, bin=parts[0], bin_parts=parts)
