"""Recorded RGB-D frames: the folder format a camera's frames are kept in, and the reader that checks it.

No Kinect is attached to a stub driver, so it takes its frames from a folder (``--backend-opt
frames=DIR``); ``clutterbt sim record`` writes one from the simulation, and frames from a real
camera can be dropped in, in the same layout::

    DIR/camera.json          the camera, once
    DIR/000000.json          frame 0: its stamp and pose (and optionally the robot's joints)
    DIR/000000.colour.png    frame 0's colour: 8-bit, 3 channels (RGB as any PNG viewer shows it)
    DIR/000000.depth.png     frame 0's depth: 16-bit, 1 channel, millimetres along the optical axis, 0 = no measurement
    DIR/000001.json ...      the next frames, in the order of their numbers

``camera.json``::

    {"format": "clutterbt-rgbd-frames", "version": 1,
     "camera": "head",                         # the backend camera they stand for
     "depth_unit": "mm",                       # as the Kinect gives it; nothing else is accepted
     "depth": {"width": 512, "height": 424, "fx": 362.0, "fy": 367.2, "cx": 255.5, "cy": 211.5},   # pixels
     "colour": null,                           # null: registered (colour pixel for pixel on depth); else its intrinsics
     "source": {...}}                          # free-form: who recorded it (the sim writes its world and seed)

``NNNNNN.json``::

    {"stamp": 12.35,                           # when it was taken, s on the recorder's clock; increasing
     "T_world_camera": [[...], [...], [...], [0, 0, 0, 1]],   # the optical frame (z forward, x right, y down) in the world, m
     "joints": {"HEAD_JOINT0": 0.0, ...}}      # optional: the robot's joints when it was taken, rad

What a pose means: where the camera's optical frame was, in the world, when that frame was taken
(for a camera on a moving head, its head's pose then; for a fixed camera, its calibrated mount).
A frame's image and pose belong together, so a backend reports the recorded pose with the frame.

:func:`read_frame_folder` reads and checks everything before anything runs. A missing or truncated
file, a JSON file that does not parse, a missing pose or stamp, a pose that is not rigid, an image
of the wrong size, bit depth or channel count, depth in another unit (its valid pixels' median
outside :data:`DEPTH_MEDIAN_RANGE_MM`) is a :class:`FrameFolderError` naming the file:
``frames/000002.depth.png: depth must be a 16-bit PNG in millimetres, this one is 8-bit``.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .calibration import parse_rigid_pose
from .camera_model import CameraIntrinsics
from .types import RGBDFrame

__all__ = [
    "CAMERA_FILE",
    "DEPTH_MEDIAN_RANGE_MM",
    "FORMAT",
    "VERSION",
    "FrameFolder",
    "FrameFolderError",
    "RecordedFrame",
    "read_frame_folder",
    "write_camera_file",
    "write_frame",
]

FloatArray = NDArray[np.float64]

FORMAT = "clutterbt-rgbd-frames"
"""``camera.json``'s ``format``."""

VERSION = 1
"""The version this module reads and writes."""

CAMERA_FILE = "camera.json"
"""The camera's file in a frame folder."""

DEPTH_MEDIAN_RANGE_MM = (100, 8000)
"""The median of a depth image's valid pixels must lie in this range (mm) for it to be millimetres.

A Kinect V2 measures 500-4500 mm; depth written in metres (medians of 0-5) or in tenths of a
millimetre (medians of 5000-45000 for the shipped scenes, which are 0.8-1.1 m away) falls outside.
"""

_FRAME_JSON = re.compile(r"^(\d+)\.json$")
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_END = b"IEND\xaeB`\x82"


class FrameFolderError(ValueError):
    """A frame folder that cannot be used; the message starts with the file it is about."""

    def __init__(self, path: str | Path, message: str) -> None:
        self.path = str(path)
        self.message = message
        super().__init__(f"{path}: {message}")


