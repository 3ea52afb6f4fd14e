"""An arm behind the fault injector: protective stops midway and actions that never finish."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from ..protocols import ActionHandle, Arm
from ..robot_model import JointLimits
from ..types import ActionStatus, JointState, JointTrajectory
from .injector import Injector

__all__ = ["FaultyArm", "NeverEnding", "StoppedMidway"]


class StoppedMidway:
    """The handle of a trajectory that a protective stop aborts at ``stop_at`` s on the clock.

    Until then it is the wrapped handle; at ``stop_at`` the wrapped motion is cancelled (the arm
    decelerates and holds where it is, as the driver's stopping plan has it) and the action FAILS.
    """

    def __init__(self, inner: ActionHandle, stop_at: float, fraction: float) -> None:
        self.inner = inner
        self.stop_at = stop_at
        self._fraction = fraction
        self._reason = ""

    def status(self) -> ActionStatus:
        return ActionStatus.FAILED if self._reason else self.inner.status()

    @property
    def reason(self) -> str:
        return self._reason or self.inner.reason

    def cancel(self) -> None:
        self.inner.cancel()

    def progress(self) -> float:
        return self.inner.progress()

    def update(self, now: float) -> None:
        """The clock moved to ``now``: stop the motion if its time has come and it is still going."""
        if not self._reason and now >= self.stop_at and self.inner.status() is ActionStatus.RUNNING:
            self.inner.cancel()
            self._reason = f"protective stop at {100 * self._fraction:.0f} % of the motion: the arm stopped where it was (injected)"


class NeverEnding:
    """The handle of a trajectory the controller accepted and never reports: RUNNING until cancelled (the arm does not move)."""

    def __init__(self) -> None:
        self._status = ActionStatus.RUNNING

    def status(self) -> ActionStatus:
        return self._status

    @property
    def reason(self) -> str:
        return "cancelled: the controller never reported the motion done (injected action_never_finishes)" if self._status.done else ""

    def cancel(self) -> None:
        self._status = ActionStatus.CANCELLED

    def progress(self) -> float:
        return 0.0


class FaultyArm:
    """An :class:`~clutterbt.backends.protocols.Arm` whose trajectories may stop midway or never end.

    Args:
        inner: the wrapped arm.
        injector: decides the faults.
    """

    def __init__(self, inner: Arm, injector: Injector) -> None:
        self.inner = inner
        self._injector = injector
        self._stopping: list[StoppedMidway] = []
        self.last: ActionHandle | None = None
        """The wrapped arm's latest motion (what a disconnect's watchdog stops)."""

    @property
    def name(self) -> str:
        return self.inner.name

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.inner.joint_names

    @property
    def limits(self) -> Mapping[str, JointLimits]:
        return self.inner.limits

    @property
    def tool_frame(self) -> str:
        return self.inner.tool_frame

    def state(self) -> JointState:
        self._injector.guard(self.name, "state")
        return self.inner.state()

    def tool_pose(self) -> NDArray[np.float64]:
        self._injector.guard(self.name, "tool_pose")
        return self.inner.tool_pose()

    def execute(self, trajectory: JointTrajectory) -> ActionHandle:
        self._injector.guard(self.name, "execute")
        spec = self._injector.strike("execute", self.name)
        if spec is not None and spec.fault == "action_never_finishes":
            return NeverEnding()
        handle = self.inner.execute(trajectory)
        self.last = handle
        if spec is not None and spec.fault == "protective_stop":
            fraction = spec.params["at"]
            stopped = StoppedMidway(handle, self._injector.now() + fraction * trajectory.duration, fraction)
            self._stopping.append(stopped)
            return stopped
        return handle

    def update(self, now: float) -> None:
        """The clock moved to ``now``: planned protective stops happen."""
        for stopped in self._stopping:
            stopped.update(now)
        self._stopping = [s for s in self._stopping if s.status() is ActionStatus.RUNNING]

    def watchdog_stop(self) -> None:
        """The link is lost: the controller's watchdog stops the arm where it is."""
        if self.last is not None and self.last.status() is ActionStatus.RUNNING:
            self.last.cancel()
