"""Tree diagrams: dot text by node kind and status, text trees, and rendering through graphviz."""

from __future__ import annotations

import re
import shutil
import textwrap
from pathlib import Path

import pytest
from clutterbt.executive import build_tree, load_tree
from clutterbt.executive.render import STATUS_FILL, RenderError, render_dot, render_to, to_dot
from clutterbt.executive.running.runner import shape_of
from clutterbt.executive.testing import mock
from clutterbt.executive.treeview import ShapeNode, text_tree

needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' is not installed")

MAIN = """
    tree: main
    root:
      sequence:
        name: Main
        memory: true
        children:
          - selector:
              name: Pick
              memory: false
              children:
                - guard:
                    name: Safe
                    condition: {Success: {name: Ok}}
                    child: {Wait: {name: 'Say "hi"', duration: 1}}
                - Failure: {}
          - parallel:
              name: Both
              children:
                - inverter: {child: {Failure: {}}}
                - subtree: {file: sub.yaml, name: Fetch}
"""
SUB = """
    tree: fetch
    root:
      sequence:
        name: Go
        memory: true
        children:
          - Log: {message: going}
"""


pytestmark = pytest.mark.usefixtures("clean_blackboard")  # every test starts and ends with an empty blackboard (conftest)


@pytest.fixture
def shape(tmp_path: Path) -> list[ShapeNode]:
    """Every kind of node: composites, a guard, a decorator (mocked), a subtree and leaves."""
    (tmp_path / "main.yaml").write_text(textwrap.dedent(MAIN), encoding="utf-8")
    (tmp_path / "sub.yaml").write_text(textwrap.dedent(SUB), encoding="utf-8")
    built = build_tree(load_tree(tmp_path / "main.yaml"), mocks=[mock("/Main/Both/Inverter", "SUCCESS")])
    return shape_of(built)


def dot_nodes(dot: str) -> dict[str, dict[str, str]]:
    """The attributes of each node statement, by label."""
    nodes = {}
    for match in re.finditer(r'^  n\d+ \[label="((?:[^"\\]|\\.)*)", shape=(\w+), style="([^"]*)", fillcolor="([^"]*)"\];$', dot, re.MULTILINE):
        label, shape_name, style, fill = match.groups()
        nodes[label] = {"shape": shape_name, "style": style, "fill": fill}
    return nodes


# -- the structure ----------------------------------------------------------------------------------


def test_shape_lists_nodes_in_tick_order_with_their_parents(shape: list[ShapeNode]) -> None:
    assert [(n.path, n.kind, n.type, n.parent) for n in shape] == [
        ("/Main", "composite", "sequence", None),
        ("/Main/Pick", "composite", "selector", "/Main"),
        ("/Main/Pick/Safe", "decorator", "guard", "/Main/Pick"),
        ("/Main/Pick/Safe/Ok", "leaf", "Success", "/Main/Pick/Safe"),
        ('/Main/Pick/Safe/Say "hi"', "leaf", "Wait", "/Main/Pick/Safe"),
        ("/Main/Pick/Failure", "leaf", "Failure", "/Main/Pick"),
        ("/Main/Both", "composite", "parallel", "/Main"),
        ("/Main/Both/Inverter", "mock", "mock of inverter", "/Main/Both"),
        ("/Main/Both/Fetch", "subtree", "subtree", "/Main/Both"),
        ("/Main/Both/Fetch/Go", "composite", "sequence", "/Main/Both/Fetch"),
        ("/Main/Both/Fetch/Go/Log", "leaf", "Log", "/Main/Both/Fetch/Go"),
    ]


def test_shape_nodes_round_trip_through_json(shape: list[ShapeNode]) -> None:
    assert [ShapeNode.from_json(n.to_json()) for n in shape] == shape


# -- dot ----------------------------------------------------------------------------------------------


def test_dot_draws_each_kind_with_its_own_shape_and_prefix(shape: list[ShapeNode]) -> None:
    nodes = dot_nodes(to_dot(shape, title="main"))
    assert nodes["→ Main"]["shape"] == "box"
    assert nodes["? Pick"]["shape"] == "octagon"
    assert nodes["⇉ Both"]["shape"] == "parallelogram"
    assert nodes["Fetch"]["shape"] == "folder"
    assert any(label.startswith("Safe") and label.endswith("guard") for label in nodes), "a guard is drawn as the composite it is, named as one"
    leaf = next(v for k, v in nodes.items() if k.startswith("Ok"))
    assert (leaf["shape"], leaf["style"]) == ("box", "filled,rounded")
    mocked = next(v for k, v in nodes.items() if k.startswith("Inverter"))
    assert mocked["style"] == "filled,rounded,dashed", "a mock is drawn dashed"
    assert len(nodes) == len(shape)


