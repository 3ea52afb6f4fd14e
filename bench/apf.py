"""``clutterbt apf``: paper B's perception and artificial potential field on one simulated table scene (Figs. 2-4, 6).

::

    clutterbt apf --seed N -o DIR [--target apple|banana|cup|bottle] [--policy apf|random|nearest] [--renderer egl|tiny]

A CLI tool, not a skill: it creates the ``sim`` backend's table world of seed N (with ``--target``,
a scene whose target is of that class; without, the scene's own target class), captures the
``overhead`` camera once and runs paper B's perception on the frame alone
(:func:`~clutterbt.skills.clear_then_grasp.obstacles.association.estimate_table`, the robot's
points removed by the self-filter at the arm's measured joint positions). The detections come from
a :data:`~clutterbt.skills.clear_then_grasp.obstacles.association.DetectionSource` (``apf``'s
``detector`` argument makes it from the capture); until the SSD is built it is
:func:`segmentation_source`, :func:`clutterbt.bench.detections.segmentation_detections`' boxes drawn from the
simulator's segmentation (a labeller's boxes, as LabelImg's for the paper's data set) — the one
place the ground truth enters, and only as detections.

Then the paper's rule (:func:`~clutterbt.skills.clear_then_grasp.obstacles.interference.paper_interfering`)
says which obstacles to move, and they are moved in turn (nearest to the target first), each by
``--policy`` (default ``apf``) on a 1 cm grid over the table top, the earlier ones at their new
spots when the later ones' fields are made; the cells offered are the table's within the arm's
reach (:data:`REACH_M`, the stand-in for the planner's veto) and clear of the other objects. Writes
into DIR:

- ``clusters.png``: the extracted clusters and the detections over the colour image (960 x 540,
  shown twice as large and cropped to the objects),
  :func:`~clutterbt.skills.clear_then_grasp.obstacles.overlays.cluster_overlay`;
- ``fields_<k>.png``, for the k-th moved obstacle (k = 1, 2, ...): its attraction, repulsion and
  total maps side by side (Figs. 2, 3 and 4), top-down as the camera sees the table (world x up,
  y to the left), every object's footprint outlined (target blue, the moving obstacle red, the
  others white) with its id and height, the chosen spot marked (a star) and the moved footprint
  dashed; the total map also greys the cells the obstacle may not go to (their edge dashed) and
  marks where the ``nearest`` (triangle) and ``random`` (cross) policies would put it;
- ``apf.json``: seed, target class, the perceived objects (id, label, position, height,
  footprint), the target, the rule's verdict per obstacle (gap, height excess), and per moved
  obstacle every policy's spot (position, F, distance).

When the rule finds nothing to move, the maps are drawn for the obstacle nearest the target (a
note in ``apf.json`` says so). When no cluster holds the target's detection, only ``clusters.png``
and ``apf.json`` are written, and the command ends with that message and exit code 2.
Prints the paths written, one per line. Bad options or a DIR that cannot be written end in one
line on stderr and exit code 2 (:class:`UsageError`).

Registered as the ``apf`` command (entry point group ``clutterbt.commands``) in pyproject.toml.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from clutterbt.executive.cli.args import output_directory
from clutterbt.executive.errors import UsageError
from numpy.typing import NDArray

if TYPE_CHECKING:
    from clutterbt.backends.robot_model import RobotModel
    from clutterbt.backends.types import RGBDFrame
    from clutterbt.backends.workspace import Workspace
    from clutterbt.skills.clear_then_grasp.obstacles.association import DetectionSource
    from clutterbt.skills.clear_then_grasp.relocation.placement import Relocation
    from clutterbt.skills.clear_then_grasp.types import Detection, TableEstimate, TableObject

__all__ = ["COMMAND", "ApfCommand", "TableCapture", "apf", "capture_table", "draw_map", "segmentation_source"]

CLASSES = ("apple", "banana", "cup", "bottle")
POLICY_NAMES = ("apf", "random", "nearest")
MAPS = ("attraction", "repulsion", "total")
TITLES = {
    "attraction": "attraction F_at (Eq. 1, Fig. 2)",
    "repulsion": "repulsion F_re (Eq. 2, Fig. 3)",
    "total": "total F = F_re + F_at (Eq. 3, Fig. 4)",
}

CELL_M = 0.01
"""The placement grid's cell, m."""

