"""Drawing over a camera frame: pinhole projection, shapes in pixels, figures sized by the image itself."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive.report import Circle, EmbeddedImage, Label, Overlay, PinholeCamera, Polyline, figure, project
from clutterbt.executive.report.images import embed_image, image_size

K = [[360.0, 0.0, 255.5], [0.0, 360.0, 211.5], [0.0, 0.0, 1.0]]
# The camera 1 m above the world origin looking straight down: camera x = world x, camera y = -world y, z = -world z.
T_WORLD_CAMERA = [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.0], [0.0, 0.0, 0.0, 1.0]]


def test_project_is_a_pinhole_camera() -> None:
    assert project([0.0, 0.0, 0.0], K, T_WORLD_CAMERA) == pytest.approx((255.5, 211.5))
    assert project([0.1, 0.0, 0.5], K, T_WORLD_CAMERA) == pytest.approx((255.5 + 360 * 0.1 / 0.5, 211.5))
    assert project([0.0, 0.0, 2.0], K, T_WORLD_CAMERA) is None, "behind the camera"
    assert project(["x", 0.0, 0.0], K, T_WORLD_CAMERA) is None


def test_a_camera_is_taken_only_from_matrices_of_the_right_shape() -> None:
    camera = PinholeCamera.from_logged(K, T_WORLD_CAMERA)
    assert camera is not None
    assert camera.project([0.05, 0.05, 0.0]) == pytest.approx((273.5, 193.5))
    assert PinholeCamera.from_logged({"array": [3, 3]}, T_WORLD_CAMERA) is None, "a summarised array is not a matrix"
    assert PinholeCamera.from_logged(K, [[1.0, 0.0, 0.0]]) is None


def test_a_figure_takes_its_size_from_the_image_when_none_is_given() -> None:
    image = EmbeddedImage("data:image/png;base64,AAAA", 40, 30)
    html = figure(image, [Overlay([Circle((20.0, 15.0), 3)], "#ff2bd6", "a ring")], key="f1")
    assert 'viewBox="0 0 40 30"' in html
    assert "aspect-ratio:40/30" in html
    assert '<g style="--c:#ff2bd6"><title>a ring</title>' in html
    assert 'class="frame has-overlays"' in html, "the image is dimmed under its overlays"
    assert 'viewBox="0 0 640 480"' in figure(image, [], key="f2", size=(640, 480)), "a camera's size wins over the image's"


def test_a_figure_without_any_size_shows_the_image_only() -> None:
    html = figure(EmbeddedImage("data:image/jpeg;base64,AAAA", None, None), [Overlay([Circle((1.0, 1.0), 3)])], key="f")
    assert "<svg" not in html
    assert '<img src="data:image/jpeg;base64,AAAA"' in html


def test_shapes_are_drawn_in_pixels_with_halos_arrows_and_labels_kept_inside() -> None:
    image = EmbeddedImage("data:image/png;base64,AAAA", 100, 50)
    shapes = [
        Polyline([(10.0, 10.0), (90.0, 40.0)], arrow=True),
        Polyline([(0.0, 0.0), (5.0, 5.0)], dashed=True, halo=False),
        Label((95.0, 1.0), "a <b>"),
    ]
    html = figure(image, [Overlay(shapes, "red; background:url(x)")], key="frame 1")
    assert '<polyline points="10.0,10.0 90.0,40.0" class="halo"/><polyline points="10.0,10.0 90.0,40.0" marker-end="url(#frame-1-arrow1)"/>' in html
    assert '<marker id="frame-1-arrow1"' in html
    assert 'style="fill:#00e5ff;stroke:none"' in html, "the arrowhead in the overlay's colour (a bad colour replaced)"
    assert '<polyline points="0.0,0.0 5.0,5.0" class="dashed"/>' in html
    assert '<text x="83.0" y="14.0" text-anchor="end">a &lt;b&gt;</text>' in html, "near the right edge the label goes left; never above the top"
    assert "url(x)" not in html, "a colour that is not a colour is replaced"


def test_image_sizes_come_from_png_and_jpeg_headers(tmp_path: Path, png: Any) -> None:
    assert image_size(png(8, 6)) == (8, 6)
    # The smallest JPEG header that matters: SOI, an APP0 segment, then a baseline start-of-frame (height 30, width 40).
    jpeg = b"\xff\xd8" + b"\xff\xe0\x00\x04ab" + b"\xff\xc0\x00\x0b\x08\x00\x1e\x00\x28\x01\x01\x11\x00"
    assert image_size(jpeg) == (40, 30)
    assert image_size(b"GIF89a...") is None
    (tmp_path / "a.png").write_bytes(png(5, 4))
    embedded = embed_image(tmp_path, "a.png")
    assert embedded is not None
    assert (embedded.width, embedded.height) == (5, 4)
    assert re.fullmatch(r"data:image/png;base64,[A-Za-z0-9+/=]+", embedded.uri)


def test_images_outside_the_run_folder_or_not_images_are_not_embedded(tmp_path: Path, png: Any) -> None:
    (tmp_path / "secret.png").write_bytes(png())
    run = tmp_path / "run"
    run.mkdir()
    (run / "notes.txt").write_text("hello", encoding="utf-8")
    assert embed_image(run, "../secret.png") is None
    assert embed_image(run, "notes.txt") is None
    assert embed_image(run, "missing.png") is None
    assert embed_image(run, None) is None
