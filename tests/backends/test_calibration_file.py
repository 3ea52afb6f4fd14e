"""Calibration files and the calibration target's description: round trips, clear errors naming the file, the target's frames."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from clutterbt.backends.calibration import FORMAT, VERSION, CalibrationFileError, CameraCalibration, read_calibration, write_calibration
from clutterbt.backends.calibration_target import CALIBRATION_TARGET, CharucoTarget
from clutterbt.backends.frames import axis_angle_matrix

POSE = np.array([[0.0, -1.0, 0.0, 0.45], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.1], [0.0, 0.0, 0.0, 1.0]])


def _tilted(pose: np.ndarray, degrees: float) -> np.ndarray:
    out = pose.copy()
    out[:3, :3] = out[:3, :3] @ axis_angle_matrix(np.array([0.3, -0.5, 0.81]) / np.linalg.norm([0.3, -0.5, 0.81]), math.radians(degrees))
    out[:3, 3] += [0.004, -0.007, 0.011]
    return out


def _calibration() -> CameraCalibration:
    return CameraCalibration(
        camera="overhead",
        T_world_camera=_tilted(POSE, 1.3),
        stamp="2025-06-01T12:00:00Z",
        T_tool_target=CALIBRATION_TARGET.T_tool_target,
        residuals={"reprojection_rms_px": 0.12, "views": [{"view": 0, "corners": 20}]},
        method={"solver": "park + reprojection least squares"},
    )


def test_a_calibration_file_round_trips_exactly(tmp_path: Path) -> None:
    original = _calibration()
    path = write_calibration(tmp_path / "sub" / "cal.json", original)
    back = read_calibration(path)
    assert back.camera == "overhead"
    assert np.array_equal(back.T_world_camera, original.T_world_camera)  # floats written with repr: exact
    assert back.T_tool_target is not None
    assert np.array_equal(back.T_tool_target, original.T_tool_target)
    assert dict(back.residuals) == dict(original.residuals)
    assert dict(back.method) == dict(original.method)
    content = json.loads(path.read_text())
    assert content["format"] == FORMAT
    assert content["version"] == VERSION
    assert '"T_world_camera": [\n    [' in path.read_text()  # one row per line


def test_the_poses_read_are_read_only(tmp_path: Path) -> None:
    back = read_calibration(write_calibration(tmp_path / "cal.json", _calibration()))
    with pytest.raises(ValueError, match="read-only"):
        back.T_world_camera[0, 3] = 1.0


def _write(path: Path, content: object) -> Path:
    path.write_text(json.dumps(content) if not isinstance(content, str) else content)
    return path


def _valid() -> dict[str, object]:
    return json.loads(json.dumps(_calibration().as_json()))


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "not JSON: Expecting property name enclosed in double quotes at line 1"),
        ([1, 2], "must hold a JSON object, got list"),
        ({"camera": "overhead"}, "format must be 'clutterbt-camera-calibration', got None (not a calibration file?)"),
        ({**_valid(), "version": 7}, "version 7 is not supported"),
        ({k: v for k, v in _valid().items() if k not in ("T_world_camera", "stamp")}, "missing keys T_world_camera, stamp"),
        ({**_valid(), "T_world_camera": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "T_world_camera: must be 4 rows of 4 numbers"),
        (
            {**_valid(), "T_world_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, "x"], [0, 0, 0, 1]]},
            "T_world_camera: must be 4 rows of 4 finite numbers, got 'x'",
        ),
        (
            {**_valid(), "T_world_camera": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
            "its rotation (the upper-left 3x3) must be orthonormal",
        ),
        ({**_valid(), "T_world_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]]}, "orthonormal and right-handed"),
        ({**_valid(), "T_world_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]}, "last row must be [0, 0, 0, 1]"),
        ({**_valid(), "T_tool_target": [[1, 0], [0, 1]]}, "T_tool_target: must be 4 rows of 4 numbers"),
        ({**_valid(), "camera": ""}, "camera must be a non-empty name"),
        ({**_valid(), "residuals": [1]}, "residuals must be a JSON object, got list"),
        ({**_valid(), "stamp": 12}, "stamp must be a string, got 12"),
    ],
)
def test_a_bad_calibration_file_is_one_error_naming_it(tmp_path: Path, content: object, message: str) -> None:
    path = _write(tmp_path / "broken.json", content)
    with pytest.raises(CalibrationFileError) as caught:
        read_calibration(path)
    assert str(caught.value).startswith(f"calibration file {path}: ")
    assert message in str(caught.value)
    assert isinstance(caught.value, ValueError)  # a backend factory's ValueError: the executive prints it and exits 2


def test_a_missing_calibration_file_names_it(tmp_path: Path) -> None:
    with pytest.raises(CalibrationFileError, match=r"calibration file .*nowhere\.json: no such file"):
        read_calibration(tmp_path / "nowhere.json")


def test_an_unwritable_calibration_file_names_it(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    with pytest.raises(CalibrationFileError, match="cannot be written"):
        write_calibration(tmp_path / "file" / "cal.json", _calibration())


# -- the target ---------------------------------------------------------------------------------


def test_the_target_s_corners_are_opencv_s() -> None:
    target = CALIBRATION_TARGET
    board = cv2.aruco.CharucoBoard(target.squares, target.square_m, target.marker_m, cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50))
    assert np.allclose(target.corner_points(), np.asarray(board.getChessboardCorners(), dtype=np.float64), atol=1e-7)
    assert target.n_corners == 20


def test_the_target_is_centred_on_the_tool_axis_facing_away_from_the_wrist() -> None:
    target = CALIBRATION_TARGET
    centre = target.T_tool_target @ np.append(target.centre_point(), 1.0)
    assert np.allclose(centre[:3], [0.0, 0.0, target.standoff_m])
    # the printed face's normal (-z of the target) points along the tool's +z, away from the wrist
    assert np.allclose(target.T_tool_target[:3, :3] @ [0.0, 0.0, -1.0], [0.0, 0.0, 1.0])
    assert np.isclose(np.linalg.det(target.T_tool_target[:3, :3]), 1.0)
    plate_centre = target.T_tool_plate[:3, 3]
    assert np.allclose(plate_centre, [0.0, 0.0, target.standoff_m - target.thickness_m / 2.0])  # behind the printed face
    assert target.plate_size_m == pytest.approx((0.23, 0.195, 0.003))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"squares": (1, 5)}, "at least 2 x 2"), ({"marker_m": 0.04}, "marker_m < square_m"), ({"thickness_m": 0.0}, "thickness_m > 0")],
)
def test_a_target_that_cannot_exist_is_refused(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        CharucoTarget(**kwargs)  # type: ignore[arg-type]
