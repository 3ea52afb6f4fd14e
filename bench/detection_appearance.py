"""What the detector's generated scenes look like: colours, procedural textures and textured meshes.

Pure numpy (and OpenCV to draw and write images); no simulator. Used by
:mod:`clutterbt.bench.detection_data`, which puts these on pybullet bodies.

- **Colours** (:func:`class_colour`, :func:`distractor_colour`): each class has plausible hues (an
  apple red, green or yellow; a banana yellow or yellow-green; cups and bottles any colour); the
  distractors of a family draw from hue ranges of their own that avoid the apple's and banana's,
  and the held-out family's ranges are disjoint from the training family's.
- **Textures** (:func:`object_texture`, :func:`table_texture`): seeded RGB images, uint8
  (H, W, 3): value noise, spots, stripes, a bottle's label band, an apple's blush; tables in
  families (training: solid, wood grain, mottled; held-out: tiles, granite, cloth weave).
- **Meshes** (:class:`TexturedMesh`): vertices (N, 3) metres in the object frame (origin at the
  bottom centre, z up), triangles (M, 3), unit normals (N, 3) and texture coordinates (N, 2) in
  [0, 1]; primitives (box, cylinder, sphere, capsule, cone, prism) and the class meshes with
  cylindrical texture coordinates (:func:`with_cylindrical_uv`). :func:`write_obj` writes one as a
  Wavefront OBJ file, which pybullet's EGL renderer can texture.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeAlias

import cv2
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DISTRACTOR_SHAPES",
    "TABLE_TEXTURES",
    "Colour",
    "HueRange",
    "TexturedMesh",
    "class_colour",
    "distractor_colour",
    "hsv",
    "object_texture",
    "primitive_mesh",
    "table_texture",
    "value_noise",
    "with_cylindrical_uv",
    "write_obj",
    "write_texture",
]

FloatArray: TypeAlias = NDArray[np.float64]
IntArray: TypeAlias = NDArray[np.int64]
Image: TypeAlias = NDArray[np.uint8]
Colour: TypeAlias = tuple[float, float, float]
"""RGB, each in [0, 1]."""
HueRange: TypeAlias = tuple[float, float]
"""Hues in degrees, ``(lo, hi)``; ``lo > hi`` wraps through 0 (red)."""

DISTRACTOR_SHAPES: dict[str, tuple[str, ...]] = {"train": ("box", "cylinder", "sphere"), "heldout": ("capsule", "cone", "prism")}
"""The distractor shapes of each family (disjoint)."""

TABLE_TEXTURES: dict[str, tuple[str, ...]] = {"train": ("solid", "wood", "mottled"), "heldout": ("tiles", "granite", "weave")}
"""The table textures of each family (disjoint)."""

DISTRACTOR_HUES: dict[str, tuple[HueRange, ...]] = {
    "train": ((110.0, 150.0), (185.0, 280.0), (330.0, 342.0)),
    "heldout": ((280.0, 330.0), (150.0, 185.0)),
}
"""Hue ranges of the distractors' colours per family: away from the apple's and banana's hues (red,
orange-yellow, yellow-green), disjoint between the families. The training ranges surround the
held-out ones on the hue circle: with blues and purples alone (generator version 1) the detector
learnt "a blue or purple cylinder is a distractor, any other is a cup" and took 239 held-out
distractors for cups at a score of 0.3 or more; it must tell them by shape."""

DISTRACTOR_GREYS: dict[str, tuple[tuple[float, float], ...]] = {"train": ((0.35, 0.75),), "heldout": ((0.08, 0.3), (0.8, 0.97))}
"""Value ranges of the distractors' greys per family (disjoint)."""


def hsv(hue_deg: float, saturation: float, value: float) -> Colour:
    """RGB in [0, 1] of a hue (degrees, any), saturation and value (each in [0, 1])."""
    r, g, b = colorsys.hsv_to_rgb((hue_deg / 360.0) % 1.0, min(max(saturation, 0.0), 1.0), min(max(value, 0.0), 1.0))
    return (r, g, b)


def _hue(rng: np.random.Generator, ranges: Sequence[HueRange]) -> float:
    lo, hi = ranges[int(rng.integers(len(ranges)))]
    if lo > hi:
        hi += 360.0
    return float(rng.uniform(lo, hi)) % 360.0


