"""Whether a captured frame can be used at all: what a perception node checks before it looks at one.

A camera can drop a frame (:class:`~clutterbt.backends.errors.CameraError`), deliver one with no
depth, a black colour image, an old one (its stamp from before the robot last moved), or one of
another size than the camera's model. Each is a reason for the node to fail (and the tree to
capture again, within its bound), never something perception should try to make sense of.
"""

from __future__ import annotations

from clutterbt.backends.errors import CameraError
from clutterbt.backends.protocols import Camera
from clutterbt.backends.types import RGBDFrame

__all__ = ["BLACK_LEVEL", "MAX_FRAME_AGE_S", "MIN_VALID_DEPTH", "checked_capture", "frame_problem"]

MAX_FRAME_AGE_S = 1.0
"""A frame stamped more than this before now is stale, s (a capture is immediate; a Kinect streams at 30 Hz)."""

MIN_VALID_DEPTH = 0.05
"""Least fraction of depth pixels measured: a bin or a table scene measures more than 80 %."""

BLACK_LEVEL = 8
"""A colour image whose brightest channel value is below this is black (0..255)."""


def frame_problem(frame: RGBDFrame, camera: Camera, now: float, max_age: float = MAX_FRAME_AGE_S) -> str:
    """Why ``frame`` from ``camera`` cannot be used at ``now`` (clock s), or an empty string when it can."""
    model = camera.intrinsics
    if (frame.intrinsics.width, frame.intrinsics.height) != (model.width, model.height):
        return f"a frame of the wrong size: {frame.intrinsics.width}x{frame.intrinsics.height}, the camera's model is {model.width}x{model.height}"
    if frame.valid_fraction() < MIN_VALID_DEPTH:
        return f"no depth: {100 * frame.valid_fraction():.0f} % of the pixels measured"
    if int(frame.rgb.max(initial=0)) < BLACK_LEVEL:
        return "the colour image is black"
    age = now - frame.stamp
    if age > max_age:
        return f"a stale frame: taken {age:.1f} s ago"
    return ""


def checked_capture(camera: Camera, now: float, max_age: float = MAX_FRAME_AGE_S) -> tuple[RGBDFrame | None, str]:
    """A capture from ``camera`` and :func:`frame_problem`'s verdict: ``(frame, "")``, or ``(None, "camera NAME: why")``."""
    try:
        frame = camera.capture()
    except CameraError as error:
        return None, f"camera {camera.name}: no frame: {error}"
    problem = frame_problem(frame, camera, now, max_age)
    return (None, f"camera {camera.name}: {problem}") if problem else (frame, "")