def test_dot_has_one_edge_per_parent_child_pair_in_tick_order(shape: list[ShapeNode]) -> None:
    dot = to_dot(shape)
    ids = {n.path: f"n{i}" for i, n in enumerate(shape)}
    edges = re.findall(r"^  (n\d+) -> (n\d+);$", dot, re.MULTILINE)
    assert edges == [(ids[n.parent], ids[n.path]) for n in shape if n.parent is not None]
    assert dot.startswith('digraph "tree" {\n')
    assert "ordering=out" in dot, "children stay in tick order"


def test_dot_fills_nodes_by_status_and_white_without_statuses(shape: list[ShapeNode]) -> None:
    statuses = {"/Main": "RUNNING", "/Main/Pick": "SUCCESS", "/Main/Both": "FAILURE"}
    nodes = dot_nodes(to_dot(shape, statuses))
    assert nodes["→ Main"]["fill"] == STATUS_FILL["RUNNING"]
    assert nodes["? Pick"]["fill"] == STATUS_FILL["SUCCESS"]
    assert nodes["⇉ Both"]["fill"] == STATUS_FILL["FAILURE"]
    assert nodes["Fetch"]["fill"] == STATUS_FILL["INVALID"], "a node without a status has not run"
    assert {v["fill"] for v in dot_nodes(to_dot(shape)).values()} == {"#ffffff"}


def test_dot_escapes_quotes_in_names(shape: list[ShapeNode]) -> None:
    dot = to_dot(shape, title='say "x"')
    assert dot.startswith('digraph "say \\"x\\"" {')
    assert '[label="Say \\"hi\\"' in dot


def test_a_leaf_label_puts_its_type_on_a_second_line(shape: list[ShapeNode]) -> None:
    dot = to_dot(shape)
    assert '[label="Ok\\nSuccess"' in dot


# -- text ------------------------------------------------------------------------------------------------


def test_text_tree_indents_by_depth_with_a_glyph_per_status_and_the_feedback(shape: list[ShapeNode]) -> None:
    statuses = {"/Main": "RUNNING", "/Main/Pick": "SUCCESS", "/Main/Pick/Safe": "FAILURE"}
    lines = text_tree(shape, statuses, {"/Main/Pick": "picked"}).splitlines()
    assert lines[:4] == [
        "[*] Main (sequence)",
        "    [✔] Pick (selector) -- picked",
        "        [✕] Safe (guard)",
        "            [-] Ok (Success)",
    ]
    assert lines[-1] == "                [-] Log (Log)"
    assert len(lines) == len(shape)


# -- files ---------------------------------------------------------------------------------------------


def test_render_to_writes_dot_and_ascii(shape: list[ShapeNode], tmp_path: Path) -> None:
    dot = render_to(shape, "dot", tmp_path / "out" / "t.dot", {"/Main": "SUCCESS"}, "main")
    assert dot.read_text(encoding="utf-8") == to_dot(shape, {"/Main": "SUCCESS"}, "main")
    ascii_file = render_to(shape, "ascii", tmp_path / "t.txt", {"/Main": "SUCCESS"})
    assert ascii_file.read_text(encoding="utf-8") == text_tree(shape, {"/Main": "SUCCESS"})


def test_render_to_rejects_an_unknown_format(shape: list[ShapeNode], tmp_path: Path) -> None:
    with pytest.raises(RenderError, match="unknown format 'pdf': use one of svg, png, dot, ascii"):
        render_to(shape, "pdf", tmp_path / "t.pdf")
    assert not (tmp_path / "t.pdf").exists()


@needs_dot
def test_render_to_makes_svg_and_png_with_graphviz(shape: list[ShapeNode], tmp_path: Path) -> None:
    svg = render_to(shape, "svg", tmp_path / "t.svg", title="main").read_text(encoding="utf-8")
    assert "<svg" in svg
    assert "<title>main</title>" in svg
    assert render_to(shape, "png", tmp_path / "t.png").read_bytes().startswith(b"\x89PNG\r\n")


@needs_dot
def test_render_dot_reports_a_graphviz_failure() -> None:
    with pytest.raises(RenderError, match="dot -Tsvg failed"):
        render_dot("digraph { this is not dot", "svg")


def test_without_graphviz_svg_is_a_render_error_naming_the_package(shape: list[ShapeNode], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    with pytest.raises(RenderError, match="graphviz 'dot' is not installed"):
        render_to(shape, "svg", tmp_path / "t.svg")
    render_to(shape, "dot", tmp_path / "t.dot")
    assert (tmp_path / "t.dot").is_file(), "the .dot file can still be written"
