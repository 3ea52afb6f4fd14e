"""Drawing over an image: a pinhole camera to project world points, shapes in pixels, and the figure that holds them.

A section that shows a camera frame with something on it (a planned grasp, a path) projects its
world points (m) with the frame's :class:`PinholeCamera` and draws :class:`Polyline`,
:class:`Circle` and :class:`Label` shapes in that frame's pixels, grouped in coloured
:class:`Overlay` s; :func:`figure` lays them as an SVG over the embedded image, scaled with it.
Pixel coordinates: origin at the image's top-left corner, u to the right, v down.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from clutterbt.executive.report.images import EmbeddedImage
from clutterbt.executive.report.markup import esc

__all__ = ["Circle", "Label", "Overlay", "PinholeCamera", "Pixel", "Polyline", "figure", "project"]

Pixel = tuple[float, float]
"""(u, v) in pixels."""

_COLOUR = re.compile(r"#[0-9a-fA-F]{3,8}|[a-z]+")
DEFAULT_COLOUR = "#00e5ff"


def project(point: Sequence[Any], k: Sequence[Sequence[Any]], t_world_camera: Sequence[Sequence[Any]]) -> Pixel | None:
    """Pixel (u, v) of a world point (m) in a pinhole camera; ``None`` behind the camera or on bad input.

    ``t_world_camera`` is the camera's pose in the world (4x4, rigid; camera frame x right,
    y down, z forward), so ``p_cam = inv(T) @ p_world``, inverted as ``R^T (p - t)``;
    ``u = fx x / z + cx``, ``v = fy y / z + cy`` with ``K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``.
    """
    try:
        d = [float(point[i]) - float(t_world_camera[i][3]) for i in range(3)]
        x, y, z = (sum(float(t_world_camera[r][c]) * d[r] for r in range(3)) for c in range(3))
        fx, cx, fy, cy = float(k[0][0]), float(k[0][2]), float(k[1][1]), float(k[1][2])
    except (TypeError, ValueError, IndexError, KeyError):
        return None
    if not z > 1e-6 or not all(math.isfinite(v) for v in (x, y, z)):
        return None
    return fx * x / z + cx, fy * y / z + cy


@dataclass(frozen=True)
class PinholeCamera:
    """A frame's camera as logged: intrinsics ``k`` (3x3, px) and pose ``t_world_camera`` (4x4, m; x right, y down, z forward)."""

    k: Sequence[Sequence[Any]]
    t_world_camera: Sequence[Sequence[Any]]

    @classmethod
    def from_logged(cls, k: Any, t_world_camera: Any) -> PinholeCamera | None:
        """The camera of an event's ``K`` and ``T_world_camera`` fields (nested lists); None when either is not a matrix of the right shape."""
        if not (isinstance(k, list) and len(k) == 3 and all(isinstance(row, list) and len(row) == 3 for row in k)):
            return None
        pose = t_world_camera
        if not (isinstance(pose, list) and len(pose) in (3, 4) and all(isinstance(row, list) and len(row) == 4 for row in pose)):
            return None
        return cls(k, pose)

    def project(self, point: Sequence[Any]) -> Pixel | None:
        """Pixel of a world point (m); None behind the camera or for a point that is not three numbers."""
        return project(point, self.k, self.t_world_camera)


@dataclass(frozen=True)
class Polyline:
    """A path through ``points`` (px), with an arrowhead at its end if ``arrow``, dashed if ``dashed``, on a white halo if ``halo``."""

    points: Sequence[Pixel]
    arrow: bool = False
    dashed: bool = False
    halo: bool = True


@dataclass(frozen=True)
class Circle:
    """A ring of ``radius`` px at ``centre``; ``filled`` tints its inside with the overlay's colour."""

    centre: Pixel
    radius: float
    filled: bool = True
    halo: bool = True


@dataclass(frozen=True)
class Label:
    """Text beside ``at`` (px), on whichever side has room, kept inside the image."""

    at: Pixel
    text: str


