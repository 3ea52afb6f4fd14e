"""``report.html``: one self-contained page that shows what a run did, from its run folder alone.

The page reads only the run folder (``summary.json``, ``events.jsonl``, ``tree.svg`` or
``tree.txt``, and the PNG artifacts the perception events name) and needs nothing else to be
viewed: CSS and JavaScript are inline and images are embedded once each as base64 data URIs,
so it opens offline and can be mailed around.

It shows the header (outcome, reason, ticks, times, backend, params), the tree coloured by
status at the tick chosen with a slider, a timeline of the leaves' RUNNING spans and results on
the run's clock, each perception frame with its objects' top-3 identities and the plans made
from it (suction contacts and sweep paths projected into the image with the frame's pinhole
camera), failed plans, errors, log lines, and figures: actions and RUNNING time per node type.

Only the standard library is used, so the executive stays light.
"""

from __future__ import annotations

import base64
import html
import json
import logging
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

_LOG = logging.getLogger(__name__)

REPORT_NAME = "report.html"
STATUSES = ("SUCCESS", "FAILURE", "RUNNING", "INVALID")
DEFAULT_FRAME_SIZE = (512, 424)
MAX_LISTED = 500  # log lines and failed plans beyond this are counted, not listed: the page must stay small
TIMELINE_WIDTH = 900  # px of the timeline's plot area (the SVG scales to the page)
TIMELINE_ROW = 22
TIMELINE_LABEL = 230


# -- reading the run folder ---------------------------------------------------------------


def read_run_events(path: Path) -> tuple[list[dict[str, Any]], list[str]]:
    """The events of ``events.jsonl`` and a note for every line that could not be read.

    Unlike :func:`.runlog.read_events` (which skips a torn line silently, as replay must),
    the report says what it skipped, so a person knows the page is incomplete.
    """
    events: list[dict[str, Any]] = []
    notes: list[str] = []
    if not path.is_file():
        return events, [f"{path.name} is missing: no tree, timeline or frames"]
    with path.open(encoding="utf-8", errors="replace") as stream:
        for number, raw in enumerate(stream, start=1):
            line = raw.strip()
            if not line:
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as error:
                notes.append(f"{path.name} line {number} skipped: not JSON ({error.msg})")
                continue
            if not isinstance(record, dict) or not isinstance(record.get("event"), str):
                notes.append(f"{path.name} line {number} skipped: not an event object")
                continue
            events.append(record)
    return events, notes


def _read_summary(run_dir: Path) -> tuple[dict[str, Any], list[str]]:
    path = run_dir / "summary.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}, ["summary.json is missing: the header shows what events.jsonl says"]
    except (OSError, ValueError) as error:
        return {}, [f"summary.json could not be read ({type(error).__name__}): the header shows what events.jsonl says"]
    if not isinstance(data, dict):
        return {}, ["summary.json is not an object: ignored"]
    return data, []


def _num(value: Any, default: float = 0.0) -> float:
    """A finite float from a logged value (logs turn non-finite floats into strings)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return default
    return number if math.isfinite(number) else default


def _int(value: Any, default: int = 0) -> int:
    try:
        return int(value)
    except (TypeError, ValueError):
        return default


def _dict(value: Any) -> dict[str, Any]:
    """``value`` if it is a mapping (as logged), else an empty one."""
    return value if isinstance(value, dict) else {}


def _list(value: Any) -> list[Any]:
    """``value`` if it is a list (as logged), else an empty one."""
    return value if isinstance(value, list) else []


# -- the model the page is drawn from ---------------------------------------------------


@dataclass
class Span:
    """One stretch of a leaf being RUNNING, on the run's clock (seconds) and in ticks."""

    start_tick: int
    start_t: float
    end_tick: int
    end_t: float


@dataclass
class LeafHistory:
    """What one leaf did: its RUNNING spans and its results (tick, t, status, feedback)."""

    path: str
    name: str
    type: str
    spans: list[Span] = field(default_factory=list)
    results: list[tuple[int, float, str, str]] = field(default_factory=list)


@dataclass
class Frame:
    """A perception event, the plans drawn on it and its embedded image."""

    event: dict[str, Any]
    plans: list[dict[str, Any]] = field(default_factory=list)
    failed: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class RunModel:
    """Everything the page shows, taken from the run folder."""

    run_dir: Path
    summary: dict[str, Any]
    events: list[dict[str, Any]]
    notes: list[str]
    nodes: list[dict[str, Any]]
    tree_name: str
    last_tick: int
    initial_tick: int
    tick_times: list[float]
    leaves: list[LeafHistory]
    frames: list[Frame]
    orphan_plans: list[dict[str, Any]]
    failed_plans: list[dict[str, Any]]

    @property
    def end_time(self) -> float:
        """The run's last clock time (s), at least a little above zero so scales stay finite."""
        return max(self.tick_times[-1] if self.tick_times else 0.0, 1e-3)


def load_run(run_dir: Path) -> RunModel:
    """Read ``run_dir`` into a :class:`RunModel` (missing or damaged files become notes)."""
    summary, notes = _read_summary(run_dir)
    events, event_notes = read_run_events(run_dir / "events.jsonl")
    notes += event_notes
    tree = next((e for e in events if e["event"] == "tree"), None)
    raw_nodes = tree.get("nodes", []) if tree is not None else []
    nodes = [n for n in raw_nodes if isinstance(n, dict) and isinstance(n.get("path"), str)] if isinstance(raw_nodes, list) else []
    if tree is None and events:
        notes.append("events.jsonl has no tree event: the tree is shown from tree.txt, without the slider")
    elif isinstance(raw_nodes, list) and len(nodes) < len(raw_nodes):
        # The log cuts long lists; tree.txt has every node in the same (pre-)order, so it can fill in the rest.
        rebuilt = _nodes_from_tree_txt(run_dir / "tree.txt")
        if len(rebuilt) > len(nodes) and [n["path"] for n in rebuilt[: len(nodes)]] == [n["path"] for n in nodes]:
            notes.append(
                f"the tree event lists only {len(nodes)} nodes (the log cut the list): the other {len(rebuilt) - len(nodes)} are taken from tree.txt"
            )
            nodes += rebuilt[len(nodes) :]
        else:
            notes.append(f"the tree event lists only {len(nodes)} nodes (the log cut the list) and tree.txt does not match it: the rest are left out")
    last_tick = max((_int(e.get("tick")) for e in events if e["event"] in ("status", "end", "halt")), default=0)
    ticks_run = _int(summary.get("ticks"), last_tick)
    # A halted run's last step turns everything INVALID; the tick before it shows what was running.
    initial = ticks_run if 0 < ticks_run < last_tick else last_tick
    frames, orphans, failed = _frames_and_plans(events)
    tree_name = str(summary.get("tree") or (tree or {}).get("name") or run_dir.name)
    return RunModel(
        run_dir,
        summary,
        events,
        notes,
        nodes,
        tree_name,
        last_tick,
        initial,
        _tick_times(events, last_tick),
        _leaves(nodes, events),
        frames,
        orphans,
        failed,
    )


