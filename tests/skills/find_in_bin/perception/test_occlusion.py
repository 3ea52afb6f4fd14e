"""The occlusion status check (Fig. 7) on depth images rendered directly from known geometry."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from clutterbt.backends.camera_model import CameraIntrinsics
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.find_in_bin.perception.occlusion import RingStatus, is_occluded, occlusion_rays
from clutterbt.skills.find_in_bin.perception.types import DetectedSurface
from numpy.typing import NDArray
from scipy.spatial import ConvexHull

INTR = CameraIntrinsics(200, 160, 365.0, 365.0, 99.5, 79.5)  # about Kinect V2's pixel density
CAMERA_Z = 1.0
# camera 1 m above the world origin, looking straight down: x_c = x_w, y_c = -y_w, z_c = -z_w
T_WORLD_CAMERA = np.array([[1.0, 0, 0, 0], [0, -1.0, 0, 0], [0, 0, -1.0, CAMERA_Z], [0, 0, 0, 1.0]])
FLOOR_Z = 0.1  # depth 0.9 m


@dataclass(frozen=True)
class Rect:
    """A horizontal rectangle at height z, world, m."""

    z: float
    x: tuple[float, float]
    y: tuple[float, float]


@dataclass(frozen=True)
class Cylinder:
    """A cylinder lying along world x: axis at (y, z), radius r, from x0 to x1, m."""

    y: float
    z: float
    r: float
    x: tuple[float, float]


Primitive = Rect | Cylinder


def render(primitives: list[Primitive]) -> tuple[NDArray[np.float32], NDArray[np.int64], NDArray[np.float64]]:
    """Depth (H, W) m, label (H, W) (-1 floor, i primitive i) and world points (H, W, 3) of floor + primitives."""
    rays_c = INTR.rays().reshape(-1, 3)
    d = rays_c @ T_WORLD_CAMERA[:3, :3].T  # world directions, t = optical depth
    o = T_WORLD_CAMERA[:3, 3]
    depth = (FLOOR_Z - o[2]) / d[:, 2]
    label = np.full(len(d), -1, dtype=np.int64)
    for k, prim in enumerate(primitives):
        if isinstance(prim, Rect):
            t = (prim.z - o[2]) / d[:, 2]
            p = o + t[:, None] * d
            hit = (p[:, 0] >= prim.x[0]) & (p[:, 0] <= prim.x[1]) & (p[:, 1] >= prim.y[0]) & (p[:, 1] <= prim.y[1])
        else:
            oy, oz = o[1] - prim.y, o[2] - prim.z
            a = d[:, 1] ** 2 + d[:, 2] ** 2
            b = 2 * (oy * d[:, 1] + oz * d[:, 2])
            c = oy**2 + oz**2 - prim.r**2
            disc = b**2 - 4 * a * c
            t = np.where(disc >= 0, (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a), np.inf)
            px = o[0] + t * d[:, 0]
            hit = np.isfinite(t) & (px >= prim.x[0]) & (px <= prim.x[1])
        closer = hit & (t < depth)
        depth[closer] = t[closer]
        label[closer] = k
    points = o + depth[:, None] * d
    shape = (INTR.height, INTR.width)
    return depth.reshape(shape).astype(np.float32), label.reshape(shape), points.reshape(*shape, 3)


def frame_of(depth: NDArray[np.float32]) -> RGBDFrame:
    rgb = np.zeros((INTR.height, INTR.width, 3), dtype=np.uint8)
    return RGBDFrame(rgb=rgb, depth=depth, intrinsics=INTR, T_world_camera=T_WORLD_CAMERA, stamp=0.0)


def plane_surface(points_img: NDArray[np.float64], mask: NDArray[np.bool_], *, with_boundary: bool = True) -> DetectedSurface:
    """A horizontal plane surface (normal +z, towards the camera) from the pixels in ``mask``."""
    pixels = np.argwhere(mask).astype(np.int64)
    points = points_img[mask]
    boundary = np.zeros((0, 3))
    if with_boundary:
        hull = ConvexHull(points[:, :2])
        boundary = points[hull.vertices]
    return DetectedSurface(0, "red", "plane", points, pixels, points.mean(axis=0), np.array([0.0, 0.0, 1.0]), boundary=boundary)


def cylinder_surface(points_img: NDArray[np.float64], mask: NDArray[np.bool_], cyl: Cylinder, max_angle_deg: float) -> DetectedSurface:
    """The cylinder's pixels whose normal is within ``max_angle_deg`` of up; boundary left to the hull fallback."""
    pts = points_img[mask]
    radial = pts[:, 1:] - np.array([cyl.y, cyl.z])
    keep = np.degrees(np.arccos(np.clip(radial[:, 1] / np.linalg.norm(radial, axis=1), -1, 1))) <= max_angle_deg
    pixels = np.argwhere(mask).astype(np.int64)[keep]
    points = pts[keep]
    centroid = points.mean(axis=0)
    normal = np.array([0.0, centroid[1] - cyl.y, centroid[2] - cyl.z])
    normal /= np.linalg.norm(normal)
    return DetectedSurface(1, "red", "cylinder", points, pixels, centroid, normal, axis=np.array([1.0, 0, 0]), radius=cyl.r)