Shape = Polyline | Circle | Label


@dataclass(frozen=True)
class Overlay:
    """Shapes drawn in one ``colour`` (``#rrggbb`` or a CSS colour name), with a ``title`` (the tooltip)."""

    shapes: Sequence[Shape]
    colour: str = DEFAULT_COLOUR
    title: str = ""


def _points(points: Sequence[Pixel]) -> str:
    return " ".join(f"{u:.1f},{v:.1f}" for u, v in points)


def _shape(shape: Shape, arrow_id: str, width: float, height: float) -> str:
    if isinstance(shape, Polyline):
        if len(shape.points) < 2:
            return ""
        points = _points(shape.points)
        halo = f'<polyline points="{points}" class="halo"/>' if shape.halo else ""
        marker = f' marker-end="url(#{arrow_id})"' if shape.arrow else ""
        css = ' class="dashed"' if shape.dashed else ""
        return f'{halo}<polyline points="{points}"{css}{marker}/>'
    if isinstance(shape, Circle):
        (u, v), r = shape.centre, shape.radius
        halo = f'<circle cx="{u:.1f}" cy="{v:.1f}" r="{r:g}" class="halo"/>' if shape.halo else ""
        css = ' class="filled"' if shape.filled else ""
        return f'{halo}<circle cx="{u:.1f}" cy="{v:.1f}" r="{r:g}"{css}/>'
    u, v = shape.at
    right = u < width * 0.6
    x = u + 12 if right else u - 12
    y = min(max(v - 10, 14.0), height - 6.0)
    return f'<text x="{x:.1f}" y="{y:.1f}" text-anchor="{"start" if right else "end"}">{esc(shape.text)}</text>'


def figure(image: EmbeddedImage, overlays: Sequence[Overlay], *, key: str, size: tuple[int, int] | None = None, alt: str = "") -> str:
    """``image`` with ``overlays`` drawn over it, scaling with the page; ``key`` makes its SVG ids unique in the page.

    ``size`` is the (width, height) in pixels the shapes are given in (the camera's image size);
    by default the image's own. Without either, the image is shown without overlays. The image is
    dimmed under the overlays; a section's :func:`~.markup.overlay_toggle` hides them.
    """
    width, height = size if size is not None else (image.width, image.height)
    if width is None or height is None or width <= 0 or height <= 0:
        return f'<div class="frame"><img src="{image.uri}" alt="{esc(alt)}"></div>'
    stem = re.sub(r"[^A-Za-z0-9_-]", "-", key)
    markers: list[str] = []
    groups: list[str] = []
    for number, overlay in enumerate(overlays, start=1):
        colour = overlay.colour if _COLOUR.fullmatch(overlay.colour) else DEFAULT_COLOUR
        arrow_id = f"{stem}-arrow{number}"
        # The arrowhead is filled by an inline style: the stylesheet's "fill: none" for shapes would override a fill attribute.
        if any(isinstance(shape, Polyline) and shape.arrow for shape in overlay.shapes):
            markers.append(
                f'<marker id="{arrow_id}" viewBox="0 0 10 10" refX="8" refY="5" markerWidth="4" markerHeight="4" orient="auto-start-reverse">'
                f'<path d="M0 0 L10 5 L0 10 z" style="fill:{colour};stroke:none"/></marker>'
            )
        title = f"<title>{esc(overlay.title)}</title>" if overlay.title else ""
        groups.append(f'<g style="--c:{colour}">{title}{"".join(_shape(s, arrow_id, width, height) for s in overlay.shapes)}</g>')
    svg = f'<svg class="overlay" viewBox="0 0 {width} {height}" preserveAspectRatio="none"><defs>{"".join(markers)}</defs>{"".join(groups)}</svg>'
    dim = " has-overlays" if groups else ""
    return f'<div class="frame{dim}" style="aspect-ratio:{width}/{height}"><img src="{image.uri}" alt="{esc(alt)}">{svg}</div>'
