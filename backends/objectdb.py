"""Paper A's object database (Sec. III-A): surface models, object models, their solids and meshes.

The database is data (``objects/blocks.yaml``); this module loads and validates it and derives what
perception and the simulation need from the *same* file:

- :func:`load_blocks` -> :class:`ObjectDatabase` (surface models, object models, colours).
- :func:`face_adjacency`: which faces of an object model touch (what Eq. 5's pair term counts over;
  the probabilities of Eq. 4-5 themselves are identification's:
  :mod:`clutterbt.skills.find_in_bin.perception.priors`).
- :func:`mesh`: a closed, outward-oriented triangle mesh of an object's solid, in metres, in the
  object frame (origin at the centre of mass), each triangle labelled with its surface id (or face).
- :func:`face_frames`: per face, its centre, outward normal and in-plane axes, in the same frame.

Size parameters of the generic shapes (millimetres, what perception fits and compares within 10 mm):

- ``rectangle``: (long edge, short edge), sorted.
- ``triangle``: (base, height): base is the longest side, height the altitude onto it.
- ``circle``: (diameter, diameter).
- ``cylinder``: (diameter, length along the axis) of the curved surface.

Virtual models: a cylindrical surface is sometimes seen as two planes. Each virtual surface model is
one of those planes (a rectangle spanning 90 degrees of arc: (length, diameter / sqrt 2), sorted), and
each virtual object model is its real object with the cylindrical face replaced by two such planes.
Virtual models are counted like real ones in P(O_m, S_m) (they are models the scene can match); a
probability over object models is turned into one over real objects by identification's ``fold_virtual``.

Pure Python (numpy, yaml); no pybullet. Nothing here mutates its inputs.
"""

from __future__ import annotations

import importlib.resources
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal, TypeAlias, cast

import numpy as np
import yaml
from numpy.typing import NDArray

from .frames import unit

__all__ = [
    "SHAPES",
    "BoxSolid",
    "CylinderSolid",
    "FaceFrame",
    "ObjectDatabase",
    "ObjectDatabaseError",
    "ObjectModel",
    "PrismSolid",
    "Solid",
    "SurfaceModel",
    "face_adjacency",
    "face_frames",
    "load_blocks",
    "mesh",
    "mesh_volume_centroid",
]

FloatArray: TypeAlias = NDArray[np.float64]
IntArray: TypeAlias = NDArray[np.int64]
Shape: TypeAlias = Literal["rectangle", "triangle", "circle", "cylinder"]
RGB: TypeAlias = tuple[float, float, float]

SHAPES: tuple[Shape, ...] = ("rectangle", "triangle", "circle", "cylinder")
"""The generic surface shapes: three planar ones and the cylindrical one."""

GEOMETRY_TOLERANCE_MM = 0.5
"""How closely a solid's face must reproduce the size parameters of the surface model it names."""

_MM = 1e-3


class ObjectDatabaseError(ValueError):
    """The object database file (or a model built by hand) is inconsistent; the message says where."""


# --------------------------------------------------------------------------------------------------
# Models


@dataclass(frozen=True)
class SurfaceModel:
    """One surface model of Fig. 5.

    Attributes:
        id: the model's number (1-based, as in the paper).
        shape: the generic shape: ``rectangle``, ``triangle``, ``circle`` (planar) or ``cylinder``.
        size_mm: the shape's two size parameters in millimetres (see the module docstring).
        virtual: whether this is a virtual plane standing for a cylindrical surface.
        stands_for: for a virtual surface, the id of the cylindrical surface it stands for.
        note: where the surface occurs (free text).
    """

    id: int
    shape: Shape
    size_mm: tuple[float, float]
    virtual: bool = False
    stands_for: int | None = None
    note: str = ""

    @property
    def planar(self) -> bool:
        """Whether the surface is a plane (everything but ``cylinder``)."""
        return self.shape != "cylinder"

    def area_mm2(self) -> float:
        """The surface's area in mm^2 (a cylinder's is its full curved surface, pi * d * length)."""
        a, b = self.size_mm
        if self.shape == "rectangle":
            return a * b
        if self.shape == "triangle":
            return 0.5 * a * b
        if self.shape == "circle":
            return math.pi * a * a / 4.0
        return math.pi * a * b


@dataclass(frozen=True)
class BoxSolid:
    """A rectangular block centred at the origin; faces in the order +x, -x, +y, -y, +z, -z.

    Attributes:
        size_mm: edge lengths along x, y, z in millimetres.
    """

    size_mm: tuple[float, float, float]

    @property
    def face_count(self) -> int:
        """Number of faces (6)."""
        return 6

    def volume_m3(self) -> float:
        """Analytic volume in m^3."""
        x, y, z = self.size_mm
        return x * y * z * _MM**3


