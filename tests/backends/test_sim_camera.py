"""The simulated camera stack: projection and depth of both render paths, the noise model, captures, visibility."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
import pytest
from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD, KINECT_V2_DEPTH, CameraIntrinsics
from clutterbt.backends.frames import invert, look_at, matrix_pose, pose_matrix, transform_points
from clutterbt.backends.objectdb import load_blocks, mesh
from clutterbt.backends.protocols import Camera
from clutterbt.backends.sim.camera import SimCamera
from clutterbt.backends.sim.depth_noise import DepthNoiseModel
from clutterbt.backends.sim.render import Renderer, RendererName, depth_from_zbuffer, disable_egl_shadow_map, projection_matrix, write_obj
from clutterbt.backends.sim.visibility import AloneRenderer, visible_fraction
from numpy.typing import NDArray

KINDS: list[RendererName] = ["egl", "tiny"]
SMALL = CameraIntrinsics(160, 120, 150.0, 140.0, 83.3, 57.6)  # non-square pixels, off-centre principal point


class World:
    """A DIRECT client with its renderer, closed by the fixture."""

    def __init__(self, kind: RendererName) -> None:
        self.client = int(p.connect(p.DIRECT))
        self.renderer = Renderer.create(self.client, prefer=kind)

    def box(
        self, half_extents: tuple[float, float, float], pose: NDArray[np.float64], rgba: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0)
    ) -> int:
        shape = p.createVisualShape(p.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=list(rgba), physicsClientId=self.client)
        position, quaternion = matrix_pose(pose)
        return int(p.createMultiBody(0.0, -1, shape, position.tolist(), quaternion.tolist(), physicsClientId=self.client))

    def sphere(self, radius: float, position: NDArray[np.float64]) -> int:
        shape = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=[0.2, 0.6, 0.9, 1.0], physicsClientId=self.client)
        return int(p.createMultiBody(0.0, -1, shape, position.tolist(), physicsClientId=self.client))

    def mesh_body(self, obj: Path, pose: NDArray[np.float64]) -> int:
        shape = p.createVisualShape(p.GEOM_MESH, fileName=str(obj), rgbaColor=[0.9, 0.8, 0.1, 1.0], physicsClientId=self.client)
        position, quaternion = matrix_pose(pose)
        return int(p.createMultiBody(0.0, -1, shape, position.tolist(), quaternion.tolist(), physicsClientId=self.client))

    def close(self) -> None:
        self.renderer.close()
        if p.isConnected(physicsClientId=self.client):
            p.disconnect(physicsClientId=self.client)


def _world(kind: RendererName) -> Iterator[World]:
    world = World(kind)
    if kind == "egl" and world.renderer.name != "egl":
        world.close()
        pytest.skip("pybullet's EGL renderer plugin (eglRenderer) did not load on this machine")
    try:
        yield world
    finally:
        world.close()


@pytest.fixture(params=KINDS)
def world(request: pytest.FixtureRequest) -> Iterator[World]:
    yield from _world(request.param)


@pytest.fixture
def egl_world() -> Iterator[World]:
    yield from _world("egl")


@pytest.fixture
def tiny_world() -> Iterator[World]:
    yield from _world("tiny")


@pytest.fixture
def any_world() -> Iterator[World]:
    """An EGL world when the plugin loads, else a TinyRenderer one."""
    world = World("egl")
    try:
        yield world
    finally:
        world.close()


# --- projection and depth -------------------------------------------------------------------------


def test_projection_matrix_maps_optical_points_to_their_pixels() -> None:
    points = np.array([[0.1, -0.05, 0.7], [-0.3, 0.2, 1.9], [0.0, 0.0, 3.0]])
    matrix = projection_matrix(SMALL, 0.1, 5.0)
    opengl = np.c_[points[:, 0], -points[:, 1], -points[:, 2], np.ones(len(points))]
    clip = opengl @ matrix.T
    ndc = clip[:, :3] / clip[:, 3:]
    pixels = np.c_[(ndc[:, 0] + 1) * SMALL.width / 2 - 0.5, (1 - ndc[:, 1]) * SMALL.height / 2 - 0.5]
    np.testing.assert_allclose(pixels, SMALL.project(points), atol=1e-9)
    zbuffer = (ndc[:, 2] + 1) / 2
    np.testing.assert_allclose(depth_from_zbuffer(zbuffer, 0.1, 5.0), points[:, 2], rtol=1e-5)


def test_depth_from_zbuffer_spans_near_to_nothing() -> None:
    depth = depth_from_zbuffer(np.array([0.0, 0.5, 0.99999994, 1.0]), 0.1, 5.0)
    assert depth.dtype == np.float32
    assert depth[0] == pytest.approx(0.1)
    assert 0.1 < depth[1] < 5.0
    assert np.isinf(depth[2:]).all()


def test_a_sphere_renders_where_the_intrinsics_project_it(world: World) -> None:
    camera_pose = look_at([0.35, -0.25, 0.55], [0.0, 0.0, 0.0])
    targets = [np.array([0.0, 0.0, 0.0]), np.array([0.12, 0.05, 0.02]), np.array([-0.1, -0.12, 0.05])]
    body = world.sphere(0.025, targets[0])
    for target in targets:
        p.resetBasePositionAndOrientation(body, target.tolist(), [0, 0, 0, 1], physicsClientId=world.client)
        seg = world.renderer.render(SMALL, camera_pose, segmentation=True).seg
        assert seg is not None
        rows, cols = np.nonzero(seg == body)
        assert len(rows) > 50
        expected = SMALL.project(transform_points(invert(camera_pose), target[None]))[0]
        assert np.hypot(cols.mean() - expected[0], rows.mean() - expected[1]) < 1.0, (world.renderer.name, target)


def test_depth_is_the_distance_along_the_optical_axis(world: World) -> None:
    camera_pose = look_at([0.3, -0.2, 1.2], [0.0, 0.05, 0.1])
    distance, half_thickness = 1.0, 0.05
    wall = camera_pose @ pose_matrix([0.0, 0.0, distance + half_thickness])  # box axes along the camera's
    world.box((3.0, 3.0, half_thickness), wall)
    intrinsics = KINECT_V2_DEPTH.scaled(256, 212)
    depth = world.renderer.render(intrinsics, camera_pose).depth
    h, w = depth.shape
    for v, u in [(h // 2, w // 2), (0, 0), (0, w - 1), (h - 1, 0), (h - 1, w - 1)]:
        assert depth[v, u] == pytest.approx(distance, abs=1e-3), (world.renderer.name, u, v)
    assert np.abs(depth - distance).max() < 1e-3
    ray_length = distance * np.linalg.norm(intrinsics.rays()[0, 0])
    assert ray_length > distance + 0.3  # the corners' rays are far longer: depth is not the ray length


def test_egl_and_tiny_renderers_agree_on_depth(egl_world: World, tiny_world: World) -> None:
    camera_pose = look_at([0.25, -0.35, 0.9], [0.0, 0.0, 0.0])
    rng = np.random.default_rng(4)
    boxes = [((1.5, 1.5, 0.01), pose_matrix([0.0, 0.0, -0.01]))]
    for _ in range(6):
        hx, hy, hz = (float(x) for x in rng.uniform(0.01, 0.04, 3))
        yaw = float(rng.uniform(-np.pi, np.pi))
        boxes.append(((hx, hy, hz), pose_matrix([*rng.uniform(-0.15, 0.15, 2), hz], [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])))
    depths = []
    for world in (egl_world, tiny_world):
        for half_extents, pose in boxes:
            world.box(half_extents, pose)
        depths.append(world.renderer.render(KINECT_V2_DEPTH.scaled(256, 212), camera_pose).depth)
    egl, tiny = depths
    both = np.isfinite(egl) & np.isfinite(tiny)
    assert both.mean() > 0.9
    difference = np.abs(egl - tiny)[both]
    # EGL is within 0.2 mm of the truth; TinyRenderer is off by up to ~2.5 mm across large tilted
    # triangles (here the 3 m ground square); the rest are silhouette pixels rasterised differently.
    assert np.median(difference) < 2e-3
    assert np.mean(difference < 4e-3) > 0.95


def test_egl_renderer_must_come_before_the_bodies() -> None:
    client = int(p.connect(p.DIRECT))
    try:
        shape = p.createVisualShape(p.GEOM_SPHERE, radius=0.1, physicsClientId=client)
        p.createMultiBody(0.0, -1, shape, physicsClientId=client)
        with pytest.raises(ValueError, match="before building the scene"):
            Renderer.create(client, prefer="egl")
        assert Renderer.create(client, prefer="tiny").name == "tiny"
    finally:
        p.disconnect(physicsClientId=client)


def test_one_egl_renderer_at_a_time(egl_world: World) -> None:
    client = int(p.connect(p.DIRECT))
    try:
        second = Renderer.create(client, prefer="egl")
        assert second.name == "tiny"
        assert "another client" in second.reason
    finally:
        p.disconnect(physicsClientId=client)
    egl_world.close()  # and once it is closed, the plugin is free again
    client = int(p.connect(p.DIRECT))
    try:
        third = Renderer.create(client, prefer="egl")
        assert third.name == "egl"
        third.close()
    finally:
        p.disconnect(physicsClientId=client)


def test_the_shadow_map_switch_leaves_other_files_alone(tmp_path: Path) -> None:
    not_elf = tmp_path / "plugin.so"
    not_elf.write_text("not a shared library")
    assert disable_egl_shadow_map(str(not_elf)) is False
    assert disable_egl_shadow_map(str(tmp_path / "missing.so")) is False


# --- the noise model ------------------------------------------------------------------------------

NARROW = CameraIntrinsics(64, 48, 500.0, 500.0, 31.5, 23.5)  # ~7 degree field of view: one incidence angle per plane


def _wall(z: float, intrinsics: CameraIntrinsics = KINECT_V2_DEPTH) -> NDArray[np.float32]:
    return np.full((intrinsics.height, intrinsics.width), z, dtype=np.float32)


def test_axial_noise_grows_with_distance_as_documented() -> None:
    model = DepthNoiseModel()
    measured_sigmas = []
    for z in (0.8, 1.5, 2.5, 3.5):
        measured = model.apply(_wall(z), KINECT_V2_DEPTH, np.random.default_rng(11))
        error = (measured - np.float32(z))[np.isfinite(measured)]
        expected = math.sqrt(float(model.sigma(z)) ** 2 + model.quantum_m**2 / 12)  # plus the quantisation's
        assert np.std(error) == pytest.approx(expected, rel=0.05), z
        assert abs(np.mean(error)) < 0.1 * expected
        measured_sigmas.append(float(np.std(error)))
    assert measured_sigmas == sorted(measured_sigmas)
    assert float(model.sigma(0.8)) == pytest.approx(0.0015 + 0.0019 * 0.16)
    assert float(model.sigma(3.0)) == pytest.approx(0.0015 + 0.0019 * 2.6**2)


def test_depth_is_quantised_to_millimetres() -> None:
    measured = DepthNoiseModel().apply(_wall(1.2345), KINECT_V2_DEPTH, np.random.default_rng(0))
    valid = measured[np.isfinite(measured)]
    np.testing.assert_allclose(valid * 1000, np.round(valid * 1000), atol=1e-3)


def test_out_of_range_and_empty_pixels_are_nan() -> None:
    model = DepthNoiseModel()
    rng = np.random.default_rng(2)
    assert np.isnan(model.apply(_wall(0.45), KINECT_V2_DEPTH, rng)).all()
    assert np.isnan(model.apply(_wall(4.55), KINECT_V2_DEPTH, rng)).all()
    assert np.isfinite(model.apply(_wall(4.45), KINECT_V2_DEPTH, rng)).mean() > 0.99
    assert np.isnan(model.apply(_wall(np.inf), KINECT_V2_DEPTH, rng)).all()
    valid = np.isfinite(model.apply(_wall(2.0), KINECT_V2_DEPTH, rng)).mean()
    assert 0.995 < valid < 1.0  # only the 0.1 % dropout


def test_discontinuities_give_flying_pixels() -> None:
    z = _wall(1.0)
    z[:, 256:] = 1.5
    measured = DepthNoiseModel().apply(z, KINECT_V2_DEPTH, np.random.default_rng(5))
    edge = np.isnan(measured[:, 255:257]).mean()
    assert 0.4 < edge < 0.6  # flying_probability 0.5
    assert np.isnan(measured[:, :250]).mean() < 0.005
    assert np.isnan(measured[:, 262:]).mean() < 0.005


def test_grazing_surfaces_are_nan() -> None:
    def tilted_plane(angle_deg: float) -> NDArray[np.float32]:
        normal = np.array([math.sin(math.radians(angle_deg)), 0.0, -math.cos(math.radians(angle_deg))])
        offset = float(normal @ np.array([0.0, 0.0, 1.5]))  # the plane n . P = offset passes 1.5 m ahead
        return np.asarray(offset / (NARROW.rays() @ normal), dtype=np.float32)

    model = DepthNoiseModel()
    assert np.isnan(model.apply(tilted_plane(86.0), NARROW, np.random.default_rng(1))).mean() > 0.98
    assert np.isnan(model.apply(tilted_plane(60.0), NARROW, np.random.default_rng(1))).mean() < 0.01


def test_noise_is_reproducible_and_independent_of_the_band_size() -> None:
    z = _wall(1.3)
    z[100:200, 100:300] = 0.9
    model = DepthNoiseModel()
    a = model.apply(z, KINECT_V2_DEPTH, np.random.default_rng(7))
    b = model.apply(z, KINECT_V2_DEPTH, np.random.default_rng(7), band_rows=13)
    c = model.apply(z, KINECT_V2_DEPTH, np.random.default_rng(8))
    assert a.tobytes() == b.tobytes()
    assert a.tobytes() != c.tobytes()


def test_noise_parameters_are_validated() -> None:
    with pytest.raises(ValueError, match="min_range_m < max_range_m"):
        DepthNoiseModel(min_range_m=5.0)
    with pytest.raises(ValueError, match="probabilities"):
        DepthNoiseModel(flying_probability=1.5)


# --- the camera -----------------------------------------------------------------------------------


def _scene(world: World) -> list[int]:
    bodies = [world.box((1.5, 1.5, 0.01), pose_matrix([0.0, 0.0, -0.01]), (0.6, 0.6, 0.6, 1.0))]
    rng = np.random.default_rng(0)
    for _ in range(5):
        hx, hy, hz = (float(x) for x in rng.uniform(0.02, 0.04, 3))
        r, g, b = (float(x) for x in rng.uniform(0.2, 1.0, 3))
        bodies.append(world.box((hx, hy, hz), pose_matrix([*rng.uniform(-0.15, 0.15, 2), hz]), (r, g, b, 1.0)))
    return bodies


def test_a_registered_capture_is_a_stamped_noisy_frame(any_world: World) -> None:
    bodies = _scene(any_world)
    camera_pose = look_at([0.0, -0.4, 1.0], [0.0, 0.0, 0.0])
    clock = iter([1.25, 2.5])
    camera = SimCamera(
        any_world.client, any_world.renderer, "head", KINECT_V2_DEPTH, lambda: camera_pose, lambda: next(clock), DepthNoiseModel(), seed=3
    )
    assert isinstance(camera, Camera)
    frame = camera.capture()
    assert frame.rgb.shape == (424, 512, 3)
    assert frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (424, 512)
    assert frame.depth.dtype == np.float32
    assert frame.registered
    assert frame.camera == "head"
    assert frame.stamp == 1.25
    np.testing.assert_array_equal(frame.T_world_camera, camera_pose)
    assert 0.9 < frame.valid_fraction() < 1.0
    assert camera.last_segmentation() is None
    camera.capture(with_segmentation=True)
    seg = camera.last_segmentation()
    assert seg is not None
    assert seg.shape == (424, 512)
    assert seg.dtype == np.int32
    assert set(bodies) <= set(np.unique(seg).tolist())


def test_an_unregistered_capture_has_both_resolutions(any_world: World) -> None:
    _scene(any_world)
    camera_pose = look_at([0.0, 0.0, 1.2], [0.0, 0.0, 0.0], up=[0.0, 1.0, 0.0])
    camera = SimCamera(
        any_world.client,
        any_world.renderer,
        "kinect",
        KINECT_V2_DEPTH,
        lambda: camera_pose,
        lambda: 0.0,
        DepthNoiseModel(),
        rgb_intrinsics=KINECT_V2_COLOUR_QHD,
    )
    frame = camera.capture()
    assert frame.rgb.shape == (540, 960, 3)
    assert frame.depth.shape == (424, 512)
    assert frame.rgb_intrinsics == KINECT_V2_COLOUR_QHD
    assert frame.intrinsics == KINECT_V2_DEPTH
    assert not frame.registered


def test_the_same_seed_gives_the_same_frames_bit_for_bit(any_world: World) -> None:
    _scene(any_world)
    camera_pose = look_at([0.1, -0.4, 0.9], [0.0, 0.0, 0.0])

    def camera(seed: int) -> SimCamera:
        return SimCamera(
            any_world.client, any_world.renderer, "head", KINECT_V2_DEPTH, lambda: camera_pose, lambda: 0.0, DepthNoiseModel(), seed=seed
        )

    first, second, other = camera(5), camera(5), camera(6)
    for _ in range(2):  # and the second frames too: the generators advance alike
        a, b, c = first.capture(), second.capture(), other.capture()
        assert a.depth.tobytes() == b.depth.tobytes()
        assert a.rgb.tobytes() == b.rgb.tobytes()
        assert a.depth.tobytes() != c.depth.tobytes()
    assert first.capture().depth.tobytes() != a.depth.tobytes()


def test_without_a_noise_model_depth_is_true_with_nan_for_nothing(any_world: World) -> None:
    any_world.box((0.1, 0.1, 0.01), pose_matrix([0.0, 0.0, 0.0]))
    camera_pose = look_at([0.0, 0.0, 1.01], [0.0, 0.0, 0.0], up=[0.0, 1.0, 0.0])
    camera = SimCamera(any_world.client, any_world.renderer, "ideal", SMALL, lambda: camera_pose, lambda: 0.0)
    depth = camera.capture().depth
    assert np.nanmax(np.abs(depth - 1.0)) < 1e-3
    assert np.isnan(depth[0, 0])  # beyond the box: nothing within the far plane


# --- visibility -----------------------------------------------------------------------------------


def test_visible_fraction_alone_half_hidden_and_out_of_view(world: World, tmp_path: Path) -> None:
    model = load_blocks().real_objects[0]
    vertices, triangles, _ = mesh(model)
    obj = write_obj(tmp_path / "block.obj", vertices, triangles)
    yaw = math.radians(30)
    object_pose = pose_matrix([0.0, 0.0, 0.03], [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])
    body = world.mesh_body(obj, object_pose)
    camera_pose = look_at([0.0, 0.0, 0.8], [0.0, 0.0, 0.0], up=[0.0, 1.0, 0.0])
    intrinsics = KINECT_V2_DEPTH

    with AloneRenderer.create() as alone:
        alone_mask = alone.mask(model.id, vertices, triangles, object_pose, intrinsics, camera_pose)
        assert alone_mask.sum() > 500
        np.testing.assert_array_equal(alone.mask(model.id, vertices, triangles, object_pose, intrinsics, camera_pose, crop=False), alone_mask)
        seg = world.renderer.render(intrinsics, camera_pose, segmentation=True).seg
        assert seg is not None
        assert visible_fraction(seg, body, alone_mask) == pytest.approx(1.0, abs=0.01)

        world.box((0.1, 0.2, 0.005), pose_matrix([-0.1, 0.0, 0.2]))  # covers x < 0, the object's half
        seg = world.renderer.render(intrinsics, camera_pose, segmentation=True).seg
        assert seg is not None
        assert visible_fraction(seg, body, alone_mask) == pytest.approx(0.5, abs=0.1)

        behind = pose_matrix([0.0, 0.0, 1.5])
        empty = alone.mask(model.id, vertices, triangles, behind, intrinsics, camera_pose)
        assert not empty.any()
        assert visible_fraction(seg, body, empty) == 0.0
        assert alone.cached == 1
