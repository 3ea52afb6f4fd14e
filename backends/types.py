"""The data that crosses the hardware abstraction: frames, trajectories, joint states, action states.

All frozen dataclasses, validated on construction, with shapes, units and frames stated.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .camera_model import CameraIntrinsics


class ActionStatus(enum.Enum):
    """Where a backend action is: still going, or how it ended."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"

    @property
    def done(self) -> bool:
        """Whether the action has ended (in any way)."""
        return self is not ActionStatus.RUNNING


@dataclass(frozen=True)
class RGBDFrame:
    """One RGB-D capture.

    Attributes:
        rgb: colour image, uint8 (H_rgb, W_rgb, 3).
        depth: depth along the optical axis, float32 metres (H, W), NaN where invalid.
        intrinsics: the depth camera (and the point cloud's) pinhole model, (W, H) = depth.shape[::-1].
        rgb_intrinsics: the colour image's pinhole model; the same object when the frame is
            registered (rgb and depth pixel for pixel, as the bin world's head camera gives).
        T_world_camera: 4x4 pose of the optical frame (z forward, x right, y down) in the world;
            colour and depth share it (registered optical centres).
        stamp: the clock's time of capture, seconds.
        camera: the camera's name.
    """

    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    intrinsics: CameraIntrinsics
    T_world_camera: NDArray[np.float64]
    stamp: float
    camera: str = "camera"
    rgb_intrinsics: CameraIntrinsics | None = None

    def __post_init__(self) -> None:
        rgb_model = self.rgb_intrinsics or self.intrinsics
        if self.rgb.dtype != np.uint8 or self.rgb.shape != (rgb_model.height, rgb_model.width, 3):
            raise ValueError(f"rgb must be uint8 ({rgb_model.height}, {rgb_model.width}, 3), got {self.rgb.dtype} {self.rgb.shape}")
        if self.depth.dtype != np.float32 or self.depth.shape != (self.intrinsics.height, self.intrinsics.width):
            raise ValueError(f"depth must be float32 ({self.intrinsics.height}, {self.intrinsics.width}), got {self.depth.dtype} {self.depth.shape}")
        if np.asarray(self.T_world_camera).shape != (4, 4):
            raise ValueError("T_world_camera must be a 4x4 matrix")

    @property
    def K(self) -> NDArray[np.float64]:  # noqa: N802 - K is the standard name
        """3x3 intrinsic matrix of the depth image."""
        return self.intrinsics.K

    @property
    def registered(self) -> bool:
        """Whether colour and depth are pixel-aligned."""
        return self.rgb_intrinsics is None or self.rgb_intrinsics == self.intrinsics

    def valid_fraction(self) -> float:
        """Fraction of depth pixels that are valid (finite)."""
        return float(np.isfinite(self.depth).mean())

    def points_camera(self) -> NDArray[np.float64]:
        """Points (H, W, 3) in the optical frame, NaN where depth is invalid."""
        return self.intrinsics.deproject(self.depth)

    def points_world(self) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Valid points (N, 3) in the world frame, and the (H, W) mask of the pixels they came from."""
        points = self.points_camera()
        mask = np.isfinite(self.depth)
        selected = points[mask]
        rotation, translation = self.T_world_camera[:3, :3], self.T_world_camera[:3, 3]
        return selected @ rotation.T + translation, mask


@dataclass(frozen=True)
class JointState:
    """Measured joint positions (rad or m) and velocities (rad/s or m/s) at ``stamp`` seconds."""

    names: tuple[str, ...]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]
    stamp: float

    def as_dict(self) -> dict[str, float]:
        """Positions by joint name."""
        return {name: float(q) for name, q in zip(self.names, self.positions, strict=True)}


@dataclass(frozen=True)
class JointTrajectory:
    """A timed joint-space path.

    Attributes:
        joint_names: the J joints, in column order.
        times: (N,) seconds from the trajectory's start, starting at 0, strictly increasing.
        positions: (N, J) rad (or m for prismatic joints).
        velocities: (N, J) rad/s; zeros when omitted.
        accelerations: (N, J) rad/s^2; zeros when omitted.

    Between waypoints, :meth:`sample` interpolates with cubic Hermite splines on position and
    velocity (so a trajectory timed by Ruckig is reproduced exactly at its samples and
    smoothly between them).
    """

    joint_names: tuple[str, ...]
    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 0)))
    accelerations: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 0)))

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=np.float64)
        positions = np.asarray(self.positions, dtype=np.float64)
        n, j = len(times), len(self.joint_names)
        if n < 1 or positions.shape != (n, j):
            raise ValueError(f"positions must be ({n}, {j}) for {n} times and {j} joints, got {positions.shape}")
        if times[0] != 0.0 or np.any(np.diff(times) <= 0):
            raise ValueError("times must start at 0 and increase strictly")
        if not np.all(np.isfinite(positions)):
            raise ValueError("positions must be finite")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", positions)
        for name in ("velocities", "accelerations"):
            value = np.asarray(getattr(self, name), dtype=np.float64)
            if value.size == 0:
                value = np.zeros((n, j))
            if value.shape != (n, j) or not np.all(np.isfinite(value)):
                raise ValueError(f"{name} must be finite ({n}, {j}), got {value.shape}")
            object.__setattr__(self, name, value)

    @property
    def duration(self) -> float:
        """Seconds from start to end."""
        return float(self.times[-1])

    def sample(self, t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Position (J,) and velocity (J,) at ``t`` seconds (clamped to the trajectory)."""
        if t <= 0.0 or len(self.times) == 1:
            return self.positions[0].copy(), self.velocities[0].copy()
        if t >= self.duration:
            return self.positions[-1].copy(), self.velocities[-1].copy()
        i = int(np.searchsorted(self.times, t, side="right")) - 1
        t0, t1 = self.times[i], self.times[i + 1]
        h = t1 - t0
        s = (t - t0) / h
        p0, p1 = self.positions[i], self.positions[i + 1]
        m0, m1 = self.velocities[i] * h, self.velocities[i + 1] * h
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        position = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1
        d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        velocity = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / h
        return position, velocity


@dataclass(frozen=True)
class Fault:
    """Something a driver refused or detected: ``code`` (e.g. ``joint_limit``), message, when, which device."""

    code: str
    message: str
    stamp: float
    device: str
