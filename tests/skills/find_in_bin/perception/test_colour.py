"""container_mask and colour_clusters: on synthetic frames and on frames the simulator renders."""

from __future__ import annotations

import colorsys
from collections.abc import Iterator

import numpy as np
import pytest
from clutterbt.backends.camera_model import KINECT_V2_DEPTH
from clutterbt.backends.objectdb import load_blocks
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.skills.find_in_bin.perception.colour import colour_clusters, container_mask, database_hues

BIN_WORLD = shipped_workspace("bin")
BIN = BIN_WORLD.container
TABLE = BIN_WORLD.table
assert BIN is not None

COLOURS = load_blocks().colours


def _looking_down(height: float = 0.65) -> np.ndarray:
    """Camera above the bin's centre, optical z pointing down (x along world x, y along -y)."""
    t = np.eye(4)
    t[:3, :3] = np.diag([1.0, -1.0, -1.0])
    t[:3, 3] = [BIN.center_xy[0], BIN.center_xy[1], height]
    return t


def _frame(rgb: np.ndarray, depth: np.ndarray) -> RGBDFrame:
    return RGBDFrame(rgb=rgb, depth=depth.astype(np.float32), intrinsics=KINECT_V2_DEPTH, T_world_camera=_looking_down(), stamp=0.0, camera="test")


def _flat_scene(height_above_bottom: float) -> tuple[np.ndarray, np.ndarray]:
    """Depth of a horizontal plane at ``BIN.bottom_z + height_above_bottom`` and a grey image."""
    h, w = KINECT_V2_DEPTH.height, KINECT_V2_DEPTH.width
    depth = np.full((h, w), 0.65 - (BIN.bottom_z + height_above_bottom), dtype=np.float32)
    return np.full((h, w, 3), 128, dtype=np.uint8), depth


def test_database_hues_match_the_yaml() -> None:
    hues = database_hues(COLOURS)
    assert hues["red"] == pytest.approx(0.0, abs=1.0)
    assert hues["yellow"] == pytest.approx(51.0, abs=2.0)
    assert hues["purple"] == pytest.approx(281.0, abs=2.0)


def test_container_mask_keeps_contents_and_drops_bin_and_table() -> None:
    rgb, depth = _flat_scene(0.02)
    mask = container_mask(_frame(rgb, depth), BIN, TABLE)
    points, valid = _frame(rgb, depth).points_world()
    r = np.hypot(points[:, 0] - BIN.center_xy[0], points[:, 1] - BIN.center_xy[1])
    inner = np.zeros(depth.shape, dtype=bool)
    inner[valid] = r < 0.05  # a plane 20 mm up is inside the bowl well within 50 mm of the axis
    assert mask[inner].all()
    # Just above the bowl's bottom (1 mm): the bin's own surface, excluded.
    rgb, depth = _flat_scene(0.001)
    assert not container_mask(_frame(rgb, depth), BIN, TABLE)[inner].any()
    # The table (z = 0, outside and below the bowl): excluded.
    depth = np.full_like(depth, 0.65)
    assert not container_mask(_frame(rgb, depth), BIN, TABLE).any()


def test_all_nan_depth_gives_empty_mask_and_no_clusters() -> None:
    rgb, depth = _flat_scene(0.02)
    frame = _frame(rgb, np.full_like(depth, np.nan))
    mask = container_mask(frame, BIN, TABLE)
    assert mask.shape == depth.shape
    assert not mask.any()
    assert colour_clusters(frame, mask, COLOURS) == []
    assert colour_clusters(frame, np.ones_like(mask), COLOURS) == []  # invalid depth never clusters


