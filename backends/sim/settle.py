"""Early sleep: put the scene's objects to sleep once none of them has moved for half a second.

Why: Bullet deactivates a body after it has stayed below its sleep velocity for 2 s, and a
simulation island (a pile of touching blocks is one) sleeps only when every body in it does. A
stirred pile keeps a few blocks rocking on their contacts at 0.1-0.3 rad/s while they go nowhere
(measured: < 5 mm/s, no net motion over seconds), so after a sweep the whole pile of 30 blocks
steps at ~1.3 ms per 1/240 s step (~3x real time) for tens of seconds, through the arm's
retreat, the next perception and the next approach: in a ten-sweep episode it was awake for 160
of 258 sim seconds. A real pile at rest does not rock.

What: every :attr:`SettleParams.period_s` the settler reads every object's pose. When some object
is awake (a non-zero velocity) and no object's pose has changed by more than
:attr:`SettleParams.max_shift_m` or :attr:`SettleParams.max_turn_deg` over the last
:attr:`SettleParams.quiet_checks` periods (0.5 s by default), it puts every object to sleep
(``ACTIVATION_STATE_SLEEP``: velocities zeroed), except those the caller excludes (the body the
suction holds). A moving robot wakes what it comes near, as before: Bullet merges islands whose
bounding boxes overlap, so forcing a pile to sleep next to the moving arm is undone at the next
step and costs nothing but the calls.

The thresholds are below what perception can see (the depth noise is ~1.5 mm at 0.6 m), and the
rule reads only the scene's own state, so runs stay deterministic. A block balanced on an edge and
slowly tipping over (> 2 mm/s) keeps moving; one creeping slower than 1 mm per half second is
frozen where it is, as friction would hold it on a real pile.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p
from numpy.typing import NDArray

__all__ = ["SettleParams", "Settler"]

BASE_LINK = -1


@dataclass(frozen=True)
class SettleParams:
    """When a scene counts as settled.

    Attributes:
        period_s: time between two pose checks, s.
        quiet_checks: consecutive periods in which nothing moved more than the limits.
        max_shift_m: the most an object's origin may move over one period, m.
        max_turn_deg: the most an object may turn over one period, degrees.
    """

    period_s: float = 0.25
    quiet_checks: int = 2
    max_shift_m: float = 0.001
    max_turn_deg: float = 1.0

    def __post_init__(self) -> None:
        if not (self.period_s > 0.0 and self.quiet_checks >= 1 and self.max_shift_m >= 0.0 and self.max_turn_deg >= 0.0):
            raise ValueError(f"SettleParams needs period_s > 0, quiet_checks >= 1 and limits >= 0, got {self}")


def turn_angles(q_a: NDArray[np.float64], q_b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation angle between two rows of unit quaternions, rad.

    Args:
        q_a: (N, 4) quaternions ``(x, y, z, w)``.
        q_b: (N, 4) quaternions, same order.

    Returns:
        (N,) angles in ``[0, pi]``: ``2 acos |<q_a, q_b>|`` (``q`` and ``-q`` are one rotation).
    """
    dots = np.clip(np.abs(np.einsum("ij,ij->i", q_a, q_b)), 0.0, 1.0)
    return np.asarray(2.0 * np.arccos(dots), dtype=np.float64)


class Settler:
    """Early sleep for a scene's objects (see the module docstring); call :meth:`post_step` after every physics step.

    Attributes:
        forced: how many times it has put the scene to sleep.
    """

    def __init__(
        self,
        client_id: int,
        bodies: Sequence[int],
        dt: float,
        params: SettleParams = SettleParams(),
        exclude: Callable[[], Collection[int]] = tuple,
    ) -> None:
        """``bodies``: the scene's movable objects (single-link bodies); ``dt``: the physics step, s; ``exclude``: the bodies to leave alone now (held ones)."""
        self._client = client_id
        self._bodies = list(bodies)
        self._params = params
        self._exclude = exclude
        self._every = max(1, round(params.period_s / dt))
        self._steps = 0
        self._quiet = 0
        self._positions: NDArray[np.float64] | None = None
        self._quaternions: NDArray[np.float64] | None = None
        self.forced = 0

    def post_step(self) -> None:
        """Count a step; on every period's last step check the poses and maybe put the scene to sleep."""
        self._steps += 1
        if self._steps % self._every or not self._bodies:
            return
        client = self._client
        states = [p.getBasePositionAndOrientation(b, physicsClientId=client) for b in self._bodies]
        positions = np.array([s[0] for s in states], dtype=np.float64)
        quaternions = np.array([s[1] for s in states], dtype=np.float64)
        previous_p, previous_q = self._positions, self._quaternions
        self._positions, self._quaternions = positions, quaternions
        if previous_p is None or previous_q is None:
            return
        excluded = set(self._exclude())
        free = np.array([b not in excluded for b in self._bodies])
        shift = np.linalg.norm(positions - previous_p, axis=1)[free]
        turn = turn_angles(quaternions, previous_q)[free]
        if np.any(shift > self._params.max_shift_m) or np.any(turn > math.radians(self._params.max_turn_deg)):
            self._quiet = 0
            return
        self._quiet += 1
        if self._quiet < self._params.quiet_checks:
            return
        self._quiet = 0
        if not any(_moving(client, b) for b in self._bodies if b not in excluded):
            return
        for body in self._bodies:
            if body not in excluded:
                p.changeDynamics(body, BASE_LINK, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=client)
        self.forced += 1


def _moving(client: int, body: int) -> bool:
    """Whether Bullet is simulating ``body`` now (a sleeping body's velocities are exactly zero)."""
    linear, angular = p.getBaseVelocity(body, physicsClientId=client)
    return any(v != 0.0 for v in linear) or any(v != 0.0 for v in angular)
