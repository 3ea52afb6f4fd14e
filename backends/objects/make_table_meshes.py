"""Generate the table-world meshes of paper B (apple, banana, cup, bottle) as Wavefront OBJ files.

Run from anywhere; deterministic (same numbers, same bytes)::

    python backends/objects/make_table_meshes.py            # writes backends/objects/table/*.obj
    python backends/objects/make_table_meshes.py --out DIR  # writes DIR/*.obj

Frames and units: metres; z up; origin at the centre of the bottom of the mesh's bounding box (the
object stands on z = 0 in its resting pose). Every mesh is closed and outward-oriented
(counter-clockwise triangles seen from outside).

- ``apple.obj``: a slightly flattened sphere, wider at the top, with a dimple at the stem and a
  smaller one at the bottom.
- ``banana.obj``: a tapered tube swept along a circular arc lying in the x-y plane (the banana lies
  on its side, on a flat strip along its underside), closed by a stub at each end.
- ``cup.obj``: a thin-walled open cylinder with a bottom (lathe profile), no handle.
- ``bottle.obj``: a lathe profile: body, shoulder, neck, cap.

Collision pieces (each convex, for pybullet's compound shapes): ``cup_collision_00.obj`` (the
bottom, a 16-sided slab) and ``cup_collision_01..16.obj`` (wall segments as boxes), so the cup's
collision shape is open at the top; ``banana_collision_00..03.obj`` (convex hulls of four
overlapping stretches of the tube). The apple and the bottle use their mesh's convex hull.

The numbers printed (and tabled in ``table.yaml``) are each mesh's bounding-box size.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Mesh = tuple[FloatArray, IntArray]

HERE = Path(__file__).resolve().parent

# Cup: outer radius, wall thickness, height, bottom thickness (m); collision wall segments.
CUP_RADIUS, CUP_WALL, CUP_HEIGHT, CUP_BOTTOM, CUP_PIECES = 0.040, 0.004, 0.095, 0.006, 16


def lathe(profile: Sequence[tuple[float, float]], segments: int) -> Mesh:
    """Revolve a profile (r, z) about z. First and last points must have r = 0 (the poles).

    The profile must run with the material on its left in the (r, z) half-plane (e.g. from the
    bottom pole outwards and up), which makes the triangles counter-clockwise seen from outside.
    """
    if profile[0][0] != 0.0 or profile[-1][0] != 0.0:
        raise ValueError("a lathe profile starts and ends on the axis (r = 0)")
    theta = 2.0 * np.pi * np.arange(segments) / segments
    rings = profile[1:-1]
    vertices: list[tuple[float, float, float]] = [(0.0, 0.0, profile[0][1])]
    for r, z in rings:
        vertices += [(r * math.cos(t), r * math.sin(t), z) for t in theta]
    vertices.append((0.0, 0.0, profile[-1][1]))
    last = len(vertices) - 1
    tris: list[tuple[int, int, int]] = []

    def ring(i: int, k: int) -> int:
        return 1 + i * segments + (k % segments)

    for k in range(segments):
        tris.append((0, ring(0, k + 1), ring(0, k)))
        for i in range(len(rings) - 1):
            tris += [(ring(i, k), ring(i, k + 1), ring(i + 1, k + 1)), (ring(i, k), ring(i + 1, k + 1), ring(i + 1, k))]
        tris.append((last, ring(len(rings) - 1, k), ring(len(rings) - 1, k + 1)))
    return np.asarray(vertices, dtype=np.float64), np.asarray(tris, dtype=np.int64)


def signed_volume(mesh: Mesh) -> float:
    """Signed volume (m^3) of a closed mesh; positive when outward-oriented."""
    v, t = mesh
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0


def outward(mesh: Mesh) -> Mesh:
    """The mesh with its triangles flipped if it was inward-oriented."""
    v, t = mesh
    return (v, t) if signed_volume(mesh) > 0 else (v, t[:, ::-1].copy())


def stand_on_floor(mesh: Mesh) -> Mesh:
    """Translate so the bounding box is centred in x, y and its bottom is at z = 0."""
    v, t = mesh
    lo, hi = v.min(axis=0), v.max(axis=0)
    shift = np.array([-(lo[0] + hi[0]) / 2.0, -(lo[1] + hi[1]) / 2.0, -lo[2]])
    return v + shift, t


def apple() -> Mesh:
    """75 mm wide, 61.5 mm tall, a 5 mm-deep dimple at the stem and a 1 mm one at the bottom; 520 triangles.

    A lathe of a spheroid flatter below the equator than above it, a little wider above the
    equator, with Gaussian dimples (8 mm wide) at both poles.
    """
    n_lat, n_lon = 14, 20
    a, c_top, c_bottom = 0.0375, 0.0370, 0.0300
    profile: list[tuple[float, float]] = []
    for i in range(n_lat + 1):
        phi = math.pi * i / n_lat  # 0 at the bottom pole, pi at the top
        r = a * math.sin(phi) * (1.0 - 0.06 * math.cos(phi))
        dimple = math.exp(-((r / 0.008) ** 2))
        z = -c_bottom * math.cos(phi) + 0.003 * dimple if phi < math.pi / 2 else -c_top * math.cos(phi) - 0.009 * dimple
        profile.append((0.0 if i in (0, n_lat) else r, z))
    return stand_on_floor(outward(lathe(profile, n_lon)))


def _banana_rings() -> tuple[FloatArray, list[int]]:
    """The banana's cross-section rings (n_rings * n_around points) plus the two tip points."""
    n_rings, n_around = 18, 12
    bend, half_angle, r_max, r_tip = 0.15, 0.60, 0.018, 0.004
    points: list[FloatArray] = []
    for i in range(n_rings):
        s = i / (n_rings - 1)
        alpha = -half_angle + 2.0 * half_angle * s
        centre = np.array([bend * math.sin(alpha), -bend * math.cos(alpha), r_max])
        side = np.array([math.sin(alpha), -math.cos(alpha), 0.0])  # away from the centre of the bend
        up = np.array([0.0, 0.0, 1.0])
        r = r_tip + (r_max - r_tip) * math.sin(math.pi * s) ** 0.7
        for k in range(n_around):
            beta = 2.0 * math.pi * k / n_around
            # the underside is cut flat at 0.7 r: the side the banana lies on (a round tube would roll)
            points.append(centre + r * (math.cos(beta) * side + max(math.sin(beta), -0.7) * up))
    tips = []
    for alpha in (-half_angle - 0.06, half_angle + 0.06):
        tips.append(np.array([bend * math.sin(alpha), -bend * math.cos(alpha), r_max]))
    return np.vstack([*points, *tips]), [n_rings, n_around]


