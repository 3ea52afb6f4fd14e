"""Paper B's perception drawn over the colour image (Fig. 6(b)'s extracted obstacles, Fig. 5's boxes).

:func:`cluster_overlay` takes a frame and its :class:`~clutterbt.skills.clear_then_grasp.types.TableEstimate`
and returns a new uint8 RGB image of the colour image's size times ``scale`` (the frame is not touched):

- each cluster's points, projected into the colour image through ``rgb_intrinsics`` and the
  frame's ``T_world_camera`` (:func:`~clutterbt.skills.core.perception.projection.project_points`),
  tinted in a distinct colour, the outline of their projection (its convex hull) around them,
  and a label ``#id class score`` / ``h 9.5 cm``; the target's outline is thicker and its label
  says ``TARGET``, interfering obstacles' labels say ``interferes``;
- every detection's box, thin yellow, with its class and score above it.
"""

from __future__ import annotations

import colorsys
from collections.abc import Collection

import cv2
import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.skills.clear_then_grasp.types import FloatArray, TableEstimate
from clutterbt.skills.core.perception.projection import colour_model, project_points
from numpy.typing import NDArray

__all__ = ["DETECTION_RGB", "TARGET_RGB", "cluster_overlay", "distinct_colour"]

Image = NDArray[np.uint8]

DETECTION_RGB: tuple[int, int, int] = (255, 220, 0)
"""Detection boxes."""
TARGET_RGB: tuple[int, int, int] = (40, 120, 255)
"""The target's outline (blue, as the paper's Fig. 4 draws the target)."""
INTERFERING_RGB: tuple[int, int, int] = (255, 40, 40)
"""Interfering obstacles' outlines (red, as Fig. 4 draws the interfering obstacle)."""

_FONT = cv2.FONT_HERSHEY_SIMPLEX


def distinct_colour(index: int) -> tuple[int, int, int]:
    """A distinct saturated RGB (0-255) for an index: hues spaced by the golden angle."""
    hue = (index * 0.618033988749895 + 0.3) % 1.0
    r, g, b = colorsys.hsv_to_rgb(hue, 0.75, 1.0)
    return (round(r * 255), round(g * 255), round(b * 255))


def _label(image: Image, lines: list[str], anchor: tuple[int, int], rgb: tuple[int, int, int], scale: float = 0.4) -> None:
    """White text on a dark box framed in ``rgb``, its top-left near ``anchor`` (x, y), kept inside the image."""
    sizes = [cv2.getTextSize(line, _FONT, scale, 1) for line in lines]
    line_h = max(size[0][1] + size[1] for size in sizes) + 3
    width = max(size[0][0] for size in sizes) + 6
    height = line_h * len(lines) + 3
    h, w = image.shape[:2]
    x = int(min(max(anchor[0], 0), max(w - width, 0)))
    y = int(min(max(anchor[1], 0), max(h - height, 0)))
    region = image[y : y + height, x : x + width]
    region[:] = (region.astype(np.float64) * 0.35).astype(np.uint8)
    cv2.rectangle(image, (x, y), (x + width - 1, y + height - 1), rgb, 1)
    for k, line in enumerate(lines):
        cv2.putText(image, line, (x + 3, y + (k + 1) * line_h - 2), _FONT, scale, (255, 255, 255), 1, cv2.LINE_AA)


def _tint(image: Image, pixels: NDArray[np.int32], rgb: tuple[int, int, int], alpha: float) -> None:
    """Blend ``rgb`` into the image at ``pixels`` (N, 2) ``(u, v)``, weight ``alpha``."""
    h, w = image.shape[:2]
    ok = (pixels[:, 0] >= 0) & (pixels[:, 0] < w) & (pixels[:, 1] >= 0) & (pixels[:, 1] < h)
    u, v = pixels[ok, 0], pixels[ok, 1]
    blended = (1.0 - alpha) * image[v, u].astype(np.float64) + alpha * np.asarray(rgb, dtype=np.float64)
    image[v, u] = np.clip(blended.round(), 0, 255).astype(np.uint8)


def cluster_overlay(frame: RGBDFrame, estimate: TableEstimate, interfering: Collection[int] = (), *, scale: int = 1) -> Image:
    """The frame's colour image (H_rgb * scale, W_rgb * scale, 3) with the estimate's clusters and detections drawn (module docstring).

    Args:
        frame: the capture the estimate was made from.
        estimate: its objects (world points) and detections (colour-image boxes).
        interfering: ids of obstacles to mark as interfering.
        scale: the image is enlarged this many times (nearest neighbour) before drawing, so the
            labels stay legible on small objects.
    """
    if scale < 1:
        raise ValueError(f"scale must be >= 1, got {scale}")
    base = np.asarray(frame.rgb, dtype=np.uint8)
    image = np.ascontiguousarray(np.repeat(np.repeat(base, scale, axis=0), scale, axis=1)) if scale > 1 else base.copy()
    model = colour_model(frame)

    def scaled(uv: FloatArray) -> FloatArray:
        out: FloatArray = (uv + 0.5) * scale - 0.5
        return out

    for detection in estimate.detections:
        u0, v0 = (round(v) for v in scaled(np.array(detection.box[:2])))
        u1, v1 = (round(v) for v in scaled(np.array(detection.box[2:])))
        cv2.rectangle(image, (u0, v0), (u1, v1), DETECTION_RGB, 1, cv2.LINE_AA)
        cv2.putText(image, f"{detection.label} {detection.score:.2f}", (u0, max(v0 - 4, 10)), _FONT, 0.4, DETECTION_RGB, 1, cv2.LINE_AA)
    for obj in estimate.objects:
        uv, visible = project_points(obj.points, frame.T_world_camera, model)
        pixels = np.round(scaled(uv[visible])).astype(np.int32)
        if len(pixels) == 0:
            continue
        is_target = obj.id == estimate.target
        colour = TARGET_RGB if is_target else INTERFERING_RGB if obj.id in interfering else distinct_colour(obj.id)
        spread = [pixels + np.array([du, dv], dtype=np.int32) for du in range(scale) for dv in range(scale)]
        _tint(image, np.concatenate(spread), colour, 0.45)
        if len(pixels) >= 3:
            hull = cv2.convexHull(pixels.reshape(-1, 1, 2))
            cv2.polylines(image, [hull], True, colour, 3 if is_target else 2 if obj.id in interfering else 1, cv2.LINE_AA)
        name = obj.label or "?"
        head = f"#{obj.id} {name}" + (f" {obj.score:.2f}" if obj.label else "")
        tail = "TARGET" if is_target else "interferes" if obj.id in interfering else ""
        lines = [head, f"h {obj.height * 100:.1f} cm" + (f"  {tail}" if tail else "")]
        _label(image, lines, (int(pixels[:, 0].max()) + 4, int(pixels[:, 1].min())), colour)
    return image