def class_colour(cls: str, rng: np.random.Generator) -> Colour:
    """A plausible colour of an object of class ``cls`` (module docstring)."""
    if cls == "apple":
        hues: tuple[HueRange, ...] = ((345.0, 12.0), (345.0, 12.0), (75.0, 110.0), (45.0, 58.0))
        return hsv(_hue(rng, hues), rng.uniform(0.55, 0.95), rng.uniform(0.45, 0.95))
    if cls == "banana":
        hues = ((42.0, 60.0), (42.0, 60.0), (42.0, 60.0), (60.0, 78.0))
        return hsv(_hue(rng, hues), rng.uniform(0.6, 0.95), rng.uniform(0.65, 1.0))
    if cls in ("cup", "bottle"):
        if rng.random() < 0.2:  # white, grey or black
            return hsv(0.0, rng.uniform(0.0, 0.08), rng.uniform(0.15, 1.0))
        return hsv(rng.uniform(0.0, 360.0), rng.uniform(0.2, 0.9), rng.uniform(0.3, 1.0))
    raise ValueError(f"unknown class {cls!r}")


def distractor_colour(family: str, rng: np.random.Generator) -> Colour:
    """A distractor's colour from ``family``'s ranges (:data:`DISTRACTOR_HUES`, :data:`DISTRACTOR_GREYS`)."""
    if rng.random() < 0.3:
        greys = DISTRACTOR_GREYS[family]
        lo, hi = greys[int(rng.integers(len(greys)))]
        return hsv(0.0, rng.uniform(0.0, 0.06), rng.uniform(lo, hi))
    return hsv(_hue(rng, DISTRACTOR_HUES[family]), rng.uniform(0.4, 0.9), rng.uniform(0.3, 0.9))


# --------------------------------------------------------------------------------------------------
# Textures


def value_noise(shape: tuple[int, int], cells: int, rng: np.random.Generator) -> FloatArray:
    """Smooth noise (H, W) in [0, 1]: a ``cells`` x ``cells`` grid of uniform values, bicubically enlarged, rescaled to [0, 1]."""
    grid = rng.random((cells, cells)).astype(np.float32)
    big = cv2.resize(grid, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC).astype(np.float64)
    lo, hi = float(big.min()), float(big.max())
    return (big - lo) / (hi - lo) if hi > lo else np.zeros(shape)


def _fill(shape: tuple[int, int], colour: Colour) -> FloatArray:
    return np.broadcast_to(np.asarray(colour, dtype=np.float64), (*shape, 3)).copy()


def _to_image(rgb: FloatArray) -> Image:
    return np.clip(np.round(rgb * 255.0), 0, 255).astype(np.uint8)


def _shade(colour: Colour, factor: float) -> Colour:
    r, g, b = colour
    return (r * factor, g * factor, b * factor)


