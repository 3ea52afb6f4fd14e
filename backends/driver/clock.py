"""A controller's clock: a count of fixed steps, so that time never drifts and runs are reproducible.

The simulation steps its physics on it; a stub driver's fake controller plays its trajectories on
it. Everything in the driver kit that moves with time (:mod:`.execution`) reads the step count,
not a float time, so "the sample at step k" is exact.
"""

from __future__ import annotations

__all__ = ["StepClock"]


class StepClock:
    """A count of fixed steps of ``dt`` seconds.

    ``now()`` is ``steps * dt`` (a product, not a running sum, so it never drifts). Its owner calls
    :meth:`tick` once per step it takes, or :meth:`skip` when time passes without stepping.

    Args:
        dt: the step, seconds (the physics step; a controller's sample period).

    Raises:
        ValueError: ``dt`` is not positive.
    """

    def __init__(self, dt: float) -> None:
        if not dt > 0.0:
            raise ValueError(f"the physics step must be positive, got {dt}")
        self.dt = dt
        self.steps = 0

    def now(self) -> float:
        """Time since the clock started, seconds."""
        return self.steps * self.dt

    def tick(self) -> None:
        """One step has passed."""
        self.steps += 1

    def skip(self, steps: int) -> None:
        """``steps`` steps' time has passed without stepping (the sim's coasting, a kinematic controller's jump)."""
        self.steps += steps
