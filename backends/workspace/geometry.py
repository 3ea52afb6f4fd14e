"""The workspace description: a backend's fixed surroundings, as frozen, validated data.

World frame: z up, x away from the robot, y to its left; metres. The shipped worlds put the origin
on the table top below the robot's base (``top_z = 0``), but nothing here assumes it: every height
is a world z. Paper A measures its container "in advance"; a :class:`Workspace` holds those
measurements, and those of everything else that does not move: the table, fixed obstacles and where
the cameras are mounted.

Every class checks its fields on construction and raises :class:`WorkspaceError` naming the field
(``radius: must be > 0, got -0.1``); :mod:`.files` adds the file and the section
(``bin.yaml: container.radius: must be > 0, got -0.1``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["BinGeometry", "CameraMount", "FixedBox", "TableGeometry", "Workspace", "WorkspaceError"]

FloatArray = NDArray[np.float64]

RIGID_TOLERANCE = 1e-6
"""How far a camera mount's rotation may be from orthonormal (per entry of R^T R - I), and a box's quaternion from unit length."""


class WorkspaceError(ValueError):
    """A workspace description that is not valid.

    Attributes:
        field: the dotted path of the offending field (``container.radius``, ``cameras[0].link``);
            empty for the description as a whole.
        message: what is wrong with it.
        source: the file it was read from, or None.
    """

    def __init__(self, field: str, message: str, source: str | None = None) -> None:
        self.field = field
        self.message = message
        self.source = source
        where = ": ".join(part for part in (source, field) if part)
        super().__init__(f"{where}: {message}" if where else message)

    def within(self, prefix: str) -> WorkspaceError:
        """The same error one level down: its field under ``prefix`` (``radius`` -> ``container.radius``)."""
        field = f"{prefix}.{self.field}" if self.field and not self.field.startswith("[") else f"{prefix}{self.field}"
        return WorkspaceError(field, self.message, self.source)

    def in_file(self, source: str) -> WorkspaceError:
        """The same error, naming the file it came from."""
        return WorkspaceError(self.field, self.message, source)


# ----------------------------------------------------------------------------------------------
# Field checks (each raises WorkspaceError naming the field)
# ----------------------------------------------------------------------------------------------


def _finite(field: str, value: float) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise WorkspaceError(field, f"must be a finite number, got {value!r}")


def _positive(field: str, value: float) -> None:
    _finite(field, value)
    if value <= 0.0:
        raise WorkspaceError(field, f"must be > 0, got {value!r}")


def _vector(field: str, value: Sequence[float], n: int) -> None:
    if not isinstance(value, tuple) or len(value) != n:
        raise WorkspaceError(field, f"must be {n} numbers, got {value!r}")
    for i, v in enumerate(value):
        _finite(f"{field}[{i}]", v)


def _name(field: str, value: str) -> None:
    if not isinstance(value, str) or not value.strip():
        raise WorkspaceError(field, f"must be a non-empty name, got {value!r}")


# ----------------------------------------------------------------------------------------------
# The parts
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TableGeometry:
    """The table top: a box whose top face is horizontal at ``top_z``.

    Attributes:
        center_xy: (x, y) of the top face's centre, world, m.
        size_xy: (length along x, width along y) of the top face, m.
        thickness: of the top, m (it extends from ``top_z - thickness`` up to ``top_z``).
        top_z: world height of the top face, m.
    """

    center_xy: tuple[float, float]
    size_xy: tuple[float, float]
    thickness: float
    top_z: float

    def __post_init__(self) -> None:
        _vector("center_xy", self.center_xy, 2)
        _vector("size_xy", self.size_xy, 2)
        for i, v in enumerate(self.size_xy):
            _positive(f"size_xy[{i}]", v)
        _positive("thickness", self.thickness)
        _finite("top_z", self.top_z)

    @property
    def center_z(self) -> float:
        """World height of the top's centre (half its thickness below the top face), m."""
        return self.top_z - self.thickness / 2.0

    def on_top(self, xy: NDArray[np.float64], margin: float = 0.0) -> NDArray[np.bool_]:
        """Which points ``xy`` (N, 2), world, m, lie over the table top, at least ``margin`` m inside its edges."""
        pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2) - np.asarray(self.center_xy)
        half = np.asarray(self.size_xy) / 2.0 - margin
        over: NDArray[np.bool_] = np.all(np.abs(pts) <= half, axis=1)
        return over