@dataclass(frozen=True, eq=False)
class RecordedFrame:
    """One recorded frame.

    Attributes:
        name: its number as in its file names (``000003``).
        rgb: colour, uint8 (H_rgb, W_rgb, 3), RGB.
        depth: depth along the optical axis, float32 m (H, W), NaN where there was no measurement.
        T_world_camera: 4x4 float64 pose of the optical frame in the world when it was taken (read-only).
        stamp: when it was taken, s on the recorder's clock.
        joints: the robot's joint positions when it was taken, rad (m), by name; empty when not recorded.
    """

    name: str
    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    T_world_camera: FloatArray
    stamp: float
    joints: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class FrameFolder:
    """A checked frame folder (see the module docstring).

    Attributes:
        path: the folder.
        camera: the camera they were taken with (``camera.json``'s name).
        intrinsics: the depth image's pinhole model.
        rgb_intrinsics: the colour image's, or None when registered (the same as ``intrinsics``).
        frames: the frames, in the order of their numbers (at least one).
        source: ``camera.json``'s free-form ``source``.
    """

    path: Path
    camera: str
    intrinsics: CameraIntrinsics
    rgb_intrinsics: CameraIntrinsics | None
    frames: tuple[RecordedFrame, ...]
    source: Mapping[str, Any] = field(default_factory=dict)

    def to_rgbd(self, frame: RecordedFrame, stamp: float, camera: str, T_world_camera: FloatArray | None = None) -> RGBDFrame:  # noqa: N803
        """``frame`` as a contract :class:`~.types.RGBDFrame` from ``camera``, stamped ``stamp`` (the capturing clock's), posed at its recorded pose unless given."""
        pose = frame.T_world_camera if T_world_camera is None else T_world_camera
        return RGBDFrame(
            rgb=frame.rgb,
            depth=frame.depth,
            intrinsics=self.intrinsics,
            T_world_camera=np.array(pose, dtype=np.float64),
            stamp=stamp,
            camera=camera,
            rgb_intrinsics=self.rgb_intrinsics,
        )


# --------------------------------------------------------------------------------------------------
# Reading


def read_frame_folder(path: str | Path, camera: str | None = None, depth_size: tuple[int, int] | None = None) -> FrameFolder:
    """Read and check every file of the frame folder ``path`` (see the module docstring).

    Args:
        path: the folder.
        camera: the camera the frames must have been taken with (the backend's), or None for any.
        depth_size: ``(width, height)`` the depth images must have (the backend camera's), or None for any.

    Raises:
        FrameFolderError: naming the file: anything the module docstring lists.
    """
    import cv2  # noqa: PLC0415 - heavy: loaded when frames are read

    folder = Path(path)
    if not folder.exists():
        raise FrameFolderError(folder, "no such frame folder")
    if not folder.is_dir():
        raise FrameFolderError(folder, "not a folder (frames=DIR names a folder of recorded frames)")
    camera_file = folder / CAMERA_FILE
    header = _json_object(camera_file)
    if header.get("format") != FORMAT:
        raise FrameFolderError(camera_file, f"format must be {FORMAT!r}, got {header.get('format')!r} (not a frame folder's camera file?)")
    if header.get("version") != VERSION:
        raise FrameFolderError(camera_file, f"version {header.get('version')!r} is not supported (this clutterbt reads version {VERSION})")
    name = header.get("camera")
    if not isinstance(name, str) or not name:
        raise FrameFolderError(camera_file, f"camera must be the camera's name, got {name!r}")
    if camera is not None and name != camera:
        raise FrameFolderError(camera_file, f"the frames were taken with camera {name!r}, this backend's camera is {camera!r}")
    unit = header.get("depth_unit")
    if unit != "mm":
        raise FrameFolderError(camera_file, f"depth_unit must be 'mm' (16-bit PNGs in millimetres, as the Kinect gives them), got {unit!r}")
    intrinsics = _intrinsics(camera_file, "depth", header.get("depth"))
    if depth_size is not None and (intrinsics.width, intrinsics.height) != depth_size:
        raise FrameFolderError(
            camera_file,
            f"depth is {intrinsics.width} x {intrinsics.height}: the backend's camera gives {depth_size[0]} x {depth_size[1]} depth (a Kinect V2)",
        )
    colour = header.get("colour")
    rgb_intrinsics = None if colour is None else _intrinsics(camera_file, "colour", colour)
    source = header.get("source", {})
    if not isinstance(source, dict):
        raise FrameFolderError(camera_file, f"source must be a JSON object, got {type(source).__name__}")
    numbered = sorted((int(m.group(1)), p) for p in folder.iterdir() if (m := _FRAME_JSON.match(p.name)))
    if not numbered:
        raise FrameFolderError(folder, "no frames: expected NNNNNN.json files with their NNNNNN.colour.png and NNNNNN.depth.png")
    frames: list[RecordedFrame] = []
    for _, meta in numbered:
        frame = _read_frame(cv2, meta, intrinsics, rgb_intrinsics or intrinsics)
        if frames and not frame.stamp > frames[-1].stamp:
            raise FrameFolderError(meta, f"stamp {frame.stamp} s is not after the previous frame's ({frames[-1].stamp} s): stamps increase")
        frames.append(frame)
    return FrameFolder(folder, name, intrinsics, rgb_intrinsics, tuple(frames), MappingProxyType(dict(source)))


