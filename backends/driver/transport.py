"""The transport seam: where a driver stops and the robot (or a fake of it) begins.

A stub driver turns contract calls into its robot's own calls (``backends/hiro``: hrpsys'
sequence player and I/O; ``backends/mico2``: kinova-ros' actions and services) and hands them to
a transport. Whoever attaches hardware writes one transport with the robot's protocol
(``HiroTransport``, ``Mico2Transport``) and nothing else. What every transport has:

- ``now()``: its clock, s;
- ``advance(dt)``: let ``dt`` seconds pass. The shipped fake controller plays its commands on a
  virtual clock (a dry run is as fast as the CPU allows); a real transport paces the run: it
  returns once ``dt`` of real time has passed since the previous advance (sleeping what is left
  of the tick; never longer), after reading the robot's state;
- ``close()``: release the link; idempotent.

A call the robot refuses, or a link that fails, is a :class:`TransportError`.
"""

from __future__ import annotations

from typing import Protocol

__all__ = ["Transport", "TransportError"]


class TransportError(RuntimeError):
    """The robot (or the link to it) refused or failed a call; the message says which and why."""


class Transport(Protocol):
    """What every robot's transport has (see the module docstring)."""

    def now(self) -> float:
        """The transport's clock, s."""
        ...

    def advance(self, dt: float) -> None:
        """Let ``dt`` s pass (virtual time for a fake; real time, paced, for hardware)."""
        ...

    def close(self) -> None:
        """Release the link; idempotent."""
        ...
