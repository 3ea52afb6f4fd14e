"""``report.html``: one self-contained page that shows what a run did, from its run folder alone.

- :mod:`.model`: the run folder read (summary, events, tree nodes, leaf histories, tick times);
- :mod:`.sections`: the report's own sections (header, tree with tick slider, timeline,
  problems, figures, log);
- :mod:`.contrib`: sections that installed packages contribute through the ``clutterbt.report``
  entry points, and how a failing one becomes a warning;
- :mod:`.markup`, :mod:`.images`, :mod:`.overlay`: what sections are built from (escaped HTML
  pieces, embedded images, shapes projected over a camera frame);
- :mod:`.page`: the page put together, with ``assets/report.css`` and ``assets/report.js``.

The executive's report knows no skill's events: paper A's frames and plans are its skill's
contribution. Only the standard library is used, so the executive stays light.
"""

from clutterbt.executive.report.contrib import CONTRIBUTED, Contributor, ReportPage, ReportWarning, Section
from clutterbt.executive.report.images import EmbeddedImage
from clutterbt.executive.report.model import RunModel, load_run
from clutterbt.executive.report.overlay import Circle, Label, Overlay, PinholeCamera, Polyline, figure, project
from clutterbt.executive.report.page import REPORT_NAME, render_report, report_failed, write_report

__all__ = [
    "CONTRIBUTED",
    "REPORT_NAME",
    "Circle",
    "Contributor",
    "EmbeddedImage",
    "Label",
    "Overlay",
    "PinholeCamera",
    "Polyline",
    "ReportPage",
    "ReportWarning",
    "RunModel",
    "Section",
    "figure",
    "load_run",
    "project",
    "render_report",
    "report_failed",
    "write_report",
]