def banana() -> Mesh:
    """A 36 mm wide tube, flat underneath, tapering to 8 mm stubs along a 150 mm-radius arc of 69 degrees; 432 triangles."""
    v, (n_rings, n_around) = _banana_rings()
    tip0, tip1 = n_rings * n_around, n_rings * n_around + 1
    tris: list[tuple[int, int, int]] = []
    for k in range(n_around):
        m = (k + 1) % n_around
        tris.append((tip0, m, k))
        for i in range(n_rings - 1):
            a, b = i * n_around, (i + 1) * n_around
            tris += [(a + k, a + m, b + m), (a + k, b + m, b + k)]
        last = (n_rings - 1) * n_around
        tris.append((tip1, last + k, last + m))
    return stand_on_floor(outward((v, np.asarray(tris, dtype=np.int64))))


def banana_pieces() -> list[Mesh]:
    """Convex hulls of four overlapping stretches of the banana tube (in the banana's frame)."""
    v, (n_rings, n_around) = _banana_rings()
    full = banana()[0]
    shift = full[0] - v[0]  # the same translation as stand_on_floor applied to the banana
    tips = [n_rings * n_around, n_rings * n_around + 1]
    stretches = [(0, 5), (4, 9), (8, 14), (13, 18)]
    pieces = []
    for first, end in stretches:
        idx = list(range(first * n_around, end * n_around))
        if first == 0:
            idx.append(tips[0])
        if end == n_rings:
            idx.append(tips[1])
        pieces.append(convex_hull(v[idx] + shift))
    return pieces


def convex_hull(points: FloatArray) -> Mesh:
    """The convex hull as an outward-oriented closed mesh of the points that are on it."""
    hull = ConvexHull(points)
    used = np.unique(hull.simplices)
    remap = {int(old): new for new, old in enumerate(used)}
    vertices = points[used]
    centre = vertices.mean(axis=0)
    tris = []
    for simplex in hull.simplices:
        a, b, c = (remap[int(i)] for i in simplex)
        normal = np.cross(vertices[b] - vertices[a], vertices[c] - vertices[a])
        if float(np.dot(normal, vertices[a] - centre)) < 0:
            b, c = c, b
        tris.append(_canonical((a, b, c)))
    return vertices, np.asarray(sorted(tris), dtype=np.int64)


