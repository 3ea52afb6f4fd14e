"""Paper B's table-world object classes (apple, banana, cup, bottle): meshes, masses, sizes, grasps.

The data is ``objects/table.yaml`` and the OBJ files next to it (made by
``objects/make_table_meshes.py``). Every mesh is in metres, z up, with its origin at the centre of
the bottom of its bounding box (the object stands on z = 0 in its resting pose).

Pure Python (numpy, yaml); no pybullet. The simulation builds its bodies from these paths (a
compound collision shape from :attr:`CollisionHint.pieces`); perception and tests read the same.
"""

from __future__ import annotations

import importlib.resources
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeAlias, cast

import numpy as np
import yaml
from numpy.typing import NDArray

from .objectdb import mesh_volume_centroid

__all__ = ["CollisionHint", "TableObjectError", "TableObjectModel", "load_obj", "load_table_objects"]

FloatArray: TypeAlias = NDArray[np.float64]
IntArray: TypeAlias = NDArray[np.int64]
CollisionKind: TypeAlias = Literal["convex_hull", "compound"]


class TableObjectError(ValueError):
    """``table.yaml`` or one of its OBJ files is malformed; the message names the file and class."""


@dataclass(frozen=True)
class CollisionHint:
    """How to build an object's collision shape.

    Attributes:
        kind: ``convex_hull`` (the visual mesh's convex hull, what pybullet makes of a GEOM_MESH for
            a dynamic body) or ``compound`` (the union of ``pieces``).
        pieces: for ``compound``, the convex OBJ files (absolute paths, same frame as the mesh);
            empty for ``convex_hull``.
    """

    kind: CollisionKind
    pieces: tuple[Path, ...] = ()


@dataclass(frozen=True)
class TableObjectModel:
    """One object class of the table world.

    Attributes:
        name: the class name (the detector's label): ``apple``, ``banana``, ``cup``, ``bottle``.
        mesh_path: the visual mesh, an absolute path to a Wavefront OBJ file (metres, z up, origin at
            the bottom centre of its bounding box).
        mass_kg: mass in kg.
        colour_rgb: RGB, each in [0, 1].
        size_m: bounding-box extents (x, y, z) of the mesh in metres.
        grasp_width_m: the gripper opening across the object's grasp, metres.
        grasp_height_m: the height of that grasp above the object's bottom, metres.
        collision: how to build the collision shape.
    """

    name: str
    mesh_path: Path
    mass_kg: float
    colour_rgb: tuple[float, float, float]
    size_m: tuple[float, float, float]
    grasp_width_m: float
    grasp_height_m: float
    collision: CollisionHint

    def load_mesh(self) -> tuple[FloatArray, IntArray]:
        """The visual mesh: vertices (N, 3) metres, triangles (M, 3) int64 (see :func:`load_obj`)."""
        return load_obj(self.mesh_path)

    def collision_meshes(self) -> list[tuple[FloatArray, IntArray]]:
        """The collision pieces as meshes (the visual mesh alone for ``convex_hull``)."""
        if self.collision.kind == "convex_hull":
            return [self.load_mesh()]
        return [load_obj(p) for p in self.collision.pieces]

    def centre_of_mass_m(self) -> FloatArray:
        """(3,) centre of mass in the mesh frame, metres, for a uniform solid filling the visual mesh."""
        vertices, triangles = self.load_mesh()
        return mesh_volume_centroid(vertices, triangles)[1]


def load_obj(path: str | Path) -> tuple[FloatArray, IntArray]:
    """Read a Wavefront OBJ file's vertices and faces (polygons are fan-triangulated).

    Returns:
        vertices: float64 (N, 3), in the file's units (metres here).
        triangles: int64 (M, 3), 0-based vertex indices, in the file's winding.

    Raises:
        TableObjectError: a line cannot be parsed or a face references a missing vertex.
        OSError: the file cannot be read.
    """
    vertices: list[list[float]] = []
    triangles: list[list[int]] = []
    for number, line in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), start=1):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        try:
            if parts[0] == "v":
                vertices.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
                triangles += [[idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1)]
        except ValueError:
            raise TableObjectError(f"{path}:{number}: cannot parse {line!r}") from None
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if t.size and (t.min() < 0 or t.max() >= len(v)):
        raise TableObjectError(f"{path}: a face references a vertex that does not exist ({len(v)} vertices)")
    return v, t


