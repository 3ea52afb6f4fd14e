"""The sim's calibration options: the target plate, the camera mounted off its nominal pose, and a calibration file read back."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pybullet as p
import pytest
from clutterbt.backends.calibration import CameraCalibration, write_calibration
from clutterbt.backends.calibration_target import CALIBRATION_TARGET
from clutterbt.backends.frames import invert
from clutterbt.backends.sim.backend import SimBackend, SimOptions, camera_offset_transform
from clutterbt.backends.sim.camera import SimCamera
from clutterbt.backends.sim.factory import create, parse_options
from clutterbt.backends.sim.render import RendererName
from clutterbt.backends.types import ActionStatus
from clutterbt.backends.workspace import shipped_workspace
from clutterbt.executive.cli.main import main
from clutterbt.skills.core.calibration.detect import detect_target
from clutterbt.skills.core.calibration.handeye import pose_difference

from tests.backends.simtools import smooth_move

Array = npt.NDArray[np.float64]

VIEW_Q = np.array([-0.16, 2.71, 5.07, 4.33, 3.84, -1.31])
"""A MICO2 configuration holding the target up to the overhead camera, 0.46 m from it, 34 degrees to the line of sight."""

OFFSET = (5.0, -3.0, 8.0, 0.5, -0.3, 1.0)
NOMINAL = shipped_workspace("table").camera("overhead").pose()


def _overhead(backend: SimBackend) -> SimCamera:
    camera = backend.camera("overhead")
    assert isinstance(camera, SimCamera)
    return camera


def _hold(backend: SimBackend, q: Array) -> None:
    """Put the arm at ``q`` at once (joints reset, no motion), for the camera tests."""
    arm = backend.arms["arm"]
    backend.robot.reset_joints(backend.robot.joint_indices(arm.joint_names), q, np.zeros(len(q)))


# -- options --------------------------------------------------------------------------------------


def test_the_calibration_options_are_off_by_default_and_leave_the_options_record_unchanged() -> None:
    options = parse_options({"world": "table"})
    assert (options.calibration_target, options.camera_offset, options.calibration) == (None, None, None)
    assert set(options.as_dict()) == {
        "world",
        "seed",
        "gui",
        "renderer",
        "physics_hz",
        "solver_iterations",
        "early_sleep",
        "freeze_far",
        "coast",
        "physics",
    }
    assert parse_options({"world": "table", "calibration_target": "false"}) == SimOptions(world="table")


def test_the_calibration_options_parse_as_typed_on_a_command_line() -> None:
    options = parse_options({"world": "table", "calibration_target": "yes", "camera_offset": "5, -3,8 0.5,-0.3,1", "calibration": " cal.json "})
    assert options.calibration_target is True
    assert options.camera_offset == OFFSET
    assert options.calibration == "cal.json"
    assert parse_options({"world": "table", "camera_offset": [5, -3, 8, 0.5, -0.3, 1]}).camera_offset == OFFSET
    assert "camera_offset" in options.as_dict()


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"camera_offset": "1,2,3"}, "option camera_offset must be 6 numbers x,y,z,rx,ry,rz"),
        ({"camera_offset": "1,2,3,4,5,x"}, "must be 6 numbers"),
        ({"camera_offset": "101,0,0,0,0,0"}, "each within 100"),
        ({"camera_offset": "0,0,0,0,0,11"}, "each within 10"),
        ({"camera_offset": 3}, "must be 6 numbers"),
        ({"calibration": ""}, "option calibration must be a file path"),
        ({"calibration_target": "maybe"}, "option calibration_target must be a boolean"),
        ({"world": "bin", "calibration_target": True}, "option calibration_target applies to world table only"),
    ],
)
def test_bad_calibration_options_are_value_errors_naming_the_option(options: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        parse_options({"world": "table", **options})


def test_camera_offset_transform_is_in_the_nominal_optical_frame() -> None:
    along_axis = camera_offset_transform((0.0, 0.0, 10.0, 0.0, 0.0, 0.0))
    assert np.allclose(along_axis, np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.01], [0, 0, 0, 1]]))
    about_axis = camera_offset_transform((0.0, 0.0, 0.0, 0.0, 0.0, 1.0))
    assert math.degrees(math.atan2(about_axis[1, 0], about_axis[0, 0])) == pytest.approx(1.0)
    moved, turned = pose_difference(np.eye(4), camera_offset_transform(OFFSET))
    assert moved == pytest.approx(math.sqrt(25 + 9 + 64) / 1000.0)
    assert math.degrees(turned) == pytest.approx(math.sqrt(0.25 + 0.09 + 1.0))


# -- the plate --------------------------------------------------------------------------------------


@pytest.mark.parametrize("renderer", ["egl", "tiny"])
def test_the_plate_is_drawn_where_the_tool_holds_it_and_detected_there(renderer: RendererName) -> None:
    with create({"world": "table", "seed": 1, "calibration_target": True, "renderer": renderer}) as backend:
        plate = backend.calibration_plate
        assert plate is not None
        _hold(backend, VIEW_Q)
        camera = _overhead(backend)
        frame = camera.capture()
        assert frame.rgb_intrinsics is not None
        found = detect_target(frame.rgb, frame.rgb_intrinsics, CALIBRATION_TARGET)
        assert found.detection is not None, found.reason
        assert len(found.detection.ids) == CALIBRATION_TARGET.n_corners
        truth = invert(camera.pose_fn()) @ backend.arms["arm"].tool_pose() @ CALIBRATION_TARGET.T_tool_target
        moved, turned = pose_difference(truth, found.detection.T_camera_target)
        assert moved < 0.002
        assert math.degrees(turned) < 0.5
        assert found.detection.rms_px < 0.5
        assert np.allclose(plate.pose(), backend.arms["arm"].tool_pose() @ CALIBRATION_TARGET.T_tool_plate)


def test_the_plate_is_visual_only() -> None:
    with create({"world": "table", "seed": 1, "calibration_target": True}) as backend:
        plate = backend.calibration_plate
        assert plate is not None
        assert p.getCollisionShapeData(plate.body_id, -1, physicsClientId=backend.client_id) == ()
        assert p.getDynamicsInfo(plate.body_id, -1, physicsClientId=backend.client_id)[0] == 0.0
        assert all(plate.body_id != o.body_id for o in backend.scene.objects)


def _episode(backend: SimBackend) -> tuple[Array, Array]:
    arm = backend.arms["arm"]
    q0 = arm.state().positions
    handle = arm.execute(smooth_move(arm.joint_names, q0, q0 + np.array([0.3, -0.2, 0.2, 0.3, -0.3, 0.4]), arm.limits))
    backend.advance(2.0)
    assert handle.status() is ActionStatus.SUCCEEDED
    assert backend.gripper is not None
    closing = backend.gripper.close()
    backend.advance(3.0)
    assert closing.status().done
    joints = np.concatenate([arm.state().positions, arm.state().velocities])
    poses = np.array([np.concatenate(p.getBasePositionAndOrientation(o.body_id, physicsClientId=backend.client_id)) for o in backend.scene.objects])
    return joints, poses


def test_carrying_the_plate_changes_nothing_in_the_physics() -> None:
    runs = []
    for options in ({}, {"calibration_target": True, "camera_offset": OFFSET}):
        with create({"world": "table", "seed": 4, "renderer": "tiny", "coast": False, **options}) as backend:
            runs.append(_episode(backend))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


# -- the camera off its mount, and calibrated ------------------------------------------------------


def _table_heights(backend: SimBackend) -> Array:
    """World z (N,) of the depth frame's table pixels (found with the segmentation: ground truth, for the test), m."""
    camera = _overhead(backend)
    frame = camera.capture(with_segmentation=True)
    seg = camera.last_segmentation()
    assert seg is not None
    table = seg == backend.scene.static_bodies[0]
    points = frame.points_camera()[table & np.isfinite(frame.depth)]
    world = points @ frame.T_world_camera[:3, :3].T + frame.T_world_camera[:3, 3]
    return np.asarray(world[:, 2], dtype=np.float64)


