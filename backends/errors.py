"""Errors a backend raises for what goes wrong on the robot's side (not a bug, not the user's input).

Both are :class:`~clutterbt.executive.errors.BackendFailure`: a node that does not handle one ends
the run as FAILURE with its message as the reason (exit code 1), never as a traceback.
"""

from __future__ import annotations

from clutterbt.executive.errors import BackendDisconnected, BackendFailure

__all__ = ["BackendDisconnected", "BackendFailure", "CameraError"]


class CameraError(BackendFailure):
    """A camera delivered no frame (dropped, timed out); the next capture may work."""
