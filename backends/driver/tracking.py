"""Judging a running trajectory from the measured joints: on its path, at its goal, or failed.

A backend whose joints are measured (the sim's motors, a real robot's encoders through its
transport) compares them, after each step of its clock, with the setpoint the kit's executor gives
for that step (:meth:`.execution.TrajectoryExecutor.poll`):

- while the trajectory runs, a joint further than :data:`PATH_TOLERANCE` from its setpoint fails it
  (``path_tolerance``: the arm is blocked, e.g. by an obstacle, or its controller stopped);
- from its end on, it succeeds once every joint is within :data:`TRACKING_TOLERANCE` of the final
  waypoint, or fails :data:`SETTLE_TIMEOUT` after the end (``goal_tolerance``).

:func:`judge_step` is that rule as a pure function; the backend applies the :class:`Verdict`
(``succeed()`` or ``fail(code, message)`` on the executor, and holds the arm). Units: rad (m for
prismatic joints), seconds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .execution import RunningStep

__all__ = ["DEFAULT_TRACKING", "PATH_TOLERANCE", "SETTLE_TIMEOUT", "TRACKING_TOLERANCE", "TrackingTolerances", "Verdict", "judge_step"]

FloatArray = NDArray[np.float64]

TRACKING_TOLERANCE = 0.01
"""Measured joints are within this of the final waypoint when a trajectory SUCCEEDS, rad (m). (~7 mm at HIRO's tool, 0.7 m from the shoulder.)"""

PATH_TOLERANCE = 0.1
"""A running trajectory FAILS when a joint is further than this from its setpoint (blocked), rad (m)."""

SETTLE_TIMEOUT = 1.0
"""Seconds after a trajectory's end for the joints to come within :data:`TRACKING_TOLERANCE` of its goal."""


@dataclass(frozen=True)
class TrackingTolerances:
    """How closely the measured joints must follow (defaults: the module's constants).

    Attributes:
        goal: :data:`TRACKING_TOLERANCE`, rad (m).
        path: :data:`PATH_TOLERANCE`, rad (m).
        settle_timeout: :data:`SETTLE_TIMEOUT`, s.
    """

    goal: float = TRACKING_TOLERANCE
    path: float = PATH_TOLERANCE
    settle_timeout: float = SETTLE_TIMEOUT


DEFAULT_TRACKING = TrackingTolerances()
"""The module's constants (the sim's and the stub drivers')."""


@dataclass(frozen=True)
class Verdict:
    """What to do with the running trajectory after a step: keep going, succeed, or fail with ``code`` and ``message``."""

    outcome: Literal["running", "succeeded", "failed"]
    code: str = ""
    message: str = ""


_RUNNING = Verdict("running")
_SUCCEEDED = Verdict("succeeded")


def judge_step(
    running: RunningStep,
    measured: FloatArray,
    names: Sequence[str],
    dt: float,
    prismatic: frozenset[str] = frozenset(),
    tolerances: TrackingTolerances = DEFAULT_TRACKING,
) -> Verdict:
    """The verdict on ``running`` (the executor's step k and plan) given the ``measured`` (J,) joints, in ``names`` order.

    Args:
        running: :meth:`.execution.TrajectoryExecutor.poll`'s result after the step.
        measured: (J,) measured positions, rad (m).
        names: the arm's joints (for messages).
        dt: the clock's step, s (for times in messages).
        prismatic: the joints whose unit is m.
        tolerances: path, goal and settling.

    Returns:
        ``running`` (nothing to do), ``succeeded``, or ``failed`` with code ``path_tolerance``
        (``tracking error: joint X off its command by ... at t=... s (path tolerance ...): blocked?``)
        or ``goal_tolerance`` (``did not reach the goal: joint X off by ... 1.0 s after the trajectory's end (tolerance ...)``).
    """
    k, plan = running.step, running.plan
    if k <= plan.last:
        error = np.abs(measured - plan.positions[k])
        j = int(np.argmax(error))
        if error[j] > tolerances.path:
            n = names[j]
            unit = "m" if n in prismatic else "rad"
            return Verdict(
                "failed",
                "path_tolerance",
                f"tracking error: joint {n} off its command by {error[j]:.4f} {unit} at t={k * dt:.3f} s (path tolerance {tolerances.path} {unit}): blocked?",
            )
    if k < plan.last:
        return _RUNNING
    error = np.abs(measured - plan.positions[-1])
    j = int(np.argmax(error))
    if error[j] <= tolerances.goal:
        return _SUCCEEDED
    if (k - plan.last) * dt >= tolerances.settle_timeout:
        n = names[j]
        unit = "m" if n in prismatic else "rad"
        return Verdict(
            "failed",
            "goal_tolerance",
            f"did not reach the goal: joint {n} off by {error[j]:.4f} {unit} {tolerances.settle_timeout:.1f} s after the trajectory's end "
            f"(tolerance {tolerances.goal} {unit})",
        )
    return _RUNNING
