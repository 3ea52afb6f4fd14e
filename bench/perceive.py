"""``clutterbt perceive``: run perception on one simulated capture and write overlays a person can check.

::

    clutterbt perceive --world bin --seed N -o DIR [--method proposed|no_occlusion_aware] [--n-blocks N]

A CLI tool, not a skill: it creates the ``sim`` backend (world, seed, block count), captures the
``head`` camera once and runs :func:`.pipeline.estimate_scene` on the frame (the simulator's
ground truth is never read). Writes into DIR:

The images are drawn at :data:`SCALE` times the frame's resolution and cropped to the
container's contents (plus :data:`MARGIN_PX`), so the labels are legible.

- ``clusters.png``: each colour cluster tinted (Fig. 6), :func:`.overlays.cluster_overlay`;
- ``surfaces.png``: surface boundaries, fitted outlines, occluded ones red dashed ``occ``
  (Figs. 7, 9), :func:`.overlays.surface_overlay`;
- ``objects.png``: objects in distinct colours with their top-3 identities (Figs. 10, 11),
  :func:`.overlays.object_overlay`;
- ``summary.json``: world, seed, method, and per object its colour, top-3 (id, name,
  probability), its surfaces (id, kind, occluded, fitted shape) and whether any is occluded.

Prints the four paths, one per line. A bad world, method or block count, or a DIR that cannot be
made or written, end in one line on stderr and exit code 2 (:class:`UsageError`).

Registered as the ``perceive`` command (entry point group ``clutterbt.commands``) in pyproject.toml.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
from clutterbt.backends.sim.snapshot import write_png
from clutterbt.executive.cli.args import output_directory
from clutterbt.executive.errors import UsageError
from numpy.typing import NDArray

__all__ = ["COMMAND", "WORLDS", "PerceiveCommand", "perceive"]

WORLDS: tuple[str, ...] = ("bin",)
"""Worlds with a container the pipeline knows (the bin)."""

SCALE = 4
"""The overlays are drawn at this many times the frame's resolution, then cropped to the container."""

MARGIN_PX = 12
"""Frame pixels kept around the container's contents when cropping."""


def _crop_box(mask: NDArray[np.bool_], scale: int, margin: int) -> tuple[slice, slice]:
    """Rows and columns (in the scaled image) around the mask's pixels; the whole image if it is empty."""
    h, w = mask.shape
    if not mask.any():
        return slice(0, h * scale), slice(0, w * scale)
    rows, cols = np.nonzero(mask)
    r0, r1 = max(int(rows.min()) - margin, 0), min(int(rows.max()) + margin + 1, h)
    c0, c1 = max(int(cols.min()) - margin, 0), min(int(cols.max()) + margin + 1, w)
    return slice(r0 * scale, r1 * scale), slice(c0 * scale, c1 * scale)


def capture_scene(world: str, seed: int, n_blocks: int | None = None) -> tuple[Any, Any]:
    """One head-camera frame of the seeded sim scene and the backend's workspace (the simulator is closed again); UsageError for bad options."""
    from clutterbt.backends.sim.factory import create  # noqa: PLC0415 - heavy: imported when run

    options: dict[str, Any] = {"world": world, "seed": seed}
    if n_blocks is not None:
        options["n_blocks"] = n_blocks
    try:
        backend = create(options)
    except ValueError as error:
        raise UsageError(f"backend 'sim': {error}") from None
    try:
        return backend.cameras["head"].capture(), backend.workspace
    finally:
        backend.close()


