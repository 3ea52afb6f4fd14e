"""The skills' shared section of ``report.html``: the plans that failed, with every attempt's reason.

Registered through the ``clutterbt.report`` entry point ``core`` (pyproject.toml). It reads the
``plan_failed`` events any planner node emits (``reason``, ``attempts``), whichever paper's tree ran.
"""

from __future__ import annotations

from clutterbt.executive.report import ReportPage, RunModel
from clutterbt.executive.report.markup import MAX_LISTED, esc, fmt, seconds, tick_link
from clutterbt.executive.report.values import as_list

__all__ = ["contribute"]


def contribute(run: RunModel, page: ReportPage) -> None:
    """The "Failed plans" section (nothing when no plan failed) and its tile."""
    failed = run.events_of("plan_failed")
    if not failed:
        return
    rows = []
    for event in failed[:MAX_LISTED]:
        listed = "".join(f"<li>{esc(fmt(a))}</li>" for a in as_list(event.get("attempts")))
        rows.append(
            f"<tr><td>{tick_link(event.get('tick'), str(event.get('tick')))}</td><td>{seconds(event.get('t'))}</td>"
            f"<td>{esc(event.get('node', ''))}</td><td>{esc(event.get('reason', ''))}{f'<ol>{listed}</ol>' if listed else ''}</td></tr>"
        )
    more = f'<p class="muted">{len(failed) - MAX_LISTED} more not listed</p>' if len(failed) > MAX_LISTED else ""
    body = f'<table class="list"><tr><th>tick</th><th>t</th><th>node</th><th>reason and attempts</th></tr>{"".join(rows)}</table>{more}'
    page.section("Failed plans", body, anchor="failed-plans", order=810)
    page.tile("failed plans", len(failed))
