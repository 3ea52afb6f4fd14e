"""Camera calibration files: where a calibrated camera pose is written, and where a backend reads it.

``clutterbt calibrate`` (:mod:`clutterbt.skills.core.calibration`) writes one file per camera; a
backend given it (the sim: ``--backend-opt calibration=PATH``) makes that camera's frames carry the
file's ``T_world_camera`` instead of the workspace's nominal mount pose. Pure Python (json, numpy).

The format (JSON, one object; metres, degrees where a key says ``_deg``)::

    {
      "format": "clutterbt-camera-calibration",
      "version": 1,
      "camera": "overhead",                  # the camera's name (the backend's ``cameras`` key)
      "T_world_camera": [[r, r, r, x], [r, r, r, y], [r, r, r, z], [0, 0, 0, 1]],
                                             # 4x4 pose of the camera's optical frame in the world
      "stamp": "2025-06-01T12:00:00Z",       # when it was made (UTC, ISO 8601)
      "T_tool_target": [[...4 rows...]],     # optional: the target's pose in the tool frame, as estimated
      "residuals": {...},                    # optional: how well the views agree (per view and overall)
      "method": {...}                        # optional: how it was made (views, solver, target, backend)
    }

``residuals`` and ``method`` are free-form JSON objects kept as read; the calibration skill writes
``reprojection_rms_px``, ``position_rms_mm``, ``rotation_rms_deg`` and a ``views`` list in the
first, and the solver, the target and the views used and rejected in the second.

Anything wrong with a file (missing, not JSON, another format, a missing key, a pose that is not a
rigid transform) is a :class:`CalibrationFileError` naming the file: ``calibration file
cal.json: T_world_camera: its rotation must be orthonormal and right-handed``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "FORMAT",
    "RIGID_TOLERANCE",
    "VERSION",
    "CalibrationFileError",
    "CameraCalibration",
    "parse_rigid_pose",
    "read_calibration",
    "write_calibration",
]

FloatArray = NDArray[np.float64]

FORMAT = "clutterbt-camera-calibration"
"""The ``format`` key's value."""

VERSION = 1
"""The ``version`` this module reads and writes."""

RIGID_TOLERANCE = 1e-6
"""How far a pose's rotation may be from orthonormal (per entry of R^T R - I)."""


class CalibrationFileError(ValueError):
    """A calibration file that cannot be used; the message names the file (``calibration file PATH: ...``)."""

    def __init__(self, path: str | Path, message: str) -> None:
        self.path = str(path)
        self.message = message
        super().__init__(f"calibration file {path}: {message}")


@dataclass(frozen=True)
class CameraCalibration:
    """One camera's calibrated pose, and how it was obtained.

    Attributes:
        camera: the camera's name.
        T_world_camera: 4x4 float64 pose of the camera's optical frame (z forward, x right, y down) in the world, m.
        stamp: when it was made, UTC ISO 8601 (``2025-06-01T12:00:00Z``).
        T_tool_target: 4x4 pose of the calibration target in the arm's tool frame as estimated, m; None if not given.
        residuals: JSON-able summary of the fit (see the module docstring).
        method: JSON-able description of how it was made.
    """

    camera: str
    T_world_camera: FloatArray
    stamp: str
    T_tool_target: FloatArray | None = None
    residuals: Mapping[str, Any] = field(default_factory=dict)
    method: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.camera, str) or not self.camera:
            raise ValueError(f"camera must be a non-empty name, got {self.camera!r}")
        object.__setattr__(self, "T_world_camera", _rigid("T_world_camera", self.T_world_camera))
        if self.T_tool_target is not None:
            object.__setattr__(self, "T_tool_target", _rigid("T_tool_target", self.T_tool_target))
        object.__setattr__(self, "residuals", MappingProxyType(dict(self.residuals)))
        object.__setattr__(self, "method", MappingProxyType(dict(self.method)))

    def as_json(self) -> dict[str, Any]:
        """The file's content (see the module docstring)."""
        content: dict[str, Any] = {
            "format": FORMAT,
            "version": VERSION,
            "camera": self.camera,
            "T_world_camera": self.T_world_camera.tolist(),
            "stamp": self.stamp,
        }
        if self.T_tool_target is not None:
            content["T_tool_target"] = self.T_tool_target.tolist()
        content["residuals"] = dict(self.residuals)
        content["method"] = dict(self.method)
        return content


def write_calibration(path: str | Path, calibration: CameraCalibration) -> Path:
    """Write ``calibration`` as JSON to ``path`` (its folder made if missing); returns the path.

    Raises:
        CalibrationFileError: the file cannot be written.
    """
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(_dumps(calibration.as_json()) + "\n", encoding="utf-8")
    except OSError as error:
        raise CalibrationFileError(target, f"cannot be written: {error.strerror or error}") from None
    return target


