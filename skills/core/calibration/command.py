"""``clutterbt calibrate``: calibrate a fixed camera against the arm (eye-to-hand) and write the calibration file.

::

    clutterbt calibrate --backend sim --backend-opt world=table [--backend-opt KEY=VALUE ...] [--seed N]
                        [--camera NAME] [--arm NAME] [--views N] [-o FILE] [--method park] [--no-refine]
                        [--no-target-option]

Creates the backend (any registered under ``clutterbt.backends``; options as for ``clutterbt run``),
moves the arm through ``--views`` planned poses showing the calibration target to the camera, and
solves for the camera's pose (:func:`.procedure.calibrate_camera`). Prints each view as it goes,
then a table of the views' residuals and the result: ``T_world_camera`` and how far it is from the
pose the camera's frames carried (the workspace's nominal mount, or the previous calibration).
Writes the calibration file (:mod:`clutterbt.backends.calibration`; default
``calibration-<camera>.json``), which a backend then takes as ``--backend-opt calibration=FILE``.

The target is :data:`~clutterbt.backends.calibration_target.CALIBRATION_TARGET`. The backend is
asked to carry it with the option ``calibration_target=true`` (the sim mounts its plate); give
``--no-target-option`` for a backend that takes no such option (a real arm, the target bolted on by hand).
``--camera`` and ``--arm`` may be left out when the workspace has one fixed camera and the robot one arm.

Exit codes: 0 written; 1 the calibration failed (no usable views, a degenerate motion: the line says
why); 2 bad arguments or options. Registered as the ``calibrate`` command (entry point group
``clutterbt.commands``); this module imports nothing heavy until it runs.
"""

from __future__ import annotations

import argparse
import math
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from clutterbt.executive.errors import UsageError

if TYPE_CHECKING:
    from clutterbt.backends.calibration import CameraCalibration
    from clutterbt.backends.calibration_target import CharucoTarget
    from clutterbt.backends.protocols import RobotBackend

    from .procedure import CalibrationRun

__all__ = ["COMMAND", "CalibrateCommand", "calibration_file_content", "choose_camera_and_arm"]


def choose_camera_and_arm(backend: RobotBackend, camera: str | None, arm: str | None) -> tuple[str, str]:
    """The camera and arm to calibrate with: as given, or the only fixed camera and the only arm; UsageError otherwise."""
    fixed = [m.name for m in backend.workspace.cameras if m.fixed]
    if camera is None:
        if len(fixed) != 1:
            raise UsageError(f"give --camera: the workspace has {len(fixed)} fixed cameras ({', '.join(fixed) or 'none'})")
        camera = fixed[0]
    elif camera not in backend.cameras:
        raise UsageError(f"no camera {camera!r} (cameras: {', '.join(sorted(backend.cameras)) or 'none'})")
    elif camera not in fixed:
        raise UsageError(
            f"camera {camera!r} is not fixed in the workspace: eye-to-hand calibration is for a fixed camera (fixed: {', '.join(fixed) or 'none'})"
        )
    arms = sorted(backend.arms)
    if arm is None:
        if len(arms) != 1:
            raise UsageError(f"give --arm: the robot has {len(arms)} arms ({', '.join(arms)})")
        arm = arms[0]
    elif arm not in backend.arms:
        raise UsageError(f"no arm {arm!r} (arms: {', '.join(arms)})")
    return camera, arm


def calibration_file_content(run: CalibrationRun, backend_info: dict[str, Any], target: CharucoTarget) -> CameraCalibration:
    """The :class:`~clutterbt.backends.calibration.CameraCalibration` of a finished run (stamped now, UTC) with ``target`` described."""
    from clutterbt.backends.calibration import CameraCalibration  # noqa: PLC0415 - loaded when run

    settings = run.settings
    rejected: list[dict[str, Any]] = [{"view": r.index, "reason": r.reason} for r in run.records if r.reason]
    rejected += [{"view": run.view_records[k].index, "reason": reason} for k, reason in run.solution.rejected]
    method = {
        "procedure": "eye-to-hand: ChArUco target on the tool, OpenCV hand-eye closed form, then least squares on the reprojection error",
        "solver": run.solution.method,
        "arm": run.arm,
        "target": {
            "kind": "charuco",
            "squares": list(target.squares),
            "square_m": target.square_m,
            "marker_m": target.marker_m,
            "dictionary": target.dictionary,
            "T_tool_target_nominal": target.T_tool_target.tolist(),
        },
        "views_planned": len(run.records),
        "views_used": [run.view_records[k].index for k in run.solution.used],
        "views_rejected": sorted(rejected, key=lambda e: int(e["view"])),
        "seed": settings.seed,
        "clock_s": round(run.clock_s, 3),
        "believed_T_world_camera": run.believed_T_world_camera.tolist(),
        "backend": backend_info,
    }
    return CameraCalibration(
        camera=run.camera,
        T_world_camera=run.solution.T_world_camera,
        stamp=datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        T_tool_target=run.solution.T_tool_target,
        residuals=run.summary(),
        method=method,
    )


