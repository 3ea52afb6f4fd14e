"""The base class of clutterbt node types: a py_trees ports behaviour with a clock and a backend.

The lifecycle is py_trees' own (see :class:`py_trees.behaviour.Behaviour`): ``__init__``
configures only; ``setup(**kwargs)`` receives the run's ``clock``, ``backend``, event
``sink`` and shared ``resources`` from the runner; ``initialise()`` starts work (a backend action, say);
``update()`` polls it and never blocks; ``terminate(new_status)`` cancels it when the
node is pre-empted (``new_status`` is ``INVALID``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import py_trees
from clutterbt.executive.backend import EventSink
from clutterbt.executive.errors import UsageError
from clutterbt.executive.resources import RunResources
from clutterbt.executive.running.clock import Clock
from py_trees.ports import BehaviourWithPorts

T = TypeVar("T")


class SetupError(UsageError):
    """A node cannot run as configured (for example, it needs a backend and the run has none).

    It is a :class:`~.errors.UsageError`: the run ends with exit code 2, as for any bad input.
    """


class Node(BehaviourWithPorts):
    """Base of every clutterbt leaf: declare ``INPUT_PORTS``/``OUTPUT_PORTS``, implement ``update``.

    The class docstring's first paragraph is the node's description in the catalog.
    Outputs written with :meth:`set_output` are checked against the port type and reported
    to the run log.
    """

    def __init__(self, name: str) -> None:
        super().__init__(name=name)
        self._clock: Clock | None = None
        self._backend: Any = None
        self._sink: EventSink | None = None
        self._artifacts: Path | None = None
        self._resources: RunResources | None = None
        self._own_resources = False
        self._artifact_count = 0
        self.path = f"/{name}"

    def setup(self, **kwargs: Any) -> None:
        """Take the run's ``clock``, ``backend``, ``sink``, ``artifacts`` folder and ``resources`` (each optional) from the runner."""
        self._clock = kwargs.get("clock", self._clock)
        self._backend = kwargs.get("backend", self._backend)
        self._sink = kwargs.get("sink", self._sink)
        self._artifacts = kwargs.get("artifacts", self._artifacts)
        self._resources = kwargs.get("resources", self._resources)

    @property
    def clock(self) -> Clock:
        """The run's clock; raises :class:`SetupError` before ``setup``."""
        if self._clock is None:
            raise SetupError(f"{self.path}: no clock; setup() was not called with clock=")
        return self._clock

    @property
    def backend(self) -> Any:
        """The run's backend; raises :class:`SetupError` when the run has none."""
        if self._backend is None:
            raise SetupError(f"{self.path}: this node needs a backend (run with --backend NAME)")
        return self._backend

    @property
    def has_backend(self) -> bool:
        """Whether the run has a backend."""
        return self._backend is not None

    def shared(self, key: str, factory: Callable[[], T]) -> T:
        """The run's resource ``key`` (:class:`~.resources.RunResources`), made by ``factory()`` on the run's first request.

        Outside a run (a node set up without ``resources``) the node keeps a private set, closed at
        its ``shutdown``.
        """
        if self._resources is None:
            self._resources = RunResources()
            self._own_resources = True
        return self._resources.get(key, factory)

    def shutdown(self) -> None:
        """Close the resources this node made for itself outside a run (a run's own are the runner's to close)."""
        if self._own_resources and self._resources is not None:
            self._resources.close()
            self._resources = None
            self._own_resources = False

    def emit(self, event: str, **fields: Any) -> None:
        """Report an event to the run log (a no-op outside a logged run)."""
        if self._sink is not None:
            self._sink.emit(event, node=self.path, **fields)

    def set_output(self, port: str, value: Any) -> None:
        """Write ``value`` to output ``port``, type-checked, and log the write."""
        self._set_output(port, value)
        if self._sink is not None:
            self._sink.emit("write", node=self.path, port=port, key=self._get_blackboard_key(port), value=value)

    @property
    def records_artifacts(self) -> bool:
        """Whether the run keeps artifacts (it writes a run folder); skip costly pictures otherwise."""
        return self._artifacts is not None

    def write_artifact(self, name: str, data: bytes) -> str | None:
        """Save ``data`` in the run folder's ``artifacts/`` as ``<node>-<n>-<name>``; its path relative to the run folder.

        None (nothing written) when the run keeps no folder. For pictures the run report shows
        (a perception frame with its overlays, a planned sweep): emit an event naming the path.
        """
        if self._artifacts is None:
            return None
        self._artifacts.mkdir(parents=True, exist_ok=True)
        self._artifact_count += 1
        stem = self.name.replace("/", "_").replace(" ", "_")
        file = self._artifacts / f"{stem}-{self._artifact_count:03d}-{name}"
        file.write_bytes(data)
        return f"{self._artifacts.name}/{file.name}"

    def fail(self, message: str) -> py_trees.common.Status:
        """Set the feedback message to ``message`` and return FAILURE (``return self.fail(...)``)."""
        self.feedback_message = message
        return py_trees.common.Status.FAILURE
