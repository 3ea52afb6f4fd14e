"""The detector's generated data: labels from segmentation masks, layouts, appearance, and one rendered scene of each split."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from clutterbt.backends.polygons import convex_hull, polygon_gap
from clutterbt.backends.table_objects import load_table_objects
from clutterbt.bench import detection_appearance as look
from clutterbt.bench.detection_data import (
    VIEWS_PER_SCENE,
    boxes_from_segmentation,
    ensure_cached,
    load_cached,
    sample_layout,
    scene_seed,
)
from clutterbt.skills.clear_then_grasp.types import CLASSES

TABLE = ((0.0, 0.9), (-0.6, 0.6))


def test_boxes_are_the_visible_pixels_edges() -> None:
    seg = np.full((20, 30), -1, dtype=np.int32)
    seg[2:5, 10:20] = 7  # rows 2..4, columns 10..19
    seg[10:12, 0:3] = 8  # 6 pixels: below the threshold
    seg[15, 25] = 9  # not labelled
    boxes, labels = boxes_from_segmentation(seg, {7: 3, 8: 1, 11: 2}, min_pixels=10)
    assert boxes.tolist() == [[10.0, 2.0, 20.0, 5.0]]
    assert labels.tolist() == [3]
    boxes, labels = boxes_from_segmentation(seg, {7: 3, 8: 1}, min_pixels=6)
    assert labels.tolist() == [3, 1]
    assert boxes[1].tolist() == [0.0, 10.0, 3.0, 12.0]


def test_scene_seeds_differ_between_splits_and_scenes() -> None:
    seeds = (
        {scene_seed("train", 0, k) for k in range(50)}
        | {scene_seed("train", 1, k) for k in range(50)}
        | {scene_seed("heldout", 0, k) for k in range(50)}
    )
    assert len(seeds) == 150
    assert scene_seed("heldout", 0, 3) == scene_seed("heldout", 9, 3)  # one held-out set whatever the training seed


@pytest.fixture(scope="module")
def class_vertices() -> dict[str, np.ndarray]:
    models = load_table_objects()
    return {name: models[name].load_mesh()[0] for name in CLASSES}


@pytest.mark.parametrize("split", ["train", "heldout"])
def test_layouts_rest_on_the_table_without_overlaps(split: str, class_vertices: dict[str, np.ndarray]) -> None:
    palettes = {c: [(1.0, 0.0, 0.0)] for c in (*CLASSES, "box")}
    shapes = set(look.DISTRACTOR_SHAPES[split])
    for seed in range(15):
        layout = sample_layout(np.random.default_rng(seed), split, class_vertices, TABLE, palettes)  # type: ignore[arg-type]
        assert any(p.kind == "class" for p in layout)
        footprints = []
        for p in layout:
            vertices = class_vertices[p.name] * p.scale if p.kind == "class" else look.primitive_mesh(p.name, p.size).vertices
            world = vertices @ p.rotation.T + p.position
            assert world[:, 2].min() == pytest.approx(0.0, abs=1e-9)  # resting on the table top
            assert TABLE[0][0] < world[:, 0].min()
            assert world[:, 0].max() < TABLE[0][1]
            footprints.append(convex_hull(world[:, :2]))
            if p.kind == "distractor":
                assert p.name in shapes
        for i in range(len(footprints)):
            for j in range(i):
                assert polygon_gap(footprints[i], footprints[j]) > 0.0


def test_distractor_colours_of_the_two_families_are_disjoint() -> None:
    import colorsys

    def draw(family: str) -> tuple[list[float], list[float]]:
        rng = np.random.default_rng(0)
        hues: list[float] = []
        greys: list[float] = []
        for _ in range(400):
            h, s, v = colorsys.rgb_to_hsv(*look.distractor_colour(family, rng))
            (greys if s < 0.1 else hues).append(v if s < 0.1 else h * 360.0)
        return hues, greys

    train_hues, train_greys = draw("train")
    held_hues, held_greys = draw("heldout")
    eps = 1e-6
    assert all(110.0 - eps <= h <= 150.0 + eps or 185.0 - eps <= h <= 280.0 + eps or 330.0 - eps <= h <= 342.0 + eps for h in train_hues)
    assert not any(150.0 + eps < h < 185.0 - eps or 280.0 + eps < h < 330.0 - eps for h in train_hues)  # the held-out hues are not trained on
    assert all(150.0 - 1e-6 <= h <= 185.0 + 1e-6 or 280.0 - 1e-6 <= h <= 330.0 + 1e-6 for h in held_hues)
    assert sum(h > 280.0 for h in held_hues) > 0
    assert sum(h < 185.0 for h in held_hues) > 0
    assert all(v < 0.35 or v > 0.75 for v in held_greys)
    assert all(0.35 <= v <= 0.75 for v in train_greys)
    assert set(look.DISTRACTOR_SHAPES["train"]).isdisjoint(look.DISTRACTOR_SHAPES["heldout"])
    assert set(look.TABLE_TEXTURES["train"]).isdisjoint(look.TABLE_TEXTURES["heldout"])


@pytest.mark.parametrize("shape", ["box", "cylinder", "sphere", "capsule", "cone", "prism"])
def test_primitive_meshes_stand_on_the_table_with_unit_normals_and_uvs(shape: str) -> None:
    size = (0.05, 0.06, 0.07) if shape == "box" else (0.03, 0.1)
    mesh = look.primitive_mesh(shape, size)
    assert mesh.vertices[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    assert mesh.uv.shape == (len(mesh.vertices), 2)
    assert mesh.triangles.max() < len(mesh.vertices)
    # outward winding: the signed volume is positive
    a, b, c = (mesh.vertices[mesh.triangles[:, i]] for i in range(3))
    assert np.einsum("ij,ij->i", a, np.cross(b, c)).sum() > 0


@pytest.mark.parametrize("kind", [*look.TABLE_TEXTURES["train"], *look.TABLE_TEXTURES["heldout"]])
def test_table_textures(kind: str) -> None:
    image = look.table_texture(kind, np.random.default_rng(0), size=64)
    assert image.shape == (64, 64, 3)
    assert image.dtype == np.uint8


def test_rendered_scenes_are_labelled_cached_and_reproducible(tmp_path: Path) -> None:
    folder = ensure_cached(tmp_path, "heldout", 0, VIEWS_PER_SCENE)
    images = load_cached(folder, VIEWS_PER_SCENE)
    assert json.loads((folder / "manifest.json").read_text())["split"] == "heldout"
    for image in images:
        assert image.rgb.shape == (540, 960, 3)
        assert len(image.labels) >= 1
        assert set(image.labels.tolist()) <= set(range(1, len(CLASSES) + 1))
        assert np.all(image.boxes[:, :2] >= 0)
        assert np.all(image.boxes[:, 2] <= 960)
        assert np.all(image.boxes[:, 3] <= 540)
        assert np.all(image.boxes[:, 2:] > image.boxes[:, :2])
    before = (folder / "000000.png").stat().st_mtime_ns
    ensure_cached(tmp_path, "heldout", 0, VIEWS_PER_SCENE)  # nothing to render
    assert (folder / "000000.png").stat().st_mtime_ns == before
    again = ensure_cached(tmp_path / "again", "heldout", 0, 1)
    assert np.array_equal(load_cached(again, 1)[0].rgb, images[0].rgb)
    (folder / "manifest.json").write_text('{"generator_version": 0}')
    with pytest.raises(ValueError, match="another generator"):
        ensure_cached(tmp_path, "heldout", 0, 1)