_TREE_TXT_LINE = re.compile(r"^(?P<indent>(?:    )*)\[.\] (?P<name>.+?) \((?P<type>[^()]*)\)(?: -- .*)?$")
_COMPOSITE_TYPES = ("sequence", "selector", "parallel")


def _nodes_from_tree_txt(path: Path) -> list[dict[str, Any]]:
    """The tree's nodes rebuilt from ``tree.txt`` (paths, names, types, parents, kinds guessed from types), in pre-order."""
    if not path.is_file():
        return []
    nodes: list[dict[str, Any]] = []
    stack: list[str] = []  # the path of the last node at each depth
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        match = _TREE_TXT_LINE.match(line)
        if match is None:
            continue  # the header line of a halted run, or a name the pattern cannot split
        depth = len(match["indent"]) // 4
        if depth > len(stack):
            return []  # not the indentation text_tree writes
        del stack[depth:]
        parent = stack[-1] if stack else None
        node_path = f"{parent or ''}/{match['name']}"
        nodes.append({"path": node_path, "name": match["name"], "kind": "leaf", "type": match["type"], "parent": parent})
        stack.append(node_path)
    parents = {n["parent"] for n in nodes}
    for node in nodes:
        kind_type = str(node["type"])
        if kind_type == "subtree":
            node["kind"] = "subtree"
        elif kind_type.startswith("mock of "):
            node["kind"] = "mock"
        elif node["path"] in parents:
            node["kind"] = "composite" if kind_type in _COMPOSITE_TYPES else "decorator"
    return nodes


def _tick_times(events: Sequence[Mapping[str, Any]], last_tick: int) -> list[float]:
    """The run's clock at each tick 0..last_tick: logged where an event has it, interpolated between."""
    known: dict[int, float] = {}
    for event in events:
        if "t" in event:
            tick = _int(event.get("tick"), -1)
            if 0 <= tick <= last_tick:
                known.setdefault(tick, _num(event["t"]))
    known.setdefault(0, 0.0)
    anchors = sorted(known.items())
    times: list[float] = []
    index = 0
    for tick in range(last_tick + 1):
        while index + 1 < len(anchors) and anchors[index + 1][0] <= tick:
            index += 1
        (tick_a, t_a) = anchors[index]
        if index + 1 < len(anchors):
            tick_b, t_b = anchors[index + 1]
            times.append(t_a + (t_b - t_a) * (tick - tick_a) / (tick_b - tick_a))
        else:
            times.append(t_a)
    return times


def _leaves(nodes: Sequence[Mapping[str, Any]], events: Iterable[Mapping[str, Any]]) -> list[LeafHistory]:
    """The RUNNING spans and results of every leaf that ever left INVALID, in tree order."""
    histories = {
        str(n["path"]): LeafHistory(str(n["path"]), str(n.get("name", "")), str(n.get("type", "")))
        for n in nodes
        if n.get("kind") in ("leaf", "mock")
    }
    current: dict[str, tuple[int, float] | None] = {}
    last_t = 0.0
    last_tick = 0
    for event in events:
        last_t = max(last_t, _num(event.get("t"), last_t))
        last_tick = max(last_tick, _int(event.get("tick")))
        history = histories.get(str(event.get("node"))) if event["event"] == "status" else None
        if history is None:
            continue
        tick, t, new = _int(event.get("tick")), _num(event.get("t")), str(event.get("new"))
        started = current.get(history.path)
        if new == "RUNNING" and started is None:
            current[history.path] = (tick, t)
        elif new != "RUNNING" and started is not None:
            history.spans.append(Span(started[0], started[1], tick, t))
            current[history.path] = None
        if new in ("SUCCESS", "FAILURE"):
            history.results.append((tick, t, new, str(event.get("feedback") or "")))
    for path, started in current.items():
        if started is not None:  # still RUNNING when the log ends (a killed run): the span reaches the end
            histories[path].spans.append(Span(started[0], started[1], last_tick, last_t))
    return [h for h in histories.values() if h.spans or h.results]


def _frames_and_plans(events: Iterable[Mapping[str, Any]]) -> tuple[list[Frame], list[dict[str, Any]], list[dict[str, Any]]]:
    """Perception frames with the plans that follow each; plans before any frame; failed plans."""
    frames: list[Frame] = []
    orphans: list[dict[str, Any]] = []
    failed: list[dict[str, Any]] = []
    for event in events:
        kind = event["event"]
        if kind == "perception":
            frames.append(Frame(dict(event)))
        elif kind in ("suction_plan", "sweep_plan"):
            # Drawn on the most recent frame before it: the one the plan was made from.
            (frames[-1].plans if frames else orphans).append(dict(event))
        elif kind == "plan_failed":
            failed.append(dict(event))
            if frames:
                frames[-1].failed.append(dict(event))
    return frames, orphans, failed


# -- geometry -----------------------------------------------------------------------------


def project(point: Sequence[Any], k: Sequence[Sequence[Any]], t_world_camera: Sequence[Sequence[Any]]) -> tuple[float, float] | None:
    """Pixel (u, v) of a world point (m) in a pinhole camera; ``None`` behind the camera or on bad input.

    ``t_world_camera`` is the camera's pose in the world (4x4, rigid; camera frame x right,
    y down, z forward), so ``p_cam = inv(T) @ p_world``, inverted as ``R^T (p - t)``;
    ``u = fx x / z + cx``, ``v = fy y / z + cy`` with ``K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``.
    """
    try:
        d = [float(point[i]) - float(t_world_camera[i][3]) for i in range(3)]
        x, y, z = (sum(float(t_world_camera[r][c]) * d[r] for r in range(3)) for c in range(3))
        fx, cx, fy, cy = float(k[0][0]), float(k[0][2]), float(k[1][1]), float(k[1][2])
    except (TypeError, ValueError, IndexError, KeyError):
        return None
    if not z > 1e-6 or not all(math.isfinite(v) for v in (x, y, z)):
        return None
    return fx * x / z + cx, fy * y / z + cy


