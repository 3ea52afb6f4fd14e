"""Contributed sections: any installed package adds its own part of report.html through the ``clutterbt.report`` entry points.

The third-party package here is real as far as the entry-point mechanism goes: a module and a
``.dist-info`` folder with its ``entry_points.txt`` on ``sys.path``, found by
``importlib.metadata`` exactly as an installed distribution is.
"""

from __future__ import annotations

import json
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from clutterbt.executive import NodeRegistry, Runner, RunSettings, VirtualClock, build_tree, load_tree
from clutterbt.executive.report import CONTRIBUTED, ReportPage, RunModel, render_report
from clutterbt.executive.report.contrib import collect, contributors_from_entry_points
from clutterbt.executive.report.markup import esc

REPO = Path(__file__).resolve().parents[3]
pytestmark = pytest.mark.usefixtures("clean_blackboard")

EVENTS: list[dict[str, Any]] = [
    {"event": "tree", "tick": 0, "t": 0.0, "name": "t", "nodes": [{"path": "/Grip", "name": "Grip", "kind": "leaf", "type": "Grip", "parent": None}]},
    {"event": "status", "tick": 1, "t": 0.0, "node": "/Grip", "old": "INVALID", "new": "RUNNING", "feedback": ""},
    {"event": "grip_force", "tick": 1, "t": 0.0, "node": "/Grip", "newton": 4.5},
    {"event": "grip_force", "tick": 2, "t": 0.05, "node": "/Grip", "newton": 7.25},
    {"event": "status", "tick": 2, "t": 0.05, "node": "/Grip", "old": "RUNNING", "new": "SUCCESS", "feedback": "held"},
    {"event": "end", "tick": 2, "t": 0.05, "outcome": "SUCCESS", "reason": "/Grip: held", "ticks": 2, "clock_time": 0.05, "wall_time": 0.01},
]

GRIPPERS = '''
"""A third-party package's report section: the grip forces its Grip node logs."""

from clutterbt.executive.report import ReportPage, RunModel
from clutterbt.executive.report.markup import esc, tick_link


def contribute(run: RunModel, page: ReportPage) -> None:
    forces = run.events_of("grip_force")
    if not forces:
        return
    rows = "".join(f"<li>{tick_link(e['tick'])}: {esc(e['newton'])} N</li>" for e in forces)
    page.section("Grip forces", f"<ul>{rows}</ul>", anchor="grip-forces", order=150)
    page.tile("grips", len(forces))
    page.style(".grip-forces-test{color:teal}")


def broken(run: RunModel, page: ReportPage) -> None:
    page.section("Half done", "<p>never shown</p>")
    raise RuntimeError("the force sensor table is missing")


NOT_A_FUNCTION = 42
'''


