"""report.html: one self-contained page per run folder, from the folder alone, knowing no skill's events.

A hand-made run folder (tree, status changes, events of kinds the executive does not know; no
tree.svg) checks what the report's own sections show; real runs of the demo tree on a virtual
clock check that the runner writes the page, that a damaged log still gives one, and that a
report failure never fails the run. Contributed sections: test_contrib.py.
"""

from __future__ import annotations

import json
import re
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive import NodeRegistry, Runner, RunSettings, VirtualClock, build_tree, load_tree
from clutterbt.executive.report import load_run, render_report, write_report
from clutterbt.executive.running import runner as runner_module

REPO = Path(__file__).resolve().parents[3]
pytestmark = pytest.mark.usefixtures("clean_blackboard")  # every test starts and ends with an empty blackboard (conftest)

NODES: list[dict[str, Any]] = [
    {"path": "/Find", "name": "Find", "kind": "composite", "type": "sequence", "parent": None},
    {"path": "/Find/Look", "name": "Look", "kind": "leaf", "type": "Look", "parent": "/Find"},
    {"path": "/Find/Move", "name": "Move", "kind": "leaf", "type": "ExecuteTrajectory", "parent": "/Find"},
]


def status(tick: int, t: float, node: str, old: str, new: str, feedback: str = "") -> dict[str, Any]:
    return {"event": "status", "tick": tick, "t": t, "node": node, "old": old, "new": new, "feedback": feedback}


def fake_events() -> list[dict[str, Any]]:
    return [
        {"event": "tree", "tick": 0, "t": 0.0, "name": "find", "nodes": NODES, "mocked": []},
        {"event": "start", "tick": 0, "t": 0.0, "tick_period": 0.5, "max_duration": None},
        status(1, 0.0, "/Find", "INVALID", "RUNNING"),
        {"event": "perception", "tick": 1, "t": 0.0, "node": "/Find/Look", "image": "artifacts/Look-001-frame.png", "objects": [{"id": 0}]},
        status(1, 0.0, "/Find/Look", "INVALID", "SUCCESS", "2 objects"),
        status(1, 0.0, "/Find/Move", "INVALID", "RUNNING", "0 %"),
        {"event": "command", "tick": 1, "t": 0.0, "device": "arm", "what": "execute"},
        status(3, 1.0, "/Find/Move", "RUNNING", "RUNNING", "50 %"),
        {"event": "warning", "tick": 4, "t": 1.5, "node": "/Find/Move", "message": "slow arm"},
        status(5, 2.0, "/Find/Move", "RUNNING", "SUCCESS", "100 %"),
        status(5, 2.0, "/Find", "RUNNING", "SUCCESS"),
        {"event": "end", "tick": 5, "t": 2.0, "outcome": "SUCCESS", "reason": "/Find/Move: 100 %", "ticks": 5, "clock_time": 2.0, "wall_time": 0.01},
    ]


TIMING = {
    "tick_s": 0.5,
    "nodes_s": 0.45,
    "record_s": 0.01,
    "advance_s": 1.25,
    "advance_calls": 4,
    "by_type": {"Look": 0.4, "ExecuteTrajectory": 0.04, "sequence": 0.01},
    "nodes": {
        "/Find/Look": {"type": "Look", "s": 0.4, "ticks": 1},
        "/Find/Move": {"type": "ExecuteTrajectory", "s": 0.04, "ticks": 5},
        "/Find": {"type": "sequence", "s": 0.01, "ticks": 5},
    },
    "slowest_ticks": [{"tick": 1, "s": 0.42, "node": "/Find/Look", "node_s": 0.4}],
}

SUMMARY = {
    "tree": "find",
    "outcome": "SUCCESS",
    "reason": "/Find/Move: 100 %",
    "ticks": 5,
    "clock_time_s": 2.0,
    "wall_time_s": 2.0,
    "tick_period_s": 0.5,
    "actions_by_type": {"ExecuteTrajectory": 1, "Look": 1},
    "params": {"threshold": 0.9},
    "backend": {"name": "sim", "seed": 3},
    "seed": 3,
    "timing": TIMING,
    "warnings": [],
}


@pytest.fixture
def fake_run(write_run: Any) -> Path:
    """A run folder written by hand: no simulator, no tree.svg."""
    run: Path = write_run(fake_events(), SUMMARY, images=["artifacts/Look-001-frame.png"])
    return run


def test_the_report_of_a_hand_made_run_shows_outcome_tree_and_timeline(fake_run: Path, self_contained: Any) -> None:
    path = write_report(fake_run, contributors={})
    assert path == fake_run / "report.html"
    text = path.read_text(encoding="utf-8")
    self_contained(text)
    assert "SUCCESS" in text
    assert "/Find/Move: 100 %" in text
    for node in NODES:
        assert node["path"] in text
    assert '<input id="tick" type="range" min="0" max="5" value="5"' in text
    assert 'id="timeline"' in text
    assert "tree.svg" not in text


def test_the_executive_draws_no_event_it_does_not_know(fake_run: Path, self_contained: Any) -> None:
    text = render_report(fake_run, contributors={})
    checker = self_contained(text)
    assert checker.srcs == [], "the perception event's image is a skill's business: nothing embeds it"
    assert "Perception" not in text
    assert "perceptions" not in text


def test_warnings_and_errors_are_problems(fake_run: Path) -> None:
    text = render_report(fake_run, contributors={})
    problems = text[text.index('<section id="problems">') :]
    assert "slow arm" in problems[: problems.index("</section>")]


