"""The simulation's ground truth, for benchmarks and tests to SCORE what the robot did.

Sim only. Skills never import this module (perception and planning read only camera frames, the
camera model, the known static geometry and the object database, see DESIGN.md): whatever a skill
decides from the oracle would be cheating. Benchmarks and tests use it to check the result: which
object is where, which one the suction holds, how much of each one the camera sees.

Frames and units: the world frame of :mod:`clutterbt.backends.workspace`, metres. An object's
pose is ``T_world_object`` (4x4) of its *object frame*: a block's is the object database's (origin
at the centre of mass, axes of its solid); a table object's is its mesh's (origin at the bottom
centre of the bounding box, z up in its resting pose); a box obstacle's is its bottom centre.
pybullet reports the centre of mass, :attr:`SceneObject.com_offset` converts.

Visible fraction (:meth:`SimOracle.visible_fraction`): the object's pixels in a segmentation
render of the scene now, from the named camera (its intrinsics, its pose now, its clipping
planes; a fresh render, not the camera's last capture, and without touching the camera's noise
generator), divided by its pixels when its mesh is rendered alone in the same pose by
:class:`~clutterbt.backends.sim.visibility.AloneRenderer` (a private client, the same renderer
kind as the camera's). 1: nothing hides it; 0: hidden or out of view.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from types import TracebackType
from typing import Any, Protocol, TypeAlias

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..frames import matrix_pose, pose_matrix
from ..objectdb import ObjectDatabase, load_blocks, mesh
from ..protocols import Camera
from ..table_objects import TableObjectModel, load_table_objects
from ..workspace import Workspace
from .camera import SimCamera
from .scenes import SceneObject
from .table_world import box_mesh
from .visibility import AloneRenderer, visible_fraction

__all__ = ["OracleBackend", "SimOracle"]

FloatArray: TypeAlias = NDArray[np.float64]
IntArray: TypeAlias = NDArray[np.int64]


class OracleBackend(Protocol):
    """What the oracle reads of a sim backend (:class:`~clutterbt.backends.sim.backend.SimBackend` has it all)."""

    client_id: int
    scene: Any  # BinScene | TableScene: ``objects`` (SceneObject), ``static_bodies``

    @property
    def workspace(self) -> Workspace:
        """The static geometry (its container, if any, is the bin of :meth:`SimOracle.in_bin`)."""
        ...

    def camera(self, name: str) -> Camera:
        """The camera ``name`` (KeyError when there is none)."""
        ...

    def suction_attached(self) -> int | None:
        """The body the suction nozzle holds, or None."""
        ...

    def gripper_held(self) -> int | None:
        """The body between the gripper's fingers, or None."""
        ...


