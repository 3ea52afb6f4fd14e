"""The log: ``log``, ``halt`` and ``fault`` events with tick, time and node."""

from __future__ import annotations

from clutterbt.executive.report.contrib import Section
from clutterbt.executive.report.markup import MAX_LISTED, esc, fmt, seconds, tick_link
from clutterbt.executive.report.model import RunModel

__all__ = ["LOG_ORDER", "log_section"]

LOG_ORDER = 1000


def log_section(model: RunModel) -> Section | None:
    """The first :data:`~.markup.MAX_LISTED` log lines; None when there are none."""
    logs = model.events_of("log", "halt", "fault")
    if not logs:
        return None
    rows = "".join(
        f"<tr><td>{tick_link(e.get('tick'), str(e.get('tick')))}</td><td>{seconds(e.get('t'))}</td>"
        f"<td>{esc(e['event'] if e['event'] != 'log' else e.get('level', 'info'))}</td><td>{esc(e.get('node', ''))}</td>"
        f"<td>{esc(e.get('message') or e.get('reason') or fmt({k: v for k, v in e.items() if k not in ('event', 'tick', 't')}))}</td></tr>"
        for e in logs[:MAX_LISTED]
    )
    more = f'<p class="muted">{len(logs) - MAX_LISTED} more not listed</p>' if len(logs) > MAX_LISTED else ""
    body = f'<table class="list"><tr><th>tick</th><th>t</th><th>kind</th><th>node</th><th>message</th></tr>{rows}</table>{more}'
    return Section("Log", body, "log", LOG_ORDER)
