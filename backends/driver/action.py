"""Action handles: the :class:`~clutterbt.backends.protocols.ActionHandle` a driver returns for every motion.

A skill sees only the protocol: ``status()``, ``reason``, ``progress()``, ``cancel()``. The driver
that runs the action holds the other side: it reports progress (:meth:`Action.set_progress`,
:meth:`TrajectoryAction.set_elapsed`) and ends it (:meth:`Action.finish`); a skill's ``cancel()``
is handed to the driver's callback, which stops the device and then ends the action as CANCELLED.

An action ends once: RUNNING, then SUCCEEDED, FAILED or CANCELLED, never back.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Self

from ..types import ActionStatus

__all__ = ["Action", "TrajectoryAction"]


class Action:
    """The handle of one device action (:class:`clutterbt.backends.protocols.ActionHandle`).

    Args:
        on_cancel: called with the action by :meth:`cancel` while it runs: the driver stops the
            device and ends the action (:meth:`finish` with CANCELLED). None: cancel does nothing.
        status: RUNNING, or how it has already ended (:meth:`rejected`).
        reason: why it has already ended.
    """

    def __init__(self, on_cancel: Callable[[Self], None] | None = None, status: ActionStatus = ActionStatus.RUNNING, reason: str = "") -> None:
        self._on_cancel = on_cancel
        self._status = status
        self._reason = reason
        self._fraction = 0.0

    @classmethod
    def rejected(cls, reason: str) -> Self:
        """A handle that has already FAILED with ``reason`` (a command refused before anything moved)."""
        return cls(None, ActionStatus.FAILED, reason)

    def status(self) -> ActionStatus:
        """Where the action is now."""
        return self._status

    @property
    def reason(self) -> str:
        """Why it ended (empty while running and after a success)."""
        return self._reason

    def cancel(self: Self) -> None:
        """Stop it as soon as possible (the driver decides how: an arm decelerates and holds); idempotent."""
        if self._status is ActionStatus.RUNNING and self._on_cancel is not None:
            self._on_cancel(self)

    def progress(self) -> float:
        """Fraction done, 0 to 1 (1 once it SUCCEEDED)."""
        if self._status is ActionStatus.SUCCEEDED:
            return 1.0
        return self._fraction

    # -- the driver's side -------------------------------------------------------------------------

    def set_progress(self, fraction: float) -> None:
        """The driver's measure of how far the action has got, clamped to 0..1."""
        self._fraction = min(1.0, max(0.0, fraction))

    def finish(self, status: ActionStatus, reason: str = "") -> None:
        """End it with ``status`` and ``reason`` (the driver's call, once)."""
        self._status = status
        self._reason = reason

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._status.value}, progress={self.progress():.2f}, reason={self._reason!r})"


class TrajectoryAction(Action):
    """The handle of one joint trajectory: its progress is the fraction of its duration elapsed.

    Args:
        on_cancel: see :class:`Action`.
        duration: the trajectory's duration, s (0: a single waypoint; its progress stays 0 until it succeeds).
        status: see :class:`Action`.
        reason: see :class:`Action`.
    """

    def __init__(
        self, on_cancel: Callable[[Self], None] | None, duration: float, status: ActionStatus = ActionStatus.RUNNING, reason: str = ""
    ) -> None:
        super().__init__(on_cancel, status, reason)
        self.duration = duration

    @classmethod
    def rejected(cls, reason: str) -> Self:
        """A handle that has already FAILED with ``reason`` (a trajectory refused by validation)."""
        return cls(None, 0.0, ActionStatus.FAILED, reason)

    def set_elapsed(self, elapsed: float) -> None:
        """``elapsed`` seconds of the trajectory have been played."""
        self.set_progress(elapsed / self.duration if self.duration > 0.0 else 0.0)
