"""The timeline: one row per leaf that ran, its RUNNING spans as bars and its results as diamonds, on the run's clock.

Below the leaves, when the backend reported any, a ``faults`` row marks each ``fault`` event (a
refusal, a fault the backend detected, or one injected on purpose) as a red cross at its time.
"""

from __future__ import annotations

import math

from clutterbt.executive.report.contrib import Section
from clutterbt.executive.report.markup import esc
from clutterbt.executive.report.model import RunModel
from clutterbt.executive.report.values import as_num

__all__ = ["TIMELINE_LABEL", "TIMELINE_ORDER", "TIMELINE_WIDTH", "timeline_section"]

TIMELINE_ORDER = 200
TIMELINE_WIDTH = 900
"""px of the timeline's plot area (the SVG scales to the page)."""
TIMELINE_ROW = 22
TIMELINE_LABEL = 230


def _axis_step(span: float) -> float:
    """A round step giving 4 to 10 gridlines over ``span`` seconds."""
    raw = span / 8
    magnitude = 10.0 ** math.floor(math.log10(raw))
    return next(float(m * magnitude) for m in (1, 2, 5, 10) if m * magnitude >= raw)


def timeline_section(model: RunModel) -> Section:
    """The timeline; clicking a bar or a diamond moves the tick slider there (``data-tick``)."""
    if not model.leaves:
        return Section("Timeline", '<p class="muted">no leaf ran</p>', "timeline-section", TIMELINE_ORDER)
    end = model.end_time
    faults = model.events_of("fault")
    width = TIMELINE_LABEL + TIMELINE_WIDTH + 20
    height = TIMELINE_ROW * (len(model.leaves) + (1 if faults else 0)) + 30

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
            f'<text x="{TIMELINE_LABEL - 8}" y="{y + 15}" class="label"><title>{esc(leaf.path)}</title>{esc(leaf.name)} <tspan class="ty">{esc(leaf.type)}</tspan></text>'
        )
        for span in leaf.spans:
            x0, x1 = x(span.start_t), x(span.end_t)
            tip = f"{leaf.path} RUNNING {span.start_t:.2f}-{span.end_t:.2f} s (ticks {span.start_tick}-{span.end_tick})"
            parts.append(
                f'<rect x="{x0:.1f}" y="{y + 5}" width="{max(x1 - x0, 2):.1f}" height="{TIMELINE_ROW - 10}" class="bar" data-tick="{span.start_tick}"><title>{esc(tip)}</title></rect>'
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
                f'<path d="M{px} {cy - 6:.1f} L{px + 4} {cy:.1f} L{px} {cy + 6:.1f} L{px - 4} {cy:.1f} Z" class="mark m-{status}" data-tick="{tick}"><title>{esc(tip)}</title></path>'
            )
    if faults:
        y = len(model.leaves) * TIMELINE_ROW
        parts.append(f'<text x="{TIMELINE_LABEL - 8}" y="{y + 15}" class="label">faults <tspan class="ty">backend</tspan></text>')
        for event in faults:
            fx, fy = x(as_num(event.get("t"))), y + TIMELINE_ROW / 2
            what = event.get("what") or event.get("fault") or "fault"
            tip = f"{what} on {event.get('device', '?')} at {as_num(event.get('t')):.2f} s (tick {event.get('tick')}): {event.get('reason', '')}"
            parts.append(
                f'<path d="M{fx - 5:.1f} {fy - 5:.1f} L{fx + 5:.1f} {fy + 5:.1f} M{fx - 5:.1f} {fy + 5:.1f} L{fx + 5:.1f} {fy - 5:.1f}" '
                f'class="fault" data-tick="{esc(event.get("tick"))}"><title>{esc(tip)}</title></path>'
            )
    parts.append(f'<line id="cursor" x1="{TIMELINE_LABEL}" y1="0" x2="{TIMELINE_LABEL}" y2="{height - 22}" class="cursor"/>')
    parts.append("</svg>")
    controls = '<span class="muted small">bars: RUNNING, diamonds: SUCCESS / FAILURE, crosses: faults; click one to move the slider there</span>'
    return Section("Timeline", f'<div class="tlbox">{"".join(parts)}</div>', "timeline-section", TIMELINE_ORDER, controls)
