"""Registries of node types, backends, CLI commands and benchmarks, filled from entry points.

Packages extend clutterbt through five entry-point groups (see docs/extending.md):

- ``clutterbt.nodes``: a callable ``register(registry: NodeRegistry) -> None``;
- ``clutterbt.backends``: a backend factory ``(options) -> Backend``;
- ``clutterbt.commands``: a :class:`~.cli.plugin.Command`;
- ``clutterbt.benchmarks``: a :class:`~.bench.base.Benchmark`;
- ``clutterbt.report``: a callable ``contribute(run, page) -> None`` adding sections to
  ``report.html`` (:mod:`.report.contrib`).

Node types come only from here, never from importing a name written in a tree file.
"""

from __future__ import annotations

import keyword
import re
from collections.abc import Iterator
from dataclasses import dataclass
from importlib import metadata
from typing import Any

import py_trees
from clutterbt.executive.errors import RegistryError
from clutterbt.executive.loading.parse import suggest
from clutterbt.executive.loading.vocabulary import KEYWORDS, NODE_NAME_KEY, SUBTREE
from py_trees.ports import PortInformation, PortsMixin

NODES_GROUP = "clutterbt.nodes"
BACKENDS_GROUP = "clutterbt.backends"
COMMANDS_GROUP = "clutterbt.commands"
BENCHMARKS_GROUP = "clutterbt.benchmarks"
REPORT_GROUP = "clutterbt.report"

_TYPE_NAME_RE = re.compile(r"^[A-Z][A-Za-z0-9_]*$")
_PORT_NAME_RE = re.compile(r"^[a-z_][a-z0-9_]*$")


@dataclass(frozen=True)
class NodeType:
    """A registered leaf node type: its tree-file name, class and where it came from."""

    name: str
    cls: type[py_trees.behaviour.Behaviour]
    description: str
    source: str

    @property
    def input_ports(self) -> dict[str, PortInformation]:
        """Declared input ports (py_trees :class:`~py_trees.ports.PortInformation`)."""
        return dict(getattr(self.cls, "INPUT_PORTS", {}))

    @property
    def output_ports(self) -> dict[str, PortInformation]:
        """Declared output ports."""
        return dict(getattr(self.cls, "OUTPUT_PORTS", {}))

    def create(self, name: str) -> py_trees.behaviour.Behaviour:
        """A new instance named ``name`` (its ports are wired later, by the builder)."""
        return self.cls(name=name)


def _description_of(cls: type) -> str:
    doc = (cls.__doc__ or "").strip()
    return doc.split("\n\n")[0].replace("\n", " ").strip() if doc else ""


class NodeRegistry:
    """Node types by name. Create one with :meth:`from_entry_points` or empty, then :meth:`register`."""

    def __init__(self) -> None:
        self._types: dict[str, NodeType] = {}
        self._source = "python"

    @classmethod
    def from_entry_points(cls, group: str = NODES_GROUP) -> NodeRegistry:
        """A registry holding every node type that installed packages register under ``group``."""
        registry = cls()
        for entry_point in sorted(metadata.entry_points(group=group), key=lambda ep: ep.name):
            register = load_entry_point(entry_point)
            if not callable(register):
                raise RegistryError(f"entry point '{entry_point.name}' ({entry_point.value}) of {group} is not a register(registry) function")
            registry._source = f"{entry_point.name} ({entry_point.value})"
            try:
                register(registry)
            finally:
                registry._source = "python"
        return registry

    def register(self, cls: type[Any], name: str | None = None, *, description: str | None = None) -> type[Any]:
        """Register the node class ``cls`` under ``name`` (default: the class name).

        ``cls`` must combine :class:`py_trees.ports.PortsMixin` with a py_trees
        ``Behaviour`` and declare ``INPUT_PORTS``/``OUTPUT_PORTS``. Returns ``cls``, so it
        also works as a decorator: ``registry.register(MyNode)``.

        Raises:
            RegistryError: for a bad name, a class that is not a ports behaviour, a port
                named ``name`` (reserved for the node's name) or a name already taken.
        """
        if not isinstance(cls, type):
            raise RegistryError(f"register() takes a node class, got the instance {cls!r}")
        name = name or cls.__name__
        if not _TYPE_NAME_RE.match(name) or name in KEYWORDS or name == SUBTREE:
            raise RegistryError(f"node type name '{name}' must be CamelCase (a capital letter, then letters, digits, '_')")
        if not (isinstance(cls, type) and issubclass(cls, PortsMixin) and issubclass(cls, py_trees.behaviour.Behaviour)):
            raise RegistryError(f"node type '{name}': {cls!r} must subclass py_trees.ports.PortsMixin and py_trees.behaviour.Behaviour")
        if not (hasattr(cls, "INPUT_PORTS") and hasattr(cls, "OUTPUT_PORTS")):
            raise RegistryError(f"node type '{name}': {cls.__name__} declares no INPUT_PORTS/OUTPUT_PORTS")
        for port in (*cls.INPUT_PORTS, *cls.OUTPUT_PORTS):
            if port == NODE_NAME_KEY or not _PORT_NAME_RE.match(port) or keyword.iskeyword(port):
                raise RegistryError(f"node type '{name}': port name '{port}' is reserved or not snake_case")
        existing = self._types.get(name)
        if existing is not None and existing.cls is not cls:
            raise RegistryError(f"node type '{name}' is registered twice: by {existing.source} and by {self._source}")
        self._types[name] = NodeType(name, cls, description or _description_of(cls), self._source)
        return cls

    def get(self, name: str) -> NodeType:
        """The node type ``name``; :class:`RegistryError` with a suggestion when unknown."""
        try:
            return self._types[name]
        except KeyError:
            raise RegistryError(f"unknown node type '{name}'{suggest(name, self.names())}") from None

    def names(self) -> list[str]:
        """Registered names, sorted."""
        return sorted(self._types)

    def __contains__(self, name: object) -> bool:
        return name in self._types

    def __iter__(self) -> Iterator[NodeType]:
        return iter(self._types[name] for name in self.names())

    def __len__(self) -> int:
        return len(self._types)


def load_entry_point(entry_point: metadata.EntryPoint) -> Any:
    """Load ``entry_point``, turning any import failure into a :class:`RegistryError` naming it."""
    try:
        return entry_point.load()
    except Exception as error:
        raise RegistryError(
            f"cannot load entry point '{entry_point.name}' ({entry_point.value}) of {entry_point.group}: {type(error).__name__}: {error}"
        ) from error


def plugins(group: str) -> dict[str, metadata.EntryPoint]:
    """Entry points of ``group`` by name (not loaded)."""
    return {ep.name: ep for ep in metadata.entry_points(group=group)}


def load_plugin(group: str, name: str, what: str) -> Any:
    """Load the entry point ``name`` of ``group``; ``what`` names the kind in messages ("backend")."""
    available = plugins(group)
    if name not in available:
        known = ", ".join(sorted(available)) or "none installed"
        raise RegistryError(f"unknown {what} '{name}'{suggest(name, sorted(available))}; available: {known}")
    return load_entry_point(available[name])