BLOCK_TOP = Rect(0.2, (-0.03, 0.03), (-0.02, 0.02))  # depth 0.8 m over the floor at 0.9 m
PLATE = Rect(0.15, (-0.05, 0.05), (-0.05, 0.05))
OCCLUDER = Rect(0.25, (0.02, 0.08), (-0.08, 0.08))  # covers the plate's +x strip, across its boundary


def test_block_on_the_floor_seen_from_above_is_not_occluded() -> None:
    depth, label, pts = render([BLOCK_TOP])
    surface = plane_surface(pts, label == 0)
    rays = occlusion_rays(surface, frame_of(depth))
    assert len(rays.ring_points) > 50
    assert np.all(rays.status == RingStatus.CLEAR)
    assert rays.obstructed_fraction == 0.0
    assert not is_occluded(surface, frame_of(depth))
    # the ring lies in the surface's plane, just outside it
    assert np.allclose(rays.ring_points[:, 2], BLOCK_TOP.z, atol=1e-3)
    assert np.all((np.abs(rays.ring_points[:, 0]) > 0.03) | (np.abs(rays.ring_points[:, 1]) > 0.02))
    assert np.allclose(rays.expected_depth, CAMERA_Z - BLOCK_TOP.z, atol=1e-6)


def test_surface_partly_covered_by_a_nearer_patch_is_occluded() -> None:
    depth, label, pts = render([PLATE, OCCLUDER])
    surface = plane_surface(pts, label == 0)
    rays = occlusion_rays(surface, frame_of(depth))
    assert is_occluded(surface, frame_of(depth))
    # the obstructed ring points are the ones along the edge under the occluder (x ~ 0.02 + ring)
    obstructed = rays.ring_points[rays.obstructed]
    assert len(obstructed) > 0
    assert np.all(obstructed[:, 0] > 0.015)
    assert 0.2 < rays.obstructed_fraction < 0.4  # one of the 70 x 100 mm visible region's four edges


def test_same_plate_without_the_occluder_is_not_occluded() -> None:
    depth, label, pts = render([PLATE])
    assert not is_occluded(plane_surface(pts, label == 0), frame_of(depth))


def test_fraction_threshold_and_margin_decide() -> None:
    depth, label, pts = render([PLATE, OCCLUDER])
    surface = plane_surface(pts, label == 0)
    assert not is_occluded(surface, frame_of(depth), min_fraction=0.5)
    # the occluder is 100 mm nearer: a margin larger than that sees nothing in front
    assert not is_occluded(surface, frame_of(depth), depth_margin_mm=150.0)


def test_boundary_falls_back_to_the_points_hull() -> None:
    depth, label, pts = render([PLATE, OCCLUDER])
    assert is_occluded(plane_surface(pts, label == 0, with_boundary=False), frame_of(depth))
    depth, label, pts = render([BLOCK_TOP])
    assert not is_occluded(plane_surface(pts, label == 0, with_boundary=False), frame_of(depth))


