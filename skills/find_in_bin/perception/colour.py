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
import math
from collections.abc import Mapping

import cv2
import numpy as np
from clutterbt.backends.types import RGBDFrame
from clutterbt.backends.workspace import BinGeometry, TableGeometry
from clutterbt.skills.find_in_bin.perception.types import ColourCluster
from numpy.typing import NDArray

__all__ = ["colour_clusters", "container_cloud", "container_mask", "container_window", "database_hues", "rgb_on_depth", "valid_world_points"]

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
    :func:`valid_world_points` of the frame already computed (else only the pixels that can see the
    container are deprojected, :func:`container_cloud`).
    """
    if world is None:
        return container_cloud(
            frame, container, table, margin_m=margin_m, surface_clearance_m=surface_clearance_m, table_clearance_m=table_clearance_m
        )[0]
    h, w = frame.depth.shape
    out = np.zeros((h, w), dtype=bool)
    points, valid = world
    if points.shape[0] == 0:
        return out
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    cand = np.flatnonzero(_height_ok(z, container, table, margin_m, table_clearance_m))
    keep = np.zeros(points.shape[0], dtype=bool)
    keep[cand] = _inside(x[cand], y[cand], z[cand], container, margin_m, surface_clearance_m)
    out[valid] = keep
    return out


def container_cloud(
    frame: RGBDFrame,
    container: BinGeometry,
    table: TableGeometry,
    *,
    margin_m: float = 0.005,
    surface_clearance_m: float = 0.004,
    table_clearance_m: float = 0.005,
) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """:func:`container_mask` (H, W) and the world points (N, 3), m, of its pixels in row-major order (the pipeline's cloud).

    The same mask and points as :func:`valid_world_points` and the tests over the whole image, in
    the same arithmetic, at a fraction of the cost: only the pixels inside the image of the
    container's bounding box are deprojected (:func:`container_window`: a point outside that box
    fails the tests), their world height first, and the other two coordinates only for the points
    at a height the container can hold.
    """
    h, w = frame.depth.shape
    out = np.zeros((h, w), dtype=bool)
    r0, r1, c0, c1 = container_window(frame, container, table, margin_m, table_clearance_m)
    if r0 >= r1 or c0 >= c1:
        return out, np.zeros((0, 3))
    depth = np.asarray(frame.depth)[r0:r1, c0:c1].astype(np.float64)  # NaN where invalid: every test below is then False
    k = frame.intrinsics
    # Over the window's pixels as images, no selection until the end (a boolean selection costs ~10x
    # an arithmetic pass); the rays' (u - cx) / fx once per column and row and the world
    # coordinates in valid_world_points's operation order (the same values).
    cam_x = ((np.arange(c0, c1, dtype=np.float64) - k.cx) / k.fx)[None, :] * depth
    cam_y = ((np.arange(r0, r1, dtype=np.float64) - k.cy) / k.fy)[:, None] * depth
    t = np.asarray(frame.T_world_camera, dtype=np.float64)

    def world(i: int) -> NDArray[np.float64]:
        """World coordinate ``i`` (h, w), contiguous (strided arithmetic costs ~10x)."""
        coordinate: NDArray[np.float64] = cam_x * t[i, 0]
        coordinate += cam_y * t[i, 1]
        coordinate += depth * t[i, 2]
        coordinate += t[i, 3]
        return coordinate

    x, y, z = world(0), world(1), world(2)
    with np.errstate(invalid="ignore"):
        window = _height_ok(z, container, table, margin_m, table_clearance_m)
        window &= _inside(x, y, z, container, margin_m, surface_clearance_m)
    out[r0:r1, c0:c1] = window
    # The kept points by their flat indices (row-major): np.take is several times cheaper than a boolean selection.
    kept = np.flatnonzero(window)
    cloud = np.empty((len(kept), 3))
    for i, coordinate in enumerate((x, y, z)):
        cloud[:, i] = coordinate.ravel().take(kept)
    return out, cloud


def container_window(
    frame: RGBDFrame, container: BinGeometry, table: TableGeometry, margin_m: float, table_clearance_m: float
) -> tuple[int, int, int, int]:
    """Pixel rows and columns ``(r0, r1, c0, c1)`` (half-open) that can see a point passing :func:`container_mask`'s tests.

    Such a point lies in the box: height in [max(bottom - margin, table top + clearance), rim +
    margin], and within the sphere of radius + margin, whose horizontal section is widest at the
    box's height nearest the sphere's centre. A pinhole camera images a convex box in front of it
    inside the bounding rectangle of its 8 corners' projections; 2 pixels of slack cover the
    rounding. The whole image when a corner is not in front of the camera; empty when no point passes.
    """
    h, w = frame.depth.shape
    centre = container.sphere_center
    reach = container.radius + margin_m
    z_lo = max(container.bottom_z - margin_m, table.top_z + table_clearance_m)
    z_hi = container.rim_z + margin_m
    if z_lo > z_hi:
        return (0, 0, 0, 0)
    zc = float(centre[2])
    gap = 0.0 if z_lo <= zc <= z_hi else min(abs(z_lo - zc), abs(z_hi - zc))
    if gap >= reach:
        return (0, 0, 0, 0)
    half = math.sqrt(reach * reach - gap * gap)
    corners = np.array([[x, y, z] for x in (centre[0] - half, centre[0] + half) for y in (centre[1] - half, centre[1] + half) for z in (z_lo, z_hi)])
    t = np.asarray(frame.T_world_camera, dtype=np.float64)
    camera = (corners - t[:3, 3]) @ t[:3, :3]  # R^T (p - t), row-wise
    if not np.all(camera[:, 2] > 1e-6):
        return (0, h, 0, w)
    uv = frame.intrinsics.project(camera)
    c0, c1 = math.floor(float(uv[:, 0].min())) - 2, math.ceil(float(uv[:, 0].max())) + 3
    r0, r1 = math.floor(float(uv[:, 1].min())) - 2, math.ceil(float(uv[:, 1].max())) + 3
    return (min(max(r0, 0), h), min(max(r1, 0), h), min(max(c0, 0), w), min(max(c1, 0), w))


def _height_ok(z: NDArray[np.float64], container: BinGeometry, table: TableGeometry, margin_m: float, table_clearance_m: float) -> NDArray[np.bool_]:
    """The height part (N,) of :func:`container_mask`'s tests on world heights ``z`` (N,), m: between bottom and rim (with the margin), above the table."""
    ok: NDArray[np.bool_] = z <= container.rim_z + margin_m
    ok &= z >= container.bottom_z - margin_m
    ok &= z > table.top_z + table_clearance_m
    return ok


