"""The "Robot commands" section of ``report.html``: what a stub driver told (or would have told) the robot.

Registered through the ``clutterbt.report`` entry point ``commands`` (pyproject.toml). It reads the
run folder's ``commands.jsonl`` (:mod:`.commandlog`), which a driver writes there when the run's
sink tells it the folder (the executive's ``RunFolderSink``), and lists every command: when, for
which device, the robot's call, and its one-line description; refusals are marked with their
reason. A run without the file (the sim) gets no section. The executive draws it without knowing
drivers; this module uses only its report plugin interface.
"""

from __future__ import annotations

from clutterbt.executive.report import ReportPage, RunModel
from clutterbt.executive.report.markup import MAX_LISTED, esc, seconds

from .commandlog import COMMANDS_FILE, read_command_log

__all__ = ["contribute"]

_STYLE = ".commands td.refused{color:#a11;font-weight:600} .commands td.call{font-family:monospace;white-space:nowrap}"


def contribute(run: RunModel, page: ReportPage) -> None:
    """The "Robot commands" section and its tiles (nothing when the run folder has no ``commands.jsonl``)."""
    records, notes = read_command_log(run.run_dir / COMMANDS_FILE)
    if not records and not notes:
        return
    rows = []
    for record in records[:MAX_LISTED]:
        if record.get("call") is None:
            what = f"refused before sending: {record.get('asked', '')}: {record.get('refused', '')}"
            rows.append(
                f"<tr><td>{esc(record.get('seq', ''))}</td><td>{seconds(record.get('t'))}</td><td>{esc(record.get('device', ''))}</td>"
                f'<td class="call">-</td><td class="refused">{esc(what)}</td></tr>'
            )
            continue
        rows.append(
            f"<tr><td>{esc(record.get('seq', ''))}</td><td>{seconds(record.get('t'))}</td><td>{esc(record.get('device', ''))}</td>"
            f'<td class="call">{esc(record.get("call", ""))}</td><td>{esc(record.get("says", ""))}</td></tr>'
        )
    sent = sum(1 for r in records if r.get("call") is not None)
    refused = len(records) - sent
    robot = next((str(r["robot"]) for r in records if r.get("robot")), "the robot")
    more = f'<p class="muted">{len(records) - MAX_LISTED} more not listed (all are in {COMMANDS_FILE})</p>' if len(records) > MAX_LISTED else ""
    skipped = "".join(f'<p class="muted small">{esc(n)}</p>' for n in notes)
    intro = (
        f"<p>What {esc(robot)} was told, in its own calls, in order: {sent} sent, {refused} refused before sending. "
        f"Every argument is in <code>{COMMANDS_FILE}</code> in the run folder.</p>"
    )
    body = (
        f'{intro}<table class="list commands"><tr><th>#</th><th>t</th><th>device</th><th>call</th><th>what it says</th></tr>'
        f"{''.join(rows)}</table>{more}{skipped}"
    )
    page.section("Robot commands", body, anchor="robot-commands", order=600)
    page.style(_STYLE)
    page.tile("robot commands", sent)
    if refused:
        page.tile("commands refused", refused)
