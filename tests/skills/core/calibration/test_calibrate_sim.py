"""The whole calibration on the sim, scored against the sim's known camera pose (within 5 mm and 0.5 degrees), and ``clutterbt calibrate``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from clutterbt.backends.calibration import read_calibration
from clutterbt.backends.calibration_target import CALIBRATION_TARGET
from clutterbt.backends.sim.backend import camera_offset_transform
from clutterbt.backends.sim.camera import SimCamera
from clutterbt.backends.sim.factory import create
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.executive.cli.main import main
from clutterbt.skills.core.calibration.handeye import CalibrationError, pose_difference
from clutterbt.skills.core.calibration.procedure import CalibrationSettings, calibrate_camera
from clutterbt.skills.core.calibration.views import ViewParams

NOMINAL = shipped_workspace("table").camera("overhead").pose()
OFFSET = (-12.0, 7.0, 9.0, 0.8, -1.1, 1.5)
QUICK = CalibrationSettings(n_views=6, seed=1, views=ViewParams(samples=8000))


def _error_mm_deg(estimate: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    moved, turned = pose_difference(truth, estimate)
    return moved * 1000.0, math.degrees(turned)


def test_the_calibration_finds_the_sim_camera_where_it_is() -> None:
    lines: list[str] = []
    with create({"world": "table", "seed": 1, "calibration_target": True}) as backend:
        start = backend.arms["arm"].state().positions
        run = calibrate_camera(backend, "overhead", "arm", CALIBRATION_TARGET, QUICK, progress=lines.append)
        camera = backend.camera("overhead")
        assert isinstance(camera, SimCamera)
        truth = camera.pose_fn()
        assert backend.faults() == []
        assert np.allclose(backend.arms["arm"].state().positions, start, atol=0.02)
    mm, deg = _error_mm_deg(run.solution.T_world_camera, truth)
    assert mm < 5.0
    assert deg < 0.5
    assert len(run.solution.used) >= 5
    assert np.array_equal(run.believed_T_world_camera, NOMINAL)
    tool_mm, tool_deg = _error_mm_deg(run.solution.T_tool_target, CALIBRATION_TARGET.T_tool_target)
    assert tool_mm < 5.0  # the plate is where the target's description mounts it
    assert tool_deg < 0.5
    assert lines[1] == "6 views planned"
    assert lines[-1] == "back at the start"
    summary = run.summary()
    assert summary["views_used"] == len(run.solution.used)
    assert summary["reprojection_rms_px"] < 0.5
    assert [v["view"] for v in summary["views"]] == sorted(v["view"] for v in summary["views"])


def test_no_view_within_reach_is_a_clear_calibration_error() -> None:
    with create({"world": "table", "seed": 1, "calibration_target": True}) as backend:
        settings = CalibrationSettings(n_views=4, views=ViewParams(samples=2000, min_distance_m=1.5, max_distance_m=2.0))
        with pytest.raises(CalibrationError, match=r"no arm configuration shows the target to camera 'overhead' from 1\.5-2 m within 40 deg"):
            calibrate_camera(backend, "overhead", "arm", CALIBRATION_TARGET, settings)
        with pytest.raises(CalibrationError, match=r"no camera 'side' \(cameras: overhead\)"):
            calibrate_camera(backend, "side", "arm", CALIBRATION_TARGET, settings)


def test_clutterbt_calibrate_writes_a_file_the_backend_then_reads(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "overhead.json"
    offset = ",".join(f"{v:g}" for v in OFFSET)
    code = main(
        [
            "calibrate",
            "--backend",
            "sim",
            "--backend-opt",
            "world=table",
            "--backend-opt",
            f"camera_offset={offset}",
            "--views",
            "6",
            "--seed",
            "2",
            "-o",
            str(path),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0, out
    assert "calibrating camera 'overhead' with the target on arm 'arm' (6 views)" in out
    assert f"written: {path}" in out
    calibration = read_calibration(path)
    truth = NOMINAL @ camera_offset_transform(OFFSET)
    mm, deg = _error_mm_deg(calibration.T_world_camera, truth)
    assert mm < 5.0
    assert deg < 0.5
    believed_mm, believed_deg = _error_mm_deg(NOMINAL, truth)
    assert believed_mm > 15.0  # the offset was worth calibrating
    assert believed_deg > 1.5
    content = json.loads(path.read_text())
    assert content["camera"] == "overhead"
    assert content["method"]["backend"]["options"]["camera_offset"] == list(OFFSET)
    assert content["method"]["backend"]["options"]["calibration_target"] is True
    assert content["residuals"]["views_used"] >= 5
    with create({"world": "table", "seed": 2, "camera_offset": offset, "calibration": str(path)}) as calibrated:
        assert np.array_equal(calibrated.cameras["overhead"].capture().T_world_camera, calibration.T_world_camera)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--views", "2"], "--views must be at least 3, got 2"),
        (["--method", "magic"], "unknown --method 'magic'; choose one of park"),
        (["--camera", "side"], "no camera 'side' (cameras: overhead)"),
        (["--arm", "left"], "no arm 'left' (arms: arm)"),
        (["--backend-opt", "world=bin"], "option calibration_target applies to world table only"),
        (["--backend-opt", "world=bin", "--no-target-option"], "give --camera: the workspace has 0 fixed cameras (none)"),
    ],
)
def test_clutterbt_calibrate_rejects_bad_arguments_in_one_line(arguments: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["calibrate", "--backend", "sim", "--backend-opt", "world=table", *arguments])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1
    assert message in err[0]
