"""Paper B's sections of ``report.html``: each table frame with its detections and clusters, the interference verdicts, the grasps and the relocations.

Registered through the ``clutterbt.report`` entry point ``clear_then_grasp`` (pyproject.toml). It
reads the events this package's nodes emit:

- ``table_perception`` (``PerceiveTable``): the frame with its detections (boxes and scores) and the
  objects' clusters drawn (an artifact), ``detections`` (label, score, box in colour pixels),
  ``objects`` (id, label, score, position (x, y) m, height m), ``target`` (an id or null);
- ``interference`` (``FindInterfering``): ``move`` (the ids to move, in order), ``verdicts``
  (id -> why), ``graspable``, ``rule``;
- ``grasp_plan`` (``PlanGrasp``): ``object``, ``grasp`` (its candidate's label), ``width_m``;
- ``relocation_plan`` (``PlanRelocation``): ``object``, ``policy``, ``spot`` and ``origin`` (x, y)
  m, ``total`` (Eq. 3 at the spot), ``skipped`` (better cells that did not plan), the field's
  picture (an artifact: the total potential over the table, the origin and the spot marked).

Each event is shown under the most recent frame before it: the frame it was decided from.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from clutterbt.executive.report import ReportPage, RunModel
from clutterbt.executive.report.markup import esc, seconds, tick_link
from clutterbt.executive.report.values import as_dict, as_int, as_list, as_num

__all__ = ["TableFrame", "contribute", "table_frames"]

FOLLOWERS = ("interference", "grasp_plan", "relocation_plan")

CSS = """
.ctg td{font-size:12px}.ctg .tgt{font-weight:600;color:#2860d8}.ctg .mv{color:#c0302b;font-weight:600}
.ctg-row{display:flex;gap:14px;flex-wrap:wrap;align-items:flex-start}.ctg-row img{max-width:560px;width:100%;border-radius:4px}
.ctg-field img{width:260px;image-rendering:pixelated;border-radius:4px}
"""


@dataclass
class TableFrame:
    """A ``table_perception`` event and the decisions made from it (up to the next frame)."""

    event: dict[str, Any]
    decisions: list[dict[str, Any]] = field(default_factory=list)


def table_frames(events: Sequence[Mapping[str, Any]]) -> list[TableFrame]:
    """The table frames, each with the interference, grasp and relocation events that followed it."""
    frames: list[TableFrame] = []
    for event in events:
        kind = event.get("event")
        if kind == "table_perception":
            frames.append(TableFrame(dict(event)))
        elif kind in FOLLOWERS and frames:
            frames[-1].decisions.append(dict(event))
    return frames


def _to_move(frame: TableFrame) -> list[int]:
    for decision in frame.decisions:
        if decision.get("event") == "interference":
            return [as_int(i) for i in as_list(decision.get("move"))]
    return []


def _objects_table(frame: TableFrame) -> str:
    target = frame.event.get("target")
    move = _to_move(frame)
    rows = []
    for obj in as_list(frame.event.get("objects")):
        o = as_dict(obj)
        oid = as_int(o.get("id"), -1)
        role = "target" if oid == target else f"to move ({move.index(oid) + 1})" if oid in move else ""
        css = "tgt" if oid == target else "mv" if oid in move else ""
        position = as_list(o.get("position"))
        where = f"({as_num(position[0]):.3f}, {as_num(position[1]):.3f})" if len(position) == 2 else "?"
        label = f"{esc(o.get('label'))} {as_num(o.get('score')):.2f}" if o.get("label") else '<span class="muted">undetected</span>'
        rows.append(
            f'<tr class="{css}"><td>{oid}</td><td>{label}</td><td>{where}</td><td>{as_num(o.get("height")) * 100:.1f}</td><td>{esc(role)}</td></tr>'
        )
    return (
        '<table class="ctg"><tr><th>id</th><th>detected</th><th>position (x, y) m</th><th>height cm</th><th></th></tr>' + "".join(rows) + "</table>"
    )


def _detections(frame: TableFrame) -> str:
    items = [
        f"{esc(as_dict(d).get('label'))} {as_num(as_dict(d).get('score')):.2f}"
        + " ["
        + ", ".join(f"{as_num(v):.0f}" for v in as_list(as_dict(d).get("box")))
        + "]"
        for d in as_list(frame.event.get("detections"))
    ]
    return f'<p class="muted">detections: {"; ".join(items) or "none"}</p>'


def _decision(run: RunModel, decision: Mapping[str, Any]) -> str:
    kind = decision.get("event")
    when = tick_link(decision.get("tick"))
    if kind == "interference":
        verdicts = as_dict(decision.get("verdicts"))
        move = [as_int(i) for i in as_list(decision.get("move"))]
        rule = decision.get("rule") or "planning"
        if not move:
            return f"<li>{when} nothing in the way of the target's grasp ({esc(rule)} rule)</li>"
        why = "".join(f"<li>object {i}: {esc(verdicts.get(str(i), ''))}</li>" for i in move)
        return f"<li>{when} in the way ({esc(rule)} rule): move {', '.join(map(str, move))}<ul>{why}</ul></li>"
    if kind == "grasp_plan":
        return f"<li>{when} grasp of object {esc(decision.get('object'))}: {esc(decision.get('grasp'))}, {as_num(decision.get('width_m')) * 1e3:.0f} mm wide</li>"
    spot, origin = as_list(decision.get("spot")), as_list(decision.get("origin"))
    moved = ""
    if len(spot) == 2 and len(origin) == 2:
        moved = f" from ({as_num(origin[0]):.3f}, {as_num(origin[1]):.3f}) to ({as_num(spot[0]):.3f}, {as_num(spot[1]):.3f})"
    skipped = as_int(decision.get("skipped"))
    note = f", {skipped} better cells did not plan" if skipped else ""
    image = run.image(decision.get("image"))
    picture = f'<div class="ctg-field"><img src="{image.uri}" alt="potential field"></div>' if image else ""
    return (
        f"<li>{when} relocation of object {esc(decision.get('object'))} by {esc(decision.get('policy'))}{moved}"
        f" (F = {as_num(decision.get('total')):.4f}{note}){picture}</li>"
    )


def _frames_section(run: RunModel, page: ReportPage, frames: list[TableFrame]) -> None:
    cards = []
    for index, frame in enumerate(frames):
        event = frame.event
        image = run.image(event.get("image"))
        picture = (
            f'<img src="{image.uri}" alt="table frame {index + 1}">' if image else f'<p class="muted">image not found: {esc(event.get("image"))}</p>'
        )
        decisions = "".join(_decision(run, d) for d in frame.decisions)
        cards.append(f"""
<div class="card" id="table{index + 1}">
  <h3>table frame {index + 1} {tick_link(event.get("tick"))}
      <span class="muted">{seconds(event.get("t"))} · {esc(event.get("node", ""))} · {len(as_list(event.get("objects")))} objects</span></h3>
  <div class="ctg-row"><div>{picture}{_detections(frame)}</div><div>{_objects_table(frame)}<ul class="plans-list">{decisions}</ul></div></div>
</div>""")
    page.section("Table frames", "".join(cards), anchor="table-frames", order=500)


def contribute(run: RunModel, page: ReportPage) -> None:
    """The ``clutterbt.report`` entry point: paper B's table frames and tiles (a run without its events gets nothing)."""
    frames = table_frames(run.events)
    if not frames:
        return
    page.style(CSS)
    _frames_section(run, page, frames)
    page.tile("table perceptions", len(frames))
    page.tile("relocations planned", len(run.events_of("relocation_plan")))
    page.tile("grasps planned", len(run.events_of("grasp_plan")))
