"""Paper A's sections of ``report.html``: perception frames with their plans, held-object views.

Registered through the ``clutterbt.report`` entry point ``find_in_bin`` (pyproject.toml); the
executive's report calls :func:`contribute` with the run folder read
(:class:`~clutterbt.executive.report.RunModel`) and knows nothing of what is drawn. It reads the
events this package's nodes emit:

- ``perception`` (``Perceive``): the frame's image and object overlay (artifact paths), camera
  ``K`` (3x3, px) and ``T_world_camera`` (4x4, m), ``size`` [width, height] px, and ``objects``
  (id, colour, top-3 identities);
- ``suction_plan`` (``PlanSuction``): ``object``, ``surface``, ``yaw_deg``, ``contact`` (world, m);
- ``sweep_plan`` (``PlanSweep``): ``candidate``, ``criterion``, ``score_cm3``, ``path`` (world, m);
- ``plan_failed`` (the planners): ``reason``, ``attempts``, listed under the frame they were planned from
  (the "Failed plans" section itself is :mod:`clutterbt.skills.core.report`'s);
- ``verification_view`` (``VerifyHeld``): the view's image, ``colour``, ``surfaces``, ``probabilities``.

A plan is drawn on the most recent frame before it (the one it was planned from), projected with
that frame's pinhole camera: a suction contact as a magenta ring with an arrow coming down onto it
and a dashed line for its yaw, a sweep path as a cyan polyline with an arrowhead at its end.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

from clutterbt.executive.report import Circle, Label, Overlay, PinholeCamera, Polyline, ReportPage, RunModel, figure
from clutterbt.executive.report.markup import esc, fmt, overlay_toggle, seconds, tick_link
from clutterbt.executive.report.values import as_dict, as_int, as_list, as_num

__all__ = ["SUCTION_COLOUR", "SWEEP_COLOUR", "Frame", "contribute", "frames_of", "suction_overlay", "sweep_overlay"]

SUCTION_COLOUR = "#ff2bd6"
SWEEP_COLOUR = "#00e5ff"
MIN_ARROW_PX = 28.0
"""A camera looking down sees a vertical approach foreshortened; the arrow must still show."""
APPROACH_M = 0.1
"""The suction arrow starts this far above the contact (world z, m)."""
YAW_M = 0.03
"""Length of the yaw line (m)."""
PLAN_EVENTS = ("suction_plan", "sweep_plan")


@dataclass
class Frame:
    """A ``perception`` event and the plan and ``plan_failed`` events that followed it (up to the next frame)."""

    event: dict[str, Any]
    plans: list[dict[str, Any]] = field(default_factory=list)
    failed: list[dict[str, Any]] = field(default_factory=list)


def frames_of(events: Sequence[Mapping[str, Any]]) -> tuple[list[Frame], list[dict[str, Any]]]:
    """The perception frames with the plans made from each, and the plans that came before any frame."""
    frames: list[Frame] = []
    orphans: list[dict[str, Any]] = []
    for event in events:
        kind = event["event"]
        if kind == "perception":
            frames.append(Frame(dict(event)))
        elif kind in PLAN_EVENTS:
            (frames[-1].plans if frames else orphans).append(dict(event))
        elif kind == "plan_failed" and frames:
            frames[-1].failed.append(dict(event))
    return frames, orphans


def suction_overlay(plan: Mapping[str, Any], camera: PinholeCamera, number: int) -> Overlay | None:
    """A suction plan over its frame: a ring at the contact, an arrow coming down onto it, a dashed yaw line, a label."""
    contact = plan.get("contact")
    if not isinstance(contact, list) or len(contact) < 3:
        return None
    at = camera.project(contact)
    if at is None:
        return None
    c = [as_num(v) for v in contact[:3]]
    u, v = at
    # The nozzle comes down onto the contact: the arrow points from a little above it to it.
    above = camera.project([c[0], c[1], c[2] + APPROACH_M]) or (u, v - MIN_ARROW_PX)
    du, dv = above[0] - u, above[1] - v
    length = math.hypot(du, dv)
    if length < MIN_ARROW_PX:
        du, dv = (du / length * MIN_ARROW_PX, dv / length * MIN_ARROW_PX) if length > 1e-6 else (0.0, -MIN_ARROW_PX)
    x0, y0 = u + du, v + dv
    rim = 9.0 / max(math.hypot(du, dv), 1e-6)  # the arrow stops at the ring's rim, so its head stays visible
    yaw = math.radians(as_num(plan.get("yaw_deg")))
    heading = camera.project([c[0] + YAW_M * math.cos(yaw), c[1] + YAW_M * math.sin(yaw), c[2]])
    shapes: list[Polyline | Circle | Label] = [Polyline([(x0, y0), (u + du * rim, v + dv * rim)], arrow=True)]
    if heading is not None:
        shapes.append(Polyline([(u, v), heading], dashed=True, halo=False))
    shapes += [Circle((u, v), 7), Label((x0, y0), f"{number} suction · obj {plan.get('object', '?')}")]
    title = f"{number}: suction on object {plan.get('object', '?')}, surface {plan.get('surface', '?')}, yaw {as_num(plan.get('yaw_deg')):g}° (tick {plan.get('tick')})"
    return Overlay(shapes, SUCTION_COLOUR, title)


def sweep_overlay(plan: Mapping[str, Any], camera: PinholeCamera, number: int) -> Overlay | None:
    """A sweep plan over its frame: its path with an arrowhead at the end, a dot and a label at its start."""
    pixels = [p for p in (camera.project(q) for q in as_list(plan.get("path")) if isinstance(q, list)) if p is not None]
    if len(pixels) < 2:
        return None
    title = f"{number}: sweep {plan.get('candidate', '')}, criterion {plan.get('criterion', '?')}, {as_num(plan.get('score_cm3')):.1f} cm³ (tick {plan.get('tick')})"
    shapes: list[Polyline | Circle | Label] = [
        Polyline(pixels, arrow=True),
        Circle(pixels[0], 4, halo=False),
        Label(pixels[0], f"{number} sweep {plan.get('candidate', '')}"),
    ]
    return Overlay(shapes, SWEEP_COLOUR, title)


def _objects_table(objects: Any) -> str:
    if not isinstance(objects, list) or not objects:
        return '<p class="muted">no objects</p>'
    rows = []
    for obj in objects:
        if not isinstance(obj, dict):
            continue
        cells = []
        for guess in as_list(obj.get("top3"))[:3]:
            if isinstance(guess, dict):
                p = as_num(guess.get("p"))
                cells.append(
                    f'<td><span class="pname">{esc(guess.get("name", "?"))}</span> <span class="muted">#{esc(guess.get("model", "?"))}</span>'
                    f'<span class="pbar"><i style="width:{100 * min(max(p, 0), 1):.0f}%"></i></span><span class="p">{p:.2f}</span></td>'
                )
        cells += ["<td></td>"] * (3 - len(cells))
        colour = str(obj.get("colour", ""))
        swatch = f'<span class="sw" style="background:{esc(colour)}"></span>' if re.fullmatch(r"[a-z]+", colour) else ""
        rows.append(f"<tr><td>{esc(obj.get('id', '?'))}</td><td>{swatch}{esc(colour)}</td>{''.join(cells)}</tr>")
    return f'<table class="objects"><tr><th>id</th><th>colour</th><th>1st</th><th>2nd</th><th>3rd</th></tr>{"".join(rows)}</table>'


def _plan_items(frame: Frame) -> str:
    items = []
    for number, plan in enumerate(frame.plans, start=1):
        if plan["event"] == "suction_plan":
            what = f"suction: object {plan.get('object', '?')}, surface {plan.get('surface', '?')}, yaw {as_num(plan.get('yaw_deg')):g}°, contact {fmt(plan.get('contact'))} m"
        else:
            what = f"sweep: {plan.get('candidate', '')}, criterion {plan.get('criterion', '?')}, score {as_num(plan.get('score_cm3')):.1f} cm³, {len(as_list(plan.get('path')))} waypoints"
        items.append(f'<li>{tick_link(plan.get("tick"))} <b>{number}</b> {esc(what)} <span class="muted">{esc(plan.get("node", ""))}</span></li>')
    for failed in frame.failed:
        items.append(f'<li class="bad">{tick_link(failed.get("tick"))} plan failed: {esc(failed.get("reason", ""))}</li>')
    return f'<ul class="plans-list">{"".join(items)}</ul>' if items else ""


def _frame_size(event: Mapping[str, Any]) -> tuple[int, int] | None:
    """The frame's logged ``size`` (width, height) px, or None (then the image's own size is used)."""
    size = as_list(event.get("size"))
    if len(size) == 2 and as_int(size[0]) > 0 and as_int(size[1]) > 0:
        return as_int(size[0]), as_int(size[1])
    return None


def _frames_section(run: RunModel, page: ReportPage) -> None:
    frames, orphans = frames_of(run.events)
    if not frames:
        return
    cards = []
    for index, frame in enumerate(frames):
        event = frame.event
        image = run.image(event.get("overlay")) or run.image(event.get("image"))
        if image is None:
            picture = f'<p class="muted">image not found: {esc(event.get("overlay") or event.get("image"))}</p>'
        else:
            camera = PinholeCamera.from_logged(event.get("K"), event.get("T_world_camera"))
            overlays: list[Overlay] = []
            if camera is not None:
                for number, plan in enumerate(frame.plans, start=1):
                    draw = suction_overlay if plan["event"] == "suction_plan" else sweep_overlay
                    if (overlay := draw(plan, camera, number)) is not None:
                        overlays.append(overlay)
            picture = figure(image, overlays, key=f"fib-frame{index + 1}", size=_frame_size(event), alt=f"frame {index + 1}")
        objects = event.get("objects")
        count = len(objects) if isinstance(objects, list) else 0
        cards.append(f"""
