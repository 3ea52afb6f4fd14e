"""What a driver does with a command it refuses before sending: fail that command, or stop the run.

Every refusal (a trajectory the kit's validation rejects, a tool command the robot does not have)
is recorded in the driver's :class:`~.commandlog.CommandLog`, and the device log records its fault.
Then, by the driver's ``on_refusal`` option:

- ``fail`` (the contract's plain behaviour): the command ends at once as FAILED with the reason (a
  trajectory's handle has already failed), and the tree may recover;
- ``stop`` (a dry run's, and the stub drivers' default): :class:`CommandRefused` is raised from the
  contract call with the reason, so the run ends there with that error as its outcome, and nothing
  after it is sent. (The executive records an exception raised by a node as the run's ERROR, naming
  the node; the tree's recovery, which would otherwise run in the same tick, never starts.) Should
  anything still reach the driver after that, it is refused too (:meth:`RefusalPolicy.guard`);
  stopping a motion is always allowed.
"""

from __future__ import annotations

from typing import Literal

from .commandlog import CommandLog

__all__ = ["ON_REFUSAL", "CommandRefused", "RefusalPolicy"]

ON_REFUSAL: tuple[str, ...] = ("stop", "fail")
"""The ``on_refusal`` choices (the first is the default)."""


class CommandRefused(RuntimeError):
    """A command the driver would not send, in ``on_refusal=stop``: the message names the device, the joint, the value and the limit."""


class RefusalPolicy:
    """Records refusals and, in ``stop`` mode, ends the run at the first one (see the module docstring).

    Args:
        robot: the robot's name, in messages.
        mode: ``stop`` or ``fail``.
        log: where refusals are recorded.
    """

    def __init__(self, robot: str, mode: Literal["stop", "fail"], log: CommandLog) -> None:
        self.robot = robot
        self.mode = mode
        self._log = log
        self.stopped: str | None = None
        """The first refusal's message once the driver has stopped (``stop`` mode), else None."""

    def guard(self, device: str, asked: str) -> None:
        """Before a command is sent: raise :class:`CommandRefused` if the driver has stopped at an earlier refusal."""
        if self.stopped is not None:
            reason = f"not sent: the driver stopped at an earlier refusal ({self.stopped})"
            self._log.refused(device, asked, reason)
            raise CommandRefused(f"{self.robot}: {device}: {asked}: {reason}")

    def refuse(self, device: str, asked: str, reason: str) -> None:
        """``asked`` for ``device`` was refused before sending because of ``reason``: record it; in ``stop`` mode raise :class:`CommandRefused`."""
        self._log.refused(device, asked, reason)
        if self.mode == "stop":
            self.stopped = f"{device}: {reason}"
            raise CommandRefused(f"{self.robot}: refused before sending: {device}: {asked}: {reason}")