def _inside(
    x: NDArray[np.float64], y: NDArray[np.float64], z: NDArray[np.float64], container: BinGeometry, margin_m: float, surface_clearance_m: float
) -> NDArray[np.bool_]:
    """The rest (N,) of :func:`container_mask`'s tests on world points (x, y, z) (N,) each, m, that passed :func:`_height_ok`.

    Within radius + margin of the axis along x and y (a cheap superset), inside the sphere
    (``container.contains``), above the inner surface (``container.inner_surface_z``) by the
    clearance. Written out on the columns in those methods' arithmetic (the squares summed in the
    same order: ``np.linalg.norm``'s and ``np.sum``'s over 3 and 2 terms), so the same answers.
    """
    centre = container.sphere_center
    reach = container.radius + margin_m
    dx, dy, dz = x - centre[0], y - centre[1], z - centre[2]
    ok: NDArray[np.bool_] = np.abs(dx) <= reach
    ok &= np.abs(dy) <= reach
    dx *= dx
    dy *= dy
    r2 = dx + dy  # squared distance from the axis
    dz *= dz
    dz += r2
    ok &= np.sqrt(dz) <= reach  # inside the sphere (+ margin)
    # The inner surface below (NaN outside the rim circle: no point there passes).
    surface = centre[2] - np.sqrt(np.maximum(container.radius**2 - r2, 0.0))
    with np.errstate(invalid="ignore"):
        ok &= z > surface + surface_clearance_m
    ok &= r2 <= container.rim_radius**2
    return ok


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
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != frame.depth.shape:
        raise ValueError(f"mask is {mask.shape}, the depth image is {frame.depth.shape}")
    if not colours:
        return []
    # Everything happens in the mask's bounding box, padded by the opening's reach (an opening
    # there is the opening of the whole image, whose other pixels are 0), as images.
    rows_any, cols_any = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows_any) == 0:
        return []
    pad = max(opening_px, 1)
    h, w = mask.shape
    r0, r1 = max(int(rows_any[0]) - pad, 0), min(int(rows_any[-1]) + pad + 1, h)
    c0, c1 = max(int(cols_any[0]) - pad, 0), min(int(cols_any[-1]) + pad + 1, w)
    depth_valid = np.isfinite(frame.depth[r0:r1, c0:c1])
    inside = mask[r0:r1, c0:c1] & depth_valid
    if not inside.any():
        return []
    rgb = rgb_on_depth(frame)[r0:r1, c0:c1]
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV)  # uint8: H in [0, 180) (degrees / 2), S and V in [0, 255]
    hue_index = hsv[..., 0]
    ok = inside & (hsv[..., 1] >= min_saturation * 255.0) & (hsv[..., 2] >= min_value * 255.0)
    names = list(colours)
    hues = database_hues(colours)
    centres = np.array([hues[n] for n in names], dtype=np.float32)
    # The nearest colour and signed hue offset depend on H (uint8) alone: computed once per
    # H value (the same float32 arithmetic as per pixel) and looked up.
    hue = np.arange(256, dtype=np.float32) * 2.0  # every uint8 (cv2 gives 0..179)
    diff = (hue[:, None] - centres[None, :] + 180.0) % 360.0 - 180.0  # signed, in [-180, 180)
    nearest_of_h = np.argmin(np.abs(diff), axis=1)
    signed_of_h = diff[np.arange(len(hue)), nearest_of_h]
    # One label per pixel: its colour's index, or len(names) for none (grey, dark or far from every hue).
    none = len(names)
    label_of_h = np.where(np.abs(signed_of_h) <= max_hue_distance_deg, nearest_of_h, none).astype(np.uint8)
    label = cv2.LUT(hue_index, label_of_h)
    label[~ok] = none
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (opening_px, opening_px)) if opening_px > 1 else None
    clusters: list[ColourCluster] = []
    for index, name in enumerate(names):
        sel = label == index
        if np.count_nonzero(sel) < min_pixels:
            continue
        image = sel.view(np.uint8)
        if kernel is not None:
            image = np.asarray(cv2.morphologyEx(image, cv2.MORPH_OPEN, kernel), dtype=np.uint8)
        kept = image.view(bool) & depth_valid
        if np.count_nonzero(kept) < min_pixels:
            continue
        cluster_mask = np.zeros((h, w), dtype=bool)
        cluster_mask[r0:r1, c0:c1] = kept
        # The hue offsets of the cluster's own pixels that survived the opening (the opening may add none).
        survived = kept & sel
        offsets = signed_of_h[hue_index[survived if survived.any() else sel]]
        median = (float(centres[index]) + float(np.median(offsets))) % 360.0
        clusters.append(ColourCluster(colour=name, mask=cluster_mask, hue_deg=median))
    return clusters
