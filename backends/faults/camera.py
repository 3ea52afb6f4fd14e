"""A camera behind the fault injector: dropped, empty, black, stale or wrongly sized frames."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..camera_model import CameraIntrinsics
from ..errors import CameraError
from ..protocols import Camera
from ..types import RGBDFrame
from .injector import Injector

__all__ = ["FaultyCamera", "shrink"]


def shrink(frame: RGBDFrame, scale: float) -> RGBDFrame:
    """``frame`` subsampled to about ``scale`` of its size, its pinhole model scaled with it (a self-consistent frame of the wrong size)."""
    step = max(2, round(1.0 / scale))

    def scaled(model: CameraIntrinsics, height: int, width: int) -> CameraIntrinsics:
        return CameraIntrinsics(width, height, model.fx / step, model.fy / step, model.cx / step, model.cy / step)

    rgb = np.ascontiguousarray(frame.rgb[::step, ::step])
    depth = np.ascontiguousarray(frame.depth[::step, ::step])
    intrinsics = scaled(frame.intrinsics, *depth.shape)
    rgb_model = None if frame.rgb_intrinsics is None else scaled(frame.rgb_intrinsics, *rgb.shape[:2])
    return replace(frame, rgb=rgb, depth=depth, intrinsics=intrinsics, rgb_intrinsics=rgb_model)


class FaultyCamera:
    """A :class:`~clutterbt.backends.protocols.Camera` whose captures may be faulty (see :data:`~.classes.FAULT_CLASSES`).

    Args:
        inner: the wrapped camera.
        injector: decides the faults.
    """

    def __init__(self, inner: Camera, injector: Injector) -> None:
        self.inner = inner
        self._injector = injector
        self._last: RGBDFrame | None = None

    @property
    def name(self) -> str:
        return self.inner.name

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self.inner.intrinsics

    def capture(self) -> RGBDFrame:
        name = self.inner.name
        self._injector.guard(name, "capture")
        spec = self._injector.strike("capture", name)
        if spec is not None and spec.fault == "frame_dropped":
            raise CameraError(f"camera {name} delivered no frame (injected frame_dropped)")
        if spec is not None and spec.fault == "frame_stale" and self._last is not None:
            # An old frame from the driver's buffer: the last one delivered, stamped `age` s ago.
            return replace(self._last, stamp=self._injector.now() - spec.params["age"])
        frame = self.inner.capture()
        self._last = frame
        if spec is None:
            return frame
        if spec.fault == "depth_nan":
            return replace(frame, depth=np.full_like(frame.depth, np.nan))
        if spec.fault == "rgb_black":
            return replace(frame, rgb=np.zeros_like(frame.rgb))
        if spec.fault == "frame_stale":
            return replace(frame, stamp=self._injector.now() - spec.params["age"])
        if spec.fault == "frame_wrong_size":
            return shrink(frame, spec.params["scale"])
        return frame
