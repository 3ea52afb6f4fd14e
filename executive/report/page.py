"""``report.html``: the page put together from the run folder, the report's own sections and the contributed ones.

The page reads only the run folder and needs nothing else to be viewed: the stylesheet and script
(``assets/report.css``, ``assets/report.js``, package data) are inlined and images are embedded as
base64 data URIs, so it opens offline and can be mailed around. Sections, in order: header, tree
(slider), timeline, contributed sections (:mod:`.contrib`, by their ``order``), problems,
figures, log.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

from clutterbt.executive.report.contrib import Contributor, ReportWarning, Section, collect, contributors_from_entry_points
from clutterbt.executive.report.markup import esc
from clutterbt.executive.report.model import RunModel, load_run
from clutterbt.executive.report.sections.figures import figures_section
from clutterbt.executive.report.sections.header import header
from clutterbt.executive.report.sections.log import log_section
from clutterbt.executive.report.sections.problems import problems_section
from clutterbt.executive.report.sections.timeline import TIMELINE_LABEL, TIMELINE_WIDTH, timeline_section
from clutterbt.executive.report.sections.tree import STATUSES, tree_section
from clutterbt.executive.report.values import as_int

__all__ = ["REPORT_NAME", "page_data", "render_report", "report_failed", "write_report"]

_LOG = logging.getLogger(__name__)

REPORT_NAME = "report.html"


def _asset(name: str) -> str:
    """The text of ``assets/<name>`` (package data), read when a page is made."""
    return resources.files(__package__).joinpath("assets", name).read_text(encoding="utf-8")


def page_data(model: RunModel) -> str:
    """The JSON the page's script replays: nodes, status changes (feedback strings interned) and tick times."""
    strings: dict[str, int] = {}
    index = {str(n["path"]): i for i, n in enumerate(model.nodes)}
    by_path = {str(n["path"]): n for n in model.nodes}
    changes = []
    for event in model.events:
        if event["event"] == "status" and str(event.get("node")) in index:
            feedback = str(event.get("feedback") or "")
            changes.append(
                [
                    as_int(event.get("tick")),
                    index[str(event["node"])],
                    STATUSES.index(str(event.get("new"))) if event.get("new") in STATUSES else 3,
                    strings.setdefault(feedback, len(strings)),
                ]
            )
    nodes = []
    for node in model.nodes:
        depth, parent = 0, node.get("parent")
        while isinstance(parent, str) and parent in by_path and depth < 64:
            depth, parent = depth + 1, by_path[parent].get("parent")
        nodes.append({"path": node["path"], "name": node.get("name", ""), "kind": node.get("kind", ""), "type": node.get("type", ""), "depth": depth})
    data = {
        "nodes": nodes,
        "changes": changes,
        "strings": list(strings),
        "statuses": STATUSES,
        "times": [round(t, 4) for t in model.tick_times],
        "end": model.end_time,
        "tl": {"label": TIMELINE_LABEL, "width": TIMELINE_WIDTH},
    }
    # "<" only occurs inside JSON strings, where \u003c means the same and cannot close the script element.
    return json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")


def render_report(run_dir: Path, contributors: Mapping[str, Contributor] | None = None) -> str:
    """The report of the run folder ``run_dir`` as HTML text (reads the folder, writes nothing).

    ``contributors`` add sections (by source name, :mod:`.contrib`); by default those of the
    installed ``clutterbt.report`` entry points. One that fails becomes a warning in the header.
    """
    model = load_run(run_dir)
    warnings: list[ReportWarning] = []
    if contributors is None:
        contributors, warnings = contributors_from_entry_points()
    contributed = collect(model, contributors)
    warnings += contributed.warnings
    sections: list[Section] = [tree_section(model), timeline_section(model), *contributed.sections]
    sections += [s for s in (problems_section(model), figures_section(model, contributed.tiles), log_section(model)) if s is not None]
    sections.sort(key=lambda s: s.order)  # stable: contributed sections of one order stay in contributor order
    body = header(model, warnings) + "".join(s.html() for s in sections)
    # A contributed stylesheet cannot close the style element early.
    css = "\n".join([_asset("report.css"), *contributed.styles]).replace("</", "<\\/")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>{esc(model.tree_name)} · {esc(model.summary.get("outcome", "run"))} · clutterbt report</title>
<style>{css}</style></head>
<body><main>{body}</main>
<script id="run-data" type="application/json">{page_data(model)}</script>
<script>{_asset("report.js")}</script>
</body></html>
"""


def write_report(run_dir: Path, contributors: Mapping[str, Contributor] | None = None) -> Path:
    """Write ``run_dir/report.html`` from the run folder alone; returns its path.

    Damaged or missing parts of the folder (a corrupt ``events.jsonl`` line, no
    ``summary.json``, a missing image) and failing contributed sections are noted on the page, not raised.
    """
    path = run_dir / REPORT_NAME
    path.write_text(render_report(run_dir, contributors), encoding="utf-8")
    return path


def report_failed(error: BaseException) -> str:
    """Log that the report could not be written and return the warning line for ``summary.json``."""
    message = f"{REPORT_NAME} not written: {type(error).__name__}: {error}"
    _LOG.warning(message, exc_info=error)
    return message
