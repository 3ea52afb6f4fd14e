"""Paper A's sections of report.html (skills/find_in_bin/report.py), contributed through the ``clutterbt.report`` entry point.

A hand-made run folder (a perception frame with a tiny PNG, a sweep plan, a suction plan, a failed
plan and a held-object view) checks what the sections show and that plans are projected into the
frame with its camera.
"""

from __future__ import annotations

import json
import struct
import zlib
from importlib import metadata
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive.report import render_report
from clutterbt.skills.find_in_bin import report as fib_report

K = [[360.0, 0.0, 255.5], [0.0, 360.0, 211.5], [0.0, 0.0, 1.0]]
# The camera 1 m above the world origin looking straight down: camera x = world x, camera y = -world y, z = -world z.
T_WORLD_CAMERA = [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.0], [0.0, 0.0, 0.0, 1.0]]
ONLY_PAPER_A = {"find_in_bin": fib_report.contribute}


def tiny_png(width: int = 8, height: int = 6) -> bytes:
    raw = b"".join(b"\x00" + b"\x80\x80\x80" * width for _ in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def events(size: list[int] | None = None) -> list[dict[str, Any]]:
    objects = [
        {
            "id": 0,
            "colour": "red",
            "top3": [{"model": 3, "name": "wedge", "p": 0.46}, {"model": 4, "name": "plank", "p": 0.15}, {"model": 5, "name": "roof", "p": 0.1}],
        },
        {"id": 1, "colour": "yellow", "top3": [{"model": 6, "name": "column", "p": 1.0}]},
    ]
    perception: dict[str, Any] = {
        "event": "perception",
        "tick": 1,
        "t": 0.0,
        "node": "/Find/Perceive",
        "image": "artifacts/Perceive-001-frame.png",
        "overlay": "artifacts/Perceive-002-objects.png",
        "K": K,
        "T_world_camera": T_WORLD_CAMERA,
        "objects": objects,
    }
    if size is not None:
        perception["size"] = size
    return [
        {"event": "tree", "tick": 0, "t": 0.0, "name": "find", "nodes": [], "mocked": []},
        {"event": "suction_plan", "tick": 0, "t": 0.0, "node": "/Find/PlanSuction", "object": 9, "contact": [0.0, 0.0, 0.0]},
        perception,
        {
            "event": "plan_failed",
            "tick": 1,
            "t": 0.0,
            "node": "/Find/PlanSweep",
            "reason": "no collision-free sweep",
            "attempts": [{"candidate": "x=0.4 +y"}],
        },
        {
            "event": "sweep_plan",
            "tick": 1,
            "t": 0.0,
            "node": "/Find/PlanSweep",
            "candidate": "x=0.0 +y",
            "criterion": 2,
            "score_cm3": 17.3,
            "path": [[0.0, -0.1, 0.0], [0.0, 0.0, 0.0], [0.0, 0.1, 0.0]],
        },
        {
            "event": "suction_plan",
            "tick": 1,
            "t": 0.0,
            "node": "/Find/PlanSuction",
            "object": 1,
            "surface": 4,
            "yaw_deg": 90.0,
            "contact": [0.05, 0.05, 0.0],
        },
        {
            "event": "verification_view",
            "tick": 5,
            "t": 0.25,
            "node": "/Find/VerifyHeld",
            "image": "artifacts/VerifyHeld-001-view.png",
            "colour": "red",
            "surfaces": [{"kind": "plane", "fit": "rectangle", "top": [[1, 1.0]]}],
            "probabilities": {"1": 0.9, "2": 0.1},
        },
    ]


def write_run(root: Path, records: list[dict[str, Any]], png_size: tuple[int, int] = (8, 6)) -> Path:
    run = root / "run"
    (run / "artifacts").mkdir(parents=True)
    for name in ("Perceive-001-frame.png", "Perceive-002-objects.png", "VerifyHeld-001-view.png"):
        (run / "artifacts" / name).write_bytes(tiny_png(*png_size))
    (run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in records), encoding="utf-8")
    return run


@pytest.fixture
def fake_run(tmp_path: Path) -> Path:
    return write_run(tmp_path, events(size=[512, 424]))