def test_figures_count_commands_and_show_the_slowest_node_types(fake_run: Path) -> None:
    text = render_report(fake_run, contributors={})
    figures = text[text.index('<section id="figures">') :]
    figures = figures[: figures.index("</section>")]
    assert '<div class="tile"><b>1</b><span>backend commands</span></div>' in figures
    rows = re.findall(r"<tr><td>([^<]+)</td><td class=\"num\">([0-9.]+)</td>", figures)
    assert rows == [("Look", "0.400"), ("ExecuteTrajectory", "0.040"), ("sequence", "0.010"), ("clock advance (physics, waiting)", "1.250")]
    assert "20.0 %" in figures, "Look's share of the run's 2 s of wall time"
    assert 'data-tick="1"' in figures, "the slowest tick links to the slider"


def test_the_stylesheet_and_script_are_the_package_data_files(fake_run: Path) -> None:
    text = render_report(fake_run, contributors={})
    assets = resources.files("clutterbt.executive.report") / "assets"
    assert (assets / "report.css").read_text(encoding="utf-8") in text
    assert (assets / "report.js").read_text(encoding="utf-8") in text


def test_the_timeline_has_running_bars_and_result_marks_that_move_the_slider(fake_run: Path) -> None:
    model = load_run(fake_run)
    move = next(leaf for leaf in model.leaves if leaf.path == "/Find/Move")
    assert [(s.start_tick, s.start_t, s.end_tick, s.end_t) for s in move.spans] == [(1, 0.0, 5, 2.0)]
    assert [r[:3] for r in move.results] == [(5, 2.0, "SUCCESS")]
    assert move.running_s == 2.0
    assert model.tick_times == [0.0, 0.0, 0.5, 1.0, 1.5, 2.0], "ticks without events are interpolated"
    text = render_report(fake_run, contributors={})
    assert re.search(r'<rect [^>]*class="bar" data-tick="1"', text)
    assert re.search(r'class="mark m-SUCCESS" data-tick="5"', text)


def test_a_corrupt_line_is_skipped_with_a_note(fake_run: Path, self_contained: Any) -> None:
    lines = (fake_run / "events.jsonl").read_text(encoding="utf-8").splitlines(keepends=True)
    lines.insert(3, '{"event": "status", "tick": 1, torn\n')
    lines.insert(4, "[1, 2]\n")
    (fake_run / "events.jsonl").write_text("".join(lines), encoding="utf-8")
    text = write_report(fake_run, contributors={}).read_text(encoding="utf-8")
    self_contained(text)
    assert "events.jsonl line 4 skipped: not JSON" in text
    assert "events.jsonl line 5 skipped: not an event object" in text
    assert "/Find/Move" in text, "the rest of the log is still shown"


def test_a_folder_without_a_log_or_summary_still_gives_a_page(tmp_path: Path, self_contained: Any) -> None:
    (tmp_path / "tree.txt").write_text("[✔] Main (sequence)\n", encoding="utf-8")
    text = write_report(tmp_path, contributors={}).read_text(encoding="utf-8")
    self_contained(text)
    assert "events.jsonl is missing" in text
    assert "[✔] Main (sequence)" in text
    assert "no timing in this run folder" in text


def test_a_tree_event_cut_by_an_older_log_is_completed_from_tree_txt(fake_run: Path) -> None:
    events = fake_events()
    events[0] = {**events[0], "nodes": [*NODES[:2], "... 1 more"]}  # what runlog.summarise made of a long list before verbatim
    (fake_run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events), encoding="utf-8")
    (fake_run / "tree.txt").write_text(
        "[✔] Find (sequence)\n    [✔] Look (Look) -- 2 objects\n    [✔] Move (ExecuteTrajectory) -- 100 %\n",
        encoding="utf-8",
    )
    model = load_run(fake_run)
    assert model.nodes == NODES
    assert "the other 1 are taken from tree.txt" in " ".join(model.notes)
    assert "/Find/Move" in [leaf.path for leaf in model.leaves]


# -- real runs -----------------------------------------------------------------------------------


def run_demo(out_dir: Path, **settings: Any) -> runner_module.RunResult:
    loaded = load_tree(REPO / "trees" / "demo.yaml", registry=NodeRegistry.from_entry_points())
    return Runner(build_tree(loaded), clock=VirtualClock(), settings=RunSettings(out_dir=out_dir, **settings)).run()


def test_a_real_run_writes_its_report(tmp_path: Path, self_contained: Any) -> None:
    result = run_demo(tmp_path / "run", render=False)
    assert result.outcome == "SUCCESS"
    text = (tmp_path / "run" / "report.html").read_text(encoding="utf-8")
    self_contained(text)
    assert "/Demo/Done: demo finished" in text
    assert "/Demo/UntilItWorks/FlakyStep" in text
    assert 'id="timeline"' in text
    assert "report section" not in text, "the installed contributions draw (or skip) the demo run without failing"
    assert json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))["warnings"] == []


def test_a_halted_run_opens_at_its_last_real_tick(tmp_path: Path) -> None:
    result = run_demo(tmp_path / "run", render=False, max_duration=0.3)
    assert result.outcome == "TIMEOUT"
    text = (tmp_path / "run" / "report.html").read_text(encoding="utf-8")
    assert f'max="{result.ticks + 1}" value="{result.ticks}"' in text, "the halt's step turns everything INVALID; the tick before shows what ran"


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' is not installed")
def test_the_tree_svg_is_inlined_without_namespace_urls(tmp_path: Path, self_contained: Any) -> None:
    run_demo(tmp_path / "run", render=True)
    text = (tmp_path / "run" / "report.html").read_text(encoding="utf-8")
    self_contained(text)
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
