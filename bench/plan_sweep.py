"""``clutterbt plan-sweep``: plan a sweep on one simulated capture and draw the candidates (paper A, Figs. 14, 15).

::

    clutterbt plan-sweep --world bin --seed N -o DIR [--n-blocks N]

A CLI tool, not a skill: like ``clutterbt perceive`` (:mod:`.perceive`) it creates the ``sim``
backend, captures the ``head`` camera once and runs :func:`.pipeline.estimate_scene`; the sweep is
planned from that estimate alone by :func:`clutterbt.skills.find_in_bin.handling.sweep.choose_sweep` (the
simulator's ground truth is never read). Writes into DIR:

- ``sweep_criterion1.png``, ``sweep_criterion2.png``: the camera image (cropped and scaled as by
  ``perceive``) with every candidate's edge path projected into it (one line per plane x_c,
  coloured from blue (lowest score) to red (highest), its score in cm³ at its end), and the chosen
  one's swept band outlined in white, its swept cloud tinted and an arrow for its direction;
- ``heightmap.png``: the top-down height map above the bowl (matplotlib) with each candidate's
  strip, both criteria's choices, and the scores of both criteria per x_c;
- ``sweep.json``: world, seed, h_top, per candidate x_c, direction, both scores (m³), and per
  criterion the chosen index and the reason.

Prints the four paths, one per line. Bad options or a DIR that cannot be written end in one line on
stderr and exit code 2 (:class:`UsageError`).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from clutterbt.bench.perceive import MARGIN_PX, SCALE, WORLDS, _crop_box, capture_scene
from clutterbt.executive.cli.args import output_directory
from clutterbt.executive.errors import UsageError
from numpy.typing import NDArray

if TYPE_CHECKING:
    from clutterbt.backends.types import RGBDFrame
    from clutterbt.skills.find_in_bin.handling.sweep import Criterion, SweepChoice

__all__ = ["COMMAND", "PlanSweepCommand", "plan_sweep", "sweep_overlay"]

FILES: tuple[str, ...] = ("sweep_criterion1.png", "sweep_criterion2.png", "heightmap.png", "sweep.json")
"""What the command writes, in order."""


def _score_colour(score: float, low: float, high: float) -> tuple[int, int, int]:
    """RGB from blue (``low``) to red (``high``)."""
    t = 0.0 if high <= low else float(np.clip((score - low) / (high - low), 0.0, 1.0))
    return (round(255 * t), 64, round(255 * (1.0 - t)))


def sweep_overlay(frame: RGBDFrame, choice: SweepChoice, cloud: NDArray[np.float64], scale: int = 1) -> NDArray[np.uint8]:
    """The frame's colour image (H*scale, W*scale, 3) with the candidates of ``choice`` and its pick drawn (module docstring).

    Args:
        frame: the capture the plan was made from (its intrinsics and ``T_world_camera``).
        choice: the plan.
        cloud: (N, 3) the container's cloud, world, m (the chosen sweep's points are tinted).
        scale: the image is the frame's size times this.
    """
    import cv2  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module
    from clutterbt.skills.find_in_bin.perception.overlays import _base, _label, _tint, _uv, project_world  # noqa: PLC0415

    image = _base(frame, scale)
    scores = choice.scores
    finite = scores[np.isfinite(scores)] if len(scores) else scores
    low, high = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 0.0)
    best = choice.best
    if best is not None:
        swept = cloud[best.region.contains(cloud)]
        uv, front = project_world(frame, swept)
        px = np.round(uv[front]).astype(np.int64)
        h, w = frame.depth.shape
        ok = (px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h)
        mask = np.zeros((h, w), dtype=bool)
        mask[px[ok, 1], px[ok, 0]] = True
        _tint(image, np.repeat(np.repeat(mask, scale, axis=0), scale, axis=1), (255, 255, 255), 0.45)
    seen: set[float] = set()
    for m, candidate in enumerate(choice.candidates):
        if candidate.x_c in seen:  # +y and -y share the path and the score: one line per plane
            continue
        seen.add(candidate.x_c)
        rgb = _score_colour(float(scores[m]), low, high)
        uv, _ = project_world(frame, candidate.edge_path)
        pts = np.round(_uv(uv, scale)).astype(np.int32)
        cv2.polylines(image, [pts.reshape(-1, 1, 2)], False, rgb, max(1, scale // 2), cv2.LINE_AA)
        anchor = pts[-1] if candidate.direction > 0 else pts[0]
        _label(image, [f"{scores[m] * 1e6:.0f}"], (int(anchor[0]) + 3, int(anchor[1]) - 6), rgb)
    if best is not None:
        half = (best.region.x_max - best.region.x_min) / 2.0
        shift = np.array([half, 0.0, 0.0])
        band = np.vstack([best.edge_path - shift, (best.edge_path + shift)[::-1]])
        uv, _ = project_world(frame, band)
        cv2.polylines(image, [np.round(_uv(uv, scale)).astype(np.int32).reshape(-1, 1, 2)], True, (255, 255, 255), max(1, scale // 2), cv2.LINE_AA)
        ends, _ = project_world(frame, best.edge_path[[len(best.edge_path) // 2, -1]])
        a, b = np.round(_uv(ends, scale)).astype(int)
        cv2.arrowedLine(image, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), (255, 255, 255), max(1, scale // 2), cv2.LINE_AA, tipLength=0.1)
    title = f"criterion {choice.criterion}: " + (
        f"{best.label}  {scores[choice.chosen] * 1e6:.1f} cm3" if best is not None and choice.chosen is not None else "none"
    )
    _label(image, [title], (4, 4), (255, 255, 255), scale=0.5)
    return image


def _height_plot(path: Path, choices: Mapping[Criterion, SweepChoice]) -> None:
    """Top-down height map above the bowl with the candidates' strips and both criteria's scores, as a PNG."""
    import matplotlib as mpl  # noqa: PLC0415 - heavy: imported when run

    mpl.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    first = choices[1]
    fig, (ax_map, ax_bar) = plt.subplots(1, 2, figsize=(11, 5), gridspec_kw={"width_ratios": [1.1, 1]})
    try:
        if first.heights is not None:
            hm = first.heights
            above = np.clip(hm.top - hm.bowl, 0.0, None) * 1e3
            extent = (hm.y[-1] + hm.cell / 2, hm.y[0] - hm.cell / 2, hm.x[0] - hm.cell / 2, hm.x[-1] + hm.cell / 2)
            shown = ax_map.imshow(above, origin="lower", extent=extent, cmap="viridis", aspect="equal")
            fig.colorbar(shown, ax=ax_map, label="top above the bowl (mm)")
        styles = {1: ("tab:orange", "criterion 1"), 2: ("tab:red", "criterion 2")}
        for criterion, choice in choices.items():
            colour, name = styles[criterion]
            best = choice.best
            if best is not None:
                r = best.region
                ax_map.fill_between([r.y_max, r.y_min], r.x_min, r.x_max, color=colour, alpha=0.3, label=f"{name}: {best.label}")
                ax_map.annotate(
                    "",
                    xy=(r.y_max if best.direction > 0 else r.y_min, best.x_c),
                    xytext=(0.0, best.x_c),
                    arrowprops={"arrowstyle": "->", "color": colour},
                )
        xs = sorted({c.x_c for c in first.candidates})
        for x_c in xs:
            ax_map.axhline(x_c, color="white", lw=0.4, alpha=0.6)
        ax_map.set_xlabel("world y (m), robot's left to the left")
        ax_map.set_ylabel("world x (m), away from the robot")
        ax_map.set_title(f"height map, h_top {first.h_top * 1e3:.0f} mm above the bowl")
        if any(c.best is not None for c in choices.values()):
            ax_map.legend(loc="lower left", fontsize=8)
        width = 0.008
        for criterion, choice in choices.items():
            colour, name = styles[criterion]
            per_x = {c.x_c: float(choice.scores[m]) for m, c in enumerate(choice.candidates)}
            offset = -width / 2 if criterion == 1 else width / 2
            ax_bar.bar([x + offset for x in per_x], [v * 1e6 for v in per_x.values()], width=width, color=colour, label=name)
        ax_bar.set_xlabel("candidate plane x_c (m)")
        ax_bar.set_ylabel("score (cm³)")
        ax_bar.set_title("criterion 1: occluded volume; 2: cloud volume")
        ax_bar.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)


def plan_sweep(world: str, seed: int, out_dir: Path, n_blocks: int | None = None) -> list[Path]:
    """Capture the world's camera once, estimate the scene, plan a sweep by each criterion, write the files into ``out_dir``.

    Returns:
        The paths written (:data:`FILES`).

    Raises:
        UsageError: a bad world or option, perception failing, or ``out_dir`` cannot be made or written.
    """
    if world not in WORLDS:
        raise UsageError(f"unknown world {world!r} for plan-sweep; expected one of: {', '.join(WORLDS)}")
    output_directory(out_dir)
    from clutterbt.backends.sim.snapshot import write_png  # noqa: PLC0415
    from clutterbt.skills.find_in_bin.handling.sweep import CRITERIA, choose_sweep  # noqa: PLC0415
    from clutterbt.skills.find_in_bin.perception.colour import container_mask  # noqa: PLC0415
    from clutterbt.skills.find_in_bin.perception.pipeline import PerceptionError, PerceptionParams, estimate_scene  # noqa: PLC0415

    frame, workspace = capture_scene(world, seed, n_blocks)
    params = PerceptionParams()
    try:
        estimate = estimate_scene(frame, workspace=workspace, params=params)
    except PerceptionError as error:
        raise UsageError(f"perception failed: {error}") from None
    choices = {criterion: choose_sweep(estimate, criterion, container=workspace.container) for criterion in CRITERIA}
    mask = container_mask(
        frame,
        workspace.container,
        workspace.table,
        margin_m=params.mask_margin_m,
        surface_clearance_m=params.surface_clearance_m,
        table_clearance_m=params.table_clearance_m,
    )
    rows, cols = _crop_box(mask, SCALE, MARGIN_PX)
    first = choices[1]
    summary = {
        "world": world,
        "seed": seed,
        "h_top_m": None if not np.isfinite(first.h_top) else round(first.h_top, 5),
        "candidates": [
            {
                "x_c": round(c.x_c, 4),
                "direction": c.direction,
                "criterion1_m3": float(first.occluded_volume[m]),
                "criterion2_m3": float(first.cloud_volume[m]),
            }
            for m, c in enumerate(first.candidates)
        ],
        "chosen": {
            str(k): {"index": ch.chosen, "label": ch.best.label if ch.best is not None else None, "reason": ch.reason} for k, ch in choices.items()
        },
    }
    paths = [out_dir / name for name in FILES]
    try:
        for k, criterion in enumerate(CRITERIA):
            write_png(paths[k], sweep_overlay(frame, choices[criterion], estimate.cloud, scale=SCALE)[rows, cols])
        _height_plot(paths[2], choices)
        paths[3].write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    except OSError as error:
        raise UsageError(f"cannot write into {out_dir}: {error.strerror or error}") from None
    return paths


class PlanSweepCommand:
    """``clutterbt plan-sweep``: sweep candidates and both criteria's choices on one simulated capture (module docstring)."""

    name = "plan-sweep"
    help = "plan a sweep motion on a simulated capture; draw the candidates and both criteria's choices"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        """Add the command's options."""
        parser.add_argument("--world", default="bin", metavar="bin", help="which world (default bin)")
        parser.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
        parser.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="directory to write into (made if missing)")
        parser.add_argument("--n-blocks", type=int, default=None, metavar="N", help="number of blocks (default: the scene's, 28)")

    def run(self, args: argparse.Namespace) -> int:
        """Write the files and print their paths; 0 on success."""
        for path in plan_sweep(args.world, args.seed, args.output, args.n_blocks):
            print(path)
        return 0


COMMAND = PlanSweepCommand()
"""The object the ``clutterbt.commands`` entry point ``plan-sweep`` names."""
