"""A purely kinematic arm: its joints are exactly where their setpoint puts them (measured = commanded).

What a stub driver's fake controller plays trajectories against: the same validation, playback,
progress, cancel (with its stopping plan) and superseding as the simulated arm
(:class:`.execution.TrajectoryExecutor`), with no physics, so nothing lags, nothing is blocked
and a trajectory succeeds when its end is reached. The sim's coasting (moving the arm along its
trajectory without physics steps) is the same rule.

The driver owns the clock: after it has moved (one step, or many at once) it calls
:meth:`KinematicArm.update`, and :meth:`~KinematicArm.state` then reports the joints at the
current step. Tool frames and poses need the robot's kinematics, which the driver has; this class
gives the joints only.

Units: rad, rad/s (m, m/s for prismatic joints); stamps in the clock's seconds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from ..robot_model import JointLimits
from ..types import JointState, JointTrajectory
from .action import TrajectoryAction
from .clock import StepClock
from .devicelog import DeviceLog
from .execution import TrajectoryExecutor
from .validation import DEFAULT_TOLERANCES, Tolerances

__all__ = ["KinematicArm"]

FloatArray = NDArray[np.float64]


class KinematicArm:
    """One arm of a fake controller (see the module docstring).

    Args:
        name: the arm's name, in events and faults.
        joint_names: its joints, in command order.
        limits: their limits, by name.
        clock: the controller's clock (its step is the sample period).
        log: where commands, results and faults go.
        positions: (J,) where the joints start, rad (m).
        prismatic: the joints whose units are m rather than rad.
        tolerances: the validation's start tolerance and limit margins.
    """

    def __init__(
        self,
        name: str,
        joint_names: Sequence[str],
        limits: Mapping[str, JointLimits],
        clock: StepClock,
        log: DeviceLog,
        positions: FloatArray,
        prismatic: frozenset[str] = frozenset(),
        tolerances: Tolerances = DEFAULT_TOLERANCES,
    ) -> None:
        self._name = name
        self._names = tuple(joint_names)
        if np.shape(positions) != (len(self._names),):
            raise ValueError(f"positions must be ({len(self._names)},) for the joints {list(self._names)}, got {np.shape(positions)}")
        self._limits = MappingProxyType({n: limits[n] for n in self._names})
        self._clock = clock
        self._positions = np.array(positions, dtype=np.float64)
        self._velocities = np.zeros(len(self._names))
        self._executor = TrajectoryExecutor(name, self._names, self._limits, clock, log, self._measure, prismatic, tolerances)

    @property
    def name(self) -> str:
        """The arm's name."""
        return self._name

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Its joints, in command order."""
        return self._names

    @property
    def limits(self) -> Mapping[str, JointLimits]:
        """Position, velocity, acceleration and jerk limits by joint."""
        return self._limits

    @property
    def busy(self) -> bool:
        """Whether a trajectory (or a stop after a cancel) is being played."""
        return self._executor.busy

    def state(self) -> JointState:
        """The joints at the last :meth:`update`: positions (J,) rad and velocities (J,) rad/s, stamped now."""
        return JointState(names=self._names, positions=self._positions.copy(), velocities=self._velocities.copy(), stamp=self._clock.now())

    def execute(self, trajectory: JointTrajectory) -> TrajectoryAction:
        """Validate ``trajectory`` against the joints now and play it (:meth:`.TrajectoryExecutor.execute`); never blocks."""
        return self._executor.execute(trajectory)

    def update(self) -> None:
        """The clock has moved: put the joints on the current step's setpoint; end the trajectory when its end is reached."""
        setpoint = self._executor.command()
        if setpoint is not None:
            self._positions = np.array(setpoint.positions, dtype=np.float64)
            self._velocities = np.array(setpoint.velocities, dtype=np.float64)
        self._executor.succeed_at_end()

    def _measure(self) -> FloatArray:
        """The executor's measurement: the joints are on their last setpoint."""
        return self._positions.copy()
