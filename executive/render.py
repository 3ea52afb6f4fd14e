"""Tree diagrams: graphviz dot (and SVG/PNG through the ``dot`` binary) and text.

Nodes are drawn by kind — sequence ``→`` box, selector ``?`` octagon, parallel ``⇉``
parallelogram, decorator ellipse, subtree folder, leaf rounded box — and, when statuses
are given, filled by status (green success, red failure, amber running, grey not run).
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path

from clutterbt.executive.errors import ClutterbtError
from clutterbt.executive.treeview import ShapeNode, text_tree

FORMATS = ("svg", "png", "dot", "ascii")
STATUS_FILL = {"SUCCESS": "#9be59b", "FAILURE": "#f28b82", "RUNNING": "#fbd38d", "INVALID": "#eeeeee"}
_COMPOSITE_STYLE = {
    "sequence": ("box", "→ "),
    "selector": ("octagon", "? "),
    "parallel": ("parallelogram", "⇉ "),
    "guard": ("box", ""),  # its label says "guard"; the font has no guard glyph
}


class RenderError(ClutterbtError):
    """A diagram could not be made (typically: graphviz's ``dot`` is not installed)."""


def _quote(text: str) -> str:
    """A dot string literal; a newline in ``text`` becomes dot's centred line break."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(shape: Sequence[ShapeNode], statuses: Mapping[str, str] | None = None, title: str = "tree") -> str:
    """The tree as graphviz dot text (top to bottom, children in tick order)."""
    lines = [
        f"digraph {_quote(title)} {{",
        '  graph [rankdir=TB, ordering=out, fontname="Helvetica"];',
        '  node [fontname="Helvetica", fontsize=11, style=filled, fillcolor="#ffffff"];',
    ]
    ids = {node.path: f"n{i}" for i, node in enumerate(shape)}
    for node in shape:
        if node.kind == "composite" or node.type == "guard":
            shape_name, prefix = _COMPOSITE_STYLE.get(node.type, ("box", ""))
        elif node.kind == "decorator":
            shape_name, prefix = "ellipse", ""
        elif node.kind == "subtree":
            shape_name, prefix = "folder", ""  # the folder shape marks it; fonts lack a subtree glyph
        else:
            shape_name, prefix = "box", ""
        label = f"{prefix}{node.name}"
        if node.type not in (node.name, "subtree") and node.kind != "composite":
            label += f"\n{node.type}"
        style = "filled,rounded" if node.kind in ("leaf", "mock") else "filled"
        fill = STATUS_FILL.get(statuses.get(node.path, "INVALID"), "#ffffff") if statuses is not None else "#ffffff"
        if node.kind == "mock":
            style += ",dashed"
        lines.append(f"  {ids[node.path]} [label={_quote(label)}, shape={shape_name}, style={_quote(style)}, fillcolor={_quote(fill)}];")
    for node in shape:
        if node.parent is not None:
            lines.append(f"  {ids[node.parent]} -> {ids[node.path]};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def dot_available() -> bool:
    """Whether graphviz's ``dot`` binary is on the PATH."""
    return shutil.which("dot") is not None


def render_dot(dot_text: str, fmt: str) -> bytes:
    """Run graphviz ``dot`` to turn ``dot_text`` into ``svg`` or ``png`` bytes.

    Raises:
        RenderError: when ``dot`` is missing or fails.
    """
    executable = shutil.which("dot")
    if executable is None:
        raise RenderError("graphviz 'dot' is not installed (Debian: apt-get install graphviz); the .dot file can still be written")
    result = subprocess.run([executable, f"-T{fmt}"], input=dot_text.encode(), capture_output=True, check=False, timeout=60)
    if result.returncode != 0:
        raise RenderError(f"dot -T{fmt} failed: {result.stderr.decode(errors='replace').strip()}")
    return result.stdout


def render_to(shape: Sequence[ShapeNode], fmt: str, path: Path, statuses: Mapping[str, str] | None = None, title: str = "tree") -> Path:
    """Write the tree as ``fmt`` (svg, png, dot or ascii) to ``path``; returns ``path``."""
    if fmt not in FORMATS:
        raise RenderError(f"unknown format '{fmt}': use one of {', '.join(FORMATS)}")
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "ascii":
        path.write_text(text_tree(shape, statuses or {}), encoding="utf-8")
        return path
    dot_text = to_dot(shape, statuses, title)
    if fmt == "dot":
        path.write_text(dot_text, encoding="utf-8")
    else:
        path.write_bytes(render_dot(dot_text, fmt))
    return path
