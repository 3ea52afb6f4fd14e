"""Clustering surfaces into objects (Sec. III-C) and object pose/extent, on synthetic box faces."""

from __future__ import annotations

import numpy as np
import pytest
from clutterbt.skills.find_in_bin.perception.objects import cluster_surfaces, object_pose_extent, surfaces_join
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface, SurfaceIdentity
from numpy.typing import NDArray

SPACING = 0.002
_ids = iter(range(10_000))


def face(
    centre: NDArray[np.float64],
    normal: NDArray[np.float64],
    u: NDArray[np.float64],
    size: tuple[float, float],
    colour: str = "yellow",
    noise: float = 0.0,
) -> SurfaceIdentity:
    """A rectangular plane patch of points (grid with its edges), ``size`` along u and normal x u, m."""
    v = np.cross(normal, u)
    a = np.linspace(-size[0] / 2, size[0] / 2, round(size[0] / SPACING) + 1)
    b = np.linspace(-size[1] / 2, size[1] / 2, round(size[1] / SPACING) + 1)
    aa, bb = np.meshgrid(a, b)
    points = centre + aa.reshape(-1, 1) * u + bb.reshape(-1, 1) * v
    if noise:
        points = points + np.random.default_rng(len(points)).normal(0.0, noise, points.shape)
    pixels = np.zeros((len(points), 2), dtype=np.int64)
    surface = DetectedSurface(next(_ids), colour, "plane", points, pixels, points.mean(axis=0), normal)
    return SurfaceIdentity(surface, occluded=False, fit=None, probabilities={})


def box(
    centre_xy: tuple[float, float],
    size: tuple[float, float, float],
    *,
    bottom: float = 0.0,
    yaw_deg: float = 0.0,
    faces: tuple[str, ...] = ("+z", "+x", "+y"),
    colour: str = "yellow",
    noise: float = 0.0,
) -> list[SurfaceIdentity]:
    """The listed faces of a box standing on z = ``bottom``, yawed about z."""
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    ex, ey, ez = np.array([c, s, 0.0]), np.array([-s, c, 0.0]), np.array([0.0, 0.0, 1.0])
    centre = np.array([centre_xy[0], centre_xy[1], bottom + size[2] / 2])
    sx, sy, sz = size
    table = {
        "+z": (ez, sz / 2, ex, (sx, sy)),
        "+x": (ex, sx / 2, ey, (sy, sz)),
        "-x": (-ex, sx / 2, ey, (sy, sz)),
        "+y": (ey, sy / 2, ez, (sz, sx)),
        "-y": (-ey, sy / 2, ez, (sz, sx)),
    }
    out = []
    for name in faces:
        n, half, u, fsize = table[name]
        out.append(face(centre + half * n, n, u, fsize, colour, noise))
    return out


def sizes(clusters: list[list[SurfaceIdentity]]) -> list[int]:
    return [len(c) for c in clusters]


def test_three_visible_faces_of_a_box_join() -> None:
    faces = box((0.0, 0.0), (0.06, 0.04, 0.03), yaw_deg=20.0, noise=0.0005)
    clusters = cluster_surfaces(faces)
    assert sizes(clusters) == [3]
    assert [s.surface.id for s in clusters[0]] == [f.surface.id for f in faces]


def test_two_boxes_20_mm_apart_stay_separate() -> None:
    a = box((0.0, 0.0), (0.06, 0.04, 0.03))
    b = box((0.08, 0.0), (0.06, 0.04, 0.03))  # a's +x face at 0.03, b's -x side at 0.05
    clusters = cluster_surfaces(a + b)
    assert sizes(clusters) == [3, 3]
    assert {s.surface.id for s in clusters[0]} == {s.surface.id for s in a}


def test_facing_faces_of_touching_boxes_do_not_join() -> None:
    # two boxes 1 mm apart: a's +x face and b's -x face are parallel with opposite normals
    a = box((0.0, 0.0), (0.06, 0.04, 0.03), faces=("+x",))
    b = box((0.061, 0.0), (0.06, 0.04, 0.03), faces=("-x",))
    assert not surfaces_join(a[0].surface, b[0].surface)
    assert sizes(cluster_surfaces(a + b)) == [1, 1]
    # documented limitation: co-planar touching tops of equal-height blocks do join (as the paper's rule would)
    ta = box((0.0, 0.0), (0.06, 0.04, 0.03), faces=("+z",))
    tb = box((0.061, 0.0), (0.06, 0.04, 0.03), faces=("+z",))
    assert surfaces_join(ta[0].surface, tb[0].surface)