@dataclass(frozen=True)
class PrismSolid:
    """A triangular prism: a counter-clockwise triangle in the x-y plane extruded along z.

    The object frame has its origin at the centre of mass (the triangle's centroid, mid-length).
    Faces: +z cap, -z cap, then side i from profile vertex i to vertex i+1 (i = 0, 1, 2).

    Attributes:
        profile_mm: the triangle's three vertices (x, y) in millimetres, counter-clockwise; any
            origin (the solid is re-centred).
        length_mm: the extrusion length along z in millimetres.
    """

    profile_mm: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
    length_mm: float

    @property
    def face_count(self) -> int:
        """Number of faces (5)."""
        return 5

    def profile_area_mm2(self) -> float:
        """Signed area of the profile in mm^2 (positive when counter-clockwise)."""
        (x0, y0), (x1, y1), (x2, y2) = self.profile_mm
        return 0.5 * ((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))

    def volume_m3(self) -> float:
        """Analytic volume in m^3."""
        return abs(self.profile_area_mm2()) * self.length_mm * _MM**3


@dataclass(frozen=True)
class CylinderSolid:
    """A solid circular cylinder, axis z, centred at the origin; faces +z circle, -z circle, side.

    Attributes:
        diameter_mm: diameter in millimetres.
        length_mm: length along the axis in millimetres.
        segments: facets of the mesh around the axis (vertices lie on the true circle).
    """

    diameter_mm: float
    length_mm: float
    segments: int = 32

    @property
    def face_count(self) -> int:
        """Number of faces (3)."""
        return 3

    def volume_m3(self) -> float:
        """Analytic volume in m^3 (of the true cylinder, not the faceted mesh)."""
        return math.pi * (0.5 * self.diameter_mm) ** 2 * self.length_mm * _MM**3


Solid: TypeAlias = BoxSolid | PrismSolid | CylinderSolid


@dataclass(frozen=True)
class ObjectModel:
    """One object model of Fig. 5: a solid and the surface model of each of its faces.

    Attributes:
        id: the model's number (1-based, as in the paper).
        name: a short name (``cube``, ``wedge``...).
        faces: the surface model id of each face, in the solid's face order; for a virtual model,
            its real object's faces with the cylindrical face replaced by two virtual planes.
        solid: the geometry (a virtual model shares its real object's solid).
        virtual: whether this is a virtual model (a cylinder seen as planes).
        stands_for: for a virtual model, the id of the real object model it stands for.
        colours: names (keys of :attr:`ObjectDatabase.colours`) the object may come in.
    """

    id: int
    name: str
    faces: tuple[int, ...]
    solid: Solid
    virtual: bool = False
    stands_for: int | None = None
    colours: tuple[str, ...] = ()

    def volume_m3(self) -> float:
        """The solid's analytic volume in m^3."""
        return self.solid.volume_m3()

    def mass_kg(self, density_kg_m3: float) -> float:
        """The mass in kg of the solid made of a material of the given density (kg/m^3)."""
        return self.solid.volume_m3() * density_kg_m3


@dataclass(frozen=True)
class ObjectDatabase:
    """Surface models, object models and colours, validated on construction.

    Attributes:
        surfaces: surface models by id (real ones and virtual ones).
        objects: object models by id (real ones and virtual ones).
        colours: RGB in [0, 1] by colour name.
        density_kg_m3: the blocks' material density (kg/m^3), for masses.
        source: where the database came from (a file path), named in error messages.

    Raises:
        ObjectDatabaseError: on an unknown surface or colour, a bad size, a face whose geometry does
            not match its surface model, or a virtual model that does not fit its real one.
    """

    surfaces: Mapping[int, SurfaceModel]
    objects: Mapping[int, ObjectModel]
    colours: Mapping[str, RGB]
    density_kg_m3: float = 700.0
    source: str = "<memory>"
    # the colour sub-databases, made on first use: the probability tables perception memoises per
    # database object are only reused if the same sub-database comes back for a colour
    _in_colour: dict[str, ObjectDatabase] = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "surfaces", MappingProxyType(dict(sorted(self.surfaces.items()))))
        object.__setattr__(self, "objects", MappingProxyType(dict(sorted(self.objects.items()))))
        object.__setattr__(self, "colours", MappingProxyType(dict(self.colours)))
        _validate(self)

    @property
    def real_surfaces(self) -> tuple[SurfaceModel, ...]:
        """The real (non-virtual) surface models, by id."""
        return tuple(s for s in self.surfaces.values() if not s.virtual)

    @property
    def real_objects(self) -> tuple[ObjectModel, ...]:
        """The real (non-virtual) object models, by id."""
        return tuple(o for o in self.objects.values() if not o.virtual)

    def real_object_id(self, object_id: int) -> int:
        """The real object a model stands for: itself when real, ``stands_for`` when virtual."""
        model = self.objects[object_id]
        return model.stands_for if model.stands_for is not None else model.id

    def in_colour(self, name: str) -> ObjectDatabase:
        """The database of the object models that come in colour ``name``, with every surface model.

        Eq. 4-5's P(O_m, S_m) counts a surface "over all model objects"; a detected surface of a
        known colour can only belong to a model made in that colour, so counting over those models
        is the same rule on the database a coloured scene has (paper A's scenes were one colour).
        A virtual model comes in its real object's colours. The same object is returned on every
        call for a colour.

        Raises:
            KeyError: ``name`` is not one of :attr:`colours`.
        """
        if name not in self.colours:
            raise KeyError(f"unknown colour {name!r} (known: {', '.join(self.colours)})")
        cache = self._in_colour
        if name not in cache:
            objects = {oid: o for oid, o in self.objects.items() if name in o.colours}
            cache[name] = ObjectDatabase(self.surfaces, objects, self.colours, self.density_kg_m3, f"{self.source} (colour {name})")
        return cache[name]

    def colour_rgb(self, name: str) -> RGB:
        """The RGB (each in [0, 1]) of a colour name."""
        return self.colours[name]