def perceive(world: str, seed: int, out_dir: Path, method: str = "proposed", n_blocks: int | None = None) -> list[Path]:
    """Capture the world's camera once, estimate the scene, write the overlays and summary into ``out_dir``.

    Returns:
        The paths written: clusters.png, surfaces.png, objects.png, summary.json.

    Raises:
        UsageError: a bad world, method or option, or ``out_dir`` cannot be made or written.
    """
    from clutterbt.skills.find_in_bin.perception.pipeline import METHODS  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    if world not in WORLDS:
        raise UsageError(f"unknown world {world!r} for perceive; expected one of: {', '.join(WORLDS)}")
    if method not in METHODS:
        raise UsageError(f"unknown method {method!r}; expected one of: {', '.join(METHODS)}")
    output_directory(out_dir)
    from clutterbt.backends.objectdb import load_blocks  # noqa: PLC0415
    from clutterbt.skills.find_in_bin.perception.colour import colour_clusters, container_mask  # noqa: PLC0415
    from clutterbt.skills.find_in_bin.perception.overlays import cluster_overlay, object_overlay, surface_overlay, top_identities  # noqa: PLC0415
    from clutterbt.skills.find_in_bin.perception.pipeline import PerceptionError, PerceptionParams, estimate_scene  # noqa: PLC0415

    frame, workspace = capture_scene(world, seed, n_blocks)
    db = load_blocks()
    names = {model_id: model.name for model_id, model in db.objects.items()}
    params = PerceptionParams()
    try:
        estimate = estimate_scene(frame, workspace=workspace, db=db, method=method, params=params)
    except PerceptionError as error:
        raise UsageError(f"perception failed: {error}") from None
    mask = container_mask(
        frame,
        workspace.container,
        workspace.table,
        margin_m=params.mask_margin_m,
        surface_clearance_m=params.surface_clearance_m,
        table_clearance_m=params.table_clearance_m,
    )
    clusters = colour_clusters(
        frame,
        mask,
        db.colours,
        min_saturation=params.min_saturation,
        min_value=params.min_value,
        max_hue_distance_deg=params.max_hue_distance_deg,
        opening_px=params.opening_px,
        min_pixels=params.min_cluster_pixels,
    )
    summary: dict[str, Any] = {
        "world": world,
        "seed": seed,
        "method": method,
        "n_clusters": len(clusters),
        "objects": [
            {
                "id": obj.id,
                "colour": obj.colour,
                "top3": [{"model": m, "name": name, "p": round(p, 4)} for m, name, p in top_identities(obj.probabilities, names)],
                "occluded": any(s.occluded for s in obj.surfaces),
                "surfaces": [
                    {
                        "id": s.surface.id,
                        "kind": s.surface.kind,
                        "occluded": s.occluded,
                        "fit": s.fit.shape if s.fit is not None else None,
                    }
                    for s in obj.surfaces
                ],
            }
            for obj in estimate.objects
        ],
    }
    rows, cols = _crop_box(mask, SCALE, MARGIN_PX)
    summary["crop_px"] = {"rows": [rows.start // SCALE, rows.stop // SCALE], "cols": [cols.start // SCALE, cols.stop // SCALE], "scale": SCALE}
    paths = [out_dir / "clusters.png", out_dir / "surfaces.png", out_dir / "objects.png", out_dir / "summary.json"]
    try:
        write_png(paths[0], cluster_overlay(frame, clusters, scale=SCALE)[rows, cols])
        write_png(paths[1], surface_overlay(frame, estimate, scale=SCALE)[rows, cols])
        write_png(paths[2], object_overlay(frame, estimate, names, scale=SCALE)[rows, cols])
        paths[3].write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    except OSError as error:
        raise UsageError(f"cannot write into {out_dir}: {error.strerror or error}") from None
    return paths


class PerceiveCommand:
    """``clutterbt perceive``: perception overlays of one simulated capture (see the module docstring)."""

    name = "perceive"
    help = "run perception on a simulated capture; write clusters/surfaces/objects overlays and summary.json"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        """Add the command's options."""
        parser.add_argument("--world", default="bin", metavar="bin", help="which world (default bin)")
        parser.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
        parser.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="directory to write into (made if missing)")
        parser.add_argument("--method", default="proposed", metavar="proposed|no_occlusion_aware", help="identification method (default proposed)")
        parser.add_argument("--n-blocks", type=int, default=None, metavar="N", help="number of blocks (default: the scene's, 28)")

    def run(self, args: argparse.Namespace) -> int:
        """Write the files and print their paths; 0 on success."""
        for path in perceive(args.world, args.seed, args.output, args.method, args.n_blocks):
            print(path)
        return 0


COMMAND = PerceiveCommand()
"""The object the ``clutterbt.commands`` entry point ``perceive`` names."""
