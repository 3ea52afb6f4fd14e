"""Figures: count tiles (contributed ones first), actions and RUNNING time per node type, and where the wall time went."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from clutterbt.executive.report.contrib import Section
from clutterbt.executive.report.markup import bars, esc, tick_link
from clutterbt.executive.report.model import RunModel
from clutterbt.executive.report.values import as_dict, as_int, as_list, as_num

__all__ = ["FIGURES_ORDER", "SLOWEST_TYPES", "figures_section", "timing_of"]

FIGURES_ORDER = 900
SLOWEST_TYPES = 8
"""Node types listed in the wall-time table."""


def timing_of(model: RunModel) -> dict[str, Any]:
    """The run's ``timing`` (docs/runs.md): from ``summary.json``, else from the ``end`` event; empty for runs that predate it."""
    timing = as_dict(model.summary.get("timing"))
    if not timing:
        end: dict[str, Any] = next((e for e in reversed(model.events) if e["event"] == "end"), {})
        timing = as_dict(end.get("timing"))
    return timing


def _wall_table(model: RunModel) -> str:
    """The slowest node types by their nodes' own wall time, the clock's advance, and the slowest ticks."""
    timing = timing_of(model)
    if not timing:
        return '<p class="muted">no timing in this run folder</p>'
    wall = as_num(model.summary.get("wall_time_s")) or None
    ticks_by_type: dict[str, int] = {}
    for entry in as_dict(timing.get("nodes")).values():
        node = as_dict(entry)
        ticks_by_type[str(node.get("type"))] = ticks_by_type.get(str(node.get("type")), 0) + as_int(node.get("ticks"))

    def row(name: str, spent: float, calls: int) -> str:
        share = f"{100 * spent / wall:.1f} %" if wall else "-"
        per = f"{1e3 * spent / calls:.2f}" if calls else "-"
        return f'<tr><td>{esc(name)}</td><td class="num">{spent:.3f}</td><td class="num">{share}</td><td class="num">{calls}</td><td class="num">{per}</td></tr>'

    by_type = sorted(((str(k), as_num(v)) for k, v in as_dict(timing.get("by_type")).items()), key=lambda item: -item[1])
    rows = [row(name, spent, ticks_by_type.get(name, 0)) for name, spent in by_type[:SLOWEST_TYPES]]
    rows.append(row("clock advance (physics, waiting)", as_num(timing.get("advance_s")), as_int(timing.get("advance_calls"))))
    slow = "".join(
        f"<li>{tick_link(t.get('tick'))}: {as_num(t.get('s')):.3f} s, of it {esc(t.get('node', ''))} {as_num(t.get('node_s')):.3f} s</li>"
        for t in (as_dict(v) for v in as_list(timing.get("slowest_ticks")))
    )
    return (
        '<table class="list timing"><tr><th>node type (own time)</th><th>wall s</th><th>of the run</th><th>ticks</th><th>ms per tick</th></tr>'
        f"{''.join(rows)}</table>" + (f'<h3>slowest ticks</h3><ul class="plain">{slow}</ul>' if slow else "")
    )


def figures_section(model: RunModel, tiles: Mapping[str, int | float | str]) -> Section:
    """Figures: ``tiles`` (contributed counts) then errors and backend commands; actions, RUNNING time and wall time per node type."""
    actions_raw = model.summary.get("actions_by_type", model.summary.get("actions", {}))
    actions = {str(k): as_num(v) for k, v in actions_raw.items()} if isinstance(actions_raw, dict) else {}
    running: dict[str, float] = {}
    for leaf in model.leaves:
        running[leaf.type] = running.get(leaf.type, 0.0) + leaf.running_s
    counts: dict[str, int | float | str] = {**tiles, "errors": len(model.events_of("error")), "backend commands": len(model.events_of("command"))}
    tile_html = "".join(f'<div class="tile"><b>{esc(n)}</b><span>{esc(k)}</span></div>' for k, n in counts.items())
    body = f"""
  <div class="tiles">{tile_html}</div>
  <div class="cols">
    <div><h3>actions started, per node type</h3>{bars(actions)}</div>
    <div><h3>time RUNNING on the run's clock, per leaf type</h3>{bars({k: round(v, 2) for k, v in running.items()}, " s")}</div>
  </div>
  <h3>wall time, per node type <span class="muted small">each node's own time in its ticks (initialise, update, terminate), and the clock's advance between ticks</span></h3>
  {_wall_table(model)}"""
    return Section("Figures", body, "figures", FIGURES_ORDER)
