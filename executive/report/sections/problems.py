"""Problems: the ``error`` events (message and folded traceback) and ``warning`` events of the run."""

from __future__ import annotations

from clutterbt.executive.report.contrib import Section
from clutterbt.executive.report.markup import MAX_LISTED, esc, seconds, tick_link
from clutterbt.executive.report.model import RunModel

__all__ = ["PROBLEMS_ORDER", "problems_section"]

PROBLEMS_ORDER = 800


def problems_section(model: RunModel) -> Section | None:
    """Errors, then warnings (the first :data:`~.markup.MAX_LISTED`); None when the run had neither."""
    errors = model.events_of("error")
    error_html = "".join(
        f'<div class="error"><b>{tick_link(e.get("tick"))}</b> {esc(e.get("message", ""))}'
        f"<details><summary>traceback</summary><pre>{esc(chr(10).join(map(str, e.get('traceback') or [])))}</pre></details></div>"
        for e in errors
    )
    warnings = model.events_of("warning")
    rows = "".join(
        f"<tr><td>{tick_link(e.get('tick'), str(e.get('tick')))}</td><td>{seconds(e.get('t'))}</td><td>{esc(e.get('node', ''))}</td><td>{esc(e.get('message', ''))}</td></tr>"
        for e in warnings[:MAX_LISTED]
    )
    more = f'<p class="muted">{len(warnings) - MAX_LISTED} more not listed</p>' if len(warnings) > MAX_LISTED else ""
    warning_html = (
        f'<h3>warnings</h3><table class="list"><tr><th>tick</th><th>t</th><th>node</th><th>message</th></tr>{rows}</table>{more}' if rows else ""
    )
    if not error_html and not warning_html:
        return None
    return Section("Problems", error_html + warning_html, "problems", PROBLEMS_ORDER)