@dataclass(frozen=True)
class BinGeometry:
    """A container: a part-sphere bowl standing on the table (paper A's).

    Attributes:
        center_xy: (x, y) of the bowl's axis in the world, m.
        bottom_z: world height of the inner surface's lowest point, m.
        radius: radius of the sphere the inner surface is part of, m.
        depth: from the inner bottom to the rim, m (0 < depth <= radius: at most a hemisphere).
        wall: wall thickness, m (the outside's lowest point is ``bottom_z - wall``).
    """

    center_xy: tuple[float, float]
    bottom_z: float
    radius: float
    depth: float
    wall: float

    def __post_init__(self) -> None:
        _vector("center_xy", self.center_xy, 2)
        _finite("bottom_z", self.bottom_z)
        _positive("radius", self.radius)
        _positive("depth", self.depth)
        if self.depth > self.radius:
            raise WorkspaceError("depth", f"must be at most the radius ({self.radius!r}: a bowl no deeper than a hemisphere), got {self.depth!r}")
        _positive("wall", self.wall)

    @property
    def sphere_center(self) -> NDArray[np.float64]:
        """Centre (3,) of the inner sphere, world, m."""
        return np.array([self.center_xy[0], self.center_xy[1], self.bottom_z + self.radius])

    @property
    def rim_z(self) -> float:
        """World height of the rim, m."""
        return self.bottom_z + self.depth

    @property
    def rim_radius(self) -> float:
        """Radius of the rim circle (the inner surface's edge), m."""
        return math.sqrt(self.radius**2 - (self.radius - self.depth) ** 2)

    @property
    def outer_rim_radius(self) -> float:
        """Radius of the wall's outer edge at the rim's height, m."""
        return math.sqrt((self.radius + self.wall) ** 2 - (self.radius - self.depth) ** 2)

    def inner_surface_z(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """Height (N,) of the inner surface below points ``xy`` (N, 2), world, m; NaN outside the rim circle."""
        pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        r2 = np.sum((pts - np.asarray(self.center_xy)) ** 2, axis=1)
        z = self.sphere_center[2] - np.sqrt(np.maximum(self.radius**2 - r2, 0.0))
        return np.where(r2 <= self.rim_radius**2, z, np.nan)

    def contains(self, points: NDArray[np.float64], margin: float = 0.0) -> NDArray[np.bool_]:
        """Which points (N, 3), world, m, lie inside the bowl's volume (inside the sphere, below the rim + ``margin``)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        inside_sphere = np.linalg.norm(pts - self.sphere_center, axis=1) <= self.radius + margin
        inside: NDArray[np.bool_] = inside_sphere & (pts[:, 2] <= self.rim_z + margin) & (pts[:, 2] >= self.bottom_z - margin)
        return inside


@dataclass(frozen=True)
class FixedBox:
    """A fixed obstacle: a box that never moves (a pillar, a wall, a shelf, a second robot's base).

    Attributes:
        name: unique among the workspace's obstacles; collision reports name it.
        size: (3,) full lengths along the box's own x, y, z axes, m.
        position: (3,) the box's centre, world, m.
        quaternion: (4,) its orientation ``(x, y, z, w)`` in the world, unit length.
    """

    name: str
    size: tuple[float, float, float]
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        _name("name", self.name)
        _vector("size", self.size, 3)
        for i, v in enumerate(self.size):
            _positive(f"size[{i}]", v)
        _vector("position", self.position, 3)
        _vector("quaternion", self.quaternion, 4)
        norm = math.sqrt(sum(v * v for v in self.quaternion))
        if abs(norm - 1.0) > RIGID_TOLERANCE:
            raise WorkspaceError("quaternion", f"must have unit length (x, y, z, w), got length {norm:.6g}")

    @property
    def half_extents(self) -> tuple[float, float, float]:
        """Half of :attr:`size`, m."""
        return (self.size[0] / 2.0, self.size[1] / 2.0, self.size[2] / 2.0)


Matrix4Rows = tuple[
    tuple[float, float, float, float], tuple[float, float, float, float], tuple[float, float, float, float], tuple[float, float, float, float]
]
"""A 4x4 homogeneous transform as four rows (hashable and immutable, unlike an array)."""


@dataclass(frozen=True)
class CameraMount:
    """Where a camera is: fixed in the world, or carried by a robot link.

    Exactly one of ``T_world_camera`` and ``link`` is given. The camera frame is the optical frame
    (z forward, x image right, y image down), as :class:`~clutterbt.backends.types.RGBDFrame`'s.

    Attributes:
        name: the camera's name (the backend's ``cameras`` key); unique in the workspace.
        T_world_camera: four rows of the 4x4 pose of a fixed camera's optical frame in the world
            (rotation orthonormal and right-handed, last row ``0 0 0 1``), m; None for a carried camera.
        link: the robot link (URDF) whose frame is the camera's optical frame; None for a fixed camera.
    """

    name: str
    T_world_camera: Matrix4Rows | None = None
    link: str | None = None

    def __post_init__(self) -> None:
        _name("name", self.name)
        if (self.T_world_camera is None) == (self.link is None):
            raise WorkspaceError("", f"camera {self.name!r}: give exactly one of T_world_camera (a fixed camera) and link (a carried one)")
        if self.link is not None:
            _name("link", self.link)
        if self.T_world_camera is not None:
            _rigid("T_world_camera", self.T_world_camera)

    @property
    def fixed(self) -> bool:
        """Whether the camera is fixed in the world (else a robot link carries it)."""
        return self.T_world_camera is not None

    def pose(self) -> FloatArray:
        """A new 4x4 float64 array of a fixed camera's ``T_world_camera``; ValueError for a carried camera (its pose is the link's)."""
        if self.T_world_camera is None:
            raise ValueError(f"camera {self.name!r} is carried by link {self.link!r}: its pose is the link's, not the workspace's")
        return np.array(self.T_world_camera, dtype=np.float64)


def _rigid(field: str, rows: Matrix4Rows) -> None:
    if not isinstance(rows, tuple) or len(rows) != 4 or any(not isinstance(r, tuple) or len(r) != 4 for r in rows):
        raise WorkspaceError(field, f"must be 4 rows of 4 numbers, got {rows!r}")
    for i, row in enumerate(rows):
        for j, v in enumerate(row):
            _finite(f"{field}[{i}][{j}]", v)
    matrix = np.array(rows, dtype=np.float64)
    if not np.array_equal(matrix[3], [0.0, 0.0, 0.0, 1.0]):
        raise WorkspaceError(field, f"last row must be [0, 0, 0, 1], got {list(rows[3])}")
    rotation = matrix[:3, :3]
    if np.max(np.abs(rotation.T @ rotation - np.eye(3))) > RIGID_TOLERANCE or np.linalg.det(rotation) <= 0.0:
        raise WorkspaceError(field, "its rotation (the upper-left 3x3) must be orthonormal and right-handed")


@dataclass(frozen=True)
class Workspace:
    """A backend's fixed surroundings in the world frame (see the module docstring).

    Attributes:
        table: the table top everything stands on.
        container: the container the objects are in (paper A's bowl), or None (paper B's table).
        obstacles: fixed obstacle boxes, names unique.
        cameras: camera mounts, names unique.
    """

    table: TableGeometry
    container: BinGeometry | None = None
    obstacles: tuple[FixedBox, ...] = ()
    cameras: tuple[CameraMount, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.table, TableGeometry):
            raise WorkspaceError("table", f"must be a TableGeometry, got {type(self.table).__name__}")
        if self.container is not None:
            if not isinstance(self.container, BinGeometry):
                raise WorkspaceError("container", f"must be a BinGeometry or None, got {type(self.container).__name__}")
            _check_on_table(self.container, self.table)
        _unique_names("obstacles", self.obstacles, FixedBox)
        _unique_names("cameras", self.cameras, CameraMount)

    def camera(self, name: str) -> CameraMount:
        """The camera mount ``name``; KeyError naming the mounts there are."""
        for mount in self.cameras:
            if mount.name == name:
                return mount
        raise KeyError(f"the workspace has no camera {name!r} (cameras: {', '.join(m.name for m in self.cameras) or 'none'})")


def _unique_names(label: str, items: tuple[FixedBox, ...] | tuple[CameraMount, ...], kind: type[FixedBox] | type[CameraMount]) -> None:
    """``items`` is a tuple of ``kind`` whose names are unique."""
    if not isinstance(items, tuple):
        raise WorkspaceError(label, f"must be a tuple of {kind.__name__}, got {type(items).__name__}")
    seen: set[str] = set()
    for i, item in enumerate(items):
        if not isinstance(item, kind):
            raise WorkspaceError(f"{label}[{i}]", f"must be a {kind.__name__}, got {type(item).__name__}")
        if item.name in seen:
            raise WorkspaceError(f"{label}[{i}].name", f"{item.name!r} is used twice")
        seen.add(item.name)


def _check_on_table(container: BinGeometry, table: TableGeometry) -> None:
    """The container stands on the table: its outside's bottom not below the top face, its outer rim over the top."""
    outside_bottom = container.bottom_z - container.wall
    if outside_bottom < table.top_z - 1e-9:
        raise WorkspaceError(
            "container.bottom_z",
            f"the bowl's outside reaches down to z = {outside_bottom:g} (bottom_z - wall), below the table top at {table.top_z:g}",
        )
    r = container.outer_rim_radius
    cx, cy = container.center_xy
    corners = np.array([[cx - r, cy - r], [cx + r, cy + r], [cx - r, cy + r], [cx + r, cy - r]])
    if not bool(np.all(table.on_top(corners))):
        raise WorkspaceError(
            "container.center_xy", f"the bowl (outer rim radius {r:.3f} m about {container.center_xy}) does not fit on the table top"
        )
