"""Diagnostics: what went wrong in a tree file or on the command line, and where.

Every error a user can cause is a :class:`Diagnostic` with a :class:`SourceLocation`;
the CLI prints each as ``FILE:LINE:COL: message`` and exits with code 2. Lines and
columns are 1-based, as editors show them.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class SourceLocation:
    """A position in a source file: ``file`` path as given, 1-based ``line`` and ``col``."""

    file: str
    line: int = 1
    col: int = 1

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(frozen=True)
class Diagnostic:
    """One error found in a tree, a parameter or an option, with where it is."""

    location: SourceLocation
    message: str

    def __str__(self) -> str:
        return f"{self.location}: {self.message}"


class ClutterbtError(Exception):
    """Base of every error clutterbt raises on purpose (never a bug)."""


class TreeError(ClutterbtError):
    """A tree file (or a parameter given for it) is invalid; carries every diagnostic found."""

    def __init__(self, diagnostics: Iterable[Diagnostic]) -> None:
        self.diagnostics: tuple[Diagnostic, ...] = tuple(sorted(diagnostics, key=lambda d: d.location))
        super().__init__("\n".join(str(d) for d in self.diagnostics))


class UsageError(ClutterbtError):
    """A command-line argument, option or API argument is wrong (exit code 2)."""


class RegistryError(ClutterbtError):
    """A node type, backend, command or benchmark could not be registered or found."""


class BackendFailure(ClutterbtError):
    """A backend call failed on the robot's side (a device raised, a command could not be sent).

    Not a bug and not the user's input: the run ends FAILURE with this message as its reason
    (exit code 1), the running nodes halted, the log and summary written. Backends raise it (or a
    subclass) for device errors so that the executive can tell them from a node's bug (ERROR).
    """


class BackendDisconnected(BackendFailure):
    """The backend lost its robot: every later call fails the same way."""
