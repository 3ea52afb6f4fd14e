"""Container masking and HSV colour clustering (paper A, Sec. III-B, first step).

Pure functions of an :class:`~clutterbt.backends.types.RGBDFrame`; nothing here reads the simulator.

- :func:`container_mask`: the depth pixels whose world points lie inside the known container (the
  workspace's :class:`~clutterbt.backends.workspace.BinGeometry`), minus the container's own inner
  surface and the table.
- :func:`colour_clusters`: those pixels split by the nearest database colour in hue.

Thresholds (documented defaults, all keyword arguments):

- ``margin_m = 0.005``: slack of the container volume test (``BinGeometry.contains``), m.
- ``surface_clearance_m = 0.004``: points within this height of the bin's inner surface are the bin
  itself (sensor noise is ~1.6 mm at the head camera's 0.6-0.7 m, quantised to 1 mm), m.
- ``table_clearance_m = 0.005``: points less than this above the table top are the table, m.
- ``min_saturation = 0.35``: pixels less saturated are grey (the off-white bin, specular highlights);
  the blocks' colours have saturation 0.75-0.92, the bin's pixels below 0.2.
- ``min_value = 0.15``: darker pixels are shadows, whose hue is unreliable.
- ``max_hue_distance_deg = 25``: farther than this from every database hue is no colour; the
  database's hues (0, 51, 132, 223, 281 degrees) are at least 51 degrees apart.
- ``opening_px = 3``: side of the elliptical structuring element of each colour mask's opening
  (removes speckle and one-pixel seams between colours).
- ``min_pixels = 20``: colour masks with fewer pixels after the opening are dropped.
"""

from __future__ import annotations

import colorsys
from collections.abc import Mapping

import cv2
import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import BinGeometry, TableGeometry
from clutterbt.skills.find_in_bin.perception.types import ColourCluster
from numpy.typing import NDArray

__all__ = ["colour_clusters", "container_mask", "database_hues", "rgb_on_depth", "valid_world_points"]

RGB = tuple[float, float, float]


def container_mask(
    frame: RGBDFrame,
    container: BinGeometry,
    table: TableGeometry,
    *,
    margin_m: float = 0.005,
    surface_clearance_m: float = 0.004,
    table_clearance_m: float = 0.005,
    world: tuple[NDArray[np.float64], NDArray[np.bool_]] | None = None,
) -> NDArray[np.bool_]:
    """The (H, W) bool mask of valid-depth pixels that see the container's contents.

    A pixel qualifies when its world point (``frame.points_world()``) lies inside the bowl
    (``container.contains(point, margin_m)``), more than ``surface_clearance_m`` above the bowl's inner
    surface below it (so the bowl itself is excluded; points outside the rim circle, where the
    surface is undefined, are excluded too) and more than ``table_clearance_m`` above the table
    top (``table.top_z``). All heights world z, m. An all-invalid depth image gives an all-False mask. ``world`` optionally passes
    :func:`valid_world_points` of the frame already computed.
    """
    h, w = frame.depth.shape
    out = np.zeros((h, w), dtype=bool)
    points, valid = valid_world_points(frame) if world is None else world
    if points.shape[0] == 0:
        return out
    # Cheap bounding-box pre-test first (a superset of ``container.contains``: inside the sphere of
    # radius + margin and between bottom - margin and rim + margin), then the exact tests on those.
    centre = container.sphere_center
    reach = container.radius + margin_m
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    cand = np.flatnonzero(
        (np.abs(x - centre[0]) <= reach)
        & (np.abs(y - centre[1]) <= reach)
        & (z <= container.rim_z + margin_m)
        & (z >= container.bottom_z - margin_m)
        & (z > table.top_z + table_clearance_m)
    )
    sub = points[cand]
    inside = container.contains(sub, margin=margin_m)
    surface = container.inner_surface_z(sub[:, :2])
    with np.errstate(invalid="ignore"):
        above = sub[:, 2] > surface + surface_clearance_m
    keep = np.zeros(points.shape[0], dtype=bool)
    keep[cand] = inside & above
    out[valid] = keep
    return out


def valid_world_points(frame: RGBDFrame) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """``frame.points_world()`` (valid points (N, 3), world, m, and their (H, W) mask), computed on the valid pixels only."""
    depth = np.asarray(frame.depth)
    valid = np.isfinite(depth)
    k = frame.intrinsics
    h, w = depth.shape
    # Boolean selection (row-major, the order of np.nonzero) instead of (rows, cols) indexing, float64
    # only on the valid pixels, and the rays' (u - cx) / fx once per column and row (the same
    # float64 operations as per pixel, so the same values).
    d = depth[valid].astype(np.float64)
    ray_x = np.broadcast_to(((np.arange(w, dtype=np.float64) - k.cx) / k.fx)[None, :], (h, w))
    ray_y = np.broadcast_to(((np.arange(h, dtype=np.float64) - k.cy) / k.fy)[:, None], (h, w))
    cam = (ray_x[valid] * d, ray_y[valid] * d, d)
    t = np.asarray(frame.T_world_camera, dtype=np.float64)
    # cam @ R.T + t written out on contiguous columns: a (N, 3) x (3, 3) product is a poor fit for
    # BLAS (~1.5x slower, and threaded when the BLAS pool is); equal to it within 1-2 ulp.
    # Column-major (N, 3): each world coordinate is written, and read by container_mask's tests,
    # contiguously; row selections (points[rows]) work as on any (N, 3) array.
    points: NDArray[np.float64] = np.empty((len(d), 3), order="F")
    for i in range(3):
        column = points[:, i]
        np.multiply(cam[0], t[i, 0], out=column)
        column += cam[1] * t[i, 1]
        column += cam[2] * t[i, 2]
        column += t[i, 3]
    return points, valid


