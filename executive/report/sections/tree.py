"""The tree at any tick: ``tree.svg`` (recoloured by status) and an indented list, driven by the tick slider."""

from __future__ import annotations

import re
from pathlib import Path

from clutterbt.executive.report.contrib import Section
from clutterbt.executive.report.markup import esc
from clutterbt.executive.report.model import RunModel

__all__ = ["STATUSES", "TREE_ORDER", "inline_svg", "tree_section"]

STATUSES = ("SUCCESS", "FAILURE", "RUNNING", "INVALID")
TREE_ORDER = 100

_SVG_PROLOGUE = re.compile(r"^.*?(?=<svg\b)", re.DOTALL)
_SVG_COMMENT = re.compile(r"<!--.*?-->", re.DOTALL)
_SVG_XMLNS = re.compile(r'\s+xmlns(:\w+)?="[^"]*"')


def inline_svg(run_dir: Path) -> str | None:
    """``tree.svg`` ready to sit inside the page: no XML prologue, DOCTYPE or namespace URLs.

    HTML5 puts an inline ``<svg>`` in the SVG namespace by itself, so the ``xmlns`` URLs
    (which would look like external references) can go.
    """
    path = run_dir / "tree.svg"
    if not path.is_file():
        return None
    text = path.read_text(encoding="utf-8", errors="replace")
    if "<svg" not in text:
        return None
    text = _SVG_XMLNS.sub("", _SVG_COMMENT.sub("", _SVG_PROLOGUE.sub("", text, count=1)))
    return text.replace("<svg", '<svg id="tree-svg"', 1)


def tree_section(model: RunModel) -> Section:
    """The tree section: with a tree event, the slider over the diagram and the node list; without, ``tree.txt``."""
    if not model.nodes:
        txt = model.run_dir / "tree.txt"
        body = (
            f"<pre>{esc(txt.read_text(encoding='utf-8', errors='replace'))}</pre>"
            if txt.is_file()
            else '<p class="muted">no tree in this run folder</p>'
        )
        return Section("Tree", f'<p class="muted">final statuses (no tree event to replay)</p>{body}', "tree", TREE_ORDER)
    svg = inline_svg(model.run_dir)
    legend = "".join(f'<span class="chip s-{s}">{s}</span>' for s in STATUSES)
    diagram = f'<div class="svgbox" title="click to zoom in or out">{svg}</div>' if svg else ""
    body = f"""
  <div class="slider">
    <button id="play" title="play / pause">▶</button>
    <input id="tick" type="range" min="0" max="{model.last_tick}" value="{model.initial_tick}" step="1" aria-label="tick">
    <span id="tickinfo"></span>
  </div>
  <div id="changes" class="changes"></div>
  {diagram}
  <details class="treelist-box"{" open" if len(model.nodes) <= 40 else ""}><summary>every node, with its feedback message at this tick</summary><div id="treelist" class="treelist"></div></details>
"""
    return Section("Tree", body, "tree", TREE_ORDER, controls=f'<span class="legend">{legend}</span>')
