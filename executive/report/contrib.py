"""Sections other packages add to ``report.html``, found through the ``clutterbt.report`` entry points.

An entry point of the group names a *contributor*: a function ``contribute(run, page)`` that reads
the :class:`~.model.RunModel` (typically the events its own nodes emit) and adds to its
:class:`ReportPage`: sections (HTML built with :mod:`.markup`, :mod:`.overlay` and
:mod:`.images`), count tiles for the figures section, and CSS. The executive draws whatever it is
given and knows nothing of what it shows.

A contributor that cannot be loaded or raises adds nothing (what it added before raising is
dropped) and is reported as a warning in the page's header; the report and the run go on.
"""

from __future__ import annotations

import logging
import re
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import metadata

from clutterbt.executive.errors import ClutterbtError
from clutterbt.executive.registry import REPORT_GROUP, load_entry_point
from clutterbt.executive.report.markup import esc
from clutterbt.executive.report.model import RunModel

__all__ = ["CONTRIBUTED", "Contributions", "Contributor", "ReportPage", "ReportWarning", "Section", "collect", "contributors_from_entry_points"]

_LOG = logging.getLogger(__name__)

Contributor = Callable[[RunModel, "ReportPage"], None]
"""What a ``clutterbt.report`` entry point names: ``contribute(run, page) -> None``."""

CONTRIBUTED = 500
"""The default place of a contributed section. The executive's own: tree 100, timeline 200, problems 800, figures 900, log 1000."""


@dataclass(frozen=True)
class Section:
    """One ``<section>`` of the page: its heading, body HTML, anchor id, place (``order``) and heading controls."""

    title: str
    body: str
    anchor: str
    order: int = CONTRIBUTED
    controls: str = ""

    def html(self) -> str:
        """The section as HTML."""
        controls = f" {self.controls}" if self.controls else ""
        return f'<section id="{esc(self.anchor)}"><h2>{esc(self.title)}{controls}</h2>{self.body}</section>'


@dataclass(frozen=True)
class ReportWarning:
    """A contributor that failed: a one-line ``message`` for the header and the ``detail`` (a traceback)."""

    message: str
    detail: str = ""


class ReportPage:
    """What one contributor adds to the page; its parts are placed only if the contributor returns normally.

    ``source`` names the contributor (its entry point) in anchors and warnings.
    """

    def __init__(self, source: str) -> None:
        self.source = source
        self.sections: list[Section] = []
        self.tiles: dict[str, int | float | str] = {}
        self.styles: list[str] = []

    def section(self, title: str, body: str, *, anchor: str | None = None, order: int = CONTRIBUTED, controls: str = "") -> None:
        """Add a section headed ``title`` with the HTML ``body`` (escape what you log: :func:`.markup.esc`).

        Args:
            title: the heading text (escaped here).
            body: the section's HTML.
            anchor: its ``id`` (default: the source and a number), for links from elsewhere in the page.
            order: where it goes among all sections, smaller first (:data:`CONTRIBUTED` by default).
            controls: HTML beside the heading, e.g. :func:`.markup.overlay_toggle`.
        """
        slug = re.sub(r"[^A-Za-z0-9_-]+", "-", self.source).strip("-") or "section"
        self.sections.append(Section(title, body, anchor or f"{slug}-{len(self.sections) + 1}", order, controls))

    def tile(self, label: str, value: int | float | str) -> None:
        """Add a count to the figures section's tiles (``"perceptions": 3``)."""
        self.tiles[label] = value

    def style(self, css: str) -> None:
        """Add CSS for this contributor's sections to the page's stylesheet."""
        self.styles.append(css)


@dataclass
class Contributions:
    """What every contributor added, in contributor order, and a warning for each that failed."""

    sections: list[Section] = field(default_factory=list)
    tiles: dict[str, int | float | str] = field(default_factory=dict)
    styles: list[str] = field(default_factory=list)
    warnings: list[ReportWarning] = field(default_factory=list)


def contributors_from_entry_points(group: str = REPORT_GROUP) -> tuple[dict[str, Contributor], list[ReportWarning]]:
    """The contributors installed packages register under ``group``, by entry-point name (sorted), and a warning per one that cannot be loaded."""
    contributors: dict[str, Contributor] = {}
    warnings: list[ReportWarning] = []
    for entry_point in sorted(metadata.entry_points(group=group), key=lambda ep: ep.name):
        source = f"{entry_point.name} ({entry_point.value})"
        try:
            loaded = load_entry_point(entry_point)
        except ClutterbtError as error:
            warnings.append(ReportWarning(f"report section {source} left out: {error}"))
            continue
        if not callable(loaded):
            warnings.append(ReportWarning(f"report section {source} left out: it is not a contribute(run, page) function"))
            continue
        contributors[source] = loaded
    return contributors, warnings


def collect(run: RunModel, contributors: Mapping[str, Contributor]) -> Contributions:
    """Run every contributor on ``run``; one that raises adds nothing and becomes a :class:`ReportWarning`."""
    out = Contributions()
    for source, contribute in contributors.items():
        page = ReportPage(source)
        try:
            contribute(run, page)
        except Exception as error:  # noqa: BLE001 - a contributed section must never take the report (or the run) down
            _LOG.warning("report section %s failed", source, exc_info=error)
            detail = "".join(traceback.format_exception(error)[-8:])
            out.warnings.append(ReportWarning(f"report section {source} failed and is left out: {type(error).__name__}: {error}", detail))
            continue
        out.sections += page.sections
        out.tiles.update(page.tiles)
        out.styles += page.styles
    return out