def database_hues(colours: Mapping[str, RGB]) -> dict[str, float]:
    """Hue in degrees [0, 360) of each database colour (RGB in [0, 1]), by name."""
    return {name: colorsys.rgb_to_hsv(*rgb)[0] * 360.0 for name, rgb in colours.items()}


def rgb_on_depth(frame: RGBDFrame) -> NDArray[np.uint8]:
    """The colour image resampled onto the depth image's pixels, uint8 (H, W, 3).

    Registered frames return ``frame.rgb`` itself. Otherwise colour and depth share the optical
    centre (see :class:`RGBDFrame`), so depth pixel ``x`` maps to colour pixel
    ``K_rgb K_depth^-1 x`` (nearest neighbour; pixels mapping outside the colour image are black).
    """
    if frame.registered or frame.rgb_intrinsics is None:
        return frame.rgb
    rays = frame.intrinsics.rays()
    k = frame.rgb_intrinsics
    map_x = (k.fx * rays[..., 0] + k.cx).astype(np.float32)
    map_y = (k.fy * rays[..., 1] + k.cy).astype(np.float32)
    out: NDArray[np.uint8] = np.asarray(
        cv2.remap(frame.rgb, map_x, map_y, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=0), dtype=np.uint8
    )
    return out


def colour_clusters(
    frame: RGBDFrame,
    mask: NDArray[np.bool_],
    colours: Mapping[str, RGB],
    *,
    min_saturation: float = 0.35,
    min_value: float = 0.15,
    max_hue_distance_deg: float = 25.0,
    opening_px: int = 3,
    min_pixels: int = 20,
) -> list[ColourCluster]:
    """Split the ``mask`` (H, W) pixels by the nearest database colour in hue.

    Args:
        frame: the capture (colour resampled onto the depth pixels when not registered).
        mask: (H, W) bool, the pixels to cluster (usually :func:`container_mask`); pixels with
            invalid depth are never clustered.
        colours: database colour name -> RGB in [0, 1] (``load_blocks().colours``).
        min_saturation: in [0, 1]; less saturated pixels are rejected (grey).
        min_value: in [0, 1]; darker pixels are rejected (shadows).
        max_hue_distance_deg: the largest circular hue distance to the nearest colour, degrees.
        opening_px: structuring element size of the per-colour morphological opening (<= 1: none).
        min_pixels: smallest cluster kept (after the opening), pixels.

    Returns:
        One :class:`ColourCluster` per colour present, in the order of ``colours``; its
        ``hue_deg`` is the circular median hue of its pixels, in [0, 360).
    """
    depth_valid = np.isfinite(frame.depth)
    mask = np.asarray(mask, dtype=bool) & depth_valid
    if not mask.any() or not colours:
        return []
    rgb = rgb_on_depth(frame)
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)  # uint8: H in [0, 180) (degrees / 2), S and V in [0, 255]
    rows, cols = np.nonzero(mask)
    pix = hsv[rows, cols]
    ok = (pix[:, 1] >= min_saturation * 255.0) & (pix[:, 2] >= min_value * 255.0)
    names = list(colours)
    hues = database_hues(colours)
    centres = np.array([hues[n] for n in names], dtype=np.float32)
    # The nearest colour and signed hue offset depend on H (uint8) alone: computed once per
    # H value (the same float32 arithmetic as per pixel) and looked up.
    hue = np.arange(256, dtype=np.float32) * 2.0  # every uint8 (cv2 gives 0..179)
    diff = (hue[:, None] - centres[None, :] + 180.0) % 360.0 - 180.0  # signed, in [-180, 180)
    nearest_of_h = np.argmin(np.abs(diff), axis=1)
    signed_of_h = diff[np.arange(len(hue)), nearest_of_h]
    nearest, signed = nearest_of_h[pix[:, 0]], signed_of_h[pix[:, 0]]
    ok &= np.abs(signed) <= max_hue_distance_deg
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (opening_px, opening_px)) if opening_px > 1 else None
    clusters: list[ColourCluster] = []
    for index, name in enumerate(names):
        sel = ok & (nearest == index)
        if np.count_nonzero(sel) < min_pixels:
            continue
        image = np.zeros(mask.shape, dtype=np.uint8)
        image[rows[sel], cols[sel]] = 1
        if kernel is not None:
            image = np.asarray(cv2.morphologyEx(image, cv2.MORPH_OPEN, kernel), dtype=np.uint8)
        cluster_mask = (image > 0) & depth_valid
        if np.count_nonzero(cluster_mask) < min_pixels:
            continue
        kept = cluster_mask[rows[sel], cols[sel]]
        offsets = signed[sel][kept] if kept.any() else signed[sel]
        median = (float(centres[index]) + float(np.median(offsets))) % 360.0
        clusters.append(ColourCluster(colour=name, mask=cluster_mask, hue_deg=median))
    return clusters
