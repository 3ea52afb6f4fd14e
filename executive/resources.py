"""Objects the nodes of one run share, created on first use and closed when the run ends.

A node that needs something costly that other nodes need too (a planning scene: a collision
world that perception keeps up to date and every planner reads) asks the run for it by key
(:meth:`Node.shared <clutterbt.executive.node.Node.shared>`); the first request creates it with
the factory given, later requests get the same object. The runner closes every resource after
the nodes have shut down, in the reverse order of creation, so one resource may use another.

The executive knows nothing of what the resources are: a key is any string (by convention the
skill's module, ``clutterbt.skills.core.planning_scene``), a resource any object; one with a
``close()`` method is closed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

__all__ = ["RunResources"]

T = TypeVar("T")


class RunResources:
    """One run's shared objects by key (see the module docstring)."""

    def __init__(self) -> None:
        self._items: dict[str, Any] = {}
        self._closed = False

    def get(self, key: str, factory: Callable[[], T]) -> T:
        """The resource ``key``, created by ``factory()`` on the first request.

        Raises:
            RuntimeError: the run's resources are closed (the run has ended).
        """
        if self._closed:
            raise RuntimeError(f"resource {key!r} asked for after the run ended")
        if key not in self._items:
            self._items[key] = factory()
        return cast(T, self._items[key])

    def __contains__(self, key: str) -> bool:
        return key in self._items

    def keys(self) -> list[str]:
        """The keys of the resources created so far, in creation order."""
        return list(self._items)

    def close(self) -> list[str]:
        """Close every resource (newest first); returns one message per resource whose ``close()`` raised. Idempotent."""
        problems: list[str] = []
        for key in reversed(list(self._items)):
            close = getattr(self._items[key], "close", None)
            if callable(close):
                try:
                    close()
                except Exception as error:  # noqa: BLE001 - one resource's failure must not keep the others open
                    problems.append(f"closing resource {key!r} failed: {type(error).__name__}: {error}")
        self._items.clear()
        self._closed = True
        return problems
