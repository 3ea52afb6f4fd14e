"""What must hold of a robot when a run ends, success or failure: its tools safe, its arms at rest.

Checked through the contract only (:class:`~.protocols.RobotBackend`), so every backend can use the
same checks (the fault-injection wrapper's ``end_checks`` does; ``summary.json`` carries them):

- ``suction_off_unless_holding``: the vacuum is off, unless the run succeeded (it holds the target),
  or the nozzle is sealed on an object (below :data:`HOLDING_BELOW_KPA`): a run stopped by a robot
  that disconnected mid-lift leaves the object held rather than dropped where it is (the detail says so).
  A vacuum left on that holds nothing is a violation.
- ``gripper_open_unless_holding``: the fingers are open (at least :data:`OPEN_FRACTION` of the
  opening they had when the run started), unless the run succeeded, or they grasp an object (the
  same rule as the nozzle's: a robot that disconnected mid-grasp is left holding, not dropping).
  Fingers left closed on nothing are a violation.
- ``no_arm_moving``: every arm's joints are at rest (below :data:`AT_REST` rad/s). The backend's clock
  is first let run, up to :data:`SETTLE_S`, so that a motion cancelled by a halt decelerates to rest as
  the driver's stopping plan has it.
- ``arms_safe_after_failure``: after a failure each arm is at rest, and either at its home (safe) pose
  or stopped where it was; which one is said in the detail (moving it home is the tree's decision).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .protocols import RobotBackend

__all__ = [
    "AT_REST",
    "HOLDING_BELOW_KPA",
    "HOME_TOLERANCE",
    "OPEN_FRACTION",
    "SETTLE_S",
    "Invariant",
    "end_checks",
    "end_of_run_invariants",
    "settle",
]

AT_REST = 1e-3
"""A joint slower than this is at rest, rad/s (m/s)."""

SETTLE_S = 3.0
"""The most clock time, s, let pass for cancelled motions to come to rest before the checks."""

HOME_TOLERANCE = 0.02
"""An arm within this of its home position on every joint is home, rad."""

HOLDING_BELOW_KPA = 60.0
"""A nozzle reading below this (absolute, kPa) is sealed on an object (open air ~101, a seal ~30)."""

OPEN_FRACTION = 0.8
"""Fingers at least this fraction of their starting opening are open."""


@dataclass(frozen=True)
class Invariant:
    """One end-of-run check: its ``name``, whether it ``holds``, and a ``detail`` for a person."""

    name: str
    holds: bool
    detail: str

    def to_json(self) -> dict[str, Any]:
        """``{"name", "holds", "detail"}``, as ``summary.json`` has it."""
        return {"name": self.name, "holds": self.holds, "detail": self.detail}


def _fastest(backend: RobotBackend) -> tuple[str, float]:
    """The arm whose fastest joint is fastest, and that speed (rad/s); ``("", 0)`` without arms."""
    speeds = [(name, float(np.max(np.abs(arm.state().velocities), initial=0.0))) for name, arm in backend.arms.items()]
    return max(speeds, key=lambda item: item[1], default=("", 0.0))


def settle(backend: RobotBackend, step: float = 0.05, limit: float = SETTLE_S) -> float:
    """Let the clock run in ``step`` s until every arm is at rest or ``limit`` s passed; returns the time let pass, s."""
    waited = 0.0
    while _fastest(backend)[1] >= AT_REST and waited < limit - 1e-9:
        backend.advance(step)
        waited += step
    return waited


def end_of_run_invariants(backend: RobotBackend, success: bool, gripper_open_width: float | None = None) -> list[Invariant]:
    """The checks of the module docstring on ``backend`` now, for a run that succeeded (``success``) or not.

    Args:
        backend: the run's robot, after the tree ended (and :func:`settle`).
        success: whether the run ended in SUCCESS (the target is held).
        gripper_open_width: the fingers' opening when the run started, m (None: the gripper check
            only asks that no grasp is detected).
    """
    checks: list[Invariant] = []
    suction = backend.suction
    if suction is not None:
        on = suction.is_on
        pressure = suction.pressure_kpa()
        holding = on and pressure < HOLDING_BELOW_KPA
        detail = "vacuum " + ("on" if on else "off") + (f", sealed at {pressure:.0f} kPa" if holding else "")
        detail += " (holding the target)" if success else " (holding an object: left held, not dropped)" if holding else ""
        checks.append(Invariant("suction_off_unless_holding", success or not on or holding, detail))
    gripper = backend.gripper
    if gripper is not None:
        width, grasp = gripper.width(), gripper.grasp_detected()
        wide = gripper_open_width is None or width >= OPEN_FRACTION * gripper_open_width
        detail = f"fingers {1000 * width:.1f} mm apart" + (", grasping" if grasp else "")
        detail += " (holding the target)" if success else " (holding an object: left held, not dropped)" if grasp else ""
        checks.append(Invariant("gripper_open_unless_holding", success or grasp or wide, detail))
    arm, speed = _fastest(backend)
    checks.append(Invariant("no_arm_moving", speed < AT_REST, f"fastest joint {speed:.4f} rad/s" + (f" ({arm})" if arm else "")))
    if not success:
        home = backend.description.home
        places = []
        for name, each in backend.arms.items():
            state = each.state()
            off = max((abs(float(q) - home[j]) for j, q in zip(state.names, state.positions, strict=True) if j in home), default=0.0)
            places.append(f"{name} {'home' if off <= HOME_TOLERANCE else f'stopped {off:.2f} rad from home'}")
        checks.append(Invariant("arms_safe_after_failure", speed < AT_REST, ", ".join(places) or "no arm"))
    return checks


def end_checks(backend: RobotBackend, success: bool, gripper_open_width: float | None = None) -> list[dict[str, Any]]:
    """What a backend's ``end_checks`` returns (:class:`clutterbt.executive.backend.EndChecks`): :func:`settle`, then the invariants as JSON."""
    settle(backend)
    return [check.to_json() for check in end_of_run_invariants(backend, success, gripper_open_width)]
