"""What the executive needs of a backend, and how backends are found by name.

The full hardware abstraction (arms, cameras, suction...) is ``clutterbt.backends``; the
executive only drives a backend's clock and tells it where to report what it does.
Backends are registered under the entry-point group ``clutterbt.backends``: each entry
point names a factory ``(options: dict[str, str | Any]) -> Backend``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from clutterbt.executive.errors import ClutterbtError, UsageError
from clutterbt.executive.registry import BACKENDS_GROUP, load_plugin


@runtime_checkable
class EventSink(Protocol):
    """Where backends and nodes report commands, results and faults (the run log)."""

    def emit(self, event: str, **fields: Any) -> None:
        """Record one event of kind ``event`` (``command``, ``result``, ``fault``...) with JSON-able fields."""
        ...


@runtime_checkable
class RunFolderSink(EventSink, Protocol):
    """A sink that writes a run folder: a plugin may put its own files beside ``events.jsonl`` there.

    The run's event log is one (:class:`~clutterbt.executive.runlog.EventLog`). A backend given it
    through ``attach_event_sink`` may write files of its own into :attr:`run_folder` (a stub
    driver's ``commands.jsonl``); the executive knows nothing of them, and a ``clutterbt.report``
    contributor may show them.
    """

    @property
    def run_folder(self) -> Path | None:
        """The run folder, or None when the run writes no files."""
        ...


@runtime_checkable
class Backend(Protocol):
    """The part of a backend the runner uses. It is also the run's clock."""

    def now(self) -> float:
        """The backend's time in seconds (sim time in simulation)."""
        ...

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds pass: step physics, or wait on hardware. Never blocks longer than ``dt`` of real time on hardware."""
        ...

    def attach_event_sink(self, sink: EventSink) -> None:
        """Report commands, results and faults to ``sink`` from now on."""
        ...

    def info(self) -> dict[str, Any]:
        """JSON-able description for the run summary: name, seed, options."""
        ...

    def close(self) -> None:
        """Release every resource; idempotent."""
        ...


@runtime_checkable
class EndChecks(Protocol):
    """A backend that can check its robot's state when a run ends (optional; the runner calls it if present).

    The checks are the backend's to define (the robot's tools and arms); the executive only writes
    them into ``summary.json`` under ``invariants`` and says when one fails.
    """

    def end_checks(self, success: bool) -> list[dict[str, Any]]:
        """Checks of the robot's state at the end of a run that ended in SUCCESS (``success``) or not.

        Returns:
            One ``{"name": str, "holds": bool, "detail": str}`` per check. The backend may let a
            little of its clock pass first, so that a motion cancelled by a halt comes to rest.
        """
        ...


def create_backend(name: str, options: Mapping[str, Any]) -> Backend:
    """Create the backend registered as ``name`` with ``options``.

    Raises:
        RegistryError: when no backend of that name is installed (with a did-you-mean).
        UsageError: when the backend rejects its options (its message, prefixed by the name).
    """
    factory = load_plugin(BACKENDS_GROUP, name, "backend")
    try:
        backend: Backend = factory(dict(options))
    except ClutterbtError:
        raise
    except (ValueError, TypeError, KeyError) as error:
        raise UsageError(f"backend '{name}': {error}") from None
    return backend