# --------------------------------------------------------------------------------------------------
# Loading


def load_blocks(path: str | Path | None = None) -> ObjectDatabase:
    """Load and validate a block database (default: the shipped ``objects/blocks.yaml``).

    Raises:
        ObjectDatabaseError: the file is malformed or inconsistent (the message names the file and
            the model).
        OSError: the file cannot be read.
    """
    if path is None:
        resource = importlib.resources.files(__package__ or "clutterbt.backends").joinpath("objects", "blocks.yaml")
        text, source = resource.read_text(encoding="utf-8"), str(resource)
    else:
        text, source = Path(path).read_text(encoding="utf-8"), str(path)
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ObjectDatabaseError(f"{source}: not valid YAML: {exc}") from None
    return _parse(raw, source)


def _parse(raw: object, source: str) -> ObjectDatabase:
    top = _mapping(raw, f"{source}: top level")
    if top.get("format", 1) != 1:
        raise ObjectDatabaseError(f"{source}: unsupported format {top.get('format')!r} (expected 1)")
    colours: dict[str, RGB] = {}
    for name, value in _mapping(top.get("colours", {}), f"{source}: colours").items():
        rgb = _floats(value, 3, f"{source}: colour {name!r}")
        if not all(0.0 <= c <= 1.0 for c in rgb):
            raise ObjectDatabaseError(f"{source}: colour {name!r}: RGB components must be in [0, 1], got {list(rgb)}")
        colours[str(name)] = (rgb[0], rgb[1], rgb[2])

    surfaces: dict[int, SurfaceModel] = {}
    for i, item in enumerate(_list(top.get("surfaces"), f"{source}: surfaces")):
        where = f"{source}: surfaces[{i}]"
        entry = _mapping(item, where)
        sid = _int(_key(entry, "id", where), f"{where}: id")
        where = f"{source}: surface {sid}"
        if sid in surfaces:
            raise ObjectDatabaseError(f"{where}: duplicate id")
        shape = _key(entry, "shape", where)
        if shape not in SHAPES:
            raise ObjectDatabaseError(f"{where}: unknown shape {shape!r} (expected one of {', '.join(SHAPES)})")
        size = _floats(_key(entry, "size_mm", where), 2, f"{where}: size_mm")
        stands_for = entry.get("stands_for")
        surfaces[sid] = SurfaceModel(
            id=sid,
            shape=cast(Shape, shape),
            size_mm=(size[0], size[1]),
            virtual=_bool(entry.get("virtual", False), f"{where}: virtual"),
            stands_for=None if stands_for is None else _int(stands_for, f"{where}: stands_for"),
            note=str(entry.get("note", "")),
        )

    objects: dict[int, ObjectModel] = {}
    pending_virtual: list[tuple[int, str, tuple[int, ...], int, tuple[str, ...] | None, str]] = []
    for i, item in enumerate(_list(top.get("objects"), f"{source}: objects")):
        where = f"{source}: objects[{i}]"
        entry = _mapping(item, where)
        oid = _int(_key(entry, "id", where), f"{where}: id")
        name = str(_key(entry, "name", where))
        where = f"{source}: object {oid} ({name})"
        if oid in objects or any(p[0] == oid for p in pending_virtual):
            raise ObjectDatabaseError(f"{where}: duplicate id")
        faces = tuple(_int(f, f"{where}: faces") for f in _list(_key(entry, "faces", where), f"{where}: faces"))
        colour_list = entry.get("colours")
        colour_names = None if colour_list is None else tuple(str(c) for c in _list(colour_list, f"{where}: colours"))
        if _bool(entry.get("virtual", False), f"{where}: virtual"):
            if "solid" in entry:
                raise ObjectDatabaseError(f"{where}: a virtual object model takes its real object's solid; remove 'solid'")
            real = _int(_key(entry, "stands_for", where), f"{where}: stands_for")
            pending_virtual.append((oid, name, faces, real, colour_names, where))
            continue
        if "stands_for" in entry:
            raise ObjectDatabaseError(f"{where}: only a virtual object model stands for another")
        solid = _parse_solid(_key(entry, "solid", where), f"{where}: solid")
        objects[oid] = ObjectModel(oid, name, faces, solid, virtual=False, colours=colour_names or ())
    for oid, name, faces, real, colour_names, where in pending_virtual:
        if real not in objects:
            raise ObjectDatabaseError(f"{where}: stands_for {real} is not a real object model")
        base = objects[real]
        objects[oid] = ObjectModel(
            oid, name, faces, base.solid, virtual=True, stands_for=real, colours=base.colours if colour_names is None else colour_names
        )

    density = _float(top.get("density_kg_m3", 700.0), f"{source}: density_kg_m3")
    return ObjectDatabase(surfaces, objects, colours, density_kg_m3=density, source=source)


