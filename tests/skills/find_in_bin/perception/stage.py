"""A sim stage for perception tests: the seed-0 bin world with every block hidden, to place blocks by hand."""

from __future__ import annotations

from typing import Any

import pybullet as p
from clutterbt.backends.types import RGBDFrame

AWAY = (5.0, 5.0, -5.0)
"""Where hidden blocks wait, far out of the camera's view."""


class Stage:
    """The seed-0 bin world (28 blocks, 4 of each model) with every block moved out of sight."""

    def __init__(self) -> None:
        from clutterbt.backends.sim.factory import create

        self.backend: Any = create({"world": "bin", "seed": 0})
        self.client = self.backend.client_id
        self.objects = list(self.backend.scene.objects)
        self.full: RGBDFrame = self.backend.cameras["head"].capture()
        for obj in self.objects:
            self.hide(obj.body_id)

    def hide(self, body: int) -> None:
        p.resetBasePositionAndOrientation(body, AWAY, (0, 0, 0, 1), physicsClientId=self.client)

    def place(self, body: int, xyz: tuple[float, float, float], rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        p.resetBasePositionAndOrientation(body, xyz, p.getQuaternionFromEuler(rpy), physicsClientId=self.client)

    def find(self, model: str, colour: str | None = None, not_colour: str | None = None) -> Any:
        return next(o for o in self.objects if o.model_name == model and colour in (None, o.colour) and o.colour != not_colour)

    def capture(self) -> RGBDFrame:
        frame: RGBDFrame = self.backend.cameras["head"].capture()
        return frame
