"""A camera of recorded frames: in order, stamped now, at the recorded pose; what it gives after the last; a head that moved since."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from clutterbt.backends.camera_model import KINECT_V2_DEPTH
from clutterbt.backends.driver.devicelog import DeviceLog
from clutterbt.backends.driver.recorded import FramesExhausted, RecordedCamera
from clutterbt.backends.recorded_frames import FrameFolder, read_frame_folder, write_camera_file, write_frame
from clutterbt.backends.types import RGBDFrame

from tests.backends.driver.test_devicelog import Events


def _pose(x: float) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = [[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    pose[0, 3] = x
    return pose


@pytest.fixture
def folder(tmp_path: Path) -> FrameFolder:
    write_camera_file(tmp_path, "head", KINECT_V2_DEPTH, None, {})
    for i in range(3):
        depth = np.full((424, 512), 0.8 + 0.1 * i, dtype=np.float32)
        rgb = np.full((424, 512, 3), 40 * i, dtype=np.uint8)
        write_frame(tmp_path, i, RGBDFrame(rgb, depth, KINECT_V2_DEPTH, _pose(0.1 * i), stamp=10.0 + i, camera="head"), {"HEAD_JOINT1": 0.85})
    return read_frame_folder(tmp_path)


def _camera(folder: FrameFolder, after_last: str, joints: dict[str, float] | None = None) -> tuple[RecordedCamera, DeviceLog, list[float]]:
    now = [0.0]
    log = DeviceLog(lambda: now[0])
    camera = RecordedCamera(
        "head", folder, lambda: now[0], log, after_last, carried_by=("HEAD_JOINT1",), joints_now=(lambda: joints) if joints is not None else None
    )
    return camera, log, now


def _depths(camera: RecordedCamera, n: int) -> list[float]:
    return [round(float(camera.capture().depth[0, 0]), 3) for _ in range(n)]


def test_frames_come_in_order_stamped_now_at_their_recorded_pose(folder: FrameFolder) -> None:
    camera, log, now = _camera(folder, "repeat")
    sink = Events()
    log.attach(sink)
    now[0] = 4.5
    frame = camera.capture()
    assert frame.stamp == 4.5
    assert frame.camera == "head"
    np.testing.assert_array_equal(frame.T_world_camera, _pose(0.0))
    frame.rgb[:] = 255  # a new image per capture: the recording is untouched
    assert camera.capture().T_world_camera[0, 3] == pytest.approx(0.1)
    assert int(camera.capture().rgb[0, 0, 0]) == 80
    assert [f["frame"] for k, f in sink.events if k == "command"] == ["000000", "000001", "000002"]
    assert [f["recorded_stamp"] for k, f in sink.events if k == "command"] == [10.0, 11.0, 12.0]


def test_after_the_last_frame_it_repeats_cycles_or_stops(folder: FrameFolder) -> None:
    assert _depths(_camera(folder, "repeat")[0], 5) == [0.8, 0.9, 1.0, 1.0, 1.0]
    assert _depths(_camera(folder, "cycle")[0], 5) == [0.8, 0.9, 1.0, 0.8, 0.9]
    stopping = _camera(folder, "stop")[0]
    assert _depths(stopping, 3) == [0.8, 0.9, 1.0]
    with pytest.raises(FramesExhausted, match=r"camera head: the recording is used up: its 3 frames .* have all been captured \(after_last=stop\)"):
        stopping.capture()


def test_a_head_that_moved_since_the_recording_is_a_fault_and_the_frame_keeps_its_pose(folder: FrameFolder) -> None:
    camera, log, _ = _camera(folder, "repeat", joints={"HEAD_JOINT1": 0.5})
    frame = camera.capture()
    np.testing.assert_array_equal(frame.T_world_camera, _pose(0.0))
    (fault,) = log.take_faults()
    assert fault.code == "frame_pose_mismatch"
    assert fault.message.startswith("frame 000000 was recorded with HEAD_JOINT1 at 0.8500 rad and the joint is at 0.5000 rad")
    still, still_log, _ = _camera(folder, "repeat", joints={"HEAD_JOINT1": 0.855})
    still.capture()
    assert still_log.take_faults() == []