def _parse_solid(raw: object, where: str) -> Solid:
    entry = _mapping(raw, where)
    kind = _key(entry, "kind", where)
    if kind == "box":
        x, y, z = _floats(_key(entry, "size_mm", where), 3, f"{where}: size_mm")
        return BoxSolid((x, y, z))
    if kind == "prism":
        points = _list(_key(entry, "profile_mm", where), f"{where}: profile_mm")
        if len(points) != 3:
            raise ObjectDatabaseError(f"{where}: profile_mm must have 3 vertices (a triangular prism), got {len(points)}")
        p = [_floats(q, 2, f"{where}: profile_mm") for q in points]
        length = _float(_key(entry, "length_mm", where), f"{where}: length_mm")
        return PrismSolid(((p[0][0], p[0][1]), (p[1][0], p[1][1]), (p[2][0], p[2][1])), length)
    if kind == "cylinder":
        segments = _int(entry.get("segments", 32), f"{where}: segments")
        return CylinderSolid(
            _float(_key(entry, "diameter_mm", where), f"{where}: diameter_mm"),
            _float(_key(entry, "length_mm", where), f"{where}: length_mm"),
            segments,
        )
    raise ObjectDatabaseError(f"{where}: unknown kind {kind!r} (expected box, prism or cylinder)")