REACH_M = (0.25, 0.70)
"""The stand-in for the planner's veto: cells whose distance from the robot's base (its ``base_pose``,
in the table plane) is outside this range, m, are not offered. 0.70 m is the MICO2's reach (Kinova's
specification); inside 0.25 m the hand cannot come down beside its own base. The planning-scene
check, when built, replaces this with the cells it can place on without collision."""

OVERLAY_SCALE = 2
"""``clusters.png`` is the colour image enlarged this many times, then cropped to the clusters."""

CROP_MARGIN_PX = 60
"""Colour-image pixels kept around the clusters and boxes in ``clusters.png``."""


@dataclass(frozen=True)
class TableCapture:
    """One capture of a table scene and what the tool needs besides the frame.

    Attributes:
        seed: the scene's seed.
        target_class: the class to grasp.
        frame: the overhead camera's frame.
        segmentation: (H, W) body ids of the frame's depth pixels (-1 background): the ground
            truth, used for the stand-in detections only.
        labels: body id -> class of every table object of the four classes (the detector's).
        workspace: the backend's workspace.
        robot: the robot's description (for the self-filter).
        joint_positions: the arms' measured joint positions at capture time, rad (the fingers,
            in no arm, take the model's home: open, as they are at capture).
    """

    seed: int
    target_class: str
    frame: RGBDFrame
    segmentation: NDArray[np.int32]
    labels: Mapping[int, str]
    workspace: Workspace
    robot: RobotModel
    joint_positions: Mapping[str, float]


def capture_table(seed: int, target: str | None = None, renderer: str = "egl") -> TableCapture:
    """Create the sim's table world of ``seed`` (target class ``target``, default the scene's), capture the overhead camera, close it."""
    from clutterbt.backends.sim.camera import SimCamera  # noqa: PLC0415 - heavy: imported when run
    from clutterbt.backends.sim.factory import create  # noqa: PLC0415

    if target is not None and target not in CLASSES:
        raise UsageError(f"unknown target class {target!r}; expected one of: {', '.join(CLASSES)}")
    options: dict[str, Any] = {"world": "table", "seed": seed, "renderer": renderer}
    if target is not None:
        options["target"] = target
    try:
        backend = create(options)
    except ValueError as error:
        raise UsageError(f"backend 'sim': {error}") from None
    try:
        camera = backend.camera("overhead")
        if not isinstance(camera, SimCamera):
            raise TypeError("the overhead camera is not a simulated camera")
        frame = camera.capture(with_segmentation=True)
        segmentation = camera.last_segmentation()
        assert segmentation is not None
        joints: dict[str, float] = {}
        for arm in backend.arms.values():
            joints.update(arm.state().as_dict())
        labels = {o.body_id: str(o.model_name) for o in backend.scene.objects if o.model_name in CLASSES}
        return TableCapture(
            seed=seed,
            target_class=str(backend.scene.objects[0].model_name),
            frame=frame,
            segmentation=segmentation,
            labels=labels,
            workspace=backend.workspace,
            robot=backend.description,
            joint_positions=joints,
        )
    finally:
        backend.close()


def _outline(ax: Any, obj: TableObject, colour: str, *, style: str = "-", width: float = 1.5, text: str | None = None) -> None:
    """The object's footprint on a top-down axis (horizontal: world y, vertical: world x), ``text`` just beyond its far side."""
    poly = np.vstack([obj.footprint, obj.footprint[:1]]) if len(obj.footprint) else obj.position[None, :]
    ax.plot(poly[:, 1], poly[:, 0], style, color=colour, lw=width)
    if text:
        top = float(poly[:, 0].max()) + 0.012
        box = {"boxstyle": "round,pad=0.15", "facecolor": "black", "alpha": 0.6, "edgecolor": colour}
        ax.text(float(obj.position[1]), top, text, color="white", fontsize=7, ha="center", va="bottom", bbox=box)


