"""Paper B's sections of report.html (skills/clear_then_grasp/report.py): a hand-made run folder of one table frame and its decisions."""

from __future__ import annotations

import json
import struct
import zlib
from importlib import metadata
from pathlib import Path
from typing import Any

from clutterbt.executive.report import render_report
from clutterbt.skills.clear_then_grasp import report as ctg_report

ONLY_PAPER_B = {"clear_then_grasp": ctg_report.contribute}


def tiny_png(width: int = 8, height: int = 6) -> bytes:
    raw = b"".join(b"\x00" + b"\x80\x80\x80" * width for _ in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


def events() -> list[dict[str, Any]]:
    objects = [
        {"id": 0, "label": "apple", "score": 0.97, "position": [0.45, 0.0], "height": 0.061},
        {"id": 1, "label": "cup", "score": 0.91, "position": [0.54, 0.0], "height": 0.095},
        {"id": 2, "label": None, "score": 0.0, "position": [0.62, -0.18], "height": 0.21},
    ]
    return [
        {"event": "tree", "tick": 0, "name": "clear_then_grasp", "nodes": []},
        {
            "event": "table_perception",
            "tick": 1,
            "t": 0.0,
            "node": "/C/PerceiveTable",
            "image": "artifacts/PerceiveTable-001-table.png",
            "detections": [
                {"label": "apple", "score": 0.97, "box": [400.0, 250.0, 450.0, 300.0]},
                {"label": "cup", "score": 0.91, "box": [470.0, 250.0, 530.0, 310.0]},
            ],
            "objects": objects,
            "target": 0,
            "table_z": 0.0,
        },
        {
            "event": "interference",
            "tick": 1,
            "t": 0.0,
            "node": "/C/FindInterfering",
            "target": 0,
            "graspable": False,
            "move": [1],
            "verdicts": {"1": "interferes: removing it alone frees top-down yaw 90"},
        },
        {"event": "grasp_plan", "tick": 2, "t": 0.05, "node": "/C/PlanGrasp", "object": 1, "grasp": "top-down yaw 0", "width_m": 0.08},
        {
            "event": "relocation_plan",
            "tick": 40,
            "t": 2.0,
            "node": "/C/PlanRelocation",
            "object": 1,
            "policy": "apf",
            "spot": [0.40, 0.25],
            "origin": [0.54, 0.0],
            "total": 0.0512,
            "skipped": 2,
            "free_cells": 900,
            "image": "artifacts/PlanRelocation-001-field.png",
        },
    ]


def write_run(root: Path, records: list[dict[str, Any]]) -> Path:
    run = root / "run"
    (run / "artifacts").mkdir(parents=True)
    for name in ("PerceiveTable-001-table.png", "PlanRelocation-001-field.png"):
        (run / "artifacts" / name).write_bytes(tiny_png())
    (run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in records), encoding="utf-8")
    return run


def section(text: str, anchor: str) -> str:
    start = text.index(f'<section id="{anchor}">')
    return text[start : text.index("</section>", start)]


def test_the_entry_point_is_installed() -> None:
    (entry_point,) = [ep for ep in metadata.entry_points(group="clutterbt.report") if ep.name == "clear_then_grasp"]
    assert entry_point.load() is ctg_report.contribute


def test_a_table_frame_shows_its_detections_objects_and_the_decisions_made_from_it(tmp_path: Path) -> None:
    text = render_report(write_run(tmp_path, events()), ONLY_PAPER_B)
    frames = section(text, "table-frames")
    assert frames.count('src="data:image/png;base64,') == 2  # the frame and the field's map
    assert "apple 0.97 [400, 250, 450, 300]" in frames
    assert '<tr class="tgt"><td>0</td><td>apple 0.97</td>' in frames
    assert '<tr class="mv"><td>1</td><td>cup 0.91</td>' in frames
    assert "to move (1)" in frames
    assert "undetected" in frames
    assert "move 1" in frames
    assert "removing it alone frees top-down yaw 90" in frames
    assert "grasp of object 1: top-down yaw 0, 80 mm wide" in frames
    assert "relocation of object 1 by apf from (0.540, 0.000) to (0.400, 0.250)" in frames
    assert "2 better cells did not plan" in frames
    for label, count in (("table perceptions", 1), ("relocations planned", 1), ("grasps planned", 1)):
        assert f'<div class="tile"><b>{count}</b><span>{label}</span></div>' in text


def test_a_run_without_paper_b_events_gets_nothing(tmp_path: Path) -> None:
    text = render_report(write_run(tmp_path, events()[:1]), ONLY_PAPER_B)
    assert 'id="table-frames"' not in text
    assert "table perceptions" not in text