def _key(entry: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in entry:
        raise ObjectDatabaseError(f"{where}: missing key {key!r}")
    return entry[key]


def _mapping(raw: object, where: str) -> Mapping[str, Any]:
    if not isinstance(raw, Mapping):
        raise ObjectDatabaseError(f"{where}: expected a mapping, got {type(raw).__name__}")
    return cast(Mapping[str, Any], raw)


def _list(raw: object, where: str) -> list[Any]:
    if not isinstance(raw, list):
        raise ObjectDatabaseError(f"{where}: expected a list, got {type(raw).__name__}")
    return raw


def _int(raw: object, where: str) -> int:
    if isinstance(raw, bool) or not isinstance(raw, int):
        raise ObjectDatabaseError(f"{where}: expected an integer, got {raw!r}")
    return raw


def _bool(raw: object, where: str) -> bool:
    if not isinstance(raw, bool):
        raise ObjectDatabaseError(f"{where}: expected true or false, got {raw!r}")
    return raw


def _float(raw: object, where: str) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise ObjectDatabaseError(f"{where}: expected a number, got {raw!r}")
    return float(raw)


def _floats(raw: object, n: int, where: str) -> tuple[float, ...]:
    values = _list(raw, where)
    if len(values) != n:
        raise ObjectDatabaseError(f"{where}: expected {n} numbers, got {len(values)}")
    return tuple(_float(v, where) for v in values)


# --------------------------------------------------------------------------------------------------
# Validation


def _validate(db: ObjectDatabase) -> None:
    src = db.source
    if not (math.isfinite(db.density_kg_m3) and db.density_kg_m3 > 0):
        raise ObjectDatabaseError(f"{src}: density_kg_m3 must be positive, got {db.density_kg_m3}")
    for name, rgb in db.colours.items():
        if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
            raise ObjectDatabaseError(f"{src}: colour {name!r}: expected 3 RGB components in [0, 1], got {rgb}")
    for sid, s in db.surfaces.items():
        _validate_surface(db, sid, s)
    for oid, o in db.objects.items():
        where = f"{src}: object {oid} ({o.name})"
        if o.id != oid:
            raise ObjectDatabaseError(f"{where}: keyed as {oid} but its id is {o.id}")
        if not o.faces:
            raise ObjectDatabaseError(f"{where}: has no faces")
        for k, f in enumerate(o.faces):
            if f not in db.surfaces:
                raise ObjectDatabaseError(f"{where}: face {k} references unknown surface {f} (known: {', '.join(map(str, db.surfaces))})")
        for c in o.colours:
            if c not in db.colours:
                raise ObjectDatabaseError(f"{where}: unknown colour {c!r} (known: {', '.join(db.colours)})")
        if o.virtual:
            _validate_virtual_object(db, o, where)
        else:
            if o.stands_for is not None:
                raise ObjectDatabaseError(f"{where}: only a virtual object model stands for another")
            _validate_solid_faces(db, o, where)


def _validate_surface(db: ObjectDatabase, sid: int, s: SurfaceModel) -> None:
    where = f"{db.source}: surface {sid}"
    if s.id != sid:
        raise ObjectDatabaseError(f"{where}: keyed as {sid} but its id is {s.id}")
    if s.shape not in SHAPES:
        raise ObjectDatabaseError(f"{where}: unknown shape {s.shape!r} (expected one of {', '.join(SHAPES)})")
    a, b = s.size_mm
    if not all(math.isfinite(v) and v > 0 for v in (a, b)):
        raise ObjectDatabaseError(f"{where}: size_mm must be two positive numbers, got {list(s.size_mm)}")
    if s.shape == "rectangle" and a < b:
        raise ObjectDatabaseError(f"{where}: a rectangle's size_mm is [long edge, short edge], got {list(s.size_mm)}")
    if s.shape == "triangle" and b > a * math.sqrt(3.0) / 2.0 + 1e-9:
        raise ObjectDatabaseError(
            f"{where}: a triangle's size_mm is [longest side, altitude onto it]; the altitude cannot exceed sqrt(3)/2 of the base, got {list(s.size_mm)}"
        )
    if s.shape == "circle" and abs(a - b) > 1e-9:
        raise ObjectDatabaseError(f"{where}: a circle's size_mm is [diameter, diameter], got {list(s.size_mm)}")
    if not s.virtual:
        if s.stands_for is not None:
            raise ObjectDatabaseError(f"{where}: only a virtual surface model stands for another")
        return
    if s.stands_for is None or s.stands_for not in db.surfaces:
        raise ObjectDatabaseError(f"{where}: a virtual surface needs stands_for, the id of a known cylindrical surface (got {s.stands_for})")
    real = db.surfaces[s.stands_for]
    if real.virtual or real.shape != "cylinder":
        raise ObjectDatabaseError(
            f"{where}: stands_for {real.id} must be a real cylindrical surface, it is a {'virtual ' if real.virtual else ''}{real.shape}"
        )
    if s.shape != "rectangle":
        raise ObjectDatabaseError(f"{where}: a virtual plane is a rectangle, got {s.shape}")
    chord = real.size_mm[0] / math.sqrt(2.0)
    expected = tuple(sorted((real.size_mm[1], chord), reverse=True))
    if not _sizes_close(s.size_mm, expected):
        raise ObjectDatabaseError(
            f"{where}: a plane spanning 90 degrees of cylinder {real.id} is {_fmt(expected)} mm (length, diameter/sqrt 2), got {_fmt(s.size_mm)}"
        )


def _validate_solid_faces(db: ObjectDatabase, o: ObjectModel, where: str) -> None:
    solid = o.solid
    if isinstance(solid, BoxSolid):
        dims: tuple[float, ...] = solid.size_mm
    elif isinstance(solid, PrismSolid):
        dims = (solid.length_mm,)
        area = solid.profile_area_mm2()
        if area <= 0:
            raise ObjectDatabaseError(
                f"{where}: the prism's profile must be a counter-clockwise, non-degenerate triangle (signed area {area:.3g} mm^2)"
            )
    else:
        dims = (solid.diameter_mm, solid.length_mm)
        if solid.segments < 8:
            raise ObjectDatabaseError(f"{where}: a cylinder needs at least 8 segments, got {solid.segments}")
    if not all(math.isfinite(v) and v > 0 for v in dims):
        raise ObjectDatabaseError(f"{where}: the solid's dimensions must be positive, got {list(dims)}")
    if len(o.faces) != solid.face_count:
        raise ObjectDatabaseError(f"{where}: a {_kind(solid)} has {solid.face_count} faces but {len(o.faces)} are listed")
    for face in _geometry(solid).faces:
        model = db.surfaces[o.faces[face.index]]
        if model.virtual:
            raise ObjectDatabaseError(
                f"{where}: face {face.index} ({face.label}) is a virtual surface {model.id}; only virtual object models have virtual faces"
            )
        if face.shape != model.shape or not _sizes_close(face.size_mm, model.size_mm):
            raise ObjectDatabaseError(
                f"{where}: face {face.index} ({face.label}) is a {face.shape} {_fmt(face.size_mm)} mm but surface {model.id} is a {model.shape} {_fmt(model.size_mm)} mm"
            )


def _validate_virtual_object(db: ObjectDatabase, o: ObjectModel, where: str) -> None:
    if o.stands_for is None or o.stands_for not in db.objects or db.objects[o.stands_for].virtual:
        raise ObjectDatabaseError(f"{where}: stands_for {o.stands_for} is not a real object model")
    real = db.objects[o.stands_for]
    if not any(db.surfaces[f].virtual for f in o.faces):
        raise ObjectDatabaseError(f"{where}: a virtual object model needs at least one virtual surface")
    expected = sorted(_expected_virtual_faces(db, real))
    if sorted(o.faces) != expected:
        raise ObjectDatabaseError(
            f"{where}: faces must be those of object {real.id} with each cylindrical face replaced by two of its virtual planes, i.e. {expected}, got {sorted(o.faces)}"
        )


def _expected_virtual_faces(db: ObjectDatabase, real: ObjectModel) -> list[int]:
    stand_ins = {s.stands_for: s.id for s in db.surfaces.values() if s.virtual}
    faces: list[int] = []
    for f in real.faces:
        faces.extend([stand_ins[f]] * 2 if f in stand_ins else [f])
    return faces


def _sizes_close(a: Sequence[float], b: Sequence[float]) -> bool:
    return all(abs(x - y) <= GEOMETRY_TOLERANCE_MM for x, y in zip(a, b, strict=True))


def _fmt(size: Sequence[float]) -> str:
    return "x".join(f"{v:.2f}" for v in size)


def _kind(solid: Solid) -> str:
    return {BoxSolid: "box", PrismSolid: "prism", CylinderSolid: "cylinder"}[type(solid)]


# --------------------------------------------------------------------------------------------------
# Geometry: faces and meshes of a solid, in millimetres, centred at the centre of mass


@dataclass(frozen=True)
class _Face:
    index: int
    label: str
    shape: Shape
    size_mm: tuple[float, float]
    centre: FloatArray
    normal: FloatArray
    u: FloatArray
    v: FloatArray


@dataclass(frozen=True)
class _Geometry:
    vertices: FloatArray  # (N, 3) mm
    triangles: IntArray  # (M, 3)
    triangle_face: IntArray  # (M,) face index
    faces: tuple[_Face, ...]


def _planar_face(index: int, label: str, corners: FloatArray) -> _Face:
    """A planar face from its polygon (k, 3), counter-clockwise seen from outside (k = 3 or 4)."""
    k = len(corners)
    normal = unit(np.cross(corners[1] - corners[0], corners[2] - corners[1]))
    edges = [corners[(i + 1) % k] - corners[i] for i in range(k)]
    lengths = [float(np.linalg.norm(e)) for e in edges]
    if k == 4:
        longest = int(np.argmax(lengths))  # first of the longest: ties keep the first edge
        u = unit(edges[longest])
        return _Face(index, label, "rectangle", (max(lengths[:2]), min(lengths[:2])), corners.mean(axis=0), normal, u, np.cross(normal, u))
    base_i = int(np.argmax(lengths))
    base = lengths[base_i]
    area = 0.5 * float(np.linalg.norm(np.cross(edges[0], -edges[2])))
    u = unit(edges[base_i])
    v = np.cross(normal, u)
    apex = corners[(base_i + 2) % 3]
    if float(np.dot(apex - corners[base_i], v)) < 0:  # v points from the base to the apex
        u, v = -u, -v
    return _Face(index, label, "triangle", (base, 2.0 * area / base), corners.mean(axis=0), normal, u, v)


def _geometry(solid: Solid) -> _Geometry:
    if isinstance(solid, BoxSolid):
        return _box_geometry(solid)
    if isinstance(solid, PrismSolid):
        return _prism_geometry(solid)
    return _cylinder_geometry(solid)


def _from_polygons(vertices: FloatArray, polygons: Sequence[tuple[int, Sequence[int]]], faces: tuple[_Face, ...]) -> _Geometry:
    """Fan-triangulate convex polygons (face index, vertex indices counter-clockwise from outside)."""
    tris: list[tuple[int, int, int]] = []
    owner: list[int] = []
    for face_index, poly in polygons:
        for i in range(1, len(poly) - 1):
            tris.append((poly[0], poly[i], poly[i + 1]))
            owner.append(face_index)
    return _Geometry(vertices, np.asarray(tris, dtype=np.int64), np.asarray(owner, dtype=np.int64), faces)


def _box_geometry(solid: BoxSolid) -> _Geometry:
    half = 0.5 * np.asarray(solid.size_mm, dtype=np.float64)
    signs = np.array([[sx, sy, sz] for sx in (-1.0, 1.0) for sy in (-1.0, 1.0) for sz in (-1.0, 1.0)])
    vertices = signs * half  # vertex 4*ix + 2*iy + iz
    polygons: list[tuple[int, list[int]]] = []
    faces: list[_Face] = []
    labels = ("+x", "-x", "+y", "-y", "+z", "-z")
    for index, label in enumerate(labels):
        axis, sign = index // 2, (1.0 if index % 2 == 0 else -1.0)
        normal = np.zeros(3)
        normal[axis] = sign
        a = np.zeros(3)
        a[(axis + 1) % 3] = 1.0  # a x b = normal, b the remaining axis
        b = np.cross(normal, a)
        on_face = [i for i in range(8) if signs[i, axis] == sign]
        centre = normal * half

        def angle(i: int, a: FloatArray = a, b: FloatArray = b, centre: FloatArray = centre) -> float:
            d = vertices[i] - centre
            return math.atan2(float(np.dot(d, b)), float(np.dot(d, a)))

        poly = sorted(on_face, key=angle)
        polygons.append((index, poly))
        faces.append(_planar_face(index, label, vertices[poly]))
    return _from_polygons(vertices, polygons, tuple(faces))


def _prism_geometry(solid: PrismSolid) -> _Geometry:
    profile = np.asarray(solid.profile_mm, dtype=np.float64)
    profile = profile - profile.mean(axis=0)  # a triangle's centroid is its vertices' mean
    h = 0.5 * solid.length_mm
    bottom = np.column_stack([profile, np.full(3, -h)])
    top = np.column_stack([profile, np.full(3, h)])
    vertices = np.vstack([bottom, top])  # bottom 0..2, top 3..5
    polygons: list[tuple[int, list[int]]] = [(0, [3, 4, 5]), (1, [0, 2, 1])]
    for i in range(3):
        j = (i + 1) % 3
        polygons.append((2 + i, [i, j, 3 + j, 3 + i]))
    labels = ("+z cap", "-z cap", "side 0", "side 1", "side 2")
    faces = tuple(_planar_face(index, labels[index], vertices[poly]) for index, poly in polygons)
    return _from_polygons(vertices, polygons, faces)


def _cylinder_geometry(solid: CylinderSolid) -> _Geometry:
    n = solid.segments
    r, h = 0.5 * solid.diameter_mm, 0.5 * solid.length_mm
    theta = 2.0 * np.pi * np.arange(n) / n
    ring = np.column_stack([r * np.cos(theta), r * np.sin(theta)])
    vertices = np.vstack([np.column_stack([ring, np.full(n, -h)]), np.column_stack([ring, np.full(n, h)]), [[0.0, 0.0, h], [0.0, 0.0, -h]]])
    top_c, bottom_c = 2 * n, 2 * n + 1
    tris: list[tuple[int, int, int]] = []
    owner: list[int] = []
    for k in range(n):
        m = (k + 1) % n
        tris += [(top_c, n + k, n + m), (bottom_c, m, k), (k, m, n + m), (k, n + m, n + k)]
        owner += [0, 1, 2, 2]
    x, _y, z = np.eye(3)
    d = solid.diameter_mm
    faces = (
        _Face(0, "+z circle", "circle", (d, d), np.array([0.0, 0.0, h]), z, x, np.cross(z, x)),
        _Face(1, "-z circle", "circle", (d, d), np.array([0.0, 0.0, -h]), -z, x, np.cross(-z, x)),
        _Face(2, "side", "cylinder", (d, solid.length_mm), np.array([r, 0.0, 0.0]), x, z, np.cross(x, z)),
    )
    return _Geometry(vertices, np.asarray(tris, dtype=np.int64), np.asarray(owner, dtype=np.int64), faces)


# --------------------------------------------------------------------------------------------------
# Public geometry


@dataclass(frozen=True, eq=False)
class FaceFrame:
    """Where one face of an object model is, in the object frame (metres; origin at the centre of mass).

    Planar faces: ``centre`` is the face's centroid, ``normal`` the outward unit normal, ``u`` the
    in-plane unit axis along the first size parameter (a rectangle's long edge, a triangle's base;
    for a circle, the object's x axis) and ``v = normal x u`` (for a triangle it points from the
    base to the apex), so (u, v, normal) is right-handed.

    The cylindrical face: the normal varies over the face, so the frame is the one at azimuth 0:
    ``centre`` = (r, 0, 0) on the surface, ``normal`` = +x (radially outward there), ``u`` = the
    cylinder axis (+z), ``v = normal x u``. The face is every point at ``radius_m`` from the axis
    through the origin along ``u``, within half the length either side.

    Attributes:
        index: the face's index in :attr:`ObjectModel.faces`.
        surface_id: its surface model id.
        shape: its generic shape.
        centre: (3,) metres.
        normal: (3,) unit, outward.
        u: (3,) unit.
        v: (3,) unit.
        radius_m: the cylinder's radius for the cylindrical face, else None.
    """

    index: int
    surface_id: int
    shape: Shape
    centre: FloatArray
    normal: FloatArray
    u: FloatArray
    v: FloatArray
    radius_m: float | None = None


def _real_solid(model: ObjectModel, what: str) -> Solid:
    if model.virtual:
        raise ValueError(
            f"object model {model.id} ({model.name}) is virtual (object {model.stands_for} seen with planes for its cylinder); {what} its real object {model.stands_for}"
        )
    return model.solid


def mesh(model: ObjectModel, *, label: Literal["surface", "face"] = "surface") -> tuple[FloatArray, IntArray, IntArray]:
    """The object's solid as a closed, outward-oriented triangle mesh in the object frame.

    Args:
        model: a real object model (a virtual one has no solid of its own: mesh its real object).
        label: what the third array gives per triangle: ``surface`` (the surface model id) or
            ``face`` (the face's index in ``model.faces``, as in :func:`face_frames`).

    Returns:
        vertices: float64 (N, 3), metres, in the object frame: origin at the centre of mass, axes as
            the solid defines them (box edges along x, y, z; prism and cylinder extruded along z).
        triangles: int64 (M, 3) vertex indices, counter-clockwise seen from outside (right-hand
            normals point out; the signed volume is positive). Every edge is shared by exactly two
            triangles. Cylinders are faceted with ``segments`` sides, vertices on the true circle.
        labels: int64 (M,), the surface id (or face index) of each triangle.

    Raises:
        ValueError: the model is virtual.
    """
    solid = _real_solid(model, "mesh")
    g = _geometry(solid)
    faces = np.asarray(model.faces, dtype=np.int64)
    labels = g.triangle_face.copy() if label == "face" else faces[g.triangle_face]
    return g.vertices * _MM, g.triangles.copy(), labels


def face_frames(model: ObjectModel) -> tuple[FaceFrame, ...]:
    """Each face's frame (see :class:`FaceFrame`), in the order of ``model.faces``.

    Raises:
        ValueError: the model is virtual.
    """
    solid = _real_solid(model, "use")
    radius = 0.5 * solid.diameter_mm * _MM if isinstance(solid, CylinderSolid) else None
    return tuple(
        FaceFrame(
            index=f.index,
            surface_id=model.faces[f.index],
            shape=f.shape,
            centre=f.centre * _MM,
            normal=f.normal.copy(),
            u=f.u.copy(),
            v=f.v.copy(),
            radius_m=radius if f.shape == "cylinder" else None,
        )
        for f in _geometry(solid).faces
    )


def mesh_volume_centroid(vertices: FloatArray, triangles: IntArray) -> tuple[float, FloatArray]:
    """Signed volume (units^3) and volume centroid (3,) of a closed triangle mesh.

    Positive volume means outward-oriented (counter-clockwise seen from outside). Exact for any
    closed mesh, convex or not (sum of signed tetrahedra from the origin).
    """
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    six_v = np.einsum("ij,ij->i", a, np.cross(b, c))
    volume = float(six_v.sum()) / 6.0
    if volume == 0.0:
        return 0.0, np.zeros(3)
    centroid = (six_v[:, None] * (a + b + c)).sum(axis=0) / (24.0 * volume)
    return volume, cast(FloatArray, centroid)


def _solid_adjacency(solid: Solid) -> frozenset[tuple[int, int]]:
    g = _geometry(solid)
    owners: dict[tuple[int, int], set[int]] = {}
    for tri, face in zip(g.triangles.tolist(), g.triangle_face.tolist(), strict=True):
        for i in range(3):
            edge = (min(tri[i], tri[(i + 1) % 3]), max(tri[i], tri[(i + 1) % 3]))
            owners.setdefault(edge, set()).add(face)
    pairs: set[tuple[int, int]] = set()
    for fs in owners.values():
        ordered = sorted(fs)
        pairs.update((a, b) for i, a in enumerate(ordered) for b in ordered[i + 1 :])
    return frozenset(pairs)


def face_adjacency(db: ObjectDatabase, object_id: int) -> frozenset[tuple[int, int]]:
    """Which faces of an object model touch: pairs (a, b), a < b, of indices into its ``faces``.

    Real models: two faces are adjacent when they share an edge of the solid (box: all pairs but
    opposite faces; prism: each cap with each side and the sides with each other; cylinder: each
    circle with the side, the circles not with each other). Virtual models: the two planes that
    replace a cylindrical face are adjacent to each other and to every face the cylindrical one was.
    """
    model = db.objects[object_id]
    if not model.virtual:
        return _solid_adjacency(model.solid)
    real = db.objects[db.real_object_id(object_id)]
    real_adjacent = _solid_adjacency(real.solid)
    # Map every virtual-model face to the real face it comes from (a virtual plane to the cylindrical
    # face it replaces; other faces one-to-one by surface id, in order).
    unused = list(range(len(real.faces)))
    origin: list[int] = []
    for f in model.faces:
        s = db.surfaces[f]
        wanted = s.stands_for if s.virtual else f
        k = next(i for i in unused if real.faces[i] == wanted)
        if not s.virtual or origin.count(k) == 1:
            unused.remove(k)
        origin.append(k)
    pairs: set[tuple[int, int]] = set()
    for a in range(len(model.faces)):
        for b in range(a + 1, len(model.faces)):
            ra, rb = sorted((origin[a], origin[b]))
            if ra == rb or (ra, rb) in real_adjacent:
                pairs.add((a, b))
    return frozenset(pairs)