def load_table_objects(path: str | Path | None = None) -> dict[str, TableObjectModel]:
    """Load the table-world classes (default: the shipped ``objects/table.yaml``), by name.

    Mesh and piece paths are resolved relative to the YAML file and checked to exist.

    Raises:
        TableObjectError: the file is malformed (the message names the file and the class).
        OSError: the file cannot be read.
    """
    if path is None:
        resource = importlib.resources.files(__package__ or "clutterbt.backends").joinpath("objects", "table.yaml")
        if not isinstance(resource, Path):
            raise TableObjectError(f"the table objects must be installed as files, not in {resource!r}")
        file = resource
    else:
        file = Path(path)
    try:
        raw = yaml.safe_load(file.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise TableObjectError(f"{file}: not valid YAML: {exc}") from None
    if not isinstance(raw, Mapping) or not isinstance(raw.get("objects"), Mapping):
        raise TableObjectError(f"{file}: expected a mapping with an 'objects' mapping")
    if raw.get("format", 1) != 1:
        raise TableObjectError(f"{file}: unsupported format {raw.get('format')!r} (expected 1)")
    base = file.resolve().parent
    models: dict[str, TableObjectModel] = {}
    for name, entry in cast(Mapping[str, Any], raw["objects"]).items():
        models[str(name)] = _parse_model(str(name), entry, base, f"{file}: {name}")
    return models


def _parse_model(name: str, entry: object, base: Path, where: str) -> TableObjectModel:
    if not isinstance(entry, Mapping):
        raise TableObjectError(f"{where}: expected a mapping")
    e = cast(Mapping[str, Any], entry)

    def key(k: str) -> Any:
        if k not in e:
            raise TableObjectError(f"{where}: missing key {k!r}")
        return e[k]

    def positive(k: str) -> float:
        value = key(k)
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise TableObjectError(f"{where}: {k} must be a positive number, got {value!r}")
        return float(value)

    def triple(k: str, lo: float, hi: float) -> tuple[float, float, float]:
        value = key(k)
        if not (
            isinstance(value, list)
            and len(value) == 3
            and all(isinstance(x, int | float) and not isinstance(x, bool) and lo <= x <= hi for x in value)
        ):
            raise TableObjectError(f"{where}: {k} must be 3 numbers in [{lo}, {hi}], got {value!r}")
        return (float(value[0]), float(value[1]), float(value[2]))

    def existing(rel: object) -> Path:
        p = (base / str(rel)).resolve()
        if not p.is_file():
            raise TableObjectError(f"{where}: file {rel} not found (looked for {p})")
        return p

    collision = key("collision")
    if not isinstance(collision, Mapping) or collision.get("kind") not in ("convex_hull", "compound"):
        raise TableObjectError(f"{where}: collision must be {{kind: convex_hull}} or {{kind: compound, pieces: [...]}}, got {collision!r}")
    kind = cast(CollisionKind, collision["kind"])
    pieces_raw = collision.get("pieces", [])
    if kind == "compound" and not (isinstance(pieces_raw, list) and pieces_raw):
        raise TableObjectError(f"{where}: a compound collision needs a non-empty list of pieces")
    if kind == "convex_hull" and pieces_raw:
        raise TableObjectError(f"{where}: a convex_hull collision takes no pieces")
    return TableObjectModel(
        name=name,
        mesh_path=existing(key("mesh")),
        mass_kg=positive("mass_kg"),
        colour_rgb=triple("colour", 0.0, 1.0),
        size_m=triple("size_m", 1e-4, 10.0),
        grasp_width_m=positive("grasp_width_m"),
        grasp_height_m=positive("grasp_height_m"),
        collision=CollisionHint(kind, tuple(existing(p) for p in pieces_raw)),
    )