@pytest.fixture
def install(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Callable[[dict[str, str]], None]:
    """``install({name: "module:attr"})``: the package ``grippers`` installed with those ``clutterbt.report`` entry points."""

    def put(entry_points: dict[str, str]) -> None:
        site = tmp_path / "site"
        (site / "grippers_report.py").parent.mkdir(parents=True, exist_ok=True)
        (site / "grippers_report.py").write_text(textwrap.dedent(GRIPPERS), encoding="utf-8")
        info = site / "grippers-1.0.dist-info"
        info.mkdir(exist_ok=True)
        (info / "METADATA").write_text("Metadata-Version: 2.1\nName: grippers\nVersion: 1.0\n", encoding="utf-8")
        lines = "".join(f"{name} = {target}\n" for name, target in entry_points.items())
        (info / "entry_points.txt").write_text(f"[clutterbt.report]\n{lines}", encoding="utf-8")
        monkeypatch.syspath_prepend(str(site))
        monkeypatch.delitem(sys.modules, "grippers_report", raising=False)

    return put


def test_a_third_party_section_installed_through_the_entry_point_appears_in_the_page(
    install: Callable[[dict[str, str]], None], write_run: Any, self_contained: Any
) -> None:
    install({"grippers": "grippers_report:contribute"})
    text = render_report(write_run(EVENTS))
    self_contained(text)
    section = text[text.index('<section id="grip-forces">') :]
    assert section.startswith('<section id="grip-forces"><h2>Grip forces')
    assert '<a href="#tree" data-tick="2">tick 2</a>: 7.25 N' in section
    assert text.index('id="tree"') < text.index('id="grip-forces"') < text.index('id="timeline-section"'), "order 150: between tree and timeline"
    assert '<div class="tile"><b>2</b><span>grips</span></div>' in text
    assert ".grip-forces-test{color:teal}" in text


def test_a_section_that_raises_becomes_a_warning_and_the_rest_of_the_page_stays(
    install: Callable[[dict[str, str]], None], write_run: Any, self_contained: Any
) -> None:
    install({"grippers": "grippers_report:contribute", "zz-broken": "grippers_report:broken"})
    text = render_report(write_run(EVENTS))
    self_contained(text)
    assert "report section zz-broken (grippers_report:broken) failed and is left out: RuntimeError: the force sensor table is missing" in text
    assert "never shown" not in text, "what a failing contributor added before raising is dropped"
    assert 'id="grip-forces"' in text, "the other contributions are still drawn"
    assert 'id="timeline"' in text


def test_entry_points_that_cannot_be_loaded_or_called_become_warnings(install: Callable[[dict[str, str]], None]) -> None:
    install({"missing": "grippers_report:nothing_here", "number": "grippers_report:NOT_A_FUNCTION"})
    contributors, warnings = contributors_from_entry_points()
    assert not any(name.startswith(("missing", "number")) for name in contributors)
    messages = " | ".join(w.message for w in warnings)
    assert "report section missing (grippers_report:nothing_here) left out: cannot load entry point" in messages
    assert "report section number (grippers_report:NOT_A_FUNCTION) left out: it is not a contribute(run, page) function" in messages


def test_a_run_whose_contributed_section_raises_still_succeeds_and_writes_its_page(install: Callable[[dict[str, str]], None], tmp_path: Path) -> None:
    install({"zz-broken": "grippers_report:broken"})
    loaded = load_tree(REPO / "trees" / "demo.yaml", registry=NodeRegistry.from_entry_points())
    result = Runner(build_tree(loaded), clock=VirtualClock(), settings=RunSettings(out_dir=tmp_path / "run", render=False)).run()
    assert result.outcome == "SUCCESS"
    assert json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))["warnings"] == []
    assert "the force sensor table is missing" in (tmp_path / "run" / "report.html").read_text(encoding="utf-8")


def test_contributors_can_be_given_without_entry_points(write_run: Any) -> None:
    def first(run: RunModel, page: ReportPage) -> None:
        page.section("First", f"<p>{esc(run.tree_name + ' & co')}</p>")

    def second(run: RunModel, page: ReportPage) -> None:
        page.section("Early", "<p>early</p>", order=CONTRIBUTED - 1)
        page.style("</style><script>alert(1)</script>")

    text = render_report(write_run(EVENTS), contributors={"first": first, "second": second})
    assert text.index("<h2>Early") < text.index("<h2>First"), "sections are placed by order"
    assert '<section id="first-1"><h2>First</h2><p>t &amp; co</p></section>' in text, "the default anchor names the source"
    assert "</style><script>alert(1)" not in text, "contributed CSS cannot close the style element"


def test_collect_keeps_contributor_order_and_reports_each_failure(write_run: Any) -> None:
    from clutterbt.executive.report import load_run

    def tile(value: int) -> Callable[[RunModel, ReportPage], None]:
        def contribute(run: RunModel, page: ReportPage) -> None:
            page.tile("n", value)

        return contribute

    def boom(run: RunModel, page: ReportPage) -> None:
        raise ValueError("boom")

    out = collect(load_run(write_run(EVENTS)), {"a": tile(1), "b": boom, "c": tile(3)})
    assert out.tiles == {"n": 3}, "a later contributor's tile of the same label wins"
    assert [w.message for w in out.warnings] == ["report section b failed and is left out: ValueError: boom"]
    assert "ValueError: boom" in out.warnings[0].detail
