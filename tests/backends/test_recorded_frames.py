"""The recorded-frame folder: what ``clutterbt sim record`` writes reads back exactly, and every broken folder is one clear error naming its file."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import pytest
from clutterbt.backends.camera_model import KINECT_V2_COLOUR_QHD, KINECT_V2_DEPTH, CameraIntrinsics
from clutterbt.backends.recorded_frames import FrameFolderError, read_frame_folder, write_camera_file, write_frame
from clutterbt.backends.types import RGBDFrame
from clutterbt.executive.backend import create_backend
from clutterbt.executive.errors import UsageError

POSE = np.array([[0.0, -1.0, 0.0, 0.45], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.1], [0.0, 0.0, 0.0, 1.0]])


def _frame(stamp: float, intrinsics: CameraIntrinsics = KINECT_V2_DEPTH, colour: CameraIntrinsics | None = None, seed: int = 0) -> RGBDFrame:
    rng = np.random.default_rng(seed)
    model = colour or intrinsics
    rgb = rng.integers(0, 256, size=(model.height, model.width, 3), dtype=np.uint8)
    depth = rng.uniform(0.6, 1.2, size=(intrinsics.height, intrinsics.width)).astype(np.float32)
    depth[::7, ::5] = np.nan
    return RGBDFrame(rgb=rgb, depth=depth, intrinsics=intrinsics, T_world_camera=POSE, stamp=stamp, camera="head", rgb_intrinsics=colour)


def _folder(path: Path, frames: int = 2, camera: str = "head", colour: CameraIntrinsics | None = None) -> Path:
    write_camera_file(path, camera, KINECT_V2_DEPTH, colour, {"recorder": "test"})
    for i in range(frames):
        write_frame(path, i, _frame(0.5 * i, colour=colour, seed=i), {"HEAD_JOINT1": 0.85})
    return path


def test_a_written_folder_reads_back_exactly(tmp_path: Path) -> None:
    written = [_frame(0.0, seed=0), _frame(0.5, seed=1)]
    write_camera_file(tmp_path, "head", KINECT_V2_DEPTH, None, {"recorder": "test"})
    for i, frame in enumerate(written):
        write_frame(tmp_path, i, frame, {"HEAD_JOINT1": 0.85})
    folder = read_frame_folder(tmp_path, camera="head", depth_size=(512, 424))
    assert folder.camera == "head"
    assert folder.intrinsics == KINECT_V2_DEPTH
    assert folder.rgb_intrinsics is None  # registered
    assert [f.name for f in folder.frames] == ["000000", "000001"]
    for frame, read in zip(written, folder.frames, strict=True):
        np.testing.assert_array_equal(read.rgb, frame.rgb)
        expected = np.round(frame.depth.astype(np.float64) * 1000.0) / 1000.0
        np.testing.assert_allclose(read.depth, expected, atol=1e-6, equal_nan=True)
        assert np.array_equal(np.isnan(read.depth), np.isnan(frame.depth))
        assert np.array_equal(read.T_world_camera, POSE)  # every digit
        assert read.stamp == frame.stamp
        assert dict(read.joints) == {"HEAD_JOINT1": 0.85}


def test_an_unregistered_camera_keeps_its_colour_intrinsics(tmp_path: Path) -> None:
    folder = read_frame_folder(_folder(tmp_path, colour=KINECT_V2_COLOUR_QHD))
    assert folder.rgb_intrinsics == KINECT_V2_COLOUR_QHD
    assert folder.frames[0].rgb.shape == (540, 960, 3)
    rgbd = folder.to_rgbd(folder.frames[0], stamp=3.0, camera="overhead")
    assert rgbd.stamp == 3.0
    assert rgbd.rgb_intrinsics == KINECT_V2_COLOUR_QHD


def test_sim_record_writes_a_folder_the_drivers_read(bin_frames: Path, table_frames: Path) -> None:
    head = read_frame_folder(bin_frames, camera="head", depth_size=(512, 424))
    assert len(head.frames) == 2
    assert head.rgb_intrinsics is None
    assert head.source["recorder"] == "clutterbt sim record"
    assert head.frames[1].stamp > head.frames[0].stamp
    assert {"HEAD_JOINT0", "HEAD_JOINT1", "CHEST_JOINT0"} <= set(head.frames[0].joints)
    overhead = read_frame_folder(table_frames, camera="overhead", depth_size=(512, 424))
    assert overhead.rgb_intrinsics is not None
    assert overhead.frames[0].rgb.shape == (540, 960, 3)
    assert np.isfinite(overhead.frames[0].depth).mean() > 0.5


def _rewrite_json(path: Path, change: Callable[[dict[str, object]], None]) -> None:
    content = json.loads(path.read_text())
    change(content)
    path.write_text(json.dumps(content))


def _break_missing_camera(folder: Path) -> str:
    (folder / "camera.json").unlink()
    return "camera.json: missing"


def _break_truncated_json(folder: Path) -> str:
    path = folder / "000001.json"
    path.write_text(path.read_text()[:40])
    return "000001.json: not JSON (truncated?)"


def _break_unit(folder: Path) -> str:
    _rewrite_json(folder / "camera.json", lambda c: c.update(depth_unit="m"))
    return "camera.json: depth_unit must be 'mm'"


def _break_missing_pose(folder: Path) -> str:
    _rewrite_json(folder / "000001.json", lambda c: c.pop("T_world_camera"))
    return "000001.json: missing pose: no T_world_camera"


def _break_pose_not_rigid(folder: Path) -> str:
    _rewrite_json(folder / "000000.json", lambda c: c.update(T_world_camera=(2.0 * POSE).tolist()))
    return "000000.json: T_world_camera: its last row must be [0, 0, 0, 1]"


def _break_stamps(folder: Path) -> str:
    _rewrite_json(folder / "000001.json", lambda c: c.update(stamp=-1.0))
    return "000001.json: stamp -1.0 s is not after the previous frame's (0.0 s)"


def _break_truncated_png(folder: Path) -> str:
    path = folder / "000001.depth.png"
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return "000001.depth.png: truncated"


def _break_missing_png(folder: Path) -> str:
    (folder / "000000.colour.png").unlink()
    return "000000.colour.png: missing"


def _break_colour_size(folder: Path) -> str:
    cv2.imwrite(str(folder / "000001.colour.png"), np.zeros((240, 320, 3), dtype=np.uint8))
    return "000001.colour.png: colour is 320 x 240, the camera's colour is 512 x 424"


def _break_depth_bits(folder: Path) -> str:
    cv2.imwrite(str(folder / "000000.depth.png"), np.full((424, 512), 90, dtype=np.uint8))
    return "000000.depth.png: depth must be a 16-bit, 1-channel PNG in millimetres, this one is 8-bit, 1-channel"


def _break_depth_metres(folder: Path) -> str:
    cv2.imwrite(str(folder / "000001.depth.png"), np.full((424, 512), 1, dtype=np.uint16))  # 1 (m), not 1000 (mm)
    return "000001.depth.png: depth in the wrong unit? the median of its valid pixels is 1, expected millimetres"


def _break_no_frames(folder: Path) -> str:
    for path in folder.glob("00000*"):
        path.unlink()
    return ": no frames"


BROKEN = [
    _break_missing_camera,
    _break_truncated_json,
    _break_unit,
    _break_missing_pose,
    _break_pose_not_rigid,
    _break_stamps,
    _break_truncated_png,
    _break_missing_png,
    _break_colour_size,
    _break_depth_bits,
    _break_depth_metres,
    _break_no_frames,
]


@pytest.mark.parametrize("damage", BROKEN, ids=[b.__name__.removeprefix("_break_") for b in BROKEN])
def test_a_broken_folder_is_one_error_naming_its_file(tmp_path: Path, damage: Callable[[Path], str]) -> None:
    folder = _folder(tmp_path / "frames")
    expected = damage(folder)
    with pytest.raises(FrameFolderError) as raised:
        read_frame_folder(folder, camera="head", depth_size=(512, 424))
    message = str(raised.value)
    assert expected in message
    assert message.startswith(str(folder))  # the file (or the folder) comes first
    assert "\n" not in message


def test_frames_of_another_camera_or_size_are_refused(tmp_path: Path) -> None:
    folder = _folder(tmp_path)
    with pytest.raises(FrameFolderError, match="taken with camera 'head', this backend's camera is 'overhead'"):
        read_frame_folder(folder, camera="overhead")
    with pytest.raises(FrameFolderError, match=r"depth is 512 x 424: the backend's camera gives 640 x 480"):
        read_frame_folder(folder, depth_size=(640, 480))


def test_a_driver_given_a_broken_folder_stops_before_anything_runs(tmp_path: Path) -> None:
    folder = _folder(tmp_path / "frames")
    _break_depth_metres(folder)
    with pytest.raises(UsageError) as raised:
        create_backend("hiro", {"frames": str(folder)})
    assert str(raised.value).startswith(f"backend 'hiro': {folder / '000001.depth.png'}: depth in the wrong unit?")
    with pytest.raises(
        UsageError, match=r"backend 'mico2': .*camera\.json: the frames were taken with camera 'head', this backend's camera is 'overhead'"
    ):
        create_backend("mico2", {"frames": str(folder)})
    with pytest.raises(UsageError, match="backend 'hiro': option frames is required"):
        create_backend("hiro", {})
