"""``clutterbt sim snapshot`` and ``clutterbt sim record``: what the simulated camera sees of a generated scene, as files.

::

    clutterbt sim snapshot --world bin|table --seed N -o DIR [--renderer egl|tiny] [--n-blocks N]
    clutterbt sim record --world bin|table --seed N -o DIR [--frames N] [--interval S] [--renderer egl|tiny] [--n-blocks N] [--sim-opt KEY=VALUE ...]

``record`` writes a frame folder (:mod:`clutterbt.backends.recorded_frames`: ``camera.json``, and per
frame ``NNNNNN.json``, ``NNNNNN.colour.png``, ``NNNNNN.depth.png`` in millimetres) of the world's
camera: ``--frames`` captures (default 1), ``--interval`` s of sim time apart (default 0.5; the scene
rests, so they differ by the camera's noise), each with the robot's joints at capture. It is what the
stub drivers play instead of a Kinect (``--backend hiro --backend-opt frames=DIR`` for the bin world,
``--backend mico2`` for the table world), and prints DIR and the number of frames.

``snapshot``:

Creates the ``sim`` backend (:func:`clutterbt.backends.sim.factory.create`) with the world, seed,
renderer and block count, takes one capture of the world's camera (bin: ``head``, table:
``overhead``) and writes into DIR:

- ``colour.png``: the colour image (bin: 512 x 424, registered to depth; table: 960 x 540);
- ``depth.png``: the measured depth (512 x 424, the camera's noise model applied) in false colour
  (matplotlib's ``turbo``, near blue to far red, between the frame's least and greatest valid
  depth), invalid pixels black, with a legend strip of :data:`LEGEND_WIDTH` pixels on the right
  labelled in metres (so the file is ``512 + LEGEND_WIDTH`` wide);
- ``segmentation.png``: the body under each depth pixel (512 x 424), one distinct colour per body
  (:func:`body_colour`), the background black;
- ``scene.json``: seed, world, renderer, the camera (name, intrinsics, ``T_world_camera``), the
  static bodies and every object (name, kind, model, colour, pose, segmentation colour).

Then prints the four paths, one per line. A bad world or renderer, a bad option for the world,
or a DIR that cannot be made or written end in one line on stderr and exit code 2.

Registered as the ``sim`` command (entry point group ``clutterbt.commands``) in pyproject.toml.
"""

from __future__ import annotations

import argparse
import colorsys
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from clutterbt.executive.cli.args import output_directory, typed_assignments
from clutterbt.executive.errors import UsageError
from numpy.typing import NDArray

__all__ = ["COMMAND", "LEGEND_WIDTH", "SimCommand", "body_colour", "colour_depth", "colour_segmentation", "record", "snapshot"]

WORLDS = ("bin", "table")
RENDERERS = ("egl", "tiny")

LEGEND_WIDTH = 80
"""Width (pixels) of the depth legend strip appended to the right of ``depth.png``."""


def body_colour(body_id: int) -> tuple[int, int, int]:
    """A distinct RGB (0-255) for a body id: hues spaced by the golden angle, alternating brightness; black for -1."""
    if body_id < 0:
        return (0, 0, 0)
    hue = (body_id * 0.618033988749895) % 1.0
    value = 1.0 if body_id % 2 == 0 else 0.7
    r, g, b = colorsys.hsv_to_rgb(hue, 0.85, value)
    return (round(r * 255), round(g * 255), round(b * 255))


def colour_segmentation(seg: NDArray[np.integer]) -> NDArray[np.uint8]:
    """RGB (H, W, 3) uint8 of a segmentation (H, W) of body ids: :func:`body_colour` per id."""
    out = np.zeros((*seg.shape, 3), dtype=np.uint8)
    for body in np.unique(seg):
        out[seg == body] = body_colour(int(body))
    return out


