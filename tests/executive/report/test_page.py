"""report.html: one self-contained page per run folder, from the folder alone.

A hand-written run folder (tree, status changes, a perception frame with a tiny PNG, a sweep
plan, a suction plan and a failed plan; no tree.svg) checks what the page shows; real runs of
the demo tree on a virtual clock check that the runner writes it, that a damaged log still
gives a page, and that a report failure never fails the run.
"""

from __future__ import annotations

import json
import re
import shutil
import struct
import zlib
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive import NodeRegistry, Runner, RunSettings, VirtualClock, build_tree, load_tree
from clutterbt.executive import runner as runner_module
from clutterbt.executive.report import load_run, project, render_report, write_report

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.usefixtures("clean_blackboard")  # every test starts and ends with an empty blackboard (conftest)

K = [[360.0, 0.0, 255.5], [0.0, 360.0, 211.5], [0.0, 0.0, 1.0]]
# The camera 1 m above the world origin looking straight down: camera x = world x, camera y = -world y, z = -world z.
T_WORLD_CAMERA = [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.0], [0.0, 0.0, 0.0, 1.0]]


def tiny_png(width: int = 8, height: int = 6) -> bytes:
    """A valid grey RGB PNG, made without numpy or cv2."""
    raw = b"".join(b"\x00" + b"\x80\x80\x80" * width for _ in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


NODES: list[dict[str, Any]] = [
    {"path": "/Find", "name": "Find", "kind": "composite", "type": "sequence", "parent": None},
    {"path": "/Find/Perceive", "name": "Perceive", "kind": "leaf", "type": "Perceive", "parent": "/Find"},
    {"path": "/Find/PlanSweep", "name": "PlanSweep", "kind": "leaf", "type": "PlanSweep", "parent": "/Find"},
    {"path": "/Find/PlanSuction", "name": "PlanSuction", "kind": "leaf", "type": "PlanSuction", "parent": "/Find"},
    {"path": "/Find/Move", "name": "Move", "kind": "leaf", "type": "ExecuteTrajectory", "parent": "/Find"},
]


def status(tick: int, t: float, node: str, old: str, new: str, feedback: str = "") -> dict[str, Any]:
    return {"event": "status", "tick": tick, "t": t, "node": node, "old": old, "new": new, "feedback": feedback}


def fake_events() -> list[dict[str, Any]]:
    objects = [
        {
            "id": 0,
            "colour": "red",
            "top3": [{"model": 3, "name": "wedge", "p": 0.46}, {"model": 4, "name": "plank", "p": 0.15}, {"model": 5, "name": "roof", "p": 0.1}],
        },
        {"id": 1, "colour": "yellow", "top3": [{"model": 6, "name": "column", "p": 1.0}]},
    ]
    return [
        {"event": "tree", "tick": 0, "t": 0.0, "name": "find", "nodes": NODES, "mocked": []},
        {"event": "start", "tick": 0, "t": 0.0, "tick_period": 0.5, "max_duration": None},
        status(1, 0.0, "/Find", "INVALID", "RUNNING"),
        {
            "event": "perception",
            "tick": 1,
            "t": 0.0,
            "node": "/Find/Perceive",
            "image": "artifacts/Perceive-001-frame.png",
            "overlay": "artifacts/Perceive-002-objects.png",
            "K": K,
            "T_world_camera": T_WORLD_CAMERA,
            "size": [512, 424],
            "objects": objects,
        },
        status(1, 0.0, "/Find/Perceive", "INVALID", "SUCCESS", "2 objects"),
        {
            "event": "plan_failed",
            "tick": 1,
            "t": 0.0,
            "node": "/Find/PlanSweep",
            "reason": "no collision-free sweep",
            "attempts": [{"candidate": "x=0.4 +y", "why": "collision"}],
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
        status(1, 0.0, "/Find/PlanSweep", "INVALID", "SUCCESS", "x=0.0 +y"),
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
        status(1, 0.0, "/Find/PlanSuction", "INVALID", "SUCCESS", "object 1"),
        status(1, 0.0, "/Find/Move", "INVALID", "RUNNING", "0 %"),
        status(3, 1.0, "/Find/Move", "RUNNING", "RUNNING", "50 %"),
        status(5, 2.0, "/Find/Move", "RUNNING", "SUCCESS", "100 %"),
        status(5, 2.0, "/Find", "RUNNING", "SUCCESS"),
        {"event": "end", "tick": 5, "t": 2.0, "outcome": "SUCCESS", "reason": "/Find/Move: 100 %", "ticks": 5, "clock_time": 2.0, "wall_time": 0.01},
    ]


SUMMARY = {
    "tree": "find",
    "outcome": "SUCCESS",
    "reason": "/Find/Move: 100 %",
    "ticks": 5,
    "clock_time_s": 2.0,
    "wall_time_s": 0.01,
    "tick_period_s": 0.5,
    "actions_by_type": {"ExecuteTrajectory": 1, "Perceive": 1, "PlanSuction": 1, "PlanSweep": 1},
    "params": {"threshold": 0.9},
    "backend": {"name": "sim", "seed": 3},
    "seed": 3,
    "warnings": [],
}


@pytest.fixture
def fake_run(tmp_path: Path) -> Path:
    """A run folder written by hand: no simulator, no tree.svg."""
    run = tmp_path / "run"
    (run / "artifacts").mkdir(parents=True)
    for name in ("Perceive-001-frame.png", "Perceive-002-objects.png"):
        (run / "artifacts" / name).write_bytes(tiny_png())
    (run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in fake_events()), encoding="utf-8")
    (run / "summary.json").write_text(json.dumps(SUMMARY), encoding="utf-8")
    return run


class _Checker(HTMLParser):
    """Collects img sources and script sources and checks that every opened element is closed."""

    VOID = frozenset({"meta", "img", "input", "br", "link", "hr", "source"})

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.mismatched: list[str] = []
        self.srcs: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.srcs += [v or "" for k, v in attrs if k in ("src", "href") and v and not v.startswith("#")]
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.srcs += [v or "" for k, v in attrs if k in ("src", "href") and v and not v.startswith("#")]

    def handle_endtag(self, tag: str) -> None:
        if self.stack and self.stack[-1] == tag:
            self.stack.pop()
        else:
            self.mismatched.append(tag)


def check_self_contained(text: str) -> _Checker:
    assert "http://" not in text
    assert "https://" not in text
    checker = _Checker()
    checker.feed(text)
    checker.close()
    assert checker.stack == [], "every element is closed"
    assert checker.mismatched == []
    assert all(src.startswith("data:image/") for src in checker.srcs), "images are embedded, nothing else is linked"
    return checker


def test_the_report_of_a_hand_made_run_shows_outcome_tree_frames_and_plans(fake_run: Path) -> None:
    path = write_report(fake_run)
    assert path == fake_run / "report.html"
    text = path.read_text(encoding="utf-8")
    checker = check_self_contained(text)
    assert len(checker.srcs) == 1, "only the overlay image is embedded, once"
    assert "SUCCESS" in text
    assert "/Find/Move: 100 %" in text
    for node in NODES:
        assert node["path"] in text
    for name in ("wedge", "plank", "roof", "column"):
        assert name in text
    assert text.index("wedge") < text.index("plank") < text.index("roof"), "top-3 in order"
    assert '<input id="tick" type="range" min="0" max="5" value="5"' in text
    assert 'class="suction"' in text
    assert 'class="sweep"' in text
    assert "no collision-free sweep" in text
    assert "tree.svg" not in text


def test_plans_are_projected_into_the_frame(fake_run: Path) -> None:
    text = render_report(fake_run)
    # The sweep path's middle point is the world origin, straight below the camera: the principal point.
    assert "255.5,211.5" in text
    # The suction contact (0.05, 0.05, 0) m is 18 px right and 18 px up of it at 1 m and f = 360 px.
    assert '<circle cx="273.5" cy="193.5" r="7"' in text


def test_project_is_a_pinhole_camera() -> None:
    assert project([0.0, 0.0, 0.0], K, T_WORLD_CAMERA) == pytest.approx((255.5, 211.5))
    assert project([0.1, 0.0, 0.5], K, T_WORLD_CAMERA) == pytest.approx((255.5 + 360 * 0.1 / 0.5, 211.5))
    assert project([0.0, 0.0, 2.0], K, T_WORLD_CAMERA) is None, "behind the camera"
    assert project(["x", 0.0, 0.0], K, T_WORLD_CAMERA) is None


def test_the_timeline_has_running_bars_and_result_marks_that_move_the_slider(fake_run: Path) -> None:
    model = load_run(fake_run)
    move = next(leaf for leaf in model.leaves if leaf.path == "/Find/Move")
    assert [(s.start_tick, s.start_t, s.end_tick, s.end_t) for s in move.spans] == [(1, 0.0, 5, 2.0)]
    assert [r[:3] for r in move.results] == [(5, 2.0, "SUCCESS")]
    assert model.tick_times == [0.0, 0.0, 0.5, 1.0, 1.5, 2.0], "ticks without events are interpolated"
    text = render_report(fake_run)
    assert re.search(r'<rect [^>]*class="bar" data-tick="1"', text)
    assert re.search(r'class="mark m-SUCCESS" data-tick="5"', text)


def test_a_corrupt_line_is_skipped_with_a_note(fake_run: Path) -> None:
    lines = (fake_run / "events.jsonl").read_text(encoding="utf-8").splitlines(keepends=True)
    lines.insert(3, '{"event": "status", "tick": 1, torn\n')
    lines.insert(4, "[1, 2]\n")
    (fake_run / "events.jsonl").write_text("".join(lines), encoding="utf-8")
    text = write_report(fake_run).read_text(encoding="utf-8")
    check_self_contained(text)
    assert "events.jsonl line 4 skipped: not JSON" in text
    assert "events.jsonl line 5 skipped: not an event object" in text
    assert "wedge" in text, "the rest of the log is still shown"


def test_a_folder_without_a_log_or_summary_still_gives_a_page(tmp_path: Path) -> None:
    (tmp_path / "tree.txt").write_text("[✔] Main (sequence)\n", encoding="utf-8")
    text = write_report(tmp_path).read_text(encoding="utf-8")
    check_self_contained(text)
    assert "events.jsonl is missing" in text
    assert "[✔] Main (sequence)" in text


def test_images_outside_the_run_folder_are_not_embedded(fake_run: Path, tmp_path: Path) -> None:
    (tmp_path / "secret.png").write_bytes(tiny_png())
    events = fake_events()
    events[3] = {**events[3], "overlay": "../secret.png", "image": "../secret.png"}
    (fake_run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events), encoding="utf-8")
    text = render_report(fake_run)
    assert "data:image/" not in text
    assert "image not found: ../secret.png" in text