def test_an_offset_camera_renders_from_its_true_pose_and_reports_the_nominal_one() -> None:
    with create({"world": "table", "seed": 2, "camera_offset": OFFSET}) as backend:
        camera = _overhead(backend)
        assert np.allclose(camera.pose_fn(), NOMINAL @ camera_offset_transform(OFFSET))
        assert np.array_equal(camera.capture().T_world_camera, NOMINAL)
        assert np.array_equal(backend.workspace.camera("overhead").pose(), NOMINAL)
        heights = _table_heights(backend)
    # believed at its nominal pose, the camera sees the table 1.2 degrees tilted and 8 mm off: up to ~2 cm out at the edges
    assert np.percentile(np.abs(heights), 95) > 0.008


def test_a_calibrated_camera_s_frames_carry_the_calibrated_pose_and_the_table_lands_at_its_height(tmp_path: Path) -> None:
    true_pose = NOMINAL @ camera_offset_transform(OFFSET)
    path = write_calibration(tmp_path / "cal.json", CameraCalibration(camera="overhead", T_world_camera=true_pose, stamp="2025-06-01T12:00:00Z"))
    with create({"world": "table", "seed": 2, "camera_offset": OFFSET, "calibration": str(path)}) as backend:
        frame = _overhead(backend).capture()
        assert np.allclose(frame.T_world_camera, true_pose, atol=1e-15)
        assert np.allclose(backend.workspace.camera("overhead").pose(), true_pose, atol=1e-15)
        heights = _table_heights(backend)
    top = shipped_workspace("table").table.top_z
    assert abs(float(np.median(heights)) - top) < 0.001
    assert np.percentile(np.abs(heights - top), 95) < 0.006  # the depth noise: sigma 2.4 mm at 1.1 m


