"""A simulated RGB-D camera: renders its pybullet client and measures depth through a noise model.

:class:`SimCamera` implements :class:`clutterbt.backends.protocols.Camera`. It is mounted by a
function returning its optical frame's pose (a robot link's pose composed with the mount, or a
fixed pose), stamped by the run's clock, and either

- **registered** (``rgb_intrinsics=None``, the bin world's head camera): one render gives colour
  and depth pixel for pixel; or
- **unregistered** (the table world's overhead Kinect V2: 960 x 540 colour and 512 x 424 depth
  from the same optical centre): the colour image is a second render at ``rgb_intrinsics``.

It renders from where it is (``pose_fn``), and its frames carry that pose unless it is given a
``reported_pose``: the pose the robot believes the camera has (the workspace's nominal mount, or a
calibration's), which is what the sim's ``camera_offset`` and ``calibration`` options give it.

Depth noise comes from a per-camera ``numpy.random.Generator`` seeded from ``(seed, name)``
(two cameras with one seed draw different noise), advanced once per capture: the same seed,
scene and sequence of captures give the same frames, bit for bit.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..camera_model import CameraIntrinsics
from ..types import RGBDFrame
from .depth_noise import DepthNoiseModel
from .render import Renderer

__all__ = ["SimCamera"]


class SimCamera:
    """An RGB-D camera in a pybullet world (see the module docstring).

    Args:
        client_id: the pybullet client it sees (the renderer's).
        renderer: the client's renderer (:meth:`Renderer.create`, made before the scene).
        name: the camera's name (frames carry it; it also keys the noise generator).
        intrinsics: the depth image's pinhole model.
        pose_fn: returns ``T_world_camera`` now: 4x4 pose of the optical frame (z forward, x right,
            y down) in the world.
        clock_fn: returns the run's time now, seconds (the frames' stamps).
        noise: the depth noise model; None gives the true depth (NaN where nothing is hit).
        seed: seeds the noise generator (with the name).
        rgb_intrinsics: the colour image's model when it differs from the depth's (unregistered);
            None for a registered camera.
        near: the renders' near clipping distance along the optical axis, m.
        far: the renders' far clipping distance along the optical axis, m.
        reported_pose: the 4x4 ``T_world_camera`` its frames carry, when it differs from where it
            renders from (``pose_fn``); None: the frames carry ``pose_fn``'s pose.
        before_render: called before each capture renders (the sim's calibration plate follows the arm with it).
    """

    def __init__(
        self,
        client_id: int,
        renderer: Renderer,
        name: str,
        intrinsics: CameraIntrinsics,
        pose_fn: Callable[[], NDArray[np.float64]],
        clock_fn: Callable[[], float],
        noise: DepthNoiseModel | None = None,
        seed: int = 0,
        rgb_intrinsics: CameraIntrinsics | None = None,
        near: float = 0.1,
        far: float = 5.0,
        reported_pose: NDArray[np.float64] | None = None,
        before_render: Callable[[], None] | None = None,
    ) -> None:
        if renderer.client_id != client_id:
            raise ValueError(f"the renderer renders client {renderer.client_id}, the camera is in client {client_id}")
        if not 0.0 < near < far:
            raise ValueError(f"need 0 < near < far, got near={near}, far={far}")
        self.client_id = client_id
        self.renderer = renderer
        self._name = name
        self._intrinsics = intrinsics
        self.rgb_intrinsics = None if rgb_intrinsics == intrinsics else rgb_intrinsics
        self.pose_fn = pose_fn
        self.clock_fn = clock_fn
        self.noise = noise
        self.seed = seed
        self.near = near
        self.far = far
        if reported_pose is not None and np.shape(reported_pose) != (4, 4):
            raise ValueError(f"reported_pose must be a 4x4 T_world_camera, got shape {np.shape(reported_pose)}")
        self.reported_pose = None if reported_pose is None else np.array(reported_pose, dtype=np.float64)
        self.before_render = before_render
        self._rng = np.random.default_rng([seed, zlib.crc32(name.encode("utf-8"))])
        self._segmentation: NDArray[np.int32] | None = None

    @property
    def name(self) -> str:
        """The camera's name."""
        return self._name

    @property
    def intrinsics(self) -> CameraIntrinsics:
        """The depth image's pinhole model."""
        return self._intrinsics

    @property
    def registered(self) -> bool:
        """Whether colour and depth are pixel-aligned (one render per capture)."""
        return self.rgb_intrinsics is None

    def capture(self, with_segmentation: bool = False) -> RGBDFrame:
        """Take a frame now: render, measure depth through the noise model, stamp it.

        Args:
            with_segmentation: also render the body-id mask of the depth image, for the oracle
                (:meth:`last_segmentation`); costs a second pass with EGL.

        Returns:
            rgb uint8 (H_rgb, W_rgb, 3), depth float32 (H, W) metres along the optical axis
            (NaN invalid), the intrinsics, ``T_world_camera`` (``reported_pose`` when given) and the clock's stamp.
        """
        T_world_camera = np.array(self.pose_fn(), dtype=np.float64)  # noqa: N806 - frame names are capitalised
        if T_world_camera.shape != (4, 4):
            raise ValueError(f"pose_fn must return a 4x4 T_world_camera, got shape {T_world_camera.shape}")
        stamp = float(self.clock_fn())
        if self.before_render is not None:
            self.before_render()
        view = self.renderer.render(self._intrinsics, T_world_camera, self.near, self.far, segmentation=with_segmentation)
        rgb = view.rgb
        if self.rgb_intrinsics is not None:
            rgb = self.renderer.render(self.rgb_intrinsics, T_world_camera, self.near, self.far).rgb
        if self.noise is None:
            depth = view.depth.copy()
            depth[~np.isfinite(depth)] = np.nan
        else:
            depth = self.noise.apply(view.depth, self._intrinsics, self._rng)
        self._segmentation = view.seg
        if self.reported_pose is not None:
            T_world_camera = self.reported_pose.copy()  # noqa: N806 - frame names are capitalised
        return RGBDFrame(rgb, depth, self._intrinsics, T_world_camera, stamp, camera=self._name, rgb_intrinsics=self.rgb_intrinsics)

    def last_segmentation(self) -> NDArray[np.int32] | None:
        """Body ids (H, W) int32 (-1 background) of the last capture's depth image; None if it did not ask for them."""
        return self._segmentation

    def __repr__(self) -> str:
        size = f"{self._intrinsics.width}x{self._intrinsics.height}"
        colour = "" if self.rgb_intrinsics is None else f", colour {self.rgb_intrinsics.width}x{self.rgb_intrinsics.height}"
        return f"SimCamera({self._name!r}, depth {size}{colour}, renderer={self.renderer.name})"