def draw_map(
    ax: Any,
    relocation: Relocation,
    which: str,
    objects: Sequence[TableObject],
    target: int | None,
    others: Mapping[str, Relocation] | None = None,
) -> Any:
    """Draw one of the relocation's maps (``attraction``, ``repulsion``, ``total``) on a matplotlib axis; returns the image artist.

    Top-down as the overhead camera sees the table: world x up, world y to the left. Every object is
    outlined (target blue, the moving obstacle red, others white) and labelled with its id and height;
    the chosen spot is a star with the footprint there dashed. On ``total``, cells where the obstacle
    may not go are greyed, and ``others``' spots are marked (nearest: triangle, random: cross).
    """
    from clutterbt.skills.clear_then_grasp.relocation.placement import moved  # noqa: PLC0415

    field = relocation.field
    grid = field.grid
    values = {"attraction": field.attraction, "repulsion": field.repulsion, "total": field.total}[which]
    x0, x1, y0, y1 = grid.bounds
    shown = values.T[:, ::-1]  # rows: x up from the bottom; columns: y from the left (+y) to the right (-y)
    image = ax.imshow(shown, origin="lower", extent=(y1, y0, x0, x1), cmap="viridis", aspect="equal", interpolation="nearest")
    ax.contour(grid.y[::-1], grid.x, shown, levels=12, colors="white", linewidths=0.4, alpha=0.5)
    if which == "total":
        free = relocation.free.T[:, ::-1]
        blocked = np.ma.masked_where(free, np.ones_like(shown))
        ax.imshow(
            blocked, origin="lower", extent=(y1, y0, x0, x1), cmap="Greys", vmin=0.0, vmax=1.5, alpha=0.55, aspect="equal", interpolation="nearest"
        )
        if free.any() and not free.all():
            ax.contour(grid.y[::-1], grid.x, free.astype(float), levels=[0.5], colors="black", linewidths=0.9, linestyles="--")
    by_id = {o.id: o for o in objects}
    for obj in objects:
        colour = "tab:blue" if obj.id == target else "red" if obj.id == relocation.obstacle else "white"
        _outline(ax, obj, colour, width=2.0 if obj.id in (target, relocation.obstacle) else 1.2, text=f"#{obj.id} {obj.height * 100:.0f} cm")
    spot = relocation.spot
    if spot is not None:
        ax.plot(
            spot.xy[1], spot.xy[0], marker="*", color="gold", markersize=15, markeredgecolor="black", label=f"{relocation.policy}: F={spot.total:.4f}"
        )
        _outline(ax, moved(by_id[relocation.obstacle], spot.xy), "red", style="--", width=1.2)
    if which == "total" and others:
        markers = {"nearest": "^", "random": "X"}
        for name, other in others.items():
            if other.spot is not None and name in markers:
                ax.plot(
                    other.spot.xy[1],
                    other.spot.xy[0],
                    marker=markers[name],
                    color="orange",
                    markersize=9,
                    markeredgecolor="black",
                    linestyle="none",
                    label=name,
                )
    ax.set_xlim(y1, y0)
    ax.set_ylim(x0, x1)
    ax.set_xlabel("world y (m), robot's left to the left")
    ax.set_ylabel("world x (m), away from the robot")
    ax.set_title(TITLES[which], fontsize=9)
    if spot is not None or (which == "total" and others):
        ax.legend(loc="lower right", fontsize=7, framealpha=0.7)
    return image


def _figure(
    path: Path, relocation: Relocation, maps: Sequence[str], objects: Sequence[TableObject], target: int | None, others: Mapping[str, Relocation]
) -> None:
    import matplotlib as mpl  # noqa: PLC0415 - heavy: imported when run

    mpl.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, axes = plt.subplots(1, len(maps), figsize=(6.4 * len(maps), 5.0), squeeze=False)
    try:
        fig.subplots_adjust(left=0.05, right=0.98, bottom=0.1, top=0.88, wspace=0.3)
        for ax, which in zip(axes[0], maps, strict=True):
            image = draw_map(ax, relocation, which, objects, target, others)
            fig.colorbar(image, ax=ax, shrink=0.85, pad=0.02, label="F, m (the paper's value / 100)")
        fig.suptitle(f"moving obstacle #{relocation.obstacle} (red): k_at 0.18, k_re 1, u 0, sigma 10 cm; 1 cm cells; target blue", fontsize=10)
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)


def _crop(image: NDArray[np.uint8], frame: RGBDFrame, estimate: TableEstimate) -> NDArray[np.uint8]:
    """``image`` (the colour image times :data:`OVERLAY_SCALE`) cut to the clusters' and boxes' pixels plus :data:`CROP_MARGIN_PX`."""
    from clutterbt.skills.core.perception.projection import colour_model, project_points  # noqa: PLC0415

    corners = [np.array(d.box).reshape(2, 2) for d in estimate.detections]
    for obj in estimate.objects:
        uv, visible = project_points(obj.points, frame.T_world_camera, colour_model(frame))
        if np.any(visible):
            corners.append(uv[visible])
    if not corners:
        return image
    every = np.concatenate(corners)
    h, w = image.shape[:2]
    lo = np.floor((every.min(axis=0) - CROP_MARGIN_PX) * OVERLAY_SCALE).astype(int)
    hi = np.ceil((every.max(axis=0) + CROP_MARGIN_PX) * OVERLAY_SCALE).astype(int)
    return np.ascontiguousarray(image[max(lo[1], 0) : min(hi[1], h), max(lo[0], 0) : min(hi[0], w)])