def test_a_calibration_alone_changes_only_the_pose_the_frames_carry(tmp_path: Path) -> None:
    shifted = NOMINAL.copy()
    shifted[:3, 3] += [0.01, 0.0, 0.0]
    path = write_calibration(tmp_path / "cal.json", CameraCalibration(camera="overhead", T_world_camera=shifted, stamp="2025-06-01T12:00:00Z"))
    with (
        create({"world": "table", "seed": 2}) as plain,
        create({"world": "table", "seed": 2, "calibration": str(path), "renderer": "tiny"}) as calibrated,
    ):
        a, b = _overhead(plain), _overhead(calibrated)
        assert np.array_equal(a.pose_fn(), b.pose_fn())  # renders from the same (nominal, true) pose
        assert np.array_equal(b.capture().T_world_camera, shifted)


def test_a_bad_calibration_file_stops_the_backend_with_a_line_naming_it(tmp_path: Path) -> None:
    missing = tmp_path / "missing.json"
    with pytest.raises(ValueError, match=rf"calibration file {missing}: no such file"):
        create({"world": "table", "calibration": str(missing)})
    corrupted = tmp_path / "corrupted.json"
    corrupted.write_text('{"format": "clutterbt-camera-calibration", "version": 1, "camera": "overhead", "T_world_camera": [[1, 0]')
    with pytest.raises(ValueError, match=rf"calibration file {corrupted}: not JSON"):
        create({"world": "table", "calibration": str(corrupted)})
    elsewhere = write_calibration(tmp_path / "head.json", CameraCalibration(camera="head", T_world_camera=np.eye(4), stamp="2025-06-01T12:00:00Z"))
    with pytest.raises(ValueError, match=r"camera 'head' is not a fixed camera of the table world \(fixed cameras: overhead\)"):
        create({"world": "table", "calibration": str(elsewhere)})


def test_the_cli_reports_a_bad_calibration_file_in_one_line_with_exit_code_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "missing.json"
    code = main(["run", "demo", "--backend", "sim", "--backend-opt", "world=table", "--backend-opt", f"calibration={missing}", "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1] == f"clutterbt: error: backend 'sim': calibration file {missing}: no such file"