def run_demo(out_dir: Path, **settings: Any) -> runner_module.RunResult:
    loaded = load_tree(REPO / "trees" / "demo.yaml", registry=NodeRegistry.from_entry_points())
    return Runner(build_tree(loaded), clock=VirtualClock(), settings=RunSettings(out_dir=out_dir, **settings)).run()


def test_a_real_run_writes_its_report(tmp_path: Path) -> None:
    result = run_demo(tmp_path / "run", render=False)
    assert result.outcome == "SUCCESS"
    text = (tmp_path / "run" / "report.html").read_text(encoding="utf-8")
    check_self_contained(text)
    assert "/Demo/Done: demo finished" in text
    assert "/Demo/UntilItWorks/FlakyStep" in text
    assert 'id="timeline"' in text
    assert json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))["warnings"] == []


def test_a_halted_run_opens_at_its_last_real_tick(tmp_path: Path) -> None:
    result = run_demo(tmp_path / "run", render=False, max_duration=0.3)
    assert result.outcome == "TIMEOUT"
    text = (tmp_path / "run" / "report.html").read_text(encoding="utf-8")
    assert f'max="{result.ticks + 1}" value="{result.ticks}"' in text, "the halt's step turns everything INVALID; the tick before shows what ran"


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' is not installed")
def test_the_tree_svg_is_inlined_without_namespace_urls(tmp_path: Path) -> None:
    run_demo(tmp_path / "run", render=True)
    text = (tmp_path / "run" / "report.html").read_text(encoding="utf-8")
    check_self_contained(text)
    assert '<svg id="tree-svg"' in text
    assert "<title>n0</title>" in text, "the script finds each node's shape by its graphviz id"