def test_colour_clusters_assign_each_patch_to_its_colour_and_reject_grey_and_dark() -> None:
    rgb, depth = _flat_scene(0.02)
    names = list(COLOURS)
    for i, name in enumerate(names):  # 30 x 30 patches, shaded to 70 % brightness
        r, g, b = COLOURS[name]
        hue, sat, val = colorsys.rgb_to_hsv(r, g, b)
        shaded = colorsys.hsv_to_rgb(hue, sat, 0.7 * val)
        rgb[100:130, 60 + 70 * i : 90 + 70 * i] = np.round(np.array(shaded) * 255).astype(np.uint8)
    rgb[200:230, 60:90] = (25, 5, 5)  # value 0.10: a shadow
    rgb[200:230, 150:180] = (200, 190, 185)  # off-white: low saturation
    rgb[102, 62] = (0, 0, 255)  # a one-pixel speckle of blue inside red, removed by the opening
    frame = _frame(rgb, depth)
    clusters = colour_clusters(frame, np.ones(depth.shape, dtype=bool), COLOURS)
    assert [c.colour for c in clusters] == names
    hues = database_hues(COLOURS)
    for i, cluster in enumerate(clusters):
        rows, cols = np.nonzero(cluster.mask)
        assert rows.min() >= 100
        assert rows.max() < 130
        assert cols.min() >= 60 + 70 * i
        assert cols.max() < 90 + 70 * i
        assert 850 <= len(rows) <= 900  # the opening may nibble corners only
        d = (cluster.hue_deg - hues[cluster.colour] + 180.0) % 360.0 - 180.0
        assert abs(d) < 3.0


@pytest.fixture(scope="module")
def sim_frame() -> Iterator[tuple[RGBDFrame, list[tuple[str, str]]]]:
    from clutterbt.backends.sim.factory import create

    backend = create({"world": "bin", "seed": 3, "n_blocks": 7})
    try:
        frame = backend.cameras["head"].capture()
        yield frame, [(o.model_name, o.colour) for o in backend.scene.objects]
    finally:
        backend.close()


def test_sim_frame_clusters_are_the_blocks_colours(sim_frame: tuple[RGBDFrame, list[tuple[str, str]]]) -> None:
    frame, blocks = sim_frame
    mask = container_mask(frame, BIN, TABLE)
    assert mask.any()
    clusters = colour_clusters(frame, mask, COLOURS)
    found = {c.colour for c in clusters}
    present = {colour for _, colour in blocks}
    assert found <= present
    assert len(found) >= len(present) - 1  # one colour may be hidden under the others
    for cluster in clusters:
        assert cluster.mask.dtype == bool
        assert cluster.mask.shape == frame.depth.shape
        assert not (cluster.mask & ~mask).any()
        assert np.isfinite(frame.depth[cluster.mask]).all()
    union = np.zeros_like(mask)
    for cluster in clusters:
        assert not (union & cluster.mask).any()  # disjoint
        union |= cluster.mask
    assert union.sum() > 0.6 * mask.sum()  # most of the container's contents are blocks, not bin


def test_world_points_match_the_matrix_product() -> None:
    from clutterbt.skills.find_in_bin.perception.colour import valid_world_points

    rng = np.random.default_rng(0)
    h, w = KINECT_V2_DEPTH.height, KINECT_V2_DEPTH.width
    depth = rng.uniform(0.4, 0.9, size=(h, w)).astype(np.float32)
    depth[rng.random((h, w)) < 0.1] = np.nan
    t = _looking_down()
    t[:3, :3] = t[:3, :3] @ np.array([[0.8, -0.6, 0.0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0]])  # not axis-aligned
    frame = RGBDFrame(rgb=np.zeros((h, w, 3), np.uint8), depth=depth, intrinsics=KINECT_V2_DEPTH, T_world_camera=t, stamp=0.0, camera="test")
    points, valid = valid_world_points(frame)
    rows, cols = np.nonzero(np.isfinite(depth))
    k = KINECT_V2_DEPTH
    d = depth[rows, cols].astype(np.float64)
    cam = np.stack([(cols - k.cx) / k.fx * d, (rows - k.cy) / k.fy * d, d], axis=1)
    assert np.array_equal(valid, np.isfinite(depth))
    np.testing.assert_allclose(points, cam @ t[:3, :3].T + t[:3, 3], rtol=0.0, atol=1e-15)