def _read_frame(cv2: Any, meta: Path, intrinsics: CameraIntrinsics, rgb_model: CameraIntrinsics) -> RecordedFrame:
    stem = meta.name[: -len(".json")]
    content = _json_object(meta)
    stamp = content.get("stamp")
    if isinstance(stamp, bool) or not isinstance(stamp, int | float) or not math.isfinite(stamp):
        raise FrameFolderError(meta, f"stamp must be a finite number of seconds, got {stamp!r}" if "stamp" in content else "missing stamp")
    if "T_world_camera" not in content:
        raise FrameFolderError(meta, "missing pose: no T_world_camera (the optical frame's 4x4 pose in the world when the frame was taken)")
    try:
        pose = parse_rigid_pose("T_world_camera", content["T_world_camera"])
    except ValueError as error:
        raise FrameFolderError(meta, str(error)) from None
    joints = content.get("joints", {})
    if not isinstance(joints, dict) or any(
        not isinstance(k, str) or isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) for k, v in joints.items()
    ):
        raise FrameFolderError(meta, "joints must map joint names to finite positions (rad, m)")
    colour_path, depth_path = meta.with_name(f"{stem}.colour.png"), meta.with_name(f"{stem}.depth.png")
    bgr = _png(cv2, colour_path)
    if bgr.dtype != np.uint8 or bgr.ndim != 3 or bgr.shape[2] != 3:
        raise FrameFolderError(colour_path, f"colour must be an 8-bit, 3-channel PNG, got {_describe(bgr)}")
    if bgr.shape[:2] != (rgb_model.height, rgb_model.width):
        raise FrameFolderError(
            colour_path, f"colour is {bgr.shape[1]} x {bgr.shape[0]}, the camera's colour is {rgb_model.width} x {rgb_model.height}"
        )
    raw = _png(cv2, depth_path)
    if raw.dtype != np.uint16 or raw.ndim != 2:
        raise FrameFolderError(depth_path, f"depth must be a 16-bit, 1-channel PNG in millimetres, this one is {_describe(raw)}")
    if raw.shape != (intrinsics.height, intrinsics.width):
        raise FrameFolderError(
            depth_path, f"depth is {raw.shape[1]} x {raw.shape[0]}, the camera's depth is {intrinsics.width} x {intrinsics.height}"
        )
    valid = raw[raw > 0]
    if valid.size == 0:
        raise FrameFolderError(depth_path, "no valid depth: every pixel is 0")
    median = float(np.median(valid))
    lo, hi = DEPTH_MEDIAN_RANGE_MM
    if not lo <= median <= hi:
        raise FrameFolderError(
            depth_path,
            f"depth in the wrong unit? the median of its valid pixels is {median:g}, expected millimetres (between {lo} and {hi}; a Kinect V2 measures 500-4500 mm)",
        )
    depth = np.where(raw > 0, raw.astype(np.float32) / np.float32(1000.0), np.float32(np.nan)).astype(np.float32)
    rgb = np.ascontiguousarray(bgr[:, :, ::-1])
    for array in (rgb, depth):
        array.setflags(write=False)
    return RecordedFrame(stem, rgb, depth, pose, float(stamp), MappingProxyType({k: float(v) for k, v in joints.items()}))


