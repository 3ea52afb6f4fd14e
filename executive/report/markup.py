"""Small HTML pieces the report's sections are made of; contributed sections use them too.

Every function returns HTML text with its values escaped (:func:`esc`), so a section that builds
its page from these cannot be broken by a logged string.
"""

from __future__ import annotations

import html
import json
from collections.abc import Mapping
from typing import Any

from clutterbt.executive.report.values import as_num

__all__ = ["MAX_LISTED", "bars", "esc", "fmt", "kv_table", "overlay_toggle", "seconds", "tick_link"]

MAX_LISTED = 500
"""Rows beyond this are counted, not listed: the page must stay small."""


def esc(value: Any) -> str:
    """``str(value)`` escaped for HTML text and attribute values."""
    return html.escape(str(value), quote=True)


def fmt(value: Any) -> str:
    """A compact text for a logged value: floats to 4 significant digits, containers as JSON cut to 300 characters."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (dict, list)):
        text = json.dumps(value, separators=(", ", ": "), default=str)
        return text if len(text) <= 300 else text[:297] + "..."
    return str(value)


def seconds(value: Any) -> str:
    """``value`` (s) as ``"1.23 s"``; a missing value as ``"0.00 s"``."""
    return f"{as_num(value):.2f} s"


def tick_link(tick: Any, text: str | None = None) -> str:
    """A link that moves the page's tick slider to ``tick`` (and scrolls to the tree); its text defaults to ``tick N``."""
    label = f"tick {tick}" if text is None else text
    return f'<a href="#tree" data-tick="{esc(tick)}">{esc(label)}</a>'


def kv_table(items: Mapping[str, Any], css: str = "kv") -> str:
    """A two-column table of keys and their :func:`fmt` values; ``none`` when empty."""
    rows = "".join(f"<tr><th>{esc(k)}</th><td>{esc(fmt(v))}</td></tr>" for k, v in items.items())
    return f'<table class="{esc(css)}">{rows}</table>' if rows else '<p class="muted">none</p>'


def bars(values: Mapping[str, float], unit: str = "", limit: int | None = None) -> str:
    """Horizontal bars, longest first, scaled to the largest; at most ``limit`` rows (the rest counted)."""
    if not values:
        return '<p class="muted">none</p>'
    ordered = sorted(values.items(), key=lambda item: -item[1])
    shown = ordered if limit is None else ordered[:limit]
    top = max(v for _, v in shown) or 1.0
    rows = "".join(
        f'<div class="hbar"><span class="hl" title="{esc(name)}">{esc(name)}</span><span class="ht"><i style="width:{100 * max(value, 0.0) / top:.1f}%"></i></span>'
        f'<span class="hv">{value:g}{esc(unit)}</span></div>'
        for name, value in shown
    )
    more = f'<p class="muted small">{len(ordered) - len(shown)} more not shown</p>' if len(shown) < len(ordered) else ""
    return f'<div class="hbars">{rows}</div>{more}'


def overlay_toggle(label: str) -> str:
    """A checkbox for a section's heading that shows or hides the overlays of every figure in that section."""
    return f'<label class="small toggle"><input type="checkbox" class="overlay-toggle" checked> {esc(label)}</label>'
