"""detect_surfaces: synthetic planes and cylinders with known answers, then frames the simulator renders."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
import pytest
from clutterbt.backends.camera_model import KINECT_V2_DEPTH
from clutterbt.backends.objectdb import load_blocks
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.skills.find_in_bin.perception.colour import colour_clusters, container_mask
from clutterbt.skills.find_in_bin.perception.surfaces import detect_all_surfaces, detect_surfaces
from clutterbt.skills.find_in_bin.perception.types import ColourCluster

from tests.skills.find_in_bin.perception.stage import Stage

BIN_WORLD = shipped_workspace("bin")
BIN = BIN_WORLD.container
TABLE = BIN_WORLD.table
assert BIN is not None

COLOURS = load_blocks().colours
K = KINECT_V2_DEPTH
R_DOWN = np.diag([1.0, -1.0, -1.0])  # optical frame looking straight down: world = R_DOWN @ camera


def _frame(depth: np.ndarray) -> RGBDFrame:
    t = np.eye(4)
    t[:3, :3] = R_DOWN
    t[:3, 3] = [0.0, 0.0, 0.65]
    rgb = np.zeros((K.height, K.width, 3), dtype=np.uint8)
    return RGBDFrame(rgb=rgb, depth=depth.astype(np.float32), intrinsics=K, T_world_camera=t, stamp=0.0, camera="test")


def _noisy(depth: np.ndarray, seed: int = 0) -> np.ndarray:
    """Kinect-like noise: 1.6 mm Gaussian, 1 mm quantum."""
    rng = np.random.default_rng(seed)
    return np.round((depth + rng.normal(0.0, 0.0016, depth.shape)) * 1000.0) / 1000.0


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.acos(min(1.0, abs(float(np.dot(a, b))) / float(np.linalg.norm(a) * np.linalg.norm(b)))))


def test_two_planes_meeting_at_a_crease() -> None:
    rays = K.rays()
    x0 = np.array([0.0, 0.0, 0.60])  # the crease passes through here, along the optical y axis
    a, b = math.radians(20.0), math.radians(35.0)
    n1 = np.array([math.sin(a), 0.0, -math.cos(a)])  # camera frame, facing the camera
    n2 = np.array([-math.sin(b), 0.0, -math.cos(b)])
    depth = np.full((K.height, K.width), np.nan)
    left = rays[..., 0] < 0.0
    region = (np.abs(rays[..., 1]) < 0.12) & (np.abs(rays[..., 0]) < 0.12)
    d1 = (n1 @ x0) / (rays @ n1)
    d2 = (n2 @ x0) / (rays @ n2)
    depth[region & left] = d1[region & left]
    depth[region & ~left] = d2[region & ~left]
    frame = _frame(_noisy(depth))
    cluster = ColourCluster("yellow", region.copy(), 51.0)
    surfaces = detect_surfaces(frame, cluster)
    assert [s.kind for s in surfaces] == ["plane", "plane"]
    expected = {1: (R_DOWN @ n1, int((region & left).sum())), 2: (R_DOWN @ n2, int((region & ~left).sum()))}
    matched = set()
    for s in surfaces:
        key = min(expected, key=lambda k: _angle_deg(s.normal, expected[k][0]))
        normal, count = expected[key]
        matched.add(key)
        assert _angle_deg(s.normal, normal) < 3.0
        assert s.normal[2] > 0  # towards the camera above
        assert 0.85 * count <= len(s.points) <= 1.02 * count
        assert s.points.shape == (len(s.pixels), 3)
        assert s.pixels.dtype == np.int64
        assert np.allclose(s.centroid, s.points.mean(axis=0))
        assert s.boundary.shape[1] == 3
        assert len(s.boundary) >= 4
        assert np.abs((s.boundary - s.centroid) @ s.normal).max() < 1e-9  # in the plane
    assert matched == {1, 2}


def test_cylinder_radius_and_axis() -> None:
    radius, zc = 0.015, 0.62  # axis along the optical x axis at depth 0.62 m
    rays = K.rays()
    ry = rays[..., 1]
    qa, qb, qc = ry**2 + 1.0, -2.0 * zc, zc**2 - radius**2
    disc = qb**2 - 4 * qa * qc
    with np.errstate(invalid="ignore"):
        t = (-qb - np.sqrt(disc)) / (2 * qa)
    region = (disc > 0) & (np.abs(rays[..., 0] * t) < 0.03)
    # Drop the grazing rim, as the sensor does (normal more than 75 degrees from the ray).
    y, z = ry * t, t - zc
    cos_inc = np.abs(ry * y + z) / np.sqrt(ry**2 + 1.0) / radius
    region &= cos_inc > math.cos(math.radians(75.0))
    depth = np.where(region, t, np.nan)
    frame = _frame(_noisy(depth, seed=1))
    surfaces = detect_surfaces(frame, ColourCluster("blue", region, 223.0))
    cylinders = [s for s in surfaces if s.kind == "cylinder"]
    assert len(cylinders) == 1
    cyl = cylinders[0]
    assert cyl.radius is not None
    assert abs(cyl.radius - radius) < 0.002
    assert cyl.axis is not None
    assert _angle_deg(cyl.axis, np.array([1.0, 0.0, 0.0])) < 3.0
    assert len(cyl.points) >= 0.85 * region.sum()
    assert cyl.normal[2] > 0.9  # the centroid's normal points up, to the camera
    assert len(cyl.boundary) >= 4


def test_empty_inputs_give_no_surfaces() -> None:
    frame = _frame(np.full((K.height, K.width), np.nan))
    assert detect_surfaces(frame, ColourCluster("red", np.ones((K.height, K.width), dtype=bool), 0.0)) == []
    frame = _frame(np.full((K.height, K.width), 0.6))
    assert detect_surfaces(frame, ColourCluster("red", np.zeros((K.height, K.width), dtype=bool), 0.0)) == []
    speck = np.zeros((K.height, K.width), dtype=bool)
    speck[10:14, 10:14] = True  # 16 pixels: fewer than min_points
    assert detect_surfaces(frame, ColourCluster("red", speck, 0.0)) == []


def test_seeded_results_repeat() -> None:
    rays = K.rays()
    region = (np.abs(rays[..., 0]) < 0.1) & (np.abs(rays[..., 1]) < 0.1)
    frame = _frame(_noisy(np.where(region, 0.6, np.nan)))
    cluster = ColourCluster("red", region, 0.0)
    a = detect_surfaces(frame, cluster, rng=np.random.default_rng(5))
    b = detect_surfaces(frame, cluster, rng=np.random.default_rng(5))
    assert len(a) == len(b) == 1
    assert np.array_equal(a[0].pixels, b[0].pixels)


# -------------------------------------------------------------------------------------------------
# Frames rendered by the simulator: blocks placed by hand in the otherwise empty bin.


def _surfaces(frame: RGBDFrame) -> tuple[list[Any], list[ColourCluster]]:
    clusters = colour_clusters(frame, container_mask(frame, BIN, TABLE), COLOURS)
    return detect_all_surfaces(frame, clusters), clusters


CX, CY = BIN.center_xy
# model -> (rpy, centre height above the bin bottom, m); lying on a face, a side or its curved side.
POSES: dict[str, tuple[tuple[float, float, float], float]] = {
    "cube": ((0.0, 0.0, 0.5), 0.027),
    "square_bar": ((0.0, 0.0, 0.4), 0.017),
    "wedge": ((math.pi / 2, 0.0, 0.3), 0.011),
    "plank": ((0.0, 0.0, 0.6), 0.012),
    "roof": ((math.pi / 2, 0.0, 0.2), 0.012),
    "column": ((math.pi / 2, 0.0, 0.0), 0.017),  # lying, axis along world y, across the view
    "drum": ((0.0, 0.0, 0.0), 0.017),  # standing: its top circle and its curved side
}


@pytest.mark.parametrize("model", list(POSES))
def test_single_block_surfaces_match_visible_faces(stage: Stage, model: str) -> None:
    obj = stage.find(model)
    rpy, height = POSES[model]
    stage.place(obj.body_id, (CX, CY, BIN.bottom_z + height), rpy)
    try:
        frame = stage.capture()
        surfaces, clusters = _surfaces(frame)
    finally:
        stage.hide(obj.body_id)
    assert [c.colour for c in clusters] == [obj.colour]
    assert 1 <= len(surfaces) <= 4, [(s.kind, len(s.points)) for s in surfaces]
    assert all(s.colour == obj.colour for s in surfaces)
    explained = sum(len(s.points) for s in surfaces)
    assert explained >= 0.7 * clusters[0].mask.sum()
    for s in surfaces:
        to_camera = frame.T_world_camera[:3, 3] - s.centroid
        assert s.normal @ to_camera > 0
        if s.kind == "cylinder":
            assert s.radius is not None
            assert abs(s.radius - 0.015) < 0.004
    if model in ("cube", "square_bar", "plank", "wedge", "roof"):
        assert all(s.kind == "plane" for s in surfaces)
        assert len(surfaces) <= 3
    if model in ("cube", "square_bar", "plank"):  # lying on a face: the largest plane is the top
        top = max(surfaces, key=lambda s: len(s.points))
        assert _angle_deg(top.normal, np.array([0.0, 0.0, 1.0])) < 5.0
    if model == "column":  # the curved side, across the view: a cylinder along world y
        cyl = [s for s in surfaces if s.kind == "cylinder"]
        assert len(cyl) == 1
        assert cyl[0].axis is not None
        assert _angle_deg(cyl[0].axis, np.array([0.0, 1.0, 0.0])) < 8.0


def test_touching_blocks_of_one_colour_separate(stage: Stage) -> None:
    cube, bar = stage.find("cube", "blue"), stage.find("square_bar", "blue")
    stage.place(cube.body_id, (CX, CY - 0.026, BIN.bottom_z + 0.027))
    stage.place(bar.body_id, (CX, CY + 0.0155, BIN.bottom_z + 0.017), (0.0, 0.0, math.pi / 2))  # touching along y
    try:
        frame = stage.capture()
        surfaces, _ = _surfaces(frame)
    finally:
        stage.hide(cube.body_id)
        stage.hide(bar.body_id)
    assert surfaces
    owners = set()
    for s in surfaces:
        on_cube = s.points[:, 1] < CY - 0.0005
        share = max(on_cube.mean(), 1.0 - on_cube.mean())
        assert share > 0.95, (s.kind, len(s.points), on_cube.mean())
        owners.add(bool(on_cube.mean() > 0.5))
    assert owners == {True, False}
    tops = [s for s in surfaces if _angle_deg(s.normal, np.array([0.0, 0.0, 1.0])) < 5.0]
    heights = sorted(round(float(s.centroid[2] - BIN.bottom_z), 2) for s in tops)
    assert heights == [0.03, 0.05]


def test_empty_container_gives_no_surfaces(stage: Stage) -> None:
    frame = stage.capture()
    surfaces, clusters = _surfaces(frame)
    assert clusters == []
    assert surfaces == []


def test_full_bin_timing(stage: Stage) -> None:
    frame = stage.full
    mask = container_mask(frame, BIN, TABLE)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        clusters = colour_clusters(frame, mask, COLOURS)
        surfaces = detect_all_surfaces(frame, clusters)
        best = min(best, time.perf_counter() - t0)
    print(f"\ncolour_clusters + detect_surfaces on the full bin (28 blocks, seed 0): {1e3 * best:.1f} ms, {len(surfaces)} surfaces")
    assert len(surfaces) >= 15
    assert best < 1.0  # generous bound for loaded CI machines; the target (50 ms) is reported, not asserted


def test_scalar_cross_and_unit_are_bit_identical_to_the_batched_ones() -> None:
    from clutterbt.skills.core.perception.vec import cross, cross3
    from clutterbt.skills.find_in_bin.perception.surfaces import _unit, _unit3

    rng = np.random.default_rng(0)
    for a, b in rng.normal(size=(50, 2, 3)):
        assert np.array_equal(cross3(a, b), cross(a, b))
        assert np.array_equal(cross(a, b), np.cross(a, b))
        assert np.array_equal(_unit3(a), _unit(a))
