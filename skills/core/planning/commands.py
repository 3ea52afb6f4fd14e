"""Plain command objects: what planning hands to execution.

Planning returns these and never moves anything; the behaviours (:mod:`.nodes`) execute them on a
backend. Keeping them plain data makes plans testable without a robot and loggable as they are.

- :class:`ArmMotion`: one timed joint trajectory of one arm, with the collision-checked joint path
  it was timed from and a label ("approach", "descend", "lift", ...).
- :class:`ToolCommand`: switch a tool (the suction nozzle) on or off.
- :class:`PlanFailure`: why no plan was found, for the tree's FAILURE feedback and the run log.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from clutterbt.backends.types import JointTrajectory
from numpy.typing import NDArray

__all__ = ["ArmMotion", "PlanFailure", "ToolCommand"]


@dataclass(frozen=True)
class ArmMotion:
    """A timed motion of one arm.

    Attributes:
        arm: the arm's name (``right``, ``left``, ``arm``).
        trajectory: the timed trajectory (rad, s), starting where the previous motion ends.
        path: (N, J) the collision-checked joint path it was timed from, rad.
        label: what the motion is for, for logs and pictures.
    """

    arm: str
    trajectory: JointTrajectory
    path: NDArray[np.float64]
    label: str = ""

    @property
    def start(self) -> NDArray[np.float64]:
        """(J,) the first joint positions, rad."""
        return np.asarray(self.trajectory.positions[0], dtype=np.float64)

    @property
    def end(self) -> NDArray[np.float64]:
        """(J,) the last joint positions, rad."""
        return np.asarray(self.trajectory.positions[-1], dtype=np.float64)

    @property
    def duration(self) -> float:
        """Seconds."""
        return self.trajectory.duration


@dataclass(frozen=True)
class ToolCommand:
    """Switch a tool: ``suction`` on or off."""

    tool: Literal["suction"]
    on: bool


@dataclass(frozen=True)
class PlanFailure:
    """No plan: ``reason`` is one line naming what failed and where (``suction: no collision-free approach ...``).

    ``attempts`` lists the candidates tried and why each failed, for the run log. ``out_of_reach``:
    the failure was the arm's reach (no IK for a pose), not a collision or a path, so a caller
    searching over places may skip those farther out (paper B's placement does).
    """

    reason: str
    attempts: tuple[str, ...] = field(default_factory=tuple)
    out_of_reach: bool = False