def test_tall_box_beside_a_short_one_splits_at_the_concave_corner() -> None:
    tall = box((0.0, 0.0), (0.04, 0.04, 0.08), faces=("+z",))
    # the tall box's +x face shows only above the short box (z 0.04 .. 0.08)
    tall_side = face(np.array([0.02, 0.0, 0.06]), np.array([1.0, 0, 0]), np.array([0.0, 1, 0]), (0.04, 0.04))
    short = box((0.0405, 0.0), (0.04, 0.04, 0.04), faces=("+z", "+x"))
    assert not surfaces_join(tall_side.surface, short[0].surface)  # 90 deg, touching, but concave
    clusters = cluster_surfaces([*tall, tall_side, *short])
    assert sizes(clusters) == [2, 2]
    assert {s.surface.id for s in clusters[1]} == {s.surface.id for s in short}


def test_small_box_stacked_on_a_large_one_stays_separate() -> None:
    base = box((0.0, 0.0), (0.08, 0.08, 0.04), faces=("+x", "+y"))
    top = face(np.array([0.0, 0.0, 0.04]), np.array([0.0, 0, 1]), np.array([1.0, 0, 0]), (0.08, 0.08))
    # the base's top, minus what the small box covers
    pts = top.surface.points
    uncovered = pts[(np.abs(pts[:, 0]) > 0.0155) | (np.abs(pts[:, 1]) > 0.0155)]
    base_top = SurfaceIdentity(
        DetectedSurface(
            next(_ids), "yellow", "plane", uncovered, np.zeros((len(uncovered), 2), dtype=np.int64), uncovered.mean(axis=0), np.array([0.0, 0, 1])
        ),
        occluded=True,
        fit=None,
        probabilities={},
    )
    small = box((0.0, 0.0), (0.03, 0.03, 0.03), bottom=0.0405)
    clusters = cluster_surfaces([base_top, *base, *small])
    assert sizes(clusters) == [3, 3]


def test_faces_of_different_colours_never_join() -> None:
    faces = [
        *box((0.0, 0.0), (0.06, 0.04, 0.03), faces=("+z",), colour="red"),
        *box((0.0, 0.0), (0.06, 0.04, 0.03), faces=("+x",), colour="yellow"),
        *box((0.0, 0.0), (0.06, 0.04, 0.03), faces=("+y",), colour="blue"),
    ]
    assert sizes(cluster_surfaces(faces)) == [1, 1, 1]


def test_chains_join_through_union_find() -> None:
    up, ex = np.array([0.0, 0, 1]), np.array([1.0, 0, 0])
    strips = [face(np.array([0.025 * k, 0.0, 0.03]), up, ex, (0.02, 0.04)) for k in range(3)]  # 5 mm gaps
    assert not surfaces_join(strips[0].surface, strips[2].surface)
    assert sizes(cluster_surfaces(strips)) == [3]
    assert sizes(cluster_surfaces(strips, max_gap_mm=4.0)) == [1, 1, 1]


def test_cylinder_joins_its_cap_by_its_normal_at_the_closest_point() -> None:
    r, length = 0.03, 0.1
    theta = np.radians(np.linspace(-70, 70, 50))
    xs = np.linspace(-length / 2, length / 2, 51)
    tt, xx = np.meshgrid(theta, xs)
    body = np.stack([xx.ravel(), r * np.sin(tt.ravel()), r + r * np.cos(tt.ravel())], axis=1)
    centroid = body.mean(axis=0)
    cylinder = DetectedSurface(
        next(_ids),
        "green",
        "cylinder",
        body,
        np.zeros((len(body), 2), dtype=np.int64),
        centroid,
        np.array([0.0, 0, 1]),
        axis=np.array([1.0, 0, 0]),
        radius=r,
    )
    yy, zz = np.meshgrid(np.linspace(-r, r, 31), np.linspace(0, 2 * r, 31))
    disc = (yy**2 + (zz - r) ** 2 <= r**2) & (zz >= r)  # the cap's upper half, which the camera sees
    cap_pts = np.stack([np.full(disc.sum(), length / 2), yy[disc], zz[disc]], axis=1)
    cap = DetectedSurface(
        next(_ids), "green", "plane", cap_pts, np.zeros((len(cap_pts), 2), dtype=np.int64), cap_pts.mean(axis=0), np.array([1.0, 0, 0])
    )
    assert surfaces_join(cylinder, cap)
    # the same cap turned to face the cylinder (normal -x) is concave/facing: no
    facing = DetectedSurface(next(_ids), "green", "plane", cap_pts + np.array([0.002, 0.0, 0.0]), cap.pixels, cap.centroid, np.array([-1.0, 0, 0]))
    assert not surfaces_join(cylinder, facing)