# -- HTML pieces ------------------------------------------------------------------------


def _e(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _fmt(value: Any) -> str:
    """A compact text for a logged value (floats to 4 significant digits, containers as JSON)."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (dict, list)):
        text = json.dumps(value, separators=(", ", ": "), default=str)
        return text if len(text) <= 300 else text[:297] + "..."
    return str(value)


def _seconds(value: Any) -> str:
    return f"{_num(value):.2f} s"


def _data_uri(run_dir: Path, relative: Any) -> str | None:
    """The file at ``relative`` inside the run folder as a data URI; ``None`` if absent, outside the folder or not an image."""
    if not isinstance(relative, str) or not relative:
        return None
    root = run_dir.resolve()
    path = (root / relative).resolve()
    if not path.is_relative_to(root) or not path.is_file():
        return None  # the report reads the run folder and nothing else
    data = path.read_bytes()
    mime = "image/png" if data.startswith(b"\x89PNG") else "image/jpeg" if data.startswith(b"\xff\xd8") else None
    if mime is None:
        return None
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _kv_table(items: Mapping[str, Any], css: str = "kv") -> str:
    rows = "".join(f"<tr><th>{_e(k)}</th><td>{_e(_fmt(v))}</td></tr>" for k, v in items.items())
    return f'<table class="{css}">{rows}</table>' if rows else '<p class="muted">none</p>'


def _header(model: RunModel) -> str:
    s = model.summary
    end: dict[str, Any] = next((e for e in reversed(model.events) if e["event"] == "end"), {})
    outcome = str(s.get("outcome") or end.get("outcome") or "UNKNOWN")
    reason = s.get("reason") or end.get("reason") or ""
    facts = {
        "ticks": s.get("ticks", end.get("ticks", "?")),
        "clock time": _seconds(s.get("clock_time_s", end.get("clock_time"))),
        "wall time": _seconds(s.get("wall_time_s", end.get("wall_time"))),
        "tick period": _seconds(s["tick_period_s"]) if "tick_period_s" in s else "?",
        "started": s.get("started_at", "?"),
        "seed": s.get("seed"),
        "file": s.get("file", "?"),
    }
    fact_html = "".join(f'<div class="fact"><span>{_e(k)}</span><b>{_e(v)}</b></div>' for k, v in facts.items())
    backend, params = _dict(s.get("backend")), _dict(s.get("params"))
    extra = ""
    if s.get("mocked"):
        extra += f"<p><b>mocked:</b> {_e(', '.join(map(str, s['mocked'])))}</p>"
    warnings = [str(w) for w in s.get("warnings", []) if w] if isinstance(s.get("warnings"), list) else []
    notes = "".join(f'<li class="warn">{_e(w)}</li>' for w in warnings) + "".join(f'<li class="note">{_e(n)}</li>' for n in model.notes)
    return f"""
<header>
  <div class="title"><h1>{_e(model.tree_name)}</h1><span class="badge o-{_e(outcome)}">{_e(outcome)}</span></div>
  <p class="reason">{_e(reason)}</p>
  <div class="facts">{fact_html}</div>
  <div class="cols">
    <div><h3>backend</h3>{_kv_table(backend)}</div>
    <div><h3>params</h3>{_kv_table(params)}</div>
  </div>
  {extra}
  {f'<ul class="notes">{notes}</ul>' if notes else ""}
</header>"""


_SVG_PROLOGUE = re.compile(r"^.*?(?=<svg\b)", re.DOTALL)
_SVG_COMMENT = re.compile(r"<!--.*?-->", re.DOTALL)
_SVG_XMLNS = re.compile(r'\s+xmlns(:\w+)?="[^"]*"')


def _inline_svg(run_dir: Path) -> str | None:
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


def _tree_section(model: RunModel) -> str:
    svg = _inline_svg(model.run_dir)
    if not model.nodes:
        txt = model.run_dir / "tree.txt"
        body = (
            f"<pre>{_e(txt.read_text(encoding='utf-8', errors='replace'))}</pre>"
            if txt.is_file()
            else '<p class="muted">no tree in this run folder</p>'
        )
        return f'<section><h2>Tree</h2><p class="muted">final statuses (no tree event to replay)</p>{body}</section>'
    legend = "".join(f'<span class="chip s-{s}">{s}</span>' for s in STATUSES)
    diagram = f'<div class="svgbox" title="click to zoom in or out">{svg}</div>' if svg else ""
    return f"""
<section id="tree">
  <h2>Tree <span class="legend">{legend}</span></h2>
  <div class="slider">
    <button id="play" title="play / pause">▶</button>
    <input id="tick" type="range" min="0" max="{model.last_tick}" value="{model.initial_tick}" step="1" aria-label="tick">
    <span id="tickinfo"></span>
  </div>
  <div id="changes" class="changes"></div>
  {diagram}
  <details class="treelist-box"{" open" if len(model.nodes) <= 40 else ""}><summary>every node, with its feedback message at this tick</summary><div id="treelist" class="treelist"></div></details>
</section>"""


def _axis_step(span: float) -> float:
    """A round step giving 4 to 10 gridlines over ``span`` seconds."""
    raw = span / 8
    magnitude = 10.0 ** math.floor(math.log10(raw))
    return next(float(m * magnitude) for m in (1, 2, 5, 10) if m * magnitude >= raw)


def _timeline(model: RunModel) -> str:
    if not model.leaves:
        return '<section><h2>Timeline</h2><p class="muted">no leaf ran</p></section>'
    end = model.end_time
    width = TIMELINE_LABEL + TIMELINE_WIDTH + 20
    height = TIMELINE_ROW * len(model.leaves) + 30

    def x(t: float) -> float:
        return TIMELINE_LABEL + TIMELINE_WIDTH * min(max(t, 0.0), end) / end

    parts = [f'<svg id="timeline" viewBox="0 0 {width} {height}" width="{width}" height="{height}" class="timeline">']
    step = _axis_step(end)
    grid = 0.0
    while grid <= end + 1e-9:
        gx = x(grid)
        parts.append(f'<line x1="{gx:.1f}" y1="0" x2="{gx:.1f}" y2="{height - 22}" class="grid"/>')
        parts.append(f'<text x="{gx:.1f}" y="{height - 8}" class="axis">{grid:g} s</text>')
        grid += step
    for row, leaf in enumerate(model.leaves):
        y = row * TIMELINE_ROW
        if row % 2:
            parts.append(f'<rect x="0" y="{y}" width="{width}" height="{TIMELINE_ROW}" class="band"/>')
        parts.append(
            f'<text x="{TIMELINE_LABEL - 8}" y="{y + 15}" class="label"><title>{_e(leaf.path)}</title>{_e(leaf.name)} <tspan class="ty">{_e(leaf.type)}</tspan></text>'
        )
        for span in leaf.spans:
            x0, x1 = x(span.start_t), x(span.end_t)
            tip = f"{leaf.path} RUNNING {span.start_t:.2f}-{span.end_t:.2f} s (ticks {span.start_tick}-{span.end_tick})"
            parts.append(
                f'<rect x="{x0:.1f}" y="{y + 5}" width="{max(x1 - x0, 2):.1f}" height="{TIMELINE_ROW - 10}" class="bar" data-tick="{span.start_tick}"><title>{_e(tip)}</title></rect>'
            )
        drawn: set[tuple[int, str]] = set()
        for tick, t, status, feedback in leaf.results:
            px = round(x(t))
            if (px, status) in drawn:
                continue  # a condition ticked every tick would draw hundreds of marks on the same pixel
            drawn.add((px, status))
            tip = f"{leaf.path} {status} at {t:.2f} s (tick {tick}) {feedback}"
            cy = y + TIMELINE_ROW / 2
            parts.append(
                f'<path d="M{px} {cy - 6:.1f} L{px + 4} {cy:.1f} L{px} {cy + 6:.1f} L{px - 4} {cy:.1f} Z" class="mark m-{status}" data-tick="{tick}"><title>{_e(tip)}</title></path>'
            )
    parts.append(f'<line id="cursor" x1="{TIMELINE_LABEL}" y1="0" x2="{TIMELINE_LABEL}" y2="{height - 22}" class="cursor"/>')
    parts.append("</svg>")
    return f"""
<section id="timeline-section">
  <h2>Timeline <span class="muted small">bars: RUNNING, diamonds: SUCCESS / FAILURE; click one to move the slider there</span></h2>
  <div class="tlbox">{"".join(parts)}</div>
</section>"""


def _frame_overlay(frame: Frame, index: int, width: int, height: int) -> str:
    """An SVG layer over the frame image: suction contacts (marker, approach arrow, yaw) and sweep paths."""
    k, pose = frame.event.get("K"), frame.event.get("T_world_camera")
    if not isinstance(k, list) or not isinstance(pose, list):
        return ""
    marker = f"ah{index}"
    shapes: list[str] = []
    for number, plan in enumerate(frame.plans, start=1):
        draw = _suction_shape if plan["event"] == "suction_plan" else _sweep_shape
        shapes.append(draw(plan, k, pose, _Canvas(marker, number, width, height)))
    return (
        f'<svg class="plans" viewBox="0 0 {width} {height}" preserveAspectRatio="none">'
        f'<defs><marker id="{marker}" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="4" markerHeight="4" orient="auto-start-reverse">'
        f'<path d="M0 0 L10 5 L0 10 z" fill="context-stroke"/></marker></defs>{"".join(shapes)}</svg>'
    )


@dataclass(frozen=True)
class _Canvas:
    """Where a plan is drawn: the arrowhead marker's id, the plan's number and the image size (px)."""

    marker: str
    number: int
    width: int
    height: int

    def label(self, u: float, v: float, text: str) -> str:
        """A label beside (u, v), kept inside the image: anchored on its left or right, whichever side has room."""
        right = u < self.width * 0.6
        x = u + 12 if right else u - 12
        y = min(max(v - 10, 14.0), self.height - 6.0)
        return f'<text x="{x:.1f}" y="{y:.1f}" text-anchor="{"start" if right else "end"}">{_e(text)}</text>'


MIN_ARROW_PX = 28.0  # a camera looking down sees a vertical approach foreshortened; the arrow must still show


def _suction_shape(plan: Mapping[str, Any], k: Any, pose: Any, canvas: _Canvas) -> str:
    contact = plan.get("contact")
    if not isinstance(contact, list) or len(contact) < 3:
        return ""
    at = project(contact, k, pose)
    if at is None:
        return ""
    c = [_num(v) for v in contact[:3]]
    u, v = at
    # The nozzle comes down onto the contact: the arrow points from a little above it to it.
    above = project([c[0], c[1], c[2] + 0.1], k, pose) or (u, v - MIN_ARROW_PX)
    du, dv = above[0] - u, above[1] - v
    length = math.hypot(du, dv)
    if length < MIN_ARROW_PX:
        du, dv = (du / length * MIN_ARROW_PX, dv / length * MIN_ARROW_PX) if length > 1e-6 else (0.0, -MIN_ARROW_PX)
    x0, y0 = u + du, v + dv
    yaw = math.radians(_num(plan.get("yaw_deg")))
    heading = project([c[0] + 0.03 * math.cos(yaw), c[1] + 0.03 * math.sin(yaw), c[2]], k, pose)
    tip = f"{canvas.number}: suction on object {plan.get('object', '?')}, surface {plan.get('surface', '?')}, yaw {_num(plan.get('yaw_deg')):g}° (tick {plan.get('tick')})"
    out = [f'<g class="suction"><title>{_e(tip)}</title>']
    # The arrow stops at the marker's rim so its head stays visible.
    rim = 9.0 / max(math.hypot(du, dv), 1e-6)
    line = f'x1="{x0:.1f}" y1="{y0:.1f}" x2="{u + du * rim:.1f}" y2="{v + dv * rim:.1f}"'
    out.append(f'<line {line} class="halo"/><line {line} marker-end="url(#{canvas.marker})"/>')
    if heading is not None:
        out.append(f'<line x1="{u:.1f}" y1="{v:.1f}" x2="{heading[0]:.1f}" y2="{heading[1]:.1f}" class="yaw"/>')
    out.append(f'<circle cx="{u:.1f}" cy="{v:.1f}" r="7" class="halo"/><circle cx="{u:.1f}" cy="{v:.1f}" r="7"/>')
    out.append(canvas.label(x0, y0, f"{canvas.number} suction · obj {plan.get('object', '?')}") + "</g>")
    return "".join(out)


def _sweep_shape(plan: Mapping[str, Any], k: Any, pose: Any, canvas: _Canvas) -> str:
    path = plan.get("path")
    if not isinstance(path, list):
        return ""
    pixels = [p for p in (project(q, k, pose) for q in path if isinstance(q, list)) if p is not None]
    if len(pixels) < 2:
        return ""
    points = " ".join(f"{u:.1f},{v:.1f}" for u, v in pixels)
    tip = f"{canvas.number}: sweep {plan.get('candidate', '')}, criterion {plan.get('criterion', '?')}, {_num(plan.get('score_cm3')):.1f} cm³ (tick {plan.get('tick')})"
    u, v = pixels[0]
    label = canvas.label(u, v, f"{canvas.number} sweep {plan.get('candidate', '')}")
    return (
        f'<g class="sweep"><title>{_e(tip)}</title>'
        f'<polyline points="{points}" class="halo"/><polyline points="{points}" marker-end="url(#{canvas.marker})"/>'
        f'<circle cx="{u:.1f}" cy="{v:.1f}" r="4"/>{label}</g>'
    )


def _objects_table(objects: Any) -> str:
    if not isinstance(objects, list) or not objects:
        return '<p class="muted">no objects</p>'
    rows = []
    for obj in objects:
        if not isinstance(obj, dict):
            continue
        top = _list(obj.get("top3"))
        cells = []
        for guess in top[:3]:
            if isinstance(guess, dict):
                p = _num(guess.get("p"))
                cells.append(
                    f'<td><span class="pname">{_e(guess.get("name", "?"))}</span> <span class="muted">#{_e(guess.get("model", "?"))}</span>'
                    f'<span class="pbar"><i style="width:{100 * min(max(p, 0), 1):.0f}%"></i></span><span class="p">{p:.2f}</span></td>'
                )
        cells += ["<td></td>"] * (3 - len(cells))
        colour = str(obj.get("colour", ""))
        swatch = f'<span class="sw" style="background:{_e(colour)}"></span>' if re.fullmatch(r"[a-z]+", colour) else ""
        rows.append(f"<tr><td>{_e(obj.get('id', '?'))}</td><td>{swatch}{_e(colour)}</td>{''.join(cells)}</tr>")
    return f'<table class="objects"><tr><th>id</th><th>colour</th><th>1st</th><th>2nd</th><th>3rd</th></tr>{"".join(rows)}</table>'


def _plan_items(frame: Frame) -> str:
    items = []
    for number, plan in enumerate(frame.plans, start=1):
        if plan["event"] == "suction_plan":
            what = f"suction: object {plan.get('object', '?')}, surface {plan.get('surface', '?')}, yaw {_num(plan.get('yaw_deg')):g}°, contact {_fmt(plan.get('contact'))} m"
        else:
            what = f"sweep: {plan.get('candidate', '')}, criterion {plan.get('criterion', '?')}, score {_num(plan.get('score_cm3')):.1f} cm³, {len(plan.get('path') or [])} waypoints"
        items.append(
            f'<li><a href="#tree" data-tick="{_e(plan.get("tick"))}">tick {_e(plan.get("tick"))}</a> <b>{number}</b> {_e(what)} <span class="muted">{_e(plan.get("node", ""))}</span></li>'
        )
    for failed in frame.failed:
        items.append(
            f'<li class="bad"><a href="#tree" data-tick="{_e(failed.get("tick"))}">tick {_e(failed.get("tick"))}</a> plan failed: {_e(failed.get("reason", ""))}</li>'
        )
    return f'<ul class="plans-list">{"".join(items)}</ul>' if items else ""


def _frames_section(model: RunModel) -> str:
    if not model.frames:
        return ""
    cards = []
    for index, frame in enumerate(model.frames):
        event = frame.event
        size = _list(event.get("size")) if len(_list(event.get("size"))) == 2 else list(DEFAULT_FRAME_SIZE)
        width, height = _int(size[0], DEFAULT_FRAME_SIZE[0]), _int(size[1], DEFAULT_FRAME_SIZE[1])
        uri = _data_uri(model.run_dir, event.get("overlay")) or _data_uri(model.run_dir, event.get("image"))
        picture = (
            f'<div class="frame{" has-plans" if frame.plans else ""}" style="aspect-ratio:{width}/{height}"><img src="{uri}" alt="frame {index + 1}">{_frame_overlay(frame, index, width, height)}</div>'
            if uri
            else f'<p class="muted">image not found: {_e(event.get("overlay") or event.get("image"))}</p>'
        )
        objects = event.get("objects")
        count = len(objects) if isinstance(objects, list) else 0
        cards.append(f"""
<div class="card" id="frame{index + 1}">
  <h3>frame {index + 1} <a href="#tree" data-tick="{_e(event.get("tick"))}">tick {_e(event.get("tick"))}</a>
      <span class="muted">{_seconds(event.get("t"))} · {_e(event.get("node", ""))} · {count} objects</span></h3>
  <div class="framerow"><div>{picture}{_plan_items(frame)}</div><div class="objwrap">{_objects_table(objects)}</div></div>
</div>""")
    orphans = ""
    if model.orphan_plans:
        orphans = f'<p class="muted">{len(model.orphan_plans)} plan(s) came before any perception frame and are not drawn.</p>'
    return f'<section id="frames"><h2>Perception frames <label class="small"><input type="checkbox" id="showplans" checked> plans</label></h2>{orphans}{"".join(cards)}</section>'


def _verification_section(model: RunModel) -> str:
    """The views a held object was shown in (``verification_view`` events), with what each showed."""
    views = [e for e in model.events if e.get("event") == "verification_view"]
    if not views:
        return ""
    cards = []
    for index, event in enumerate(views):
        uri = _data_uri(model.run_dir, event.get("image"))
        picture = (
            f'<img class="view" src="{uri}" alt="view {index + 1}">' if uri else f'<p class="muted">image not found: {_e(event.get("image"))}</p>'
        )
        surfaces = "".join(
            f"<li>{_e(_dict(sf).get('kind'))}, fit {_e(_dict(sf).get('fit') or 'none')}: "
            + ", ".join(f"#{_e(_list(m)[0])} {_num(_list(m)[1]):.2f}" for m in _list(_dict(sf).get("top")) if len(_list(m)) == 2)
            + "</li>"
            for sf in _list(event.get("surfaces"))
        )
        top = sorted(((str(k), _num(v)) for k, v in _dict(event.get("probabilities")).items()), key=lambda kv: -kv[1])[:3]
        models = ", ".join(f"model {_e(k)}: {v:.2f}" for k, v in top) or "nothing identified"
        cards.append(f"""
<div class="card">
  <h3>view {index + 1} <a href="#tree" data-tick="{_e(event.get("tick"))}">tick {_e(event.get("tick"))}</a>
      <span class="muted">{_seconds(event.get("t"))} · {_e(event.get("node", ""))} · colour {_e(event.get("colour") or "none")}</span></h3>
  <div class="framerow"><div>{picture}</div><div><p>{models}</p><ul>{surfaces or "<li>no surface seen</li>"}</ul></div></div>
</div>""")
    return f'<section id="verification"><h2>Held-object views</h2>{"".join(cards)}</section>'


def _problems_section(model: RunModel) -> str:
    rows = []
    for failed in model.failed_plans[:MAX_LISTED]:
        attempts = _list(failed.get("attempts"))
        listed = "".join(f"<li>{_e(_fmt(a))}</li>" for a in attempts)
        rows.append(
            f'<tr><td><a href="#tree" data-tick="{_e(failed.get("tick"))}">{_e(failed.get("tick"))}</a></td><td>{_seconds(failed.get("t"))}</td>'
            f"<td>{_e(failed.get('node', ''))}</td><td>{_e(failed.get('reason', ''))}{f'<ol>{listed}</ol>' if listed else ''}</td></tr>"
        )
    more = f'<p class="muted">{len(model.failed_plans) - MAX_LISTED} more not listed</p>' if len(model.failed_plans) > MAX_LISTED else ""
    failed_html = (
        f'<h3>failed plans</h3><table class="list"><tr><th>tick</th><th>t</th><th>node</th><th>reason and attempts</th></tr>{"".join(rows)}</table>{more}'
        if rows
        else ""
    )
    errors = [e for e in model.events if e["event"] == "error"]
    error_html = "".join(
        f'<div class="error"><b>tick {_e(e.get("tick"))}</b> {_e(e.get("message", ""))}'
        f"<details><summary>traceback</summary><pre>{_e(chr(10).join(map(str, e.get('traceback') or [])))}</pre></details></div>"
        for e in errors
    )
    if not failed_html and not error_html:
        return ""
    return f'<section id="problems"><h2>Problems</h2>{error_html}{failed_html}</section>'


def _log_section(model: RunModel) -> str:
    logs = [e for e in model.events if e["event"] in ("log", "halt", "fault")]
    if not logs:
        return ""
    rows = "".join(
        f'<tr><td><a href="#tree" data-tick="{_e(e.get("tick"))}">{_e(e.get("tick"))}</a></td><td>{_seconds(e.get("t"))}</td>'
        f"<td>{_e(e['event'] if e['event'] != 'log' else e.get('level', 'info'))}</td><td>{_e(e.get('node', ''))}</td>"
        f"<td>{_e(e.get('message') or e.get('reason') or _fmt({k: v for k, v in e.items() if k not in ('event', 'tick', 't')}))}</td></tr>"
        for e in logs[:MAX_LISTED]
    )
    more = f'<p class="muted">{len(logs) - MAX_LISTED} more not listed</p>' if len(logs) > MAX_LISTED else ""
    return f'<section id="log"><h2>Log</h2><table class="list"><tr><th>tick</th><th>t</th><th>kind</th><th>node</th><th>message</th></tr>{rows}</table>{more}</section>'


def _bars(values: Mapping[str, float], unit: str) -> str:
    if not values:
        return '<p class="muted">none</p>'
    top = max(values.values()) or 1.0
    rows = "".join(
        f'<div class="hbar"><span class="hl">{_e(name)}</span><span class="ht"><i style="width:{100 * value / top:.1f}%"></i></span><span class="hv">{value:g}{unit}</span></div>'
        for name, value in sorted(values.items(), key=lambda item: -item[1])
    )
    return f'<div class="hbars">{rows}</div>'


def _figures(model: RunModel) -> str:
    actions_raw = model.summary.get("actions_by_type", model.summary.get("actions", {}))
    actions = {str(k): _num(v) for k, v in actions_raw.items()} if isinstance(actions_raw, dict) else {}
    running: dict[str, float] = {}
    for leaf in model.leaves:
        running[leaf.type] = running.get(leaf.type, 0.0) + sum(s.end_t - s.start_t for s in leaf.spans)
    running = {k: round(v, 2) for k, v in running.items()}
    kinds = [e["event"] for e in model.events]
    counts = {
        "perceptions": kinds.count("perception"),
        "sweep plans": kinds.count("sweep_plan"),
        "suction plans (lifts)": kinds.count("suction_plan"),
        "failed plans": kinds.count("plan_failed"),
        "errors": kinds.count("error"),
        "backend commands": kinds.count("command"),
    }
    tiles = "".join(f'<div class="tile"><b>{n}</b><span>{_e(k)}</span></div>' for k, n in counts.items())
    return f"""
<section id="figures">
  <h2>Figures</h2>
  <div class="tiles">{tiles}</div>
  <div class="cols">
    <div><h3>actions started, per node type</h3>{_bars(actions, "")}</div>
    <div><h3>time RUNNING, per leaf type</h3>{_bars(running, " s")}</div>
  </div>
</section>"""


def _page_data(model: RunModel) -> str:
    """The JSON the page's script replays: nodes, status changes (feedback strings interned) and tick times."""
    strings: dict[str, int] = {}
    index = {str(n["path"]): i for i, n in enumerate(model.nodes)}
    by_path = {str(n["path"]): n for n in model.nodes}
    changes = []
    for event in model.events:
        if event["event"] == "status" and str(event.get("node")) in index:
            feedback = str(event.get("feedback") or "")
            changes.append(
                [
                    _int(event.get("tick")),
                    index[str(event["node"])],
                    STATUSES.index(str(event.get("new"))) if event.get("new") in STATUSES else 3,
                    strings.setdefault(feedback, len(strings)),
                ]
            )
    nodes = []
    for node in model.nodes:
        depth, parent = 0, node.get("parent")
        while isinstance(parent, str) and parent in by_path and depth < 64:
            depth, parent = depth + 1, by_path[parent].get("parent")
        nodes.append({"path": node["path"], "name": node.get("name", ""), "kind": node.get("kind", ""), "type": node.get("type", ""), "depth": depth})
    data = {
        "nodes": nodes,
        "changes": changes,
        "strings": list(strings),
        "statuses": STATUSES,
        "times": [round(t, 4) for t in model.tick_times],
        "end": model.end_time,
        "tl": {"label": TIMELINE_LABEL, "width": TIMELINE_WIDTH},
    }
    # "<" only occurs inside JSON strings, where \u003c means the same and cannot close the script element.
    return json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")


_CSS = """img.view{max-width:100%;border-radius:6px}

:root{--ok:#2e9e48;--okf:#c8efcf;--bad:#d64541;--badf:#f9d0cd;--run:#e0a100;--runf:#fde7b0;--inv:#9aa0a6;--invf:#eceff1;--ink:#1f2933;--mut:#6b7785;--line:#e3e7eb}
*{box-sizing:border-box}body{margin:0;font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;color:var(--ink);background:#f5f7f9}
main{max-width:1400px;margin:0 auto;padding:16px 20px 60px}
header,section{background:#fff;border:1px solid var(--line);border-radius:10px;padding:14px 18px;margin:0 0 16px}
h1{margin:0;font-size:24px}h2{font-size:17px;margin:0 0 10px}h3{font-size:14px;margin:12px 0 6px}
.title{display:flex;gap:12px;align-items:center}.reason{margin:6px 0 10px;font-family:ui-monospace,Menlo,Consolas,monospace;color:#394a59}
.badge{padding:3px 10px;border-radius:999px;font-weight:700;color:#fff;background:var(--inv)}.o-SUCCESS{background:var(--ok)}.o-FAILURE,.o-ERROR{background:var(--bad)}.o-TIMEOUT,.o-INTERRUPTED{background:var(--run)}
.facts{display:flex;flex-wrap:wrap;gap:8px}.fact{background:#f1f4f7;border-radius:8px;padding:5px 10px}.fact span{color:var(--mut);margin-right:6px}
.cols{display:grid;grid-template-columns:repeat(auto-fit,minmax(320px,1fr));gap:18px}
table{border-collapse:collapse}td,th{padding:3px 8px;text-align:left;vertical-align:top;border-bottom:1px solid var(--line)}th{color:var(--mut);font-weight:600}
table.kv td{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:12px;word-break:break-all}
.notes{margin:10px 0 0;padding-left:18px}.warn{color:#9a6700}.note{color:var(--mut)}
.muted{color:var(--mut)}.small{font-size:12px;font-weight:400}
.legend{font-weight:400;margin-left:10px}.chip{display:inline-block;font-size:11px;padding:1px 7px;border-radius:6px;margin-right:4px;border:1px solid}
.s-SUCCESS{background:var(--okf);border-color:var(--ok)}.s-FAILURE{background:var(--badf);border-color:var(--bad)}.s-RUNNING{background:var(--runf);border-color:var(--run)}.s-INVALID{background:var(--invf);border-color:var(--inv);color:#555}
.slider{display:flex;align-items:center;gap:10px;position:sticky;top:0;background:#fff;padding:6px 0;z-index:2}
#tick{flex:1}#tickinfo{min-width:230px;font-family:ui-monospace,Menlo,Consolas,monospace}
#play{border:1px solid var(--line);background:#f1f4f7;border-radius:6px;width:34px;height:28px;cursor:pointer}
.changes{font-size:12px;color:var(--mut);min-height:18px;margin-bottom:6px}
.svgbox{overflow-x:auto;margin-bottom:10px;cursor:zoom-in}.svgbox svg{max-width:100%;height:auto}.svgbox.zoomed{cursor:zoom-out}.svgbox.zoomed svg{max-width:none}
.treelist-box summary{cursor:pointer;color:var(--mut);font-size:12px;margin:4px 0}
#tree-svg g.node polygon,#tree-svg g.node path,#tree-svg g.node ellipse{transition:fill .15s}
#tree-svg g.node.s-SUCCESS :is(polygon,path,ellipse){fill:var(--okf)}#tree-svg g.node.s-FAILURE :is(polygon,path,ellipse){fill:var(--badf)}
#tree-svg g.node.s-RUNNING :is(polygon,path,ellipse){fill:var(--runf)}#tree-svg g.node.s-INVALID :is(polygon,path,ellipse){fill:var(--invf)}
#tree-svg g.node{background:none;border:0}
.treelist{font-size:13px}.tn{display:flex;gap:8px;align-items:baseline;padding:2px 0;border-radius:4px}
.tn .box{border:1px solid;border-radius:5px;padding:0 8px;white-space:nowrap;background:var(--invf)}.tn .ty{color:var(--mut);font-size:12px}
.tn .fb{color:#394a59;font-family:ui-monospace,Menlo,Consolas,monospace;font-size:12px;overflow:hidden;text-overflow:ellipsis;white-space:nowrap}
.tn.leaf .box{border-radius:10px}.tn.mock .box{border-style:dashed}
.tlbox{overflow-x:auto}.timeline{max-width:100%;height:auto;font-size:12px}.timeline .grid{stroke:#edf0f3}.timeline .axis{fill:var(--mut);text-anchor:middle;font-size:11px}
.timeline .band{fill:#fafbfc}.timeline .label{text-anchor:end;fill:var(--ink)}.timeline .label .ty{fill:var(--mut);font-size:11px}
.timeline .bar{fill:var(--runf);stroke:var(--run);cursor:pointer}.timeline .mark{cursor:pointer;stroke:#fff;stroke-width:.8}.m-SUCCESS{fill:var(--ok)}.m-FAILURE{fill:var(--bad)}
.timeline .bar:hover,.timeline .mark:hover{stroke:#000}.timeline .cursor{stroke:#3367d6;stroke-width:2}
.card{border-top:1px solid var(--line);padding-top:8px;margin-top:8px}.card h3 a{margin:0 8px}
.framerow{display:grid;grid-template-columns:minmax(300px,560px) 1fr;gap:16px}
.frame{position:relative;width:100%;background:#000;border-radius:6px;overflow:hidden}.frame img{display:block;width:100%;height:100%}
.frame svg.plans{position:absolute;inset:0;width:100%;height:100%;pointer-events:none;overflow:visible}
.plans *{fill:none;stroke-width:2.5}.plans .halo{stroke:#fff;stroke-width:6;opacity:.8}
.plans .suction :not(.halo){stroke:#ff2bd6}.plans .sweep :not(.halo){stroke:#00e5ff}.plans .yaw{stroke-dasharray:3 2}
.plans text{fill:#fff;stroke:#000;stroke-width:3px;paint-order:stroke;font:bold 12px system-ui,sans-serif}.plans circle:not(.halo){fill:rgba(255,43,214,.25)}
.noplans .plans{display:none}.frame img{transition:filter .2s}body:not(.noplans) .frame.has-plans img{filter:brightness(.7) saturate(.5)}
.objects td{font-size:12px}.objwrap{overflow-x:auto}.sw{display:inline-block;width:10px;height:10px;border-radius:2px;margin-right:5px;border:1px solid #0003}
.pname{font-weight:600}.pbar{display:inline-block;width:50px;height:6px;background:#eef1f4;border-radius:3px;margin:0 6px;vertical-align:middle}.pbar i{display:block;height:100%;background:#3367d6;border-radius:3px}
.plans-list{margin:6px 0;padding-left:18px;font-size:12px;overflow-wrap:anywhere}.bad{color:var(--bad)}
.tiles{display:flex;flex-wrap:wrap;gap:10px;margin-bottom:8px}.tile{background:#f1f4f7;border-radius:8px;padding:8px 14px;min-width:120px}.tile b{font-size:20px;display:block}.tile span{color:var(--mut);font-size:12px}
.hbar{display:grid;grid-template-columns:180px 1fr 70px;gap:8px;align-items:center;margin:3px 0}.hl{overflow:hidden;text-overflow:ellipsis}.ht{background:#eef1f4;height:12px;border-radius:3px}.ht i{display:block;height:100%;background:#5b8def;border-radius:3px}.hv{text-align:right;font-variant-numeric:tabular-nums}
table.list{width:100%;font-size:12px}.error{background:var(--badf);border-radius:6px;padding:6px 10px;margin:6px 0}pre{white-space:pre-wrap;font-size:12px}
a{color:#3367d6;text-decoration:none}a:hover{text-decoration:underline}
@media (max-width:900px){.framerow{grid-template-columns:1fr}}
"""

_JS = """
(function(){
const D=JSON.parse(document.getElementById('run-data').textContent);
const slider=document.getElementById('tick');
const showPlans=document.getElementById('showplans');
if(showPlans){showPlans.addEventListener('change',()=>document.body.classList.toggle('noplans',!showPlans.checked));}
const jump=(tick)=>{if(!slider)return;slider.value=String(tick);render();};
document.addEventListener('click',(ev)=>{const el=ev.target.closest('[data-tick]');if(el){ev.preventDefault();jump(+el.dataset.tick);if(el.tagName==='A')document.getElementById('tree').scrollIntoView({behavior:'smooth'});}});
if(!slider)return;
const box=document.querySelector('.svgbox');if(box)box.addEventListener('click',()=>box.classList.toggle('zoomed'));
const list=document.getElementById('treelist');
const rows=D.nodes.map((n)=>{
  const row=document.createElement('div');row.className='tn '+n.kind;row.style.paddingLeft=(n.depth*22)+'px';
  const box=document.createElement('span');box.className='box';box.textContent=n.name;
  const ty=document.createElement('span');ty.className='ty';ty.textContent=n.kind==='composite'||n.type===n.name?n.type:n.type;
  const fb=document.createElement('span');fb.className='fb';
  row.append(box,ty,fb);row.title=n.path;list.appendChild(row);return {row:row,box:box,fb:fb};});
// graphviz names node i of the tree event "n"+i (render.to_dot), which the SVG keeps as each node's <title>.
const shapes=new Array(D.nodes.length).fill(null);
document.querySelectorAll('#tree-svg g.node').forEach((g)=>{const t=g.querySelector('title');const m=t&&/^n(\\d+)$/.exec(t.textContent.trim());if(m&&+m[1]<shapes.length)shapes[+m[1]]={g:g,title:t};});
const info=document.getElementById('tickinfo'),changesEl=document.getElementById('changes'),cursor=document.getElementById('cursor');
function render(){
  const tick=+slider.value;const st=new Array(D.nodes.length).fill(3),fb=new Array(D.nodes.length).fill('');const now=[];
  for(const c of D.changes){if(c[0]>tick)break;st[c[1]]=c[2];fb[c[1]]=D.strings[c[3]];if(c[0]===tick)now.push(c);}
  D.nodes.forEach((n,i)=>{const s=D.statuses[st[i]];const r=rows[i];r.box.className='box s-'+s;r.fb.textContent=fb[i];r.row.title=n.path+'  '+s+(fb[i]?'  '+fb[i]:'');
    const sh=shapes[i];if(sh){sh.g.setAttribute('class','node s-'+s);sh.title.textContent=n.path+'\\n'+s+(fb[i]?'\\n'+fb[i]:'');}});
  const t=D.times[Math.min(tick,D.times.length-1)]||0;
  info.textContent='tick '+tick+' / '+slider.max+'   t = '+t.toFixed(2)+' s';
  changesEl.textContent=now.length?('changed at this tick: '+now.map((c)=>D.nodes[c[1]].name+' → '+D.statuses[c[2]]).join(', ')):'no change at this tick';
  if(cursor){const x=D.tl.label+D.tl.width*Math.min(Math.max(t,0),D.end)/D.end;cursor.setAttribute('x1',x);cursor.setAttribute('x2',x);}
}
D.changes.sort((a,b)=>a[0]-b[0]);
slider.addEventListener('input',render);
let timer=null;const play=document.getElementById('play');
play.addEventListener('click',()=>{if(timer){clearInterval(timer);timer=null;play.textContent='▶';return;}
  if(+slider.value>=+slider.max)slider.value='0';play.textContent='❚❚';
  const step=Math.max(1,Math.round(+slider.max/300));
  timer=setInterval(()=>{const v=Math.min(+slider.value+step,+slider.max);slider.value=String(v);render();if(v>=+slider.max){clearInterval(timer);timer=null;play.textContent='▶';}},40);});
render();
})();
"""


def render_report(run_dir: Path) -> str:
    """The report of the run folder ``run_dir`` as HTML text (reads the folder, writes nothing)."""
    model = load_run(run_dir)
    body = "".join(
        (
            _header(model),
            _tree_section(model),
            _timeline(model),
            _frames_section(model),
            _verification_section(model),
            _problems_section(model),
            _figures(model),
            _log_section(model),
        )
    )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>{_e(model.tree_name)} · {_e(model.summary.get("outcome", "run"))} · clutterbt report</title>
<style>{_CSS}</style></head>
<body><main>{body}</main>
<script id="run-data" type="application/json">{_page_data(model)}</script>
<script>{_JS}</script>
</body></html>
"""


def write_report(run_dir: Path) -> Path:
    """Write ``run_dir/report.html`` from the run folder alone; returns its path.

    Damaged or missing parts of the folder (a corrupt ``events.jsonl`` line, no
    ``summary.json``, a missing image) are noted on the page, not raised.
    """
    path = run_dir / REPORT_NAME
    path.write_text(render_report(run_dir), encoding="utf-8")
    return path


def report_failed(error: BaseException) -> str:
    """Log that the report could not be written and return the warning line for ``summary.json``."""
    message = f"{REPORT_NAME} not written: {type(error).__name__}: {error}"
    _LOG.warning(message, exc_info=error)
    return message
