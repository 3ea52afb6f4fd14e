"""A sim stage for paper B's perception tests: the table world emptied, objects placed by hand, ground truth kept.

The seed-0 table world with its target moved out of sight; :meth:`TableStage.place` stands a
table object (or :meth:`TableStage.place_box` a box) upright on the table at a chosen x-y and yaw,
and remembers where (the truth). :meth:`TableStage.capture` renders the overhead camera (the
measured depth, with the sensor's noise) and its segmentation. The arm stays at home, in view.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
from clutterbt.backends.polygons import convex_hull, footprint
from clutterbt.backends.sim import table_world
from clutterbt.backends.table_objects import load_table_objects
from clutterbt.backends.types import RGBDFrame
from clutterbt.bench.detections import segmentation_detections
from clutterbt.skills.clear_then_grasp.types import Detection, polygon_centroid
from clutterbt.skills.core.perception.self_filter import self_filter

AWAY = (5.0, 5.0, -5.0)
"""Where hidden objects wait, far out of the camera's view."""


@dataclass(frozen=True)
class Placed:
    """One hand-placed object: its body, class, and true footprint (K, 2), position (2,) and height (world, m)."""

    body: int
    label: str
    footprint: np.ndarray
    position: np.ndarray
    height: float


class TableStage:
    """The seed-0 table world, emptied, for placing objects by hand (see the module docstring)."""

    def __init__(self) -> None:
        from clutterbt.backends.sim.factory import create

        self.backend: Any = create({"world": "table", "seed": 0, "obstacles": 0})
        self.client = self.backend.client_id
        self.table = self.backend.workspace.table
        for obj in self.backend.scene.objects:
            p.resetBasePositionAndOrientation(obj.body_id, AWAY, (0, 0, 0, 1), physicsClientId=self.client)
        self._tmp = tempfile.TemporaryDirectory(prefix="clutterbt-tablestage-")
        self._cache = table_world.ShapeCache(self.client, Path(self._tmp.name))
        self.placed: list[Placed] = []
        self._segmentation: np.ndarray | None = None

    def place(self, label: str, xy: tuple[float, float], yaw: float = 0.0, colour: str | None = None) -> Placed:
        """Stand a ``label`` object (apple, banana, cup, bottle) at ``xy`` (its mesh origin, the bottom centre), turned by ``yaw``."""
        model = load_table_objects()[label]
        rgb = table_world.PALETTES[label][colour] if colour else None
        made = table_world.create_table_object(self._cache, model, xy, yaw, rgb=rgb, z=self.table.top_z)
        outline = footprint(convex_hull(self._cache.mesh(model)[0][:, :2]), xy, yaw)
        placed = Placed(made.body_id, label, outline, polygon_centroid(outline), model.size_m[2])
        self.placed.append(placed)
        return placed

    def place_box(self, size: tuple[float, float, float], xy: tuple[float, float], yaw: float = 0.0) -> Placed:
        """Stand a box of ``size`` (x, y, z), m, with its bottom centre at ``xy``, turned by ``yaw``."""
        made = table_world.create_box(self.client, size, xy, yaw, table_world.PALETTES["box"]["teal"], z=self.table.top_z)
        sx, sy = size[0] / 2.0, size[1] / 2.0
        outline = footprint(np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]), xy, yaw)
        placed = Placed(made.body_id, "box", outline, polygon_centroid(outline), size[2])
        self.placed.append(placed)
        return placed

    def clear(self) -> None:
        """Remove every placed object."""
        for placed in self.placed:
            p.removeBody(placed.body, physicsClientId=self.client)
        self.placed = []

    def capture(self) -> RGBDFrame:
        """The overhead camera's frame now (its segmentation kept for :meth:`detections`)."""
        camera = self.backend.camera("overhead")
        frame: RGBDFrame = camera.capture(with_segmentation=True)
        self._segmentation = camera.last_segmentation()
        return frame

    def exclude(self) -> Any:
        """The robot self-filter at the arm's measured joint positions."""
        joints = self.backend.arms["arm"].state().as_dict()
        return self_filter(self.backend.description, joints)

    def detections(self, frame: RGBDFrame) -> tuple[Detection, ...]:
        """Boxes in the colour image around each placed table object's depth pixels (from the last capture's segmentation)."""
        assert self._segmentation is not None, "capture first"
        labels = {o.body: o.label for o in self.placed if o.label != "box"}
        return segmentation_detections(frame, self._segmentation, labels)

    def close(self) -> None:
        self.backend.close()
        self._tmp.cleanup()


FIG7 = {
    "apple": ("apple", (0.50, 0.00), 0.0, "red"),
    "white cup": ("cup", (0.50, 0.10), 0.3, "white"),
    "pink cup": ("cup", (0.60, -0.02), 1.1, "pink"),
    "bottle": ("bottle", (0.45, -0.25), 0.0, "green"),
    "banana": ("banana", (0.66, 0.22), 0.4, "yellow"),
}
"""Paper B's Fig. 7 on the sim's table: the apple is the target, a white and a pink cup stand 2.3-2.5 cm
from it (taller), a bottle and a banana far away; plus a tall box far away (not a detector class)."""
BOX = ((0.06, 0.08, 0.25), (0.42, 0.27), 0.5)


@dataclass(frozen=True)
class Scene:
    """The captured stage: the stage (its backend still open), the frame, and the placed objects by name."""

    stage: TableStage
    frame: RGBDFrame
    truth: dict[str, Placed]