def _json_object(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FrameFolderError(path, "missing") from None
    except (OSError, UnicodeDecodeError) as error:
        raise FrameFolderError(path, f"cannot be read: {getattr(error, 'strerror', None) or error}") from None
    try:
        content = json.loads(text)
    except json.JSONDecodeError as error:
        raise FrameFolderError(path, f"not JSON (truncated?): {error.msg} at line {error.lineno}, column {error.colno}") from None
    if not isinstance(content, dict):
        raise FrameFolderError(path, f"must hold a JSON object, got {type(content).__name__}")
    return content


def _png(cv2: Any, path: Path) -> NDArray[Any]:
    """The image in the PNG file ``path``, as stored (bit depth and channels kept)."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise FrameFolderError(path, "missing") from None
    except OSError as error:
        raise FrameFolderError(path, f"cannot be read: {error.strerror or error}") from None
    if not data.startswith(_PNG_SIGNATURE):
        raise FrameFolderError(path, "not a PNG file")
    if not data.rstrip(b"\x00").endswith(_PNG_END):
        raise FrameFolderError(path, f"truncated: the PNG ends without its IEND chunk ({len(data)} bytes)")
    image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise FrameFolderError(path, "cannot be decoded (a damaged PNG)")
    return np.asarray(image)


def _describe(image: NDArray[Any]) -> str:
    bits = {np.dtype(np.uint8): "8-bit", np.dtype(np.uint16): "16-bit"}.get(image.dtype, str(image.dtype))
    channels = 1 if image.ndim == 2 else image.shape[2]
    return f"{bits}, {channels}-channel"


def _intrinsics(path: Path, key: str, value: Any) -> CameraIntrinsics:
    if not isinstance(value, dict):
        raise FrameFolderError(path, f"{key} must be the intrinsics {{width, height, fx, fy, cx, cy}}, got {value!r}")
    missing = [k for k in ("width", "height", "fx", "fy", "cx", "cy") if k not in value]
    if missing:
        raise FrameFolderError(path, f"{key}: missing {', '.join(missing)}")
    width, height = value["width"], value["height"]
    if any(isinstance(v, bool) or not isinstance(v, int) or v <= 0 for v in (width, height)):
        raise FrameFolderError(path, f"{key}: width and height must be positive integers (pixels), got {width!r} x {height!r}")
    numbers = [value[k] for k in ("fx", "fy", "cx", "cy")]
    if any(isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) for v in numbers) or min(numbers[:2]) <= 0:
        raise FrameFolderError(path, f"{key}: fx, fy must be positive and cx, cy finite (pixels), got {numbers}")
    return CameraIntrinsics(int(width), int(height), float(numbers[0]), float(numbers[1]), float(numbers[2]), float(numbers[3]))


# --------------------------------------------------------------------------------------------------
# Writing


def _intrinsics_json(intrinsics: CameraIntrinsics) -> dict[str, Any]:
    return {
        "width": intrinsics.width,
        "height": intrinsics.height,
        "fx": intrinsics.fx,
        "fy": intrinsics.fy,
        "cx": intrinsics.cx,
        "cy": intrinsics.cy,
    }


def write_camera_file(
    folder: str | Path, camera: str, intrinsics: CameraIntrinsics, rgb_intrinsics: CameraIntrinsics | None, source: Mapping[str, Any]
) -> Path:
    """Write ``folder/camera.json`` (the folder made if missing); ``rgb_intrinsics`` None for a registered camera. Returns its path.

    Raises:
        OSError: it cannot be written.
    """
    target = Path(folder)
    target.mkdir(parents=True, exist_ok=True)
    registered = rgb_intrinsics is None or rgb_intrinsics == intrinsics
    content = {
        "format": FORMAT,
        "version": VERSION,
        "camera": camera,
        "depth_unit": "mm",
        "depth": _intrinsics_json(intrinsics),
        "colour": None if registered or rgb_intrinsics is None else _intrinsics_json(rgb_intrinsics),
        "source": dict(source),
    }
    path = target / CAMERA_FILE
    path.write_text(json.dumps(content, indent=2) + "\n", encoding="utf-8")
    return path


def write_frame(folder: str | Path, index: int, frame: RGBDFrame, joints: Mapping[str, float] | None = None) -> list[Path]:
    """Write ``frame`` as frame ``index`` of ``folder``: its JSON, colour PNG and depth PNG (depth rounded to whole mm, NaN as 0).

    The pose is written with every digit (it reads back bit for bit). Returns the three paths.

    Raises:
        OSError: a file cannot be written.
    """
    import cv2  # noqa: PLC0415 - heavy: loaded when frames are written

    target = Path(folder)
    stem = f"{index:06d}"
    meta, colour, depth = target / f"{stem}.json", target / f"{stem}.colour.png", target / f"{stem}.depth.png"
    millimetres = np.where(np.isfinite(frame.depth), np.rint(np.nan_to_num(frame.depth.astype(np.float64), nan=0.0) * 1000.0), 0.0)
    if not cv2.imwrite(str(colour), np.ascontiguousarray(frame.rgb[:, :, ::-1])):
        raise OSError(f"cannot write {colour}")
    if not cv2.imwrite(str(depth), np.clip(millimetres, 0, 65535).astype(np.uint16)):
        raise OSError(f"cannot write {depth}")
    content: dict[str, Any] = {"stamp": float(frame.stamp), "T_world_camera": np.asarray(frame.T_world_camera, dtype=np.float64).tolist()}
    if joints:
        content["joints"] = {name: float(q) for name, q in joints.items()}
    meta.write_text(json.dumps(content) + "\n", encoding="utf-8")
    return [meta, colour, depth]