def _canonical(tri: tuple[int, int, int]) -> tuple[int, int, int]:
    """The same oriented triangle, rotated to start at its smallest index."""
    k = tri.index(min(tri))
    return (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3])


def cup() -> Mesh:
    """Outer radius 40 mm, wall 4 mm, 95 mm tall, bottom 6 mm, a small bevel at the foot; 320 triangles."""
    r, t, h, b = CUP_RADIUS, CUP_WALL, CUP_HEIGHT, CUP_BOTTOM
    profile = [(0.0, 0.0), (r - 0.003, 0.0), (r, 0.003), (r, h), (r - t, h), (r - t, b), (0.0, b)]
    return outward(lathe(profile, 32))


def cup_pieces() -> list[Mesh]:
    """The cup's collision compound: the bottom slab and the wall segments, each convex."""
    r, t, h, b, n = CUP_RADIUS, CUP_WALL, CUP_HEIGHT, CUP_BOTTOM, CUP_PIECES
    theta = 2.0 * np.pi * np.arange(n) / n
    ring = np.column_stack([r * np.cos(theta), r * np.sin(theta)])
    slab = np.vstack([np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, b)])])
    pieces = [convex_hull(slab)]
    half_width = r * math.tan(math.pi / n)  # the outer faces of neighbouring boxes meet
    for k in range(n):
        radial = np.array([math.cos(theta[k]), math.sin(theta[k]), 0.0])
        tangent = np.array([-math.sin(theta[k]), math.cos(theta[k]), 0.0])
        corners = [
            radial * (r - t if inner else r) + tangent * half_width * side + np.array([0.0, 0.0, z])
            for inner in (False, True)
            for side in (-1.0, 1.0)
            for z in (0.0, h)
        ]
        pieces.append(convex_hull(np.asarray(corners)))
    return pieces


def bottle() -> Mesh:
    """A 500 ml water bottle: 65 mm body, shoulder to a 28 mm neck, 31 mm cap, 210 mm tall; 480 triangles."""
    profile = [
        (0.0, 0.0),
        (0.0300, 0.0),
        (0.0325, 0.003),
        (0.0325, 0.125),
        (0.0310, 0.140),
        (0.0260, 0.160),
        (0.0190, 0.175),
        (0.0140, 0.182),
        (0.0140, 0.192),
        (0.0155, 0.193),
        (0.0155, 0.210),
        (0.0, 0.210),
    ]
    return outward(lathe(profile, 24))


def obj_text(mesh: Mesh, name: str) -> str:
    """Wavefront OBJ text: a header, ``v x y z`` in metres (6 decimals), ``f a b c`` 1-based."""
    v, t = mesh
    lines = [f"# {name}: generated by make_table_meshes.py (clutterbt); metres, z up, origin at the bottom centre", f"o {name}"]
    lines += ["v {:.6f} {:.6f} {:.6f}".format(*(round(float(x), 6) + 0.0 for x in p)) for p in v]
    lines += ["f {} {} {}".format(*(int(i) + 1 for i in tri)) for tri in t]
    return "\n".join(lines) + "\n"


def all_meshes() -> dict[str, Mesh]:
    """Every mesh and collision piece, by file stem."""
    meshes: dict[str, Mesh] = {"apple": apple(), "banana": banana(), "cup": cup(), "bottle": bottle()}
    for i, piece in enumerate(cup_pieces()):
        meshes[f"cup_collision_{i:02d}"] = piece
    for i, piece in enumerate(banana_pieces()):
        meshes[f"banana_collision_{i:02d}"] = piece
    return meshes


def main(argv: Sequence[str] | None = None) -> int:
    """Write every OBJ file into ``--out`` (default: ``table/`` next to this script)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--out", type=Path, default=HERE / "table", help="output directory")
    args = parser.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    for name, mesh in all_meshes().items():
        if signed_volume(mesh) <= 0:
            raise RuntimeError(f"{name} is not outward-oriented")
        (out / f"{name}.obj").write_text(obj_text(mesh, name), encoding="utf-8")
        if "_collision_" not in name:
            size = mesh[0].max(axis=0) - mesh[0].min(axis=0)
            print(
                f"{name}: {len(mesh[1])} triangles, size {size[0]:.4f} x {size[1]:.4f} x {size[2]:.4f} m, volume {signed_volume(mesh) * 1e6:.1f} cm^3"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
