"""The "Faults" section of ``report.html``: the faults injected into the run and the end-of-run checks.

A ``clutterbt.report`` contributor: it reads the run's ``fault`` events marked ``injected`` and
``summary.json``'s ``invariants``; a run without either adds nothing.
"""

from __future__ import annotations

from clutterbt.executive.report import ReportPage, RunModel
from clutterbt.executive.report.markup import esc, seconds, tick_link

__all__ = ["FAULTS_ORDER", "contribute"]

FAULTS_ORDER = 210
"""Right after the timeline (200), which marks the same faults."""


def _check_row(check: dict[str, object]) -> str:
    verdict = "<td>holds</td>" if check.get("holds") else '<td class="bad">VIOLATED</td>'
    return f"<tr><td>{esc(check.get('name'))}</td>{verdict}<td>{esc(check.get('detail'))}</td></tr>"


def contribute(run: RunModel, page: ReportPage) -> None:
    """Entry point of ``clutterbt.report``: a table of the injected faults and one of the invariants."""
    injected = [e for e in run.events_of("fault") if e.get("injected")]
    checks = run.summary.get("invariants") if isinstance(run.summary.get("invariants"), list) else []
    if not injected and not checks:
        return
    parts: list[str] = []
    if injected:
        rows = "".join(
            f"<tr><td>{tick_link(e.get('tick'))}</td><td>{esc(seconds(e.get('t')))}</td><td>{esc(e.get('fault'))}</td>"
            f"<td>{esc(e.get('device'))}</td><td>{esc(e.get('call'))}</td><td>{esc(e.get('reason'))}</td></tr>"
            for e in injected
        )
        parts.append(
            '<table class="list"><tr><th>tick</th><th>time</th><th>fault</th><th>device</th><th>call</th><th>what it does</th></tr>'
            + rows
            + "</table>"
        )
    if checks:
        rows = "".join(_check_row(c) for c in checks if isinstance(c, dict))
        parts.append('<h3>End-of-run checks</h3><table class="list"><tr><th>check</th><th></th><th>detail</th></tr>' + rows + "</table>")
    page.section("Faults and end-of-run checks", "".join(parts), anchor="faults", order=FAULTS_ORDER)
    if injected:
        page.tile("faults injected", len(injected))
