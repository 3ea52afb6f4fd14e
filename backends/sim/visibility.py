"""How much of an object the camera sees: the oracle's visible-pixel fraction.

For benchmarks and tests only (they score with it); skills never import it. The fraction of an
object in view is

    visible pixels of its body in the full scene's segmentation / pixels of its mesh rendered alone

from the same camera (intrinsics and pose). :class:`AloneRenderer` renders the "alone" part in a
private DIRECT pybullet client of its own, so the simulated world is never touched.

It renders with TinyRenderer by default: a process has one EGL renderer at a time (see
:meth:`Renderer.create`), which belongs to the world's cameras. With the renderer's half-pixel
correction, TinyRenderer and EGL rasterise a silhouette to the same pixels (measured on spheres:
the same pixel count and centroid), and rendering only the mesh's projected bounding box keeps
an alone render to a millisecond or two.
"""

from __future__ import annotations

import dataclasses
import math
import shutil
import tempfile
from collections.abc import Hashable
from pathlib import Path
from types import TracebackType

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..camera_model import CameraIntrinsics
from ..frames import invert, matrix_pose, transform_points
from .render import Renderer, RendererName, write_obj

__all__ = ["AloneRenderer", "visible_fraction"]

_PARKED = (0.0, 0.0, -1.0e4)
"""Where meshes wait between renders (m): far outside any camera's clipping range."""


def _projected_window(
    vertices: NDArray[np.float64], world_object: NDArray[np.float64], intrinsics: CameraIntrinsics, world_camera: NDArray[np.float64], near: float
) -> tuple[int, int, int, int] | None:
    """Pixel window ``(u0, u1, v0, v1)`` (ends excluded, clipped to the image) holding the mesh projected at pose ``world_object``.

    None when a vertex is not beyond the near plane (the projection would not bound the silhouette).
    """
    points = transform_points(invert(world_camera) @ np.asarray(world_object, dtype=np.float64), vertices)
    if np.any(points[:, 2] <= near):
        return None
    pixels = intrinsics.project(points)
    u0 = max(0, math.floor(float(pixels[:, 0].min())) - 1)
    u1 = min(intrinsics.width, math.ceil(float(pixels[:, 0].max())) + 2)
    v0 = max(0, math.floor(float(pixels[:, 1].min())) - 1)
    v1 = min(intrinsics.height, math.ceil(float(pixels[:, 1].max())) + 2)
    return u0, u1, v0, v1


def visible_fraction(seg: NDArray[np.integer], body_id: int, alone_mask: NDArray[np.bool_]) -> float:
    """Visible fraction of body ``body_id``: its pixels in ``seg`` over the pixels of ``alone_mask``.

    Args:
        seg: the full scene's segmentation (H, W), pybullet body ids (-1 background).
        body_id: the body's unique id in the scene's client.
        alone_mask: (H, W) pixels the body covers rendered alone from the same camera
            (:meth:`AloneRenderer.mask`).

    Returns:
        In [0, 1]: 0 when the body is not in view alone; clipped at 1 (silhouette pixels may
        rasterise differently by a few pixels between two renderers).
    """
    if seg.shape != alone_mask.shape:
        raise ValueError(f"segmentation {seg.shape} and alone mask {alone_mask.shape} differ in size")
    alone = int(np.count_nonzero(alone_mask))
    if alone == 0:
        return 0.0
    return min(1.0, int(np.count_nonzero(seg == body_id)) / alone)


