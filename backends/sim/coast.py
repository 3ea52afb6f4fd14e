"""Coasting: robot motion through free space taken kinematically, without stepping the physics.

Why: most of an episode's sim time the arms travel through free space (to the bin, to the
verification pose, home) while the pile rests. Stepping that at 240 Hz costs 0.25-2 ms a step (the
robot's multibody, plus the whole pile whenever an arm's bounding box overlaps a block's: Bullet
then merges them into one awake island, though nothing touches), and computes nothing but motors
tracking their command to ~1e-4 rad: the motion is the trajectory. Coasting puts the joints where
the trajectory is at the end of the interval instead, and lets the clock move on.

When (checked by the backend before every ``advance``, one executive tick):

- every scene object but the carried one is at rest: asleep, or slower than
  :attr:`CoastParams.rest_mps` and :attr:`CoastParams.rest_radps` at this check and the one before
  (an island kept awake only by the arm's bounding box drifts at < 1 mm/s); coasting puts them to
  sleep, as the settler (:mod:`.settle`) would;
- the suction is not pressing a sealed body (contact holds it then) and no gripper acts or holds;
- the robot, and the body it carries, is farther from every other body (scene objects, table, bin)
  and each arm from the robot's other arms, than the most any of its points can move in the
  interval plus :attr:`CoastParams.margin_m`. The bound (:func:`excursion_bound`) is conservative:
  each joint's largest excursion over the interval (rad, from the measured position) times its
  lever arm (the farthest link frame it moves, plus :attr:`CoastParams.pad_m` for the links'
  thickness and a held block), summed over joints.

Then nothing can touch anything before the interval ends, so no contact is missed: a trajectory that
would strike a block is stepped from the tick it comes within that distance, and is blocked exactly
as before. What coasting gives up: the motors' small tracking error (the coasted arm is where it was
commanded, with the commanded velocity), and the seal's load while carrying through free space (the
held block's weight and inertia, < 3 N against the seal's 22.4 N). The decision reads only the
simulation's state, so runs stay deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from .freeze import box_distances

__all__ = ["CoastParams", "Coaster", "excursion_bound"]

BASE_LINK = -1


@dataclass(frozen=True)
class CoastParams:
    """How much room and rest coasting needs.

    Attributes:
        margin_m: clearance kept beyond the bound of how far the robot can move in the interval, m.
        pad_m: added to every lever arm, m: link thickness around the joint frames, and a held block.
        horizon_m: how far the clearance query looks, m; a motion needing more is stepped.
        rest_mps: a scene object slower than this (m/s) ...
        rest_radps: ... and turning slower than this (rad/s) is at rest.
    """

    margin_m: float = 0.02
    pad_m: float = 0.15
    horizon_m: float = 0.25
    rest_mps: float = 0.005
    rest_radps: float = 0.05

    def __post_init__(self) -> None:
        if not (self.margin_m >= 0.0 and self.pad_m >= 0.0 and self.horizon_m > self.margin_m and self.rest_mps >= 0.0 and self.rest_radps >= 0.0):
            raise ValueError(f"CoastParams needs margins, pad and rest speeds >= 0 and horizon_m > margin_m, got {self}")


def excursion_bound(excursions: NDArray[np.float64], lever_arms: NDArray[np.float64], pad_m: float) -> float:
    """How far any point the joints move can go, m.

    Args:
        excursions: (J,) each joint's largest |q(t) - q(t0)| over the interval, rad.
        lever_arms: (J,) each joint's distance to the farthest link frame it moves, m.
        pad_m: added to every lever arm, m.

    Returns:
        ``sum_j excursions_j * (lever_arms_j + pad_m)``: a point's displacement is at most the sum
        over joints of the joint's turn times the point's distance from that joint.
    """
    return float(np.sum(np.abs(excursions) * (np.asarray(lever_arms) + pad_m)))


class Coaster:
    """Decides whether the robot may coast and settles the scene for it (module docstring); the backend moves the robot.

    Attributes:
        coasted_steps: physics steps taken kinematically so far.
    """

    def __init__(
        self,
        client_id: int,
        robot: int,
        objects: Sequence[int],
        statics: Sequence[int],
        params: CoastParams = CoastParams(),
    ) -> None:
        """``objects``: the movable scene objects; ``statics``: fixed bodies (table, bin)."""
        self._client = client_id
        self._robot = robot
        self._objects = list(objects)
        # every robot link (the base is -1) -> its parent link
        self._parents = {BASE_LINK: BASE_LINK - 1} | {
            link: int(p.getJointInfo(robot, link, physicsClientId=client_id)[16]) for link in range(p.getNumJoints(robot, physicsClientId=client_id))
        }
        self._static_links = [(body, link) for body in statics for link in range(BASE_LINK, p.getNumJoints(body, physicsClientId=client_id))]
        self.params = params
        self.coasted_steps = 0
        self._slow_at: int | None = None

    def at_rest(self, held: int | None, step: int, recent: int) -> bool:
        """Whether every scene object other than ``held`` rests (asleep, or slow now and at the check before).

        Slow: below the rest speeds, now and at a check at most ``recent`` steps before ``step``
        (the clock's step count now). Two checks, because an object rocking on its contacts, or starting to tip, passes through
        slow instants; once coasting puts it to sleep, it stays where it is until something wakes it.
        """
        client, v2, w2 = self._client, self.params.rest_mps**2, self.params.rest_radps**2
        moving = False
        for body in self._objects:
            if body == held:
                continue
            (vx, vy, vz), (wx, wy, wz) = p.getBaseVelocity(body, physicsClientId=client)
            speed2, turn2 = vx * vx + vy * vy + vz * vz, wx * wx + wy * wy + wz * wz
            if speed2 >= v2 or turn2 >= w2:
                self._slow_at = None
                return False
            moving = moving or speed2 > 0.0 or turn2 > 0.0
        slow_before = self._slow_at is not None and step - self._slow_at <= recent
        self._slow_at = step
        return not moving or slow_before

    def settle(self, held: int | None) -> None:
        """Put every moving scene object but ``held`` to sleep (velocities zeroed): time passes for them without physics."""
        client = self._client
        for body in self._objects:
            if body == held:
                continue
            linear, angular = p.getBaseVelocity(body, physicsClientId=client)
            if any(linear) or any(angular):
                p.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=client)
                p.changeDynamics(body, BASE_LINK, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=client)

    def clear(self, links: Sequence[int], held: int | None, needed: float) -> bool:
        """Whether robot ``links`` (and ``held``) are farther than ``needed`` (m) from every other body and from the robot's other links.

        Bounding boxes first; true distances (closest points) only for the pairs whose boxes come
        within ``needed``. The parents of the moved subtrees' roots are left out of the robot's
        other links: a link touches its parent at their joint.
        """
        client, robot = self._client, self._robot
        moving = set(links)
        beside = {self._parents[link] for link in moving} - moving
        fixed = [link for link in self._parents if link not in moving and link not in beside]
        mover_boxes = [(robot, link, p.getAABB(robot, link, physicsClientId=client)) for link in links]
        if held is not None:
            mover_boxes.append((held, BASE_LINK, p.getAABB(held, BASE_LINK, physicsClientId=client)))
        targets = [(body, BASE_LINK) for body in self._objects if body != held]
        targets += self._static_links
        targets += [(robot, link) for link in fixed]
        target_boxes = [p.getAABB(body, link, physicsClientId=client) for body, link in targets]
        if not target_boxes:
            return True
        lo = np.array([box[0] for box in target_boxes], dtype=np.float64)
        hi = np.array([box[1] for box in target_boxes], dtype=np.float64)
        for mover, mover_link, (m_lo, m_hi) in mover_boxes:
            gaps = box_distances(lo, hi, np.array([m_lo], dtype=np.float64), np.array([m_hi], dtype=np.float64))
            for k in np.flatnonzero(gaps < needed):
                body, link = targets[k]
                if body == held:
                    continue
                points = p.getClosestPoints(mover, body, needed, linkIndexA=mover_link, linkIndexB=link, physicsClientId=client)
                if any(float(point[8]) < needed for point in points):
                    return False
        return True

    def clear_for(self, bound_m: float, links: Sequence[int], held: int | None, step: int, steps: int) -> bool:
        """Whether the ``steps`` steps from clock step ``step``, robot ``links`` moving at most ``bound_m`` (m), cannot touch anything.

        ``held``: the carried body. The scene must rest (:meth:`at_rest`, the earlier check within
        two such intervals) and the links must be clear (:meth:`clear`) by the bound plus the margin.
        """
        needed = bound_m + self.params.margin_m
        if needed >= self.params.horizon_m:
            return False
        return self.at_rest(held, step, 2 * steps) and self.clear(links, held, needed)