def read_calibration(path: str | Path) -> CameraCalibration:
    """The calibration in the file ``path``.

    Raises:
        CalibrationFileError: the file is missing or unreadable, not JSON, not a calibration file of
            this version, misses a key, or holds a pose that is not a rigid 4x4 transform.
    """
    source = Path(path)
    try:
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CalibrationFileError(source, "no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise CalibrationFileError(source, f"cannot be read: {getattr(error, 'strerror', None) or error}") from None
    try:
        content = json.loads(text)
    except json.JSONDecodeError as error:
        raise CalibrationFileError(source, f"not JSON: {error.msg} at line {error.lineno}, column {error.colno}") from None
    if not isinstance(content, dict):
        raise CalibrationFileError(source, f"must hold a JSON object, got {type(content).__name__}")
    if content.get("format") != FORMAT:
        raise CalibrationFileError(source, f"format must be {FORMAT!r}, got {content.get('format')!r} (not a calibration file?)")
    if content.get("version") != VERSION:
        raise CalibrationFileError(source, f"version {content.get('version')!r} is not supported (this clutterbt reads version {VERSION})")
    missing = [key for key in ("camera", "T_world_camera", "stamp") if key not in content]
    if missing:
        raise CalibrationFileError(source, f"missing key{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
    for key in ("residuals", "method"):
        if not isinstance(content.get(key, {}), dict):
            raise CalibrationFileError(source, f"{key} must be a JSON object, got {type(content[key]).__name__}")
    if not isinstance(content["stamp"], str):
        raise CalibrationFileError(source, f"stamp must be a string, got {content['stamp']!r}")
    try:
        tool_target = content.get("T_tool_target")
        return CameraCalibration(
            camera=content["camera"],
            T_world_camera=_matrix("T_world_camera", content["T_world_camera"]),
            stamp=content["stamp"],
            T_tool_target=None if tool_target is None else _matrix("T_tool_target", tool_target),
            residuals=content.get("residuals", {}),
            method=content.get("method", {}),
        )
    except ValueError as error:
        raise CalibrationFileError(source, str(error)) from None


def parse_rigid_pose(name: str, value: Any) -> FloatArray:
    """A pose read from JSON: 4 rows of 4 finite numbers forming a rigid transform, as a read-only 4x4 float64 array.

    Raises:
        ValueError: naming ``name``: not 4 rows of 4 finite numbers, a last row other than
            ``0 0 0 1``, or a rotation that is not orthonormal and right-handed (to :data:`RIGID_TOLERANCE`).
    """
    return _rigid(name, _matrix(name, value))


def _dumps(value: Any, indent: str = "") -> str:
    """JSON of ``value``, indented by two spaces a level, with lists of numbers (a matrix's rows, a vector) on one line."""
    inner = indent + "  "
    if isinstance(value, dict) and value:
        items = [f"{inner}{json.dumps(str(k))}: {_dumps(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(value, list | tuple) and value and not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        return "[\n" + ",\n".join(f"{inner}{_dumps(v, inner)}" for v in value) + "\n" + indent + "]"
    return json.dumps(value)


def _matrix(name: str, value: Any) -> FloatArray:
    """A 4x4 float64 array of 4 rows of 4 finite numbers; ValueError naming ``name`` otherwise."""
    if not isinstance(value, list) or len(value) != 4 or any(not isinstance(row, list) or len(row) != 4 for row in value):
        raise ValueError(f"{name}: must be 4 rows of 4 numbers")
    for row in value:
        for v in row:
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"{name}: must be 4 rows of 4 finite numbers, got {v!r}")
    return np.array(value, dtype=np.float64)


def _rigid(name: str, value: Any) -> FloatArray:
    """``value`` as a read-only 4x4 float64 rigid transform; ValueError naming ``name`` otherwise."""
    matrix = np.array(value, dtype=np.float64)
    if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
        raise ValueError(f"{name}: must be a finite 4x4 matrix, got shape {matrix.shape}")
    if not np.array_equal(matrix[3], [0.0, 0.0, 0.0, 1.0]):
        raise ValueError(f"{name}: its last row must be [0, 0, 0, 1], got {matrix[3].tolist()}")
    rotation = matrix[:3, :3]
    if np.max(np.abs(rotation.T @ rotation - np.eye(3))) > RIGID_TOLERANCE or np.linalg.det(rotation) <= 0.0:
        raise ValueError(f"{name}: its rotation (the upper-left 3x3) must be orthonormal and right-handed")
    matrix.setflags(write=False)
    return matrix