<div class="card" id="frame{index + 1}">
  <h3>frame {index + 1} {tick_link(event.get("tick"))}
      <span class="muted">{seconds(event.get("t"))} · {esc(event.get("node", ""))} · {count} objects</span></h3>
  <div class="framerow"><div>{picture}{_plan_items(frame)}</div><div class="objwrap">{_objects_table(objects)}</div></div>
</div>""")
    note = f'<p class="muted">{len(orphans)} plan(s) came before any perception frame and are not drawn.</p>' if orphans else ""
    page.section("Perception frames", note + "".join(cards), anchor="frames", order=500, controls=overlay_toggle("plans"))


def _views_section(run: RunModel, page: ReportPage) -> None:
    views = run.events_of("verification_view")
    if not views:
        return
    cards = []
    for index, event in enumerate(views):
        image = run.image(event.get("image"))
        picture = (
            f'<img class="view" src="{image.uri}" alt="view {index + 1}">'
            if image
            else f'<p class="muted">image not found: {esc(event.get("image"))}</p>'
        )
        surfaces = "".join(
            f"<li>{esc(as_dict(sf).get('kind'))}, fit {esc(as_dict(sf).get('fit') or 'none')}: "
            + ", ".join(f"#{esc(as_list(m)[0])} {as_num(as_list(m)[1]):.2f}" for m in as_list(as_dict(sf).get("top")) if len(as_list(m)) == 2)
            + "</li>"
            for sf in as_list(event.get("surfaces"))
        )
        top = sorted(((str(k), as_num(v)) for k, v in as_dict(event.get("probabilities")).items()), key=lambda kv: -kv[1])[:3]
        models = ", ".join(f"model {esc(k)}: {v:.2f}" for k, v in top) or "nothing identified"
        cards.append(f"""
<div class="card">
  <h3>view {index + 1} {tick_link(event.get("tick"))}
      <span class="muted">{seconds(event.get("t"))} · {esc(event.get("node", ""))} · colour {esc(event.get("colour") or "none")}</span></h3>
  <div class="framerow"><div>{picture}</div><div><p>{models}</p><ul>{surfaces or "<li>no surface seen</li>"}</ul></div></div>
</div>""")
    page.section("Held-object views", "".join(cards), anchor="verification", order=510)


def contribute(run: RunModel, page: ReportPage) -> None:
    """The ``clutterbt.report`` entry point: paper A's sections, tiles and stylesheet (``report.css`` beside this module).

    A run without any of this package's events (another tree) gets nothing.
    """
    kinds = [e["event"] for e in run.events]
    counts = {kind: kinds.count(kind) for kind in ("perception", "sweep_plan", "suction_plan", "verification_view")}
    if not any(counts.values()):
        return
    page.style(resources.files(__package__).joinpath("report.css").read_text(encoding="utf-8"))
    _frames_section(run, page)
    _views_section(run, page)
    page.tile("perceptions", counts["perception"])
    page.tile("sweep plans", counts["sweep_plan"])
    page.tile("suction plans (lifts)", counts["suction_plan"])