def section(text: str, anchor: str) -> str:
    start = text.index(f'<section id="{anchor}">')
    return text[start : text.index("</section>", start)]


def test_the_entry_point_is_installed() -> None:
    (entry_point,) = [ep for ep in metadata.entry_points(group="clutterbt.report") if ep.name == "find_in_bin"]
    assert entry_point.load() is fib_report.contribute


def test_frames_show_their_objects_top_three_and_the_plans_made_from_them(fake_run: Path) -> None:
    frames = section(render_report(fake_run, ONLY_PAPER_A), "frames")
    for name in ("wedge", "plank", "roof", "column"):
        assert name in frames
    assert frames.index("wedge") < frames.index("plank") < frames.index("roof"), "top-3 in order"
    assert frames.count("data:image/png") == 1, "the overlay image is embedded, the raw frame is not"
    assert 'class="overlay-toggle"' in frames, "the plans checkbox"
    assert "1 sweep x=0.0 +y" in frames
    assert "2 suction · obj 1" in frames
    assert "plan failed: no collision-free sweep" in frames, "listed under the frame it followed"
    assert "1 plan(s) came before any perception frame and are not drawn." in frames


def test_plans_are_projected_into_the_frame_with_its_camera(fake_run: Path) -> None:
    frames = section(render_report(fake_run, ONLY_PAPER_A), "frames")
    # The sweep path's middle point is the world origin, straight below the camera: the principal point.
    assert "255.5,211.5" in frames
    # The suction contact (0.05, 0.05, 0) m is 18 px right and 18 px up of it at 1 m and f = 360 px.
    assert '<circle cx="273.5" cy="193.5" r="7"' in frames
    assert f'<g style="--c:{fib_report.SWEEP_COLOUR}">' in frames
    assert f'<g style="--c:{fib_report.SUCTION_COLOUR}">' in frames
    assert 'viewBox="0 0 512 424"' in frames, "in the camera's pixels, as logged"


def test_without_a_logged_size_the_frame_is_drawn_in_the_image_own_pixels(tmp_path: Path) -> None:
    frames = section(render_report(write_run(tmp_path, events(size=None), png_size=(64, 48)), ONLY_PAPER_A), "frames")
    assert 'viewBox="0 0 64 48"' in frames
    assert "aspect-ratio:64/48" in frames


def test_held_object_views_are_shown_with_what_each_saw(fake_run: Path) -> None:
    views = section(render_report(fake_run, ONLY_PAPER_A), "verification")
    assert "Held-object views" in views
    assert "model 1: 0.90" in views
    assert "plane, fit rectangle: #1 1.00" in views
    assert 'src="data:image/png;base64,' in views


def test_failed_plans_are_listed_with_their_attempts_by_the_shared_section_and_paper_a_counts_its_plans(fake_run: Path) -> None:
    from clutterbt.skills.core import report as core_report

    text = render_report(fake_run, {**ONLY_PAPER_A, "core": core_report.contribute})
    failed = section(text, "failed-plans")
    assert "no collision-free sweep" in failed
    assert "x=0.4 +y" in failed
    for label, count in (("perceptions", 1), ("sweep plans", 1), ("suction plans (lifts)", 2), ("failed plans", 1)):
        assert f'<div class="tile"><b>{count}</b><span>{label}</span></div>' in text
    assert 'id="failed-plans"' not in render_report(fake_run, ONLY_PAPER_A)


def test_images_outside_the_run_folder_are_not_embedded(tmp_path: Path) -> None:
    (tmp_path / "secret.png").write_bytes(tiny_png())
    records = events(size=[512, 424])
    records[2] = {**records[2], "overlay": "../secret.png", "image": "../secret.png"}
    frames = section(render_report(write_run(tmp_path, records), ONLY_PAPER_A), "frames")
    assert "data:image/" not in frames
    assert "image not found: ../secret.png" in frames


def test_a_run_without_paper_a_events_gets_nothing(tmp_path: Path) -> None:
    run = write_run(tmp_path, [{"event": "tree", "tick": 0, "name": "demo", "nodes": []}])
    text = render_report(run, ONLY_PAPER_A)
    assert "perceptions" not in text
    assert 'id="frames"' not in text