def test_a_real_run_with_a_corrupt_log_line_still_gets_a_report(tmp_path: Path) -> None:
    run_demo(tmp_path / "run", render=False)
    log = tmp_path / "run" / "events.jsonl"
    lines = log.read_text(encoding="utf-8").splitlines(keepends=True)
    lines[5] = lines[5][: len(lines[5]) // 2] + "\n"
    log.write_text("".join(lines), encoding="utf-8")
    text = write_report(tmp_path / "run").read_text(encoding="utf-8")
    assert "events.jsonl line 6 skipped" in text
    assert "/Demo/Done" in text


def test_a_failing_report_never_fails_the_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(run_dir: Path) -> Path:
        raise RuntimeError("no ink")

    monkeypatch.setattr(runner_module, "write_report", broken)
    result = run_demo(tmp_path / "run", render=False)
    assert result.outcome == "SUCCESS"
    summary = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert summary["warnings"] == ["report.html not written: RuntimeError: no ink"]
    assert not (tmp_path / "run" / "report.html").exists()


def test_a_tree_event_cut_by_the_log_is_completed_from_tree_txt(fake_run: Path) -> None:
    events = fake_events()
    events[0] = {**events[0], "nodes": [*NODES[:3], "... 2 more"]}  # what runlog.summarise makes of a long list
    (fake_run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events), encoding="utf-8")
    (fake_run / "tree.txt").write_text(
        "[✔] Find (sequence)\n    [✔] Perceive (Perceive) -- 2 objects\n    [✔] PlanSweep (PlanSweep)\n"
        "    [✔] PlanSuction (PlanSuction) -- object 1\n    [✔] Move (ExecuteTrajectory) -- 100 %\n",
        encoding="utf-8",
    )
    model = load_run(fake_run)
    assert model.nodes == NODES
    assert "the other 2 are taken from tree.txt" in " ".join(model.notes)
    assert "/Find/Move" in [leaf.path for leaf in model.leaves]


def test_held_object_views_are_shown_with_what_each_saw(fake_run: Path) -> None:
    (fake_run / "artifacts" / "VerifyHeld-001-view.png").write_bytes(tiny_png())
    view = {
        "event": "verification_view",
        "tick": 5,
        "t": 0.25,
        "node": "/Main/VerifyHeld",
        "image": "artifacts/VerifyHeld-001-view.png",
        "colour": "red",
        "surfaces": [{"kind": "plane", "fit": "rectangle", "top": [[1, 1.0]]}],
        "probabilities": {"1": 0.9, "2": 0.1},
    }
    with (fake_run / "events.jsonl").open("a", encoding="utf-8") as log:
        log.write(json.dumps(view) + "\n")
    text = render_report(fake_run)
    checker = check_self_contained(text)
    assert "Held-object views" in text
    assert "model 1: 0.90" in text
    assert "plane, fit rectangle: #1 1.00" in text
    assert checker.mismatched == []
