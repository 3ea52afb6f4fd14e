"""Perception results drawn over the colour image, as in paper A's Figs. 6, 7, 9, 10 and 11.

Pure functions: each takes a frame and what perception made of it and returns a new uint8 RGB
image (H, W, 3) of the depth image's size (the colour image resampled onto the depth pixels,
:func:`.colour.rgb_on_depth`, so the stages' (row, col) pixels line up); the frame is not touched.

- :func:`cluster_overlay`: each colour cluster tinted in a distinct colour, outlined, labelled
  with its database colour (Fig. 6).
- :func:`surface_overlay`: each detected surface's boundary (green, solid) and its fitted generic
  shape's outline (cyan); occluded surfaces' boundaries red and dashed with an ``occ`` label
  (Figs. 7 and 9).
- :func:`object_overlay`: each object's pixels in a distinct colour with its top-3 identities and
  probabilities as text, e.g. ``#4 plank 0.62`` (Figs. 10 and 11).

World points are projected with the depth camera's model: ``frame.intrinsics.project`` of the
points in the optical frame (``invert(frame.T_world_camera)``).
"""

from __future__ import annotations

import colorsys
import itertools
from collections.abc import Mapping, Sequence

import cv2
import numpy as np
from clutterbt.backends.frames import invert, transform_points
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.find_in_bin.perception.colour import rgb_on_depth
from clutterbt.skills.find_in_bin.perception.types import ColourCluster, SceneEstimate
from numpy.typing import NDArray

__all__ = [
    "BOUNDARY_RGB",
    "OCCLUDED_RGB",
    "OUTLINE_RGB",
    "cluster_overlay",
    "distinct_colour",
    "object_overlay",
    "project_world",
    "surface_overlay",
    "top_identities",
]

Image = NDArray[np.uint8]

BOUNDARY_RGB: tuple[int, int, int] = (0, 255, 0)
"""Boundary of an un-occluded detected surface (solid)."""
OCCLUDED_RGB: tuple[int, int, int] = (255, 0, 0)
"""Boundary of an occluded detected surface (dashed, labelled ``occ``)."""
OUTLINE_RGB: tuple[int, int, int] = (0, 255, 255)
"""Outline of a surface's fitted generic shape."""

_FONT = cv2.FONT_HERSHEY_SIMPLEX


def distinct_colour(index: int) -> tuple[int, int, int]:
    """A distinct saturated RGB (0-255) for an index: hues spaced by the golden angle."""
    hue = (index * 0.618033988749895) % 1.0
    r, g, b = colorsys.hsv_to_rgb(hue, 0.9, 1.0 if index % 2 == 0 else 0.75)
    return (round(r * 255), round(g * 255), round(b * 255))