class SimOracle:
    """Ground truth of a running simulation (see the module docstring). Close it when done.

    Args:
        backend: the simulation (its client, scene, cameras and tools).
    """

    def __init__(self, backend: OracleBackend) -> None:
        self.backend = backend
        self._objects: dict[int, SceneObject] = {o.body_id: o for o in backend.scene.objects}
        self._alone: AloneRenderer | None = None
        self._db: ObjectDatabase | None = None
        self._table_models: dict[str, TableObjectModel] | None = None
        self._meshes: dict[Hashable, tuple[FloatArray, IntArray]] = {}

    # -- identities and poses ------------------------------------------------------------------

    @property
    def objects(self) -> tuple[SceneObject, ...]:
        """Every movable object of the scene, in the scene's order."""
        return tuple(self._objects.values())

    def identity(self, body_id: int) -> SceneObject:
        """What ``body_id`` is: kind, model id and name, colour, name (KeyError for a body that is no object)."""
        try:
            return self._objects[body_id]
        except KeyError:
            raise KeyError(f"body {body_id} is not an object of the scene (objects: {sorted(self._objects)})") from None

    def pose(self, body_id: int) -> FloatArray:
        """``T_world_object`` (4x4) of ``body_id`` now (object frame: see the module docstring)."""
        obj = self.identity(body_id)
        position, quaternion = p.getBasePositionAndOrientation(body_id, physicsClientId=self.backend.client_id)
        T_world_com = pose_matrix(position, quaternion)  # noqa: N806 - frame names are capitalised
        if obj.com_offset == (0.0, 0.0, 0.0):
            return T_world_com
        return T_world_com @ pose_matrix([-c for c in obj.com_offset])

    def poses(self) -> dict[int, FloatArray]:
        """``T_world_object`` (4x4) of every object now, by body id."""
        return {body: self.pose(body) for body in self._objects}

    def surface_points(self, body_id: int, spacing_m: float = 0.005) -> FloatArray:
        """Points (N, 3) on the object's whole surface now, world frame, m: its mesh's vertices and a grid on every triangle.

        Each triangle gets about one point per ``spacing_m`` squared of its area (barycentric grid,
        no randomness), so a scorer can rebuild the object's true geometry (a benchmark's ground-truth
        obstacles).
        """
        _, (vertices, triangles) = self._mesh(self.identity(body_id))
        corners = np.asarray(vertices, dtype=np.float64)[np.asarray(triangles, dtype=np.int64)]  # (M, 3, 3)
        samples = [np.asarray(vertices, dtype=np.float64)]
        for a, b, c in corners:
            area = 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))
            k = max(1, int(np.ceil(np.sqrt(area) / spacing_m)))
            i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
            keep = (i + j) <= k
            u, v = i[keep] / k, j[keep] / k
            samples.append(a + u[:, None] * (b - a) + v[:, None] * (c - a))
        local = np.concatenate(samples)
        pose = self.pose(body_id)
        world: FloatArray = local @ pose[:3, :3].T + pose[:3, 3]
        return world

    def in_bin(self, body_id: int) -> bool:
        """Whether the object's centre of mass lies inside the workspace's container (``BinGeometry.contains``); False without one (the table world)."""
        container = self.backend.workspace.container
        if container is None:
            return False
        position = p.getBasePositionAndOrientation(self.identity(body_id).body_id, physicsClientId=self.backend.client_id)[0]
        return bool(container.contains(np.asarray([position]))[0])

    # -- tools ---------------------------------------------------------------------------------

    def attached(self) -> int | None:
        """The body the suction nozzle holds now, or None (always None in the table world)."""
        return self.backend.suction_attached()

    def held(self) -> int | None:
        """The body between the gripper's fingers now, or None (always None in the bin world)."""
        return self.backend.gripper_held()

    # -- visibility ----------------------------------------------------------------------------

    def segmentation(self, camera_name: str) -> NDArray[np.int32]:
        """A segmentation render (H, W) of the scene now from camera ``camera_name``: body ids, -1 background."""
        camera = self._sim_camera(camera_name)
        view = camera.renderer.render(camera.intrinsics, camera.pose_fn(), camera.near, camera.far, segmentation=True)
        assert view.seg is not None
        return view.seg

    def visible_fraction(self, camera_name: str, body_id: int) -> float:
        """Fraction in [0, 1] of the object's silhouette the camera sees now (see the module docstring)."""
        self.identity(body_id)
        return self._fractions(camera_name, [body_id])[body_id]

    def visibility(self, camera_name: str) -> dict[int, float]:
        """Visible fraction of every object from camera ``camera_name`` now, by body id (one scene render)."""
        return self._fractions(camera_name, list(self._objects))

    def _fractions(self, camera_name: str, bodies: list[int]) -> dict[int, float]:
        camera = self._sim_camera(camera_name)
        seg = self.segmentation(camera_name)
        T_world_camera = np.asarray(camera.pose_fn(), dtype=np.float64)  # noqa: N806
        alone = self._alone_renderer(camera.renderer.name)
        out: dict[int, float] = {}
        for body in bodies:
            key, (vertices, triangles) = self._mesh(self._objects[body])
            mask = alone.mask(key, vertices, triangles, self.pose(body), camera.intrinsics, T_world_camera, camera.near, camera.far)
            out[body] = visible_fraction(seg, body, mask)
        return out

    def _sim_camera(self, name: str) -> SimCamera:
        camera = self.backend.camera(name)
        if not isinstance(camera, SimCamera):
            raise TypeError(f"camera {name!r} is a {type(camera).__name__}, not a simulated camera: the oracle renders only sim cameras")
        return camera

    def _alone_renderer(self, kind: str) -> AloneRenderer:
        if self._alone is not None and self._alone.renderer.name != kind:
            self._alone.close()
            self._alone = None
        if self._alone is None:
            self._alone = AloneRenderer.create(prefer="egl" if kind == "egl" else "tiny")
        return self._alone

    def _mesh(self, obj: SceneObject) -> tuple[Hashable, tuple[FloatArray, IntArray]]:
        """A cache key and the object's mesh (vertices (N, 3) m in its object frame, triangles (M, 3))."""
        key: Hashable = (obj.kind, obj.model, obj.size_m if obj.kind == "box" else None)
        if key not in self._meshes:
            if obj.kind == "block":
                self._db = self._db or load_blocks()
                vertices, triangles, _ = mesh(self._db.objects[int(obj.model)])
                self._meshes[key] = (vertices, triangles)
            elif obj.kind == "box":
                self._meshes[key] = box_mesh(obj.size_m)
            else:
                self._table_models = self._table_models or load_table_objects()
                self._meshes[key] = self._table_models[str(obj.model)].load_mesh()
        return key, self._meshes[key]

    # -- lifetime ------------------------------------------------------------------------------

    def close(self) -> None:
        """Release the alone renderer's private client. Idempotent; the backend stays open."""
        if self._alone is not None:
            self._alone.close()
            self._alone = None

    def __enter__(self) -> SimOracle:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None) -> None:
        self.close()

    def summary(self) -> list[Mapping[str, Any]]:
        """JSON-able ground truth of every object: name, kind, model, colour, position (m) and quaternion (x, y, z, w)."""
        out: list[Mapping[str, Any]] = []
        for body, obj in self._objects.items():
            position, quaternion = matrix_pose(self.pose(body))
            out.append(
                {
                    "body_id": body,
                    "name": obj.name,
                    "kind": obj.kind,
                    "model": obj.model,
                    "model_name": obj.model_name,
                    "colour": obj.colour,
                    "position_m": [round(float(x), 6) for x in position],
                    "quaternion_xyzw": [round(float(x), 6) for x in quaternion],
                }
            )
        return out