def _print_result(run: CalibrationRun, path: Path) -> None:
    """The rich table of views and the result."""
    import numpy as np  # noqa: PLC0415 - loaded when run
    from rich.console import Console  # noqa: PLC0415
    from rich.table import Table  # noqa: PLC0415

    from .handeye import pose_difference  # noqa: PLC0415

    solution = run.solution
    table = Table(title=f"camera {run.camera!r}: {len(solution.used)} of {len(run.records)} views used ({solution.method})")
    for column in ("view", "corners", "detection px", "reprojection px", "loop mm", "loop deg", "note"):
        table.add_column(column, justify="right" if column not in ("note", "view") else "left")
    residual_of = dict(zip(solution.used, solution.residuals, strict=True))
    outlier_of = dict(solution.rejected)
    rows: list[tuple[int, list[str]]] = []
    for k, record in enumerate(run.view_records):
        r = residual_of.get(k)
        cells = [str(record.index + 1), str(record.corners), f"{record.detection_rms_px:.3f}"]
        cells += (
            [f"{r.reprojection_rms_px:.3f}", f"{r.position_mm:.2f}", f"{r.rotation_deg:.3f}", ""]
            if r is not None
            else ["", "", "", outlier_of.get(k, "")]
        )
        rows.append((record.index, cells))
    rows += [(r.index, [str(r.index + 1), "", "", "", "", "", r.reason]) for r in run.records if r.reason]
    for _, cells in sorted(rows, key=lambda row: row[0]):
        table.add_row(*cells)
    console = Console()
    console.print(table)
    x = solution.T_world_camera
    moved, turned = pose_difference(run.believed_T_world_camera, x)
    lines = []
    with np.printoptions(precision=6, suppress=True):
        lines.append(f"T_world_camera =\n{x}")
    lines.append(
        f"reprojection {solution.reprojection_rms_px:.3f} px RMS, loop {solution.position_rms_mm:.2f} mm / {solution.rotation_rms_deg:.3f} deg RMS; "
        f"rotation between views {', '.join(f'{v:.0f}' for v in solution.spread_deg)} deg RMS about 3 axes"
    )
    lines.append(f"{moved * 1000.0:.1f} mm and {math.degrees(turned):.2f} deg from the pose the camera's frames carried")
    lines.append(f"written: {path}  (use it with --backend-opt calibration={path})")
    for line in lines:
        console.print(line, markup=False, highlight=False, soft_wrap=True)


class CalibrateCommand:
    """``clutterbt calibrate`` (see the module docstring)."""

    name = "calibrate"
    help = "calibrate a fixed camera against the arm (eye-to-hand, a ChArUco target on the tool) and write the calibration file"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--backend", required=True, metavar="NAME", help="the backend to calibrate (e.g. sim)")
        parser.add_argument("--backend-opt", action="append", metavar="KEY=VALUE", help="backend option (repeatable), as for clutterbt run")
        parser.add_argument("--seed", type=int, default=None, help="seed passed to the backend, and of the views drawn (default 0)")
        parser.add_argument("--camera", default=None, metavar="NAME", help="the camera (default: the workspace's only fixed camera)")
        parser.add_argument("--arm", default=None, metavar="NAME", help="the arm carrying the target (default: the robot's only arm)")
        parser.add_argument("--views", type=int, default=12, metavar="N", help="views to plan (default 12; at least 3 must be usable)")
        parser.add_argument(
            "-o", "--output", type=Path, default=None, metavar="FILE", help="calibration file to write (default calibration-<camera>.json)"
        )
        parser.add_argument("--method", default="park", help="OpenCV's closed form: park, tsai, horaud, andreff, daniilidis (default park)")
        parser.add_argument("--no-refine", action="store_true", help="keep the closed form (no least squares on the reprojection error)")
        parser.add_argument(
            "--no-target-option", action="store_true", help="do not pass calibration_target=true to the backend (the target is mounted by hand)"
        )

    def run(self, args: argparse.Namespace) -> int:
        from clutterbt.backends.calibration import CalibrationFileError, write_calibration  # noqa: PLC0415 - loaded when run
        from clutterbt.backends.calibration_target import CALIBRATION_TARGET  # noqa: PLC0415
        from clutterbt.executive.backend import create_backend  # noqa: PLC0415
        from clutterbt.executive.cli.args import typed_assignments  # noqa: PLC0415

        from .handeye import METHODS, CalibrationError  # noqa: PLC0415
        from .procedure import CalibrationSettings, calibrate_camera  # noqa: PLC0415

        if args.views < 3:
            raise UsageError(f"--views must be at least 3, got {args.views}")
        if args.method not in METHODS:
            raise UsageError(f"unknown --method {args.method!r}; choose one of {', '.join(METHODS)}")
        options: dict[str, Any] = typed_assignments(args.backend_opt, "--backend-opt")
        if args.seed is not None:
            options["seed"] = args.seed
        if not args.no_target_option:
            options.setdefault("calibration_target", True)
        backend: Any = create_backend(args.backend, options)
        try:
            for needed in ("arms", "cameras", "workspace", "description"):
                if not hasattr(backend, needed):
                    raise UsageError(f"backend {args.backend!r} has no {needed}: calibration needs a robot backend with an arm and a fixed camera")
            camera, arm = choose_camera_and_arm(backend, args.camera, args.arm)
            settings = CalibrationSettings(n_views=args.views, seed=args.seed or 0, method=args.method, refine=not args.no_refine)
            print(f"calibrating camera {camera!r} with the target on arm {arm!r} ({args.views} views)")
            try:
                run = calibrate_camera(backend, camera, arm, CALIBRATION_TARGET, settings, progress=lambda line: print(f"  {line}"))
            except CalibrationError as error:
                print(f"clutterbt calibrate: failed: {error}", file=sys.stderr)
                return 1
            path = args.output if args.output is not None else Path(f"calibration-{camera}.json")
            try:
                write_calibration(path, calibration_file_content(run, backend.info(), CALIBRATION_TARGET))
            except CalibrationFileError as error:
                raise UsageError(str(error)) from None
            _print_result(run, path)
        finally:
            backend.close()
        return 0


COMMAND = CalibrateCommand()
"""The object the ``clutterbt.commands`` entry point ``calibrate`` names."""