def project_world(frame: RGBDFrame, points_world: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Pixel coordinates (N, 2) ``(u, v)`` of world points (N, 3), and which lie in front of the camera."""
    pts = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
    if len(pts) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=bool)
    camera = transform_points(invert(frame.T_world_camera), pts)
    front = camera[:, 2] > 1e-6
    safe = camera.copy()
    safe[~front, 2] = 1.0
    return frame.intrinsics.project(safe), front


def top_identities(probabilities: Mapping[int, float], names: Mapping[int, str], k: int = 3) -> list[tuple[int, str, float]]:
    """The ``k`` most probable (model id, name, probability), most probable first (ties by id)."""
    ranked = sorted(probabilities.items(), key=lambda item: (-item[1], item[0]))[:k]
    return [(model, names.get(model, f"model{model}"), float(p)) for model, p in ranked]


def _base(frame: RGBDFrame, scale: int) -> Image:
    if scale < 1:
        raise ValueError(f"scale must be >= 1, got {scale}")
    image = np.array(rgb_on_depth(frame), dtype=np.uint8, copy=True)
    return image if scale == 1 else np.ascontiguousarray(np.repeat(np.repeat(image, scale, axis=0), scale, axis=1))


def _up(mask: NDArray[np.bool_], scale: int) -> NDArray[np.bool_]:
    return mask if scale == 1 else np.repeat(np.repeat(mask, scale, axis=0), scale, axis=1)


def _uv(uv: NDArray[np.float64], scale: int) -> NDArray[np.float64]:
    return (uv + 0.5) * scale - 0.5


def _tint(image: Image, mask: NDArray[np.bool_], rgb: tuple[int, int, int], alpha: float) -> None:
    if mask.any():
        blended = (1.0 - alpha) * image[mask].astype(np.float64) + alpha * np.asarray(rgb, dtype=np.float64)
        image[mask] = np.clip(blended.round(), 0, 255).astype(np.uint8)


def _pixel_mask(shape: tuple[int, int], pixels: NDArray[np.int64]) -> NDArray[np.bool_]:
    mask = np.zeros(shape, dtype=bool)
    px = np.asarray(pixels, dtype=np.int64).reshape(-1, 2)
    if len(px):
        ok = (px[:, 0] >= 0) & (px[:, 0] < shape[0]) & (px[:, 1] >= 0) & (px[:, 1] < shape[1])
        mask[px[ok, 0], px[ok, 1]] = True
    return mask


def _label(image: Image, lines: Sequence[str], anchor: tuple[int, int], rgb: tuple[int, int, int], scale: float = 0.33) -> None:
    """White text lines on a dark box framed in ``rgb``, top-left near ``anchor`` (x, y), kept inside the image."""
    if not lines:
        return
    sizes = [cv2.getTextSize(line, _FONT, scale, 1) for line in lines]
    line_h = max(size[0][1] + size[1] for size in sizes) + 2
    width = max(size[0][0] for size in sizes) + 4
    height = line_h * len(lines) + 2
    h, w = image.shape[:2]
    x = int(min(max(anchor[0], 0), max(w - width, 0)))
    y = int(min(max(anchor[1], 0), max(h - height, 0)))
    region = image[y : y + height, x : x + width]
    region[:] = (region.astype(np.float64) * 0.3).astype(np.uint8)
    cv2.rectangle(image, (x, y), (x + width - 1, y + height - 1), rgb, 1)
    for k, line in enumerate(lines):
        baseline = y + (k + 1) * line_h - 2
        cv2.putText(image, line, (x + 2, baseline), _FONT, scale, (255, 255, 255), 1, cv2.LINE_AA)


def _polyline(image: Image, uv: NDArray[np.float64], rgb: tuple[int, int, int], thickness: int, dashed: bool) -> None:
    if len(uv) < 2:
        return
    pts = np.round(uv).astype(np.int32)
    if not dashed:
        cv2.polylines(image, [pts.reshape(-1, 1, 2)], True, rgb, thickness, cv2.LINE_AA)
        return
    closed = np.vstack([uv, uv[:1]])
    dash, gap, carry = 5.0, 4.0, 0.0
    for a, b in itertools.pairwise(closed):
        length = float(np.linalg.norm(b - a))
        t = -carry
        while t < length:
            start, stop = max(t, 0.0), min(t + dash, length)
            if stop > start:
                p0 = np.round(a + (b - a) * start / max(length, 1e-9)).astype(int)
                p1 = np.round(a + (b - a) * stop / max(length, 1e-9)).astype(int)
                cv2.line(image, (int(p0[0]), int(p0[1])), (int(p1[0]), int(p1[1])), rgb, thickness, cv2.LINE_AA)
            t += dash + gap
        carry = t - length


def cluster_overlay(frame: RGBDFrame, clusters: Sequence[ColourCluster], alpha: float = 0.6, scale: int = 1) -> Image:
    """Each colour cluster tinted in its own distinct colour, its contour drawn and its colour named (Fig. 6).

    ``scale`` (every function here): the image is the frame's size times this integer (nearest
    neighbour), so labels stay readable on a small container.
    """
    image = _base(frame, scale)
    h, w = frame.depth.shape
    for index, cluster in enumerate(clusters):
        mask = np.asarray(cluster.mask, dtype=bool)
        if mask.shape != (h, w) or not mask.any():
            continue
        rgb = distinct_colour(index)
        mask = _up(mask, scale)
        _tint(image, mask, rgb, alpha)
        contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(image, contours, -1, rgb, 1, cv2.LINE_AA)
        rows, cols = np.nonzero(mask)
        _label(image, [f"{cluster.colour} ({len(rows) // scale**2} px)"], (int(cols.min()), int(rows.min()) - 14), rgb, 0.45 if scale > 1 else 0.33)
    return image


def surface_overlay(frame: RGBDFrame, estimate: SceneEstimate, alpha: float = 0.25, scale: int = 1) -> Image:
    """Every identified surface: boundary (green; red dashed + ``occ`` if occluded) and fitted outline (cyan) (Figs. 7, 9).

    Each surface's pixels are lightly tinted in its boundary colour, so small surfaces show too;
    each is labelled ``s<id> <kind>`` (plus ``occ``) at its topmost pixel.
    """
    image = _base(frame, scale)
    shape = (int(frame.depth.shape[0]), int(frame.depth.shape[1]))
    identities = [identity for obj in estimate.objects for identity in obj.surfaces]
    for identity in identities:
        colour = OCCLUDED_RGB if identity.occluded else BOUNDARY_RGB
        _tint(image, _up(_pixel_mask(shape, identity.surface.pixels), scale), colour, alpha)
    for identity in identities:
        surface = identity.surface
        colour = OCCLUDED_RGB if identity.occluded else BOUNDARY_RGB
        uv, front = project_world(frame, surface.boundary)
        _polyline(image, _uv(uv[front], scale), colour, 1 if not identity.occluded else 2, dashed=identity.occluded)
        if identity.fit is not None:
            outline, ok = project_world(frame, identity.fit.outline)
            _polyline(image, _uv(outline[ok], scale), OUTLINE_RGB, 1, dashed=False)
    for identity in identities:
        surface = identity.surface
        px = np.asarray(surface.pixels).reshape(-1, 2)
        if len(px) == 0:
            continue
        top = px[np.argmin(px[:, 0])]
        text = f"s{surface.id} {surface.kind[:3]}" + (" occ" if identity.occluded else "")
        anchor = (int(top[1]) * scale, int(top[0]) * scale - 13)
        _label(image, [text], anchor, OCCLUDED_RGB if identity.occluded else BOUNDARY_RGB, scale=0.4 if scale > 1 else 0.3)
    return image


def object_overlay(frame: RGBDFrame, estimate: SceneEstimate, names: Mapping[int, str], alpha: float = 0.55, k: int = 3, scale: int = 1) -> Image:
    """Each object's pixels in a distinct colour with its top-``k`` identities as text (Figs. 10, 11).

    Args:
        frame: the capture.
        estimate: the scene estimate.
        names: object model id -> name (``{i: m.name for i, m in db.objects.items()}``).
        alpha: tint strength.
        k: identities listed per object, e.g. ``#4 plank 0.62``.
        scale: the image is the frame's size times this.
    """
    image = _base(frame, scale)
    shape = (int(frame.depth.shape[0]), int(frame.depth.shape[1]))
    for obj in estimate.objects:
        _tint(image, _up(_pixel_mask(shape, obj.pixels), scale), distinct_colour(obj.id), alpha)
    for obj in estimate.objects:
        px = np.asarray(obj.pixels).reshape(-1, 2)
        if len(px) == 0:
            continue
        centre = px.mean(axis=0)
        lines = [f"O{obj.id} {obj.colour}"] + [f"#{m} {name} {p:.2f}" for m, name, p in top_identities(obj.probabilities, names, k)]
        anchor = (int(centre[1] * scale) - 30, int(centre[0] * scale) - 20)
        _label(image, lines, anchor, distinct_colour(obj.id), scale=0.38 if scale > 1 else 0.28)
    return image
