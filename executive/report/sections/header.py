"""The page's header: outcome and reason, the run's facts, backend and params, warnings and notes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from clutterbt.executive.report.contrib import ReportWarning
from clutterbt.executive.report.markup import esc, kv_table, seconds
from clutterbt.executive.report.model import RunModel
from clutterbt.executive.report.values import as_dict

__all__ = ["header"]


def header(model: RunModel, warnings: Sequence[ReportWarning] = ()) -> str:
    """The ``<header>``: the summary's figures (else the ``end`` event's), its warnings, the report's own ``warnings`` and notes."""
    s = model.summary
    end: dict[str, Any] = next((e for e in reversed(model.events) if e["event"] == "end"), {})
    outcome = str(s.get("outcome") or end.get("outcome") or "UNKNOWN")
    reason = s.get("reason") or end.get("reason") or ""
    facts = {
        "ticks": s.get("ticks", end.get("ticks", "?")),
        "clock time": seconds(s.get("clock_time_s", end.get("clock_time"))),
        "wall time": seconds(s.get("wall_time_s", end.get("wall_time"))),
        "tick period": seconds(s["tick_period_s"]) if "tick_period_s" in s else "?",
        "started": s.get("started_at", "?"),
        "seed": s.get("seed"),
        "file": s.get("file", "?"),
    }
    fact_html = "".join(f'<div class="fact"><span>{esc(k)}</span><b>{esc(v)}</b></div>' for k, v in facts.items())
    extra = f"<p><b>mocked:</b> {esc(', '.join(map(str, s['mocked'])))}</p>" if s.get("mocked") else ""
    summary_warnings = [str(w) for w in s.get("warnings", []) if w] if isinstance(s.get("warnings"), list) else []
    items = [f'<li class="warn">{esc(w)}</li>' for w in summary_warnings]
    for warning in warnings:
        detail = f"<details><summary>traceback</summary><pre>{esc(warning.detail)}</pre></details>" if warning.detail else ""
        items.append(f'<li class="warn">{esc(warning.message)}{detail}</li>')
    items += [f'<li class="note">{esc(n)}</li>' for n in model.notes]
    notes = f'<ul class="notes">{"".join(items)}</ul>' if items else ""
    return f"""
<header>
  <div class="title"><h1>{esc(model.tree_name)}</h1><span class="badge o-{esc(outcome)}">{esc(outcome)}</span></div>
  <p class="reason">{esc(reason)}</p>
  <div class="facts">{fact_html}</div>
  <div class="cols">
    <div><h3>backend</h3>{kv_table(as_dict(s.get("backend")))}</div>
    <div><h3>params</h3>{kv_table(as_dict(s.get("params")))}</div>
  </div>
  {extra}
  {notes}
</header>"""