def object_texture(cls: str, base: Colour, rng: np.random.Generator, size: int = 64) -> Image | None:
    """A texture (size, size, 3) uint8 for an object of class ``cls`` in colour ``base``, or None for a plain colour.

    Rows run from the object's bottom (row 0: texture coordinate v = 0) to its top; columns around it.
    """
    shape = (size, size)
    kind = rng.random()
    if cls == "apple":
        if kind < 0.2:
            return None
        second = hsv(float(rng.uniform(0.0, 60.0)), rng.uniform(0.5, 0.9), rng.uniform(0.5, 0.95))
        mix = value_noise(shape, int(rng.integers(2, 5)), rng)[..., None] * rng.uniform(0.2, 0.7)
        rgb = _fill(shape, base) * (1.0 - mix) + _fill(shape, second) * mix
        speckle = rng.random(shape) < rng.uniform(0.0, 0.05)
        rgb[speckle] = rgb[speckle] * 0.6 + 0.4
        return _to_image(rgb)
    if cls == "banana":
        if kind < 0.25:
            return None
        rgb = _fill(shape, base) * (0.85 + 0.15 * value_noise(shape, 6, rng)[..., None])
        image = _to_image(rgb)
        brown = tuple(int(c) for c in rng.integers(30, 90, size=3))
        for _ in range(int(rng.integers(0, 25))):
            centre = (int(rng.integers(size)), int(rng.integers(size)))
            cv2.circle(image, centre, int(rng.integers(1, 4)), (brown[0], brown[1] // 2 + 20, 10), -1)
        return image
    if cls in ("cup", "bottle"):
        second = hsv(float(rng.uniform(0.0, 360.0)), rng.uniform(0.0, 0.9), rng.uniform(0.2, 1.0))
        if cls == "bottle" and kind < 0.5:  # a label band around the middle
            rgb = _fill(shape, base)
            v0 = int(rng.integers(size // 5, size // 2))
            v1 = int(rng.integers(v0 + size // 8, min(size, v0 + size // 2) + 1))
            rgb[v0:v1] = second
            rgb[v0:v1] *= 0.8 + 0.2 * value_noise((v1 - v0, size), 8, rng)[..., None]
            return _to_image(rgb)
        if kind < 0.45:
            return None
        if kind < 0.65:  # stripes
            period = int(rng.integers(4, 16))
            rows = (np.arange(size) // period) % 2 == 0
            rgb = _fill(shape, base)
            if rng.random() < 0.5:
                rgb[rows] = second
            else:
                rgb[:, rows] = second
            return _to_image(rgb)
        if kind < 0.85:  # dots
            image = _to_image(_fill(shape, base))
            colour = tuple(round(c * 255) for c in second)
            for _ in range(int(rng.integers(4, 20))):
                cv2.circle(image, (int(rng.integers(size)), int(rng.integers(size))), int(rng.integers(2, 6)), colour, -1)
            return image
        return _to_image(_fill(shape, base) * (0.75 + 0.25 * value_noise(shape, int(rng.integers(3, 9)), rng)[..., None]))
    raise ValueError(f"unknown class {cls!r}")


def table_texture(kind: str, rng: np.random.Generator, size: int = 256) -> Image:
    """A table-top texture (size, size, 3) uint8 of one of :data:`TABLE_TEXTURES`' kinds."""
    shape = (size, size)
    base = hsv(rng.uniform(0.0, 360.0), rng.uniform(0.0, 0.5), rng.uniform(0.3, 0.9))
    if kind == "solid":
        return _to_image(_fill(shape, base) * (0.95 + 0.05 * value_noise(shape, 4, rng)[..., None]))
    if kind == "wood":
        wood = hsv(rng.uniform(18.0, 42.0), rng.uniform(0.3, 0.7), rng.uniform(0.35, 0.85))
        u = np.linspace(0.0, 1.0, size)[None, :]
        warp = value_noise(shape, 5, rng) * rng.uniform(2.0, 6.0)
        grain = 0.5 + 0.5 * np.sin(2.0 * math.pi * (u * rng.uniform(8.0, 25.0) + warp))
        return _to_image(_fill(shape, wood) * (0.75 + 0.25 * grain[..., None]))
    if kind == "mottled":
        second = hsv(rng.uniform(0.0, 360.0), rng.uniform(0.0, 0.5), rng.uniform(0.3, 0.9))
        mix = value_noise(shape, int(rng.integers(4, 12)), rng)[..., None]
        return _to_image(_fill(shape, base) * (1.0 - mix) + _fill(shape, second) * mix)
    if kind == "tiles":
        second = hsv(rng.uniform(0.0, 360.0), rng.uniform(0.0, 0.5), rng.uniform(0.3, 0.9))
        n = int(rng.integers(4, 12))
        ij = (np.arange(size) * n // size)[:, None] + (np.arange(size) * n // size)[None, :]
        rgb = np.where((ij % 2 == 0)[..., None], _fill(shape, base), _fill(shape, second))
        grout = (np.arange(size) * n % size) < max(1, size // 128)
        rgb[grout] = 0.25
        rgb[:, grout] = 0.25
        return _to_image(rgb)
    if kind == "granite":
        rgb = _fill(shape, base) * (0.8 + 0.2 * value_noise(shape, 16, rng)[..., None])
        for level in (0.15, 0.85):
            grains = rng.random(shape) < 0.06
            rgb[grains] = level
        return _to_image(rgb)
    if kind == "weave":
        second = _shade(base, rng.uniform(0.5, 0.8))
        period = int(rng.integers(3, 8))
        i = (np.arange(size) // period)[:, None]
        j = (np.arange(size) // period)[None, :]
        return _to_image(np.where(((i + j) % 2 == 0)[..., None], _fill(shape, base), _fill(shape, second)))
    raise ValueError(f"unknown table texture {kind!r}")


def write_texture(path: Path, image: Image) -> Path:
    """Write an RGB texture as PNG (row 0 is the image's top); returns ``path``."""
    if not cv2.imwrite(str(path), np.ascontiguousarray(image[:, :, ::-1])):
        raise OSError(f"cannot write {path}")
    return path


# --------------------------------------------------------------------------------------------------
# Meshes


@dataclass(frozen=True)
class TexturedMesh:
    """A triangle mesh with per-vertex normals and texture coordinates (module docstring's frame)."""

    vertices: FloatArray
    triangles: IntArray
    normals: FloatArray
    uv: FloatArray


def write_obj(path: Path, mesh: TexturedMesh) -> Path:
    """Write ``mesh`` as a Wavefront OBJ file with ``v``, ``vt``, ``vn`` and ``f a/a/a`` faces; returns ``path``."""
    lines = [f"v {x:.7g} {y:.7g} {z:.7g}" for x, y, z in mesh.vertices]
    lines += [f"vt {u:.5f} {v:.5f}" for u, v in mesh.uv]
    lines += [f"vn {x:.5f} {y:.5f} {z:.5f}" for x, y, z in mesh.normals]
    lines += [f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}" for a, b, c in (np.asarray(mesh.triangles, dtype=np.int64) + 1)]
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    return path


def with_cylindrical_uv(vertices: FloatArray, triangles: IntArray, normals: FloatArray, repeats: float = 1.0) -> TexturedMesh:
    """A mesh whose texture wraps around its z axis: ``u`` the angle about z (``repeats`` times round), ``v`` the height (0 bottom, 1 top)."""
    v = np.asarray(vertices, dtype=np.float64)
    height = max(float(v[:, 2].max() - v[:, 2].min()), 1e-9)
    u = (np.arctan2(v[:, 1], v[:, 0]) / (2.0 * math.pi) + 0.5) * repeats
    w = (v[:, 2] - v[:, 2].min()) / height
    return TexturedMesh(v, np.asarray(triangles, dtype=np.int64), np.asarray(normals, dtype=np.float64), np.stack([u, w], axis=1))


def _quad_strip(rings: FloatArray, normals: FloatArray, uv: FloatArray) -> TexturedMesh:
    """A surface of ``R`` rings of ``S + 1`` vertices (the last repeats the first's position, not its u): (R, S + 1, 3)."""
    r, s1 = rings.shape[:2]
    index = np.arange(r * s1).reshape(r, s1)
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, :-1], index[1:, 1:]
    triangles = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    return TexturedMesh(rings.reshape(-1, 3), triangles, normals.reshape(-1, 3), uv.reshape(-1, 2))


def _merge(parts: Sequence[TexturedMesh]) -> TexturedMesh:
    offset = 0
    triangles = []
    for part in parts:
        triangles.append(part.triangles + offset)
        offset += len(part.vertices)
    return TexturedMesh(
        np.concatenate([p.vertices for p in parts]),
        np.concatenate(triangles),
        np.concatenate([p.normals for p in parts]),
        np.concatenate([p.uv for p in parts]),
    )


def _revolve(profile: FloatArray, profile_normals: FloatArray, sides: int) -> TexturedMesh:
    """A surface of revolution about z of a profile (K, 2) of ``(radius, z)`` points (bottom to top) with 2-D normals (K, 2)."""
    phi = np.linspace(0.0, 2.0 * math.pi, sides + 1)
    c, s = np.cos(phi)[None, :], np.sin(phi)[None, :]
    radius, z = profile[:, 0:1], profile[:, 1:2]
    rings = np.stack([radius * c, radius * s, np.broadcast_to(z, (len(profile), sides + 1))], axis=-1)
    nr, nz = profile_normals[:, 0:1], profile_normals[:, 1:2]
    normals = np.stack([nr * c, nr * s, np.broadcast_to(nz, (len(profile), sides + 1))], axis=-1)
    v = (profile[:, 1] - profile[:, 1].min()) / max(float(np.ptp(profile[:, 1])), 1e-9)
    uv = np.stack(
        [np.broadcast_to(phi[None, :] / (2.0 * math.pi), (len(profile), sides + 1)), np.broadcast_to(v[:, None], (len(profile), sides + 1))], axis=-1
    )
    return _quad_strip(rings, normals, uv)


def _disc(radius: float, z: float, up: bool, sides: int) -> TexturedMesh:
    phi = np.linspace(0.0, 2.0 * math.pi, sides, endpoint=False)
    rim = np.stack([radius * np.cos(phi), radius * np.sin(phi), np.full(sides, z)], axis=1)
    vertices = np.concatenate([[[0.0, 0.0, z]], rim])
    i = np.arange(sides)
    triangles = np.stack([np.zeros(sides, dtype=np.int64), 1 + i, 1 + (i + 1) % sides], axis=1)
    if not up:
        triangles = triangles[:, [0, 2, 1]]
    normals = np.tile([0.0, 0.0, 1.0 if up else -1.0], (sides + 1, 1))
    uv = 0.5 + 0.5 * np.concatenate([[[0.0, 0.0]], np.stack([np.cos(phi), np.sin(phi)], axis=1)])
    return TexturedMesh(vertices, triangles.astype(np.int64), normals, uv)


def _box(size: Sequence[float]) -> TexturedMesh:
    hx, hy, h = size[0] / 2.0, size[1] / 2.0, size[2]
    parts = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            normal = np.zeros(3)
            normal[axis] = sign
            a, b = [k for k in range(3) if k != axis]
            corners = []
            for ua, ub in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = np.zeros(3)
                p[axis] = sign
                p[a], p[b] = 2 * ua - 1, 2 * ub - 1
                corners.append(p)
            pts = np.array(corners) * [hx, hy, h / 2.0] + [0.0, 0.0, h / 2.0]
            tri = np.array([[0, 1, 2], [0, 2, 3]])
            if np.dot(np.cross(pts[1] - pts[0], pts[2] - pts[0]), normal) < 0:
                tri = tri[:, [0, 2, 1]]
            parts.append(TexturedMesh(pts, tri.astype(np.int64), np.tile(normal, (4, 1)), np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])))
    return _merge(parts)


def primitive_mesh(shape: str, size: Sequence[float], sides: int = 24) -> TexturedMesh:
    """A distractor's mesh standing on z = 0, centred on the z axis.

    Args:
        shape: ``box`` (size: x, y, z extents), ``cylinder`` (radius, height), ``sphere`` (radius),
            ``capsule`` (radius, total height), ``cone`` (base radius, height), ``prism`` (a
            hexagonal prism: circumradius, height); metres.
        size: the shape's dimensions, metres.
        sides: segments around the z axis.
    """
    if shape == "box":
        return _box(size)
    if shape == "prism":
        radius, height = size[0], size[1]
        phi = np.linspace(0.0, 2.0 * math.pi, 7)
        parts = [_disc(radius, 0.0, False, 6), _disc(radius, height, True, 6)]
        for k in range(6):
            p0 = np.array([radius * math.cos(phi[k]), radius * math.sin(phi[k])])
            p1 = np.array([radius * math.cos(phi[k + 1]), radius * math.sin(phi[k + 1])])
            mid = (phi[k] + phi[k + 1]) / 2.0
            normal = np.array([math.cos(mid), math.sin(mid), 0.0])
            pts = np.array([[*p0, 0.0], [*p1, 0.0], [*p1, height], [*p0, height]])
            parts.append(
                TexturedMesh(
                    pts,
                    np.array([[0, 1, 2], [0, 2, 3]]),
                    np.tile(normal, (4, 1)),
                    np.array([[k / 6, 0], [(k + 1) / 6, 0], [(k + 1) / 6, 1], [k / 6, 1]]),
                )
            )
        return _merge(parts)
    if shape == "cylinder":
        radius, height = size[0], size[1]
        side = _revolve(np.array([[radius, 0.0], [radius, height]]), np.array([[1.0, 0.0], [1.0, 0.0]]), sides)
        return _merge([side, _disc(radius, 0.0, False, sides), _disc(radius, height, True, sides)])
    if shape == "cone":
        radius, height = size[0], size[1]
        slope = math.atan2(radius, height)
        n = np.array([math.cos(slope), math.sin(slope)])
        side = _revolve(np.array([[radius, 0.0], [1e-4, height]]), np.array([n, n]), sides)
        return _merge([side, _disc(radius, 0.0, False, sides)])
    if shape in ("sphere", "capsule"):
        radius = size[0]
        straight = max(0.0, size[1] - 2.0 * radius) if shape == "capsule" else 0.0
        theta = np.linspace(-math.pi / 2, math.pi / 2, 13)
        lower = theta[theta <= 0]
        upper = theta[theta >= 0]
        profile = np.concatenate(
            [
                np.stack([radius * np.cos(lower), radius + radius * np.sin(lower)], 1),
                np.stack([radius * np.cos(upper), radius + straight + radius * np.sin(upper)], 1),
            ]
        )
        normals = np.concatenate([np.stack([np.cos(lower), np.sin(lower)], 1), np.stack([np.cos(upper), np.sin(upper)], 1)])
        profile[:, 0] = np.maximum(profile[:, 0], 1e-5)
        return _revolve(profile, normals, sides)
    raise ValueError(f"unknown primitive {shape!r}")
