"""Freezing the far blocks: scene objects far from everything that moves are made static until something comes near.

Why: an awake pile of 28 blocks steps at 1.3-1.9 ms per 1/240 s step, because Bullet solves the
whole simulation island (every block touching another) whenever one of them is pushed. While the
nozzle lifts one block, or the plate pushes a few, most of the pile cannot move. Measured on a
stirred pile: with half the blocks made static a step costs 0.64-0.66 ms instead of 1.10-1.21 ms,
with three quarters 0.36-0.37 ms.

What: every :attr:`FreezeParams.period_s` the freezer measures each object's distance to what is
*active*: the robot (its true geometry: where an object's box comes within the radius of a link's
bounding box, ``getClosestPoints`` decides, since a forearm's axis-aligned box spans much of the
bin), the held body and every thawed object moving faster than :attr:`FreezeParams.moving_mps`
(their bounding boxes). An object at rest farther than :attr:`FreezeParams.radius_m` from all of
them is frozen: ``changeDynamics`` mass 0 (static, out of the solver's island; its mass and
inertia are kept and restored), velocity zeroed and put to sleep (Bullet skips the pairs of two
inactive bodies). A frozen object that comes within the radius is thawed and woken. The radius is
covered well within one period: an object moving at 0.1 m/s moves 5 mm in 50 ms, against a 6 cm
radius, so a neighbour is thawed before it is touched.

Off by default (the sim option ``freeze_far``). It changes what the simulation computes: a frozen
block cannot be nudged by a chain of contacts that starts more than the radius away.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p
from numpy.typing import NDArray

__all__ = ["FreezeParams", "Freezer", "box_distances"]

BASE_LINK = -1


@dataclass(frozen=True)
class FreezeParams:
    """When an object is frozen.

    Attributes:
        period_s: time between two checks, s.
        radius_m: an object at rest farther than this from every active box is frozen, m.
        moving_mps: a thawed object faster than this (m/s) is active itself, and is never frozen.
    """

    period_s: float = 0.05
    radius_m: float = 0.06
    moving_mps: float = 0.01

    def __post_init__(self) -> None:
        if not (self.period_s > 0.0 and self.radius_m >= 0.0 and self.moving_mps >= 0.0):
            raise ValueError(f"FreezeParams needs period_s > 0 and radius_m, moving_mps >= 0, got {self}")


def box_distances(
    lo: NDArray[np.float64], hi: NDArray[np.float64], active_lo: NDArray[np.float64], active_hi: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Each box's distance to the nearest active box, m (0 when they overlap).

    Args:
        lo: (N, 3) the boxes' lower corners.
        hi: (N, 3) their upper corners.
        active_lo: (M, 3) the active boxes' lower corners.
        active_hi: (M, 3) their upper corners.

    Returns:
        (N,) distances; +inf for every box when M = 0.
    """
    if len(active_lo) == 0:
        return np.full(len(lo), np.inf)
    gap = np.maximum(0.0, np.maximum(active_lo[None, :, :] - hi[:, None, :], lo[:, None, :] - active_hi[None, :, :]))
    return np.asarray(np.min(np.linalg.norm(gap, axis=2), axis=1), dtype=np.float64)


class Freezer:
    """Freezes the scene objects far from what moves (module docstring); call :meth:`post_step` after every physics step.

    Attributes:
        frozen: the bodies frozen now.
    """

    def __init__(
        self,
        client_id: int,
        bodies: Sequence[int],
        robot: int,
        dt: float,
        params: FreezeParams = FreezeParams(),
        exclude: Callable[[], Collection[int]] = tuple,
    ) -> None:
        """``bodies``: the movable scene objects (single-link); ``robot``: the robot's body; ``exclude``: bodies never frozen now (held ones)."""
        self._client = client_id
        self._bodies = list(bodies)
        self._robot = robot
        self._links = list(range(BASE_LINK, p.getNumJoints(robot, physicsClientId=client_id)))
        self._params = params
        self._exclude = exclude
        self._every = max(1, round(params.period_s / dt))
        self._steps = 0
        self._mass: dict[int, float] = {}
        self.frozen: set[int] = set()

    def post_step(self) -> None:
        """Count a step; on every period's last step freeze and thaw."""
        self._steps += 1
        if self._steps % self._every or not self._bodies:
            return
        client = self._client
        excluded = set(self._exclude())
        for body in excluded & self.frozen:
            self._thaw(body)
        boxes = [p.getAABB(b, BASE_LINK, physicsClientId=client) for b in self._bodies]
        lo = np.array([b[0] for b in boxes], dtype=np.float64)
        hi = np.array([b[1] for b in boxes], dtype=np.float64)
        speeds = np.array([0.0 if b in self.frozen else float(np.linalg.norm(p.getBaseVelocity(b, physicsClientId=client)[0])) for b in self._bodies])
        active = [k for k, b in enumerate(self._bodies) if b in excluded or speeds[k] > self._params.moving_mps]
        radius = self._params.radius_m
        far = box_distances(lo, hi, lo[active], hi[active]) > radius
        robot_boxes = [p.getAABB(self._robot, link, physicsClientId=client) for link in self._links]
        robot_lo = np.array([b[0] for b in robot_boxes], dtype=np.float64)
        robot_hi = np.array([b[1] for b in robot_boxes], dtype=np.float64)
        # A link's box is only a bound (a forearm's box spans much of the bin): where the boxes come
        # within the radius, the robot's true distance decides.
        near_robot_box = box_distances(lo, hi, robot_lo, robot_hi) <= radius
        for k in np.flatnonzero(far & near_robot_box).tolist():
            far[k] = not p.getClosestPoints(self._robot, self._bodies[k], radius, physicsClientId=client)
        for k, body in enumerate(self._bodies):
            if body in excluded:
                continue
            if far[k] and body not in self.frozen and speeds[k] <= self._params.moving_mps:
                self._freeze(body)
            elif not far[k] and body in self.frozen:
                self._thaw(body)

    def thaw_all(self) -> None:
        """Give every frozen object its mass back."""
        for body in list(self.frozen):
            self._thaw(body)

    def _freeze(self, body: int) -> None:
        client = self._client
        self._mass[body] = float(p.getDynamicsInfo(body, BASE_LINK, physicsClientId=client)[0])
        p.changeDynamics(body, BASE_LINK, mass=0.0, physicsClientId=client)
        # At rest and asleep: Bullet skips the pairs of two inactive bodies, and a static body keeps
        # the velocity it had (it would read as moving, and keep the settler from putting the rest to sleep).
        p.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=client)
        p.changeDynamics(body, BASE_LINK, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=client)
        self.frozen.add(body)

    def _thaw(self, body: int) -> None:
        client = self._client
        p.changeDynamics(body, BASE_LINK, mass=self._mass.pop(body), physicsClientId=client)
        p.changeDynamics(body, BASE_LINK, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=client)
        self.frozen.discard(body)