def colour_depth(depth: NDArray[np.floating]) -> tuple[NDArray[np.uint8], float, float]:
    """False-colour RGB (H, W + LEGEND_WIDTH, 3) uint8 of a depth image (H, W) in metres, NaN invalid.

    turbo between the least and greatest valid depth (``lo``, ``hi``), invalid pixels black, a
    legend strip on the right (a vertical colour bar, near at the top, with five labels in metres).

    Returns:
        The image, ``lo`` and ``hi`` (m; NaN when no pixel is valid).
    """
    import cv2  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module
    from matplotlib import colormaps  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    turbo = colormaps["turbo"]
    d = np.asarray(depth, dtype=np.float64)
    valid = np.isfinite(d)
    lo, hi = (float(d[valid].min()), float(d[valid].max())) if valid.any() else (math.nan, math.nan)
    span = hi - lo if valid.any() and hi > lo else 1.0
    image = np.zeros((*d.shape, 3), dtype=np.uint8)
    if valid.any():
        image[valid] = (turbo((d[valid] - lo) / span)[:, :3] * 255.0).round().astype(np.uint8)
    height = d.shape[0]
    legend = np.full((height, LEGEND_WIDTH, 3), 32, dtype=np.uint8)
    top, bottom = 24, height - 12
    ramp = np.linspace(0.0, 1.0, max(bottom - top, 2))
    legend[top:bottom, 6:20] = (turbo(ramp)[:, :3] * 255.0).round().astype(np.uint8)[:, None, :]
    for k in range(5):
        fraction = k / 4.0
        y = round(top + fraction * (bottom - top - 1))
        legend[y, 20:25] = 255
        label = "n/a" if not valid.any() else f"{lo + fraction * (hi - lo):.3f}"
        cv2.putText(legend, label, (27, min(y + 4, height - 3)), cv2.FONT_HERSHEY_SIMPLEX, 0.36, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(legend, "depth, m", (6, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.36, (255, 255, 255), 1, cv2.LINE_AA)
    return np.concatenate([image, legend], axis=1), lo, hi


def write_png(path: Path, rgb: NDArray[np.uint8]) -> None:
    """Write an RGB uint8 image (H, W, 3) as PNG; :class:`UsageError` when it cannot be written."""
    import cv2  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    if not cv2.imwrite(str(path), np.ascontiguousarray(rgb[:, :, ::-1])):
        raise UsageError(f"cannot write {path}")


def _intrinsics_json(intrinsics: Any) -> dict[str, Any]:
    return {k: getattr(intrinsics, k) for k in ("width", "height", "fx", "fy", "cx", "cy")}


def snapshot(world: str, seed: int, out_dir: Path, renderer: str = "egl", n_blocks: int | None = None) -> list[Path]:
    """Create the sim backend, capture its camera once, write the four files into ``out_dir``.

    Returns:
        The paths written: colour.png, depth.png, segmentation.png, scene.json.

    Raises:
        UsageError: a bad world, renderer or option, or ``out_dir`` cannot be made or written.
    """
    if world not in WORLDS:
        raise UsageError(f"unknown world {world!r}; expected one of: {', '.join(WORLDS)}")
    if renderer not in RENDERERS:
        raise UsageError(f"unknown renderer {renderer!r}; expected one of: {', '.join(RENDERERS)}")
    output_directory(out_dir)
    from .camera import SimCamera  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module
    from .factory import create  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module
    from .oracle import SimOracle  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    options: dict[str, Any] = {"world": world, "seed": seed, "renderer": renderer}
    if n_blocks is not None:
        options["n_blocks"] = n_blocks
    try:
        backend = create(options)
    except ValueError as error:
        raise UsageError(f"backend 'sim': {error}") from None
    try:
        camera_name = next(iter(backend.cameras))
        camera = backend.camera(camera_name)
        if not isinstance(camera, SimCamera):
            raise TypeError(f"camera {camera_name!r} is not a simulated camera")
        frame = camera.capture(with_segmentation=True)
        seg = camera.last_segmentation()
        assert seg is not None
        depth_rgb, lo, hi = colour_depth(frame.depth)
        paths = [out_dir / "colour.png", out_dir / "depth.png", out_dir / "segmentation.png", out_dir / "scene.json"]
        with SimOracle(backend) as oracle:
            objects = [dict(o, segmentation_rgb=list(body_colour(int(o["body_id"])))) for o in oracle.summary()]
        scene = {
            "world": world,
            "seed": seed,
            "renderer": backend.info()["renderer"],
            "camera": {
                "name": camera_name,
                "intrinsics": _intrinsics_json(frame.intrinsics),
                "rgb_intrinsics": _intrinsics_json(frame.rgb_intrinsics) if frame.rgb_intrinsics is not None else None,
                "T_world_camera": np.round(frame.T_world_camera, 6).tolist(),
                "stamp_s": frame.stamp,
            },
            "depth_range_m": [round(lo, 4), round(hi, 4)] if math.isfinite(lo) else None,
            "valid_depth_fraction": round(float(np.isfinite(frame.depth).mean()), 4),
            "static_bodies": [{"body_id": int(b), "segmentation_rgb": list(body_colour(int(b)))} for b in backend.scene.static_bodies],
            "objects": objects,
            "files": {"colour": paths[0].name, "depth": paths[1].name, "segmentation": paths[2].name},
        }
        try:
            write_png(paths[0], frame.rgb)
            write_png(paths[1], depth_rgb)
            write_png(paths[2], colour_segmentation(seg))
            paths[3].write_text(json.dumps(scene, indent=2) + "\n", encoding="utf-8")
        except OSError as error:
            raise UsageError(f"cannot write into {out_dir}: {error.strerror or error}") from None
    finally:
        backend.close()
    return paths


def record(
    world: str,
    seed: int,
    out_dir: Path,
    frames: int = 1,
    interval: float = 0.5,
    renderer: str = "egl",
    n_blocks: int | None = None,
    sim_options: dict[str, Any] | None = None,
) -> list[Path]:
    """Create the sim backend and write ``frames`` captures of its camera, ``interval`` s apart, as a frame folder in ``out_dir``.

    Returns:
        The paths written: ``camera.json``, then each frame's JSON, colour and depth files.

    Raises:
        UsageError: a bad world, renderer, count, interval or option, or ``out_dir`` cannot be made or written.
    """
    from ..recorded_frames import write_camera_file, write_frame  # noqa: PLC0415 - heavy (OpenCV): imported when run

    if world not in WORLDS:
        raise UsageError(f"unknown world {world!r}; expected one of: {', '.join(WORLDS)}")
    if renderer not in RENDERERS:
        raise UsageError(f"unknown renderer {renderer!r}; expected one of: {', '.join(RENDERERS)}")
    if frames < 1:
        raise UsageError(f"--frames must be at least 1, got {frames}")
    if not (math.isfinite(interval) and interval > 0.0):
        raise UsageError(f"--interval must be a positive number of seconds, got {interval}")
    output_directory(out_dir)
    from .factory import create  # noqa: PLC0415 - heavy: imported when run, not when the CLI loads this module

    options: dict[str, Any] = {**(sim_options or {}), "world": world, "seed": seed, "renderer": renderer}
    if n_blocks is not None:
        options["n_blocks"] = n_blocks
    try:
        backend = create(options)
    except ValueError as error:
        raise UsageError(f"backend 'sim': {error}") from None
    try:
        camera_name = next(iter(backend.cameras))
        camera = backend.camera(camera_name)
        source = {"recorder": "clutterbt sim record", "world": world, "seed": seed, "renderer": backend.info()["renderer"], "options": options}
        try:
            paths = [write_camera_file(out_dir, camera_name, camera.intrinsics, getattr(camera, "rgb_intrinsics", None), source)]
            for index in range(frames):
                if index:
                    backend.advance(interval)
                joints: dict[str, float] = {}
                for arm in backend.arms.values():
                    joints.update(arm.state().as_dict())
                paths += write_frame(out_dir, index, camera.capture(), joints)
        except OSError as error:
            raise UsageError(f"cannot write into {out_dir}: {getattr(error, 'strerror', None) or error}") from None
    finally:
        backend.close()
    return paths


class SimCommand:
    """``clutterbt sim``: simulation utilities; subcommands ``snapshot`` and ``record`` (see the module docstring)."""

    name = "sim"
    help = "simulation utilities: 'sim snapshot' writes a scene's colour, depth and segmentation images; 'sim record' a frame folder for the stub drivers"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        sub = parser.add_subparsers(dest="sim_command", metavar="SUBCOMMAND")
        shot = sub.add_parser(
            "snapshot",
            help="capture a generated scene's camera into PNGs and a scene.json",
            description="Capture one frame of a generated scene's camera: colour.png, depth.png (false colour, metres), segmentation.png, scene.json.",
        )
        shot.add_argument("--world", default="bin", metavar="bin|table", help="which world (default bin)")
        shot.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
        shot.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="directory to write into (made if missing)")
        shot.add_argument(
            "--renderer", default="egl", metavar="egl|tiny", help="EGL plugin (falls back to TinyRenderer) or TinyRenderer (default egl)"
        )
        shot.add_argument("--n-blocks", type=int, default=None, metavar="N", help="bin world: number of blocks (default: the scene's, 28)")
        rec = sub.add_parser(
            "record",
            help="record the world camera's RGB-D frames into a frame folder (what the stub drivers play)",
            description="Record frames of a generated scene's camera into a frame folder: camera.json, NNNNNN.json, "
            "NNNNNN.colour.png, NNNNNN.depth.png (16-bit, millimetres). Play them with --backend hiro|mico2 --backend-opt frames=DIR.",
        )
        rec.add_argument("--world", default="bin", metavar="bin|table", help="which world (default bin)")
        rec.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
        rec.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="directory to write into (made if missing)")
        rec.add_argument("--frames", type=int, default=1, metavar="N", help="how many frames (default 1)")
        rec.add_argument("--interval", type=float, default=0.5, metavar="S", help="sim seconds between frames (default 0.5)")
        rec.add_argument(
            "--renderer", default="egl", metavar="egl|tiny", help="EGL plugin (falls back to TinyRenderer) or TinyRenderer (default egl)"
        )
        rec.add_argument("--n-blocks", type=int, default=None, metavar="N", help="bin world: number of blocks (default: the scene's, 28)")
        rec.add_argument("--sim-opt", action="append", metavar="KEY=VALUE", help="another sim option (repeatable), e.g. target=banana")

    def run(self, args: argparse.Namespace) -> int:
        which = getattr(args, "sim_command", None)
        if which == "record":
            paths = record(
                args.world,
                args.seed,
                args.output,
                args.frames,
                args.interval,
                args.renderer,
                args.n_blocks,
                typed_assignments(args.sim_opt, "--sim-opt"),
            )
            print(args.output)
            print(f"{args.frames} frame{'s' if args.frames > 1 else ''}, {len(paths)} files")
            return 0
        if which != "snapshot":
            raise UsageError("clutterbt sim needs a subcommand: snapshot or record (clutterbt sim record --help)")
        for path in snapshot(args.world, args.seed, args.output, args.renderer, args.n_blocks):
            print(path)
        return 0


COMMAND = SimCommand()
"""The object the ``clutterbt.commands`` entry point ``sim`` names."""