def _object_json(obj: TableObject) -> dict[str, Any]:
    return {
        "id": obj.id,
        "label": obj.label,
        "score": round(obj.score, 4),
        "position_m": np.round(obj.position, 4).tolist(),
        "height_m": round(obj.height, 4),
        "points": len(obj.points),
        "footprint_m": np.round(obj.footprint, 4).tolist(),
    }


def _spot_json(relocation: Relocation) -> dict[str, Any] | None:
    spot = relocation.spot
    if spot is None:
        return None
    return {
        "xy_m": np.round(spot.xy, 4).tolist(),
        "F": round(spot.total, 6),
        "distance_m": round(spot.distance_m, 4),
        "free_cells": int(relocation.free.sum()),
    }


def segmentation_source(capture: TableCapture) -> DetectionSource:
    """The stand-in detector of a capture: :func:`clutterbt.bench.detections.segmentation_detections` bound to its segmentation and labels."""
    from clutterbt.bench.detections import segmentation_detections  # noqa: PLC0415

    def detect(frame: RGBDFrame) -> Sequence[Detection]:
        return segmentation_detections(frame, capture.segmentation, capture.labels)

    return detect


def apf(
    seed: int,
    out_dir: Path,
    target: str | None = None,
    policy: str = "apf",
    renderer: str = "egl",
    detector: Callable[[TableCapture], DetectionSource] = segmentation_source,
) -> list[Path]:
    """Capture the seed's table scene, perceive it, relocate the interfering obstacles, draw and write everything into ``out_dir``.

    ``detector`` makes the capture's detection source (default: :func:`segmentation_source`; the
    SSD, once built, is ``lambda capture: ssd``, a function of the frame alone).

    Returns:
        The paths written (see the module docstring).

    Raises:
        UsageError: a bad option, ``out_dir`` cannot be made or written, perception fails, or no
            cluster holds the target's detection (after writing ``clusters.png`` and ``apf.json``).
    """
    if policy not in POLICY_NAMES:
        raise UsageError(f"unknown placement policy {policy!r}; expected one of: {', '.join(POLICY_NAMES)}")
    if renderer not in ("egl", "tiny"):
        raise UsageError(f"unknown renderer {renderer!r}; expected one of: egl, tiny")
    output_directory(out_dir)
    from clutterbt.backends.sim.snapshot import write_png  # noqa: PLC0415 - heavy: imported when run
    from clutterbt.skills.clear_then_grasp.obstacles.association import estimate_table  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.obstacles.extract import ExtractionError  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.obstacles.interference import PAPER_RULE, paper_interference  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.obstacles.overlays import cluster_overlay  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.relocation.apf import PAPER_PARAMS, PlacementGrid  # noqa: PLC0415
    from clutterbt.skills.clear_then_grasp.relocation.placement import DEFAULT_PLACEMENT, POLICIES, moved, relocate  # noqa: PLC0415
    from clutterbt.skills.core.perception.self_filter import self_filter  # noqa: PLC0415

    capture = capture_table(seed, target, renderer)
    frame = capture.frame

    detect = detector(capture)
    try:
        estimate: TableEstimate = estimate_table(
            frame, detect(frame), capture.target_class, capture.workspace.table, exclude=self_filter(capture.robot, capture.joint_positions)
        )
    except ExtractionError as error:
        raise UsageError(f"perception failed: {error}") from None
    verdicts = paper_interference(estimate.target_object, estimate.obstacles, PAPER_RULE) if estimate.target_object is not None else ()
    to_move = [v.obstacle for v in verdicts if v.interferes]
    summary: dict[str, Any] = {
        "seed": seed,
        "target_class": capture.target_class,
        "policy": policy,
        "detections": [{"label": d.label, "score": d.score, "box": [round(v, 1) for v in d.box]} for d in estimate.detections],
        "objects": [_object_json(o) for o in estimate.objects],
        "target": estimate.target,
        "table_z_m": round(estimate.table_z, 4),
        "paper_rule": {"max_gap_m": PAPER_RULE.max_gap_m, "min_taller_m": PAPER_RULE.min_taller_m},
        "verdicts": [
            {
                "obstacle": v.obstacle,
                "gap_m": round(v.gap_m, 4),
                "height_excess_m": round(v.height_excess_m, 4),
                "close": v.close,
                "higher": v.higher,
                "interferes": v.interferes,
            }
            for v in verdicts
        ],
        "interfering": to_move,
        "apf_params": {"k_at": PAPER_PARAMS.k_at, "k_re": PAPER_PARAMS.k_re, "u_m": PAPER_PARAMS.u_m, "sigma_m": PAPER_PARAMS.sigma_m},
        "placement": {
            "cell_m": CELL_M,
            "reach_m": list(REACH_M),
            "clearance_m": DEFAULT_PLACEMENT.clearance_m,
            "target_clearance_m": DEFAULT_PLACEMENT.target_clearance_m,
        },
        "relocations": [],
    }
    paths = [out_dir / "clusters.png"]
    json_path = out_dir / "apf.json"
    try:
        write_png(paths[0], _crop(cluster_overlay(frame, estimate, to_move, scale=OVERLAY_SCALE), frame, estimate))
        if estimate.target is None:
            summary["note"] = f"no cluster holds a {capture.target_class} detection: nothing to relocate"
            json_path.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
            raise UsageError(
                f"seed {seed}: no cluster holds the {capture.target_class}'s detection ({len(estimate.objects)} clusters); wrote {paths[0]} and {json_path}"
            )
        if not to_move and verdicts:
            to_move = [verdicts[0].obstacle]
            summary["note"] = f"the paper's rule finds no interfering obstacle; the maps are drawn for the nearest, #{to_move[0]}, which is not moved"
        grid = PlacementGrid.over_table(capture.workspace.table, CELL_M)
        base = np.asarray(capture.robot.base_pose, dtype=np.float64)[:2, 3]

        def reachable(xy: NDArray[np.float64]) -> NDArray[np.bool_]:
            distance = np.linalg.norm(xy - base, axis=1)
            inside: NDArray[np.bool_] = (distance >= REACH_M[0]) & (distance <= REACH_M[1])
            return inside

        objects = {o.id: o for o in estimate.objects}
        for k, obstacle_id in enumerate(to_move, start=1):
            layout = list(objects.values())
            runs: dict[str, Relocation] = {
                name: relocate(name, grid, objects[obstacle_id], layout, target=estimate.target, valid=reachable, seed=seed) for name in POLICIES
            }
            chosen = runs[policy]
            others = {name: r for name, r in runs.items() if name != policy}
            path = out_dir / f"fields_{k}.png"
            _figure(path, chosen, MAPS, layout, estimate.target, others)
            paths.append(path)
            summary["relocations"].append({"order": k, "obstacle": obstacle_id, **{name: _spot_json(r) for name, r in runs.items()}})
            if chosen.spot is not None and "note" not in summary:
                objects[obstacle_id] = moved(objects[obstacle_id], chosen.spot.xy)
        json_path.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        paths.append(json_path)
    except OSError as error:
        raise UsageError(f"cannot write into {out_dir}: {error.strerror or error}") from None
    return paths


class ApfCommand:
    """``clutterbt apf``: paper B's perception and potential field on a simulated table scene (see the module docstring)."""

    name = "apf"
    help = "perceive a simulated table scene and draw the artificial potential field that relocates its interfering obstacles (paper B)"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        """Add the command's options."""
        parser.add_argument("--seed", type=int, default=0, help="table scene seed (default 0)")
        parser.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="directory to write into (made if missing)")
        parser.add_argument("--target", default=None, metavar="|".join(CLASSES), help="the target's class (default: the scene's)")
        parser.add_argument("--policy", default="apf", metavar="|".join(POLICY_NAMES), help="placement policy that moves the obstacles (default apf)")
        parser.add_argument(
            "--renderer", default="egl", metavar="egl|tiny", help="EGL plugin (falls back to TinyRenderer) or TinyRenderer (default egl)"
        )

    def run(self, args: argparse.Namespace) -> int:
        """Write the files and print their paths; 0 on success."""
        for path in apf(args.seed, args.output, args.target, args.policy, args.renderer):
            print(path)
        return 0


COMMAND = ApfCommand()
"""The object the ``clutterbt.commands`` entry point ``apf`` names."""