class AloneRenderer:
    """Renders one mesh at a time, alone, in a private DIRECT client; meshes are uploaded once per key.

    Create it with :meth:`create`; :meth:`close` disconnects its client. Not thread-safe.

    Attributes:
        renderer: the private client's renderer (``renderer.name`` says ``egl`` or ``tiny``).
    """

    def __init__(self, client_id: int, renderer: Renderer, mesh_dir: Path) -> None:
        self._client_id = client_id
        self.renderer = renderer
        self._mesh_dir = mesh_dir
        self._bodies: dict[Hashable, tuple[int, NDArray[np.float64]]] = {}
        self._shown: int | None = None

    @classmethod
    def create(cls, prefer: RendererName = "tiny") -> AloneRenderer:
        """Connect a private DIRECT client and its renderer (TinyRenderer unless ``prefer == "egl"`` and the plugin is free).

        Meshes are uploaded as OBJ files (the EGL plugin loads no other meshes) in a private
        temporary directory, removed by :meth:`close`.
        """
        client_id = int(p.connect(p.DIRECT))
        try:
            renderer = Renderer.create(client_id, prefer=prefer)
        except BaseException:
            p.disconnect(physicsClientId=client_id)
            raise
        return cls(client_id, renderer, Path(tempfile.mkdtemp(prefix="clutterbt-alone-")))

    @property
    def cached(self) -> int:
        """How many meshes are uploaded."""
        return len(self._bodies)

    def mask(
        self,
        key: Hashable,
        vertices: NDArray[np.floating],
        triangles: NDArray[np.integer],
        T_world_object: NDArray[np.float64],  # noqa: N803 - frame names are capitalised
        intrinsics: CameraIntrinsics,
        T_world_camera: NDArray[np.float64],  # noqa: N803
        near: float = 0.1,
        far: float = 5.0,
        crop: bool = True,
    ) -> NDArray[np.bool_]:
        """The pixels (H, W) bool the mesh covers, rendered alone at ``T_world_object`` from the camera.

        Args:
            key: names the mesh in the cache: the first call with a key uploads ``vertices`` and
                ``triangles``, later calls with it reuse them (and ignore the arrays passed).
            vertices: (N, 3) metres in the object frame.
            triangles: (M, 3) vertex indices, counter-clockwise seen from outside.
            T_world_object: 4x4 pose of the object frame in the world.
            intrinsics: the camera's image size and pinhole model.
            T_world_camera: 4x4 pose of the camera's optical frame in the world.
            near: near clipping distance, m (the scene camera's).
            far: far clipping distance, m (the scene camera's).
            crop: render only the bounding box of the mesh's projected vertices (the same pixels,
                faster); the whole image when the mesh reaches the near plane.
        """
        if self._client_id < 0:
            raise RuntimeError("the alone renderer is closed")
        cached = self._bodies.get(key)
        if cached is None:
            cached = (self._upload(vertices, triangles), np.array(vertices, dtype=np.float64).reshape(-1, 3))
            self._bodies[key] = cached
        body, mesh_vertices = cached
        if self._shown is not None and self._shown != body:
            p.resetBasePositionAndOrientation(self._shown, _PARKED, (0.0, 0.0, 0.0, 1.0), physicsClientId=self._client_id)
        position, quaternion = matrix_pose(T_world_object)
        p.resetBasePositionAndOrientation(body, position.tolist(), quaternion.tolist(), physicsClientId=self._client_id)
        self._shown = body
        mask = np.zeros((intrinsics.height, intrinsics.width), dtype=bool)
        window = _projected_window(mesh_vertices, T_world_object, intrinsics, T_world_camera, near) if crop else None
        if window is None:
            window = (0, intrinsics.width, 0, intrinsics.height)
        u0, u1, v0, v1 = window
        if u1 <= u0 or v1 <= v0:
            return mask
        sub = dataclasses.replace(intrinsics, width=u1 - u0, height=v1 - v0, cx=intrinsics.cx - u0, cy=intrinsics.cy - v0)
        mask[v0:v1, u0:u1] = np.isfinite(self.renderer.render(sub, T_world_camera, near, far).depth)
        return mask

    def _upload(self, vertices: NDArray[np.floating], triangles: NDArray[np.integer]) -> int:
        obj = write_obj(self._mesh_dir / f"mesh{len(self._bodies)}.obj", vertices, triangles)
        shape = p.createVisualShape(p.GEOM_MESH, fileName=str(obj), physicsClientId=self._client_id)
        if shape < 0:
            raise RuntimeError("pybullet could not create the mesh's visual shape")
        return int(
            p.createMultiBody(
                baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=shape, basePosition=_PARKED, physicsClientId=self._client_id
            )
        )

    def close(self) -> None:
        """Unload the renderer and disconnect the private client. Idempotent."""
        if self._client_id < 0:
            return
        self.renderer.close()
        if p.isConnected(physicsClientId=self._client_id):
            p.disconnect(physicsClientId=self._client_id)
        self._client_id = -1
        self._bodies.clear()
        self._shown = None
        shutil.rmtree(self._mesh_dir, ignore_errors=True)

    def __enter__(self) -> AloneRenderer:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None) -> None:
        self.close()
