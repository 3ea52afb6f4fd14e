"""A camera that plays recorded frames: what a stub driver has instead of its Kinect.

:class:`RecordedCamera` implements :class:`clutterbt.backends.protocols.Camera` over a checked
:class:`~clutterbt.backends.recorded_frames.FrameFolder`. Each ``capture()`` returns the next
recorded frame, in the order of their numbers, stamped with the driver's clock (as a live camera's
frame is stamped when it is taken; the recorded stamp is in the capture's event) and carrying its
recorded pose: the image and the pose it was taken from belong together.

When the tree captures more often than there are frames (``after_last``):

- ``repeat`` (the default): the last frame again, every time: the camera sees the scene as it
  was last recorded (a dry run checks the commands, and a tree that perceives after each action
  sees no change and acts on the same scene again, up to its own limits);
- ``cycle``: from the first frame again;
- ``stop``: :class:`FramesExhausted`, which ends the run saying the recording is used up.

A camera carried by a moving link (the HIRO's head camera) compares, at each capture, the joints
that move it with the ones recorded with the frame: more than :data:`POSE_JOINT_TOLERANCE` apart,
the frame's pose is no longer where the camera is, and a ``frame_pose_mismatch`` fault says so
(the frame still carries its recorded pose, which is where its image was taken from).

Every capture is a ``command`` event of the camera (``what: capture``, the frame's name, its
recorded stamp, whether it repeats one).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from ..camera_model import CameraIntrinsics
from ..recorded_frames import FrameFolder, RecordedFrame
from ..types import RGBDFrame
from .devicelog import DeviceLog

__all__ = ["AFTER_LAST", "POSE_JOINT_TOLERANCE", "FramesExhausted", "RecordedCamera"]

AFTER_LAST: tuple[str, ...] = ("repeat", "cycle", "stop")
"""What a capture after the last recorded frame gives (the first is the default)."""

POSE_JOINT_TOLERANCE = 0.01
"""How far (rad) the joints carrying a camera may be from the frame's recorded ones before its pose is called stale."""


class FramesExhausted(RuntimeError):
    """Every recorded frame has been captured and ``after_last`` is ``stop``."""


class RecordedCamera:
    """A camera playing a frame folder (see the module docstring).

    Args:
        name: the camera's name (the backend's ``cameras`` key, the frames' ``camera``).
        folder: the checked frames.
        clock: the driver's clock, s (each frame's stamp).
        log: the driver's device log (captures, faults).
        after_last: ``repeat``, ``cycle`` or ``stop``.
        pose: the 4x4 pose to report for a frame (a fixed camera's mount); None: the frame's recorded pose.
        carried_by: the joints that move the camera (a head's), compared with each frame's recorded ones.
        joints_now: () -> the robot's joints now, by name (needed with ``carried_by``).
    """

    def __init__(
        self,
        name: str,
        folder: FrameFolder,
        clock: Callable[[], float],
        log: DeviceLog,
        after_last: str = "repeat",
        pose: NDArray[np.float64] | None = None,
        carried_by: Sequence[str] = (),
        joints_now: Callable[[], Mapping[str, float]] | None = None,
    ) -> None:
        if after_last not in AFTER_LAST:
            raise ValueError(f"after_last must be one of {', '.join(AFTER_LAST)}, got {after_last!r}")
        self._name = name
        self._folder = folder
        self._clock = clock
        self._log = log
        self._after_last = after_last
        self._pose = None if pose is None else np.array(pose, dtype=np.float64)
        self._carried_by = tuple(carried_by)
        self._joints_now = joints_now
        self.captures = 0
        """How many frames have been captured."""

    @property
    def name(self) -> str:
        """The camera's name."""
        return self._name

    @property
    def intrinsics(self) -> CameraIntrinsics:
        """The depth image's pinhole model (the recording's)."""
        return self._folder.intrinsics

    def capture(self) -> RGBDFrame:
        """The next recorded frame, stamped now (see the module docstring).

        Raises:
            FramesExhausted: every frame has been captured and ``after_last`` is ``stop``.
        """
        frames = self._folder.frames
        count = len(frames)
        if self.captures >= count and self._after_last == "stop":
            raise FramesExhausted(
                f"camera {self._name}: the recording is used up: its {count} frame{'s' if count > 1 else ''} ({self._folder.path}) "
                "have all been captured (after_last=stop)"
            )
        index = self.captures % count if self._after_last == "cycle" else min(self.captures, count - 1)
        frame = frames[index]
        again = self.captures >= count
        self.captures += 1
        self._log.command(self._name, "capture", frame=frame.name, recorded_stamp=frame.stamp, again=again)
        self._check_pose(frame)
        rgbd = self._folder.to_rgbd(frame, self._clock(), self._name, self._pose)
        # a new image per capture, as a live camera gives (the recording's arrays are read-only)
        return RGBDFrame(
            rgb=rgbd.rgb.copy(),
            depth=rgbd.depth.copy(),
            intrinsics=rgbd.intrinsics,
            T_world_camera=rgbd.T_world_camera,
            stamp=rgbd.stamp,
            camera=rgbd.camera,
            rgb_intrinsics=rgbd.rgb_intrinsics,
        )

    def _check_pose(self, frame: RecordedFrame) -> None:
        if not self._carried_by or self._joints_now is None or not frame.joints:
            return
        now = self._joints_now()
        for joint in self._carried_by:
            if joint in frame.joints and joint in now and abs(now[joint] - frame.joints[joint]) > POSE_JOINT_TOLERANCE:
                self._log.fault(
                    self._name,
                    "frame_pose_mismatch",
                    f"frame {frame.name} was recorded with {joint} at {frame.joints[joint]:.4f} rad and the joint is at {now[joint]:.4f} rad: "
                    "the frame carries its recorded pose, not where the camera is now",
                )
                return