def test_invalid_depth_around_a_surface_does_not_make_it_occluded() -> None:
    depth, label, pts = render([BLOCK_TOP])
    depth[label != 0] = np.nan
    surface = plane_surface(pts, label == 0)
    rays = occlusion_rays(surface, frame_of(depth))
    assert not np.any(rays.obstructed)
    assert np.mean(rays.status == RingStatus.UNKNOWN) > 0.5
    assert not is_occluded(surface, frame_of(depth))


def test_ring_outside_the_mask_is_not_obstructed() -> None:
    depth, label, pts = render([PLATE, OCCLUDER])
    surface = plane_surface(pts, label == 0)
    mask = label != 1  # the occluder's pixels are not the container's
    rays = occlusion_rays(surface, frame_of(depth), mask=mask)
    assert np.any(rays.status == RingStatus.OUTSIDE)
    assert np.all(rays.pixels[rays.status == RingStatus.OUTSIDE] == -1)
    assert not is_occluded(surface, frame_of(depth), mask=mask)
    with pytest.raises(ValueError, match="mask"):
        occlusion_rays(surface, frame_of(depth), mask=np.ones((3, 3), dtype=bool))


def test_surface_without_a_boundary_is_reported_occluded() -> None:
    depth, _, _ = render([])
    point = np.array([[0.0, 0.0, FLOOR_Z]])
    surface = DetectedSurface(0, "red", "plane", point, np.zeros((1, 2), dtype=np.int64), point[0], np.array([0.0, 0, 1]))
    assert len(occlusion_rays(surface, frame_of(depth)).ring_points) == 0
    assert is_occluded(surface, frame_of(depth))


CYL = Cylinder(0.0, FLOOR_Z + 0.03, 0.03, (-0.05, 0.05))


@pytest.mark.parametrize("max_angle_deg", [60.0, 85.0])
def test_lying_cylinder_is_not_occluded_by_itself(max_angle_deg: float) -> None:
    depth, label, pts = render([CYL])
    surface = cylinder_surface(pts, label == 0, CYL, max_angle_deg)
    rays = occlusion_rays(surface, frame_of(depth))
    assert len(rays.ring_points) > 50
    # ring points lie on the cylinder (its unrolled boundary, offset along the surface)
    radial = np.linalg.norm(rays.ring_points[:, 1:] - np.array([CYL.y, CYL.z]), axis=1)
    assert np.allclose(radial, CYL.r, atol=1e-6)
    assert not is_occluded(surface, frame_of(depth))


def test_cylinder_under_a_bar_is_occluded() -> None:
    bar = Rect(0.2, (0.02, 0.06), (-0.08, 0.08))
    depth, label, pts = render([CYL, bar])
    surface = cylinder_surface(pts, label == 0, CYL, 60.0)
    assert is_occluded(surface, frame_of(depth))


def _offset_polygon_loop(polygon: NDArray[np.float64], offset: float, spacing: float) -> NDArray[np.float64]:
    """The per-edge loop the vectorised ring sampling replaced (the reference)."""
    x, y = polygon[:, 0], polygon[:, 1]
    if 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) < 0:
        polygon = polygon[::-1]
    samples = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        d = b - a
        length = float(np.hypot(d[0], d[1]))
        if length < 1e-9:
            continue
        outward = np.array([d[1], -d[0]]) / length
        n = max(1, round(length / spacing))
        s = (np.arange(n) + 0.5) / n
        samples.append(a + s[:, None] * d + offset * outward)
    return np.concatenate(samples, axis=0) if samples else np.zeros((0, 2))


@pytest.mark.parametrize("seed", range(5))
def test_vectorised_ring_sampling_matches_the_per_edge_loop_exactly(seed: int) -> None:
    from clutterbt.skills.find_in_bin.perception.occlusion import _offset_polygon

    rng = np.random.default_rng(seed)
    points = rng.normal(size=(30, 2)) * 0.02
    polygon = points[ConvexHull(points).vertices]
    if seed % 2:
        polygon = polygon[::-1]  # clockwise input is reversed first
    polygon = np.concatenate([polygon, polygon[:1]], axis=0)  # a repeated vertex: a zero-length edge
    assert np.array_equal(_offset_polygon(polygon, 0.006, 0.002), _offset_polygon_loop(polygon, 0.006, 0.002))