@pytest.mark.parametrize(("size", "yaw"), [((0.06, 0.04, 0.03), 30.0), ((0.05, 0.05, 0.02), 45.0)])
def test_pose_and_extent_recover_a_box(size: tuple[float, float, float], yaw: float) -> None:
    faces = box((0.1, -0.05), size, yaw_deg=yaw, noise=0.0005)
    pose, extent = object_pose_extent(faces)
    points = np.concatenate([f.surface.points for f in faces])
    assert np.allclose(pose[:3, 3], points.mean(axis=0))
    rotation = pose[:3, :3]
    assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    assert np.allclose(rotation[:, 2], [0, 0, 1], atol=1e-9)  # the top is the largest face
    assert np.allclose(extent, size, atol=0.003)
    c, s = np.cos(np.radians(yaw)), np.sin(np.radians(yaw))
    assert abs(rotation[:, 0] @ np.array([c, s, 0.0])) == pytest.approx(1.0, abs=0.01) or size[0] == size[1]
    # a DetectedSurface sequence works too
    pose2, extent2 = object_pose_extent([f.surface for f in faces])
    assert np.allclose(pose, pose2)
    assert np.allclose(extent, extent2)


def test_pose_of_nothing_is_an_error() -> None:
    with pytest.raises(ValueError, match="at least one"):
        object_pose_extent([])


@pytest.mark.parametrize("seed", range(5))
def test_hull_area_matches_scipy(seed: int) -> None:
    from clutterbt.skills.find_in_bin.perception.objects import _hull_area
    from scipy.spatial import ConvexHull

    coords = np.random.default_rng(seed).normal(size=(200, 2)) * 0.03 + 0.4
    assert _hull_area(coords, len(coords)) == pytest.approx(ConvexHull(coords).volume, rel=1e-9)


def test_hull_area_of_collinear_points_is_the_count_fallback() -> None:
    from clutterbt.skills.find_in_bin.perception.objects import _hull_area

    coords = np.column_stack([np.linspace(0.0, 0.1, 20), np.zeros(20)])
    assert _hull_area(coords, 20) == pytest.approx(20e-12)


@pytest.mark.parametrize("seed", range(4))
def test_convexity_bounds_agree_with_the_nearest_neighbour_test(seed: int) -> None:
    from clutterbt.skills.find_in_bin.perception.objects import _convex_from, _Prepared, _signed_front

    rng = np.random.default_rng(seed)
    normal = np.array([0.0, 0.0, 1.0])
    grid = np.stack(np.meshgrid(np.linspace(0, 0.04, 20), np.linspace(0, 0.03, 15)), axis=-1).reshape(-1, 2)
    own_points = np.column_stack([grid, rng.normal(0.0, 0.0015, len(grid))])  # a noisy horizontal face
    own = _Prepared.of(DetectedSurface(0, "red", "plane", own_points, np.zeros((len(grid), 2), np.int64), own_points.mean(axis=0), normal))
    for offset in np.linspace(-0.02, 0.02, 41):  # other points from well behind to well in front, through tol
        other = np.column_stack([rng.uniform(0, 0.04, (100, 2)), rng.normal(offset, 0.002, 100)])
        _, nearest = own.tree.query(other, k=1)
        expected = _signed_front(own, other, nearest) <= 0.005
        assert _convex_from(own, other, 0.005) == expected
