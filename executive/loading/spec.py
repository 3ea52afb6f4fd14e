"""The parsed form of a tree file, before parameters are applied.

A tree file (see docs/trees.md) parses into a :class:`TreeSpec`; each node into a
:class:`NodeSpec`. Every binding keeps the :class:`~clutterbt.executive.errors.SourceLocation`
it was written at, so later checks can point at the exact line.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clutterbt.executive.errors import SourceLocation


class BindingKind(enum.Enum):
    """What a port or option value refers to."""

    LITERAL = "literal"  #: a YAML value, used as is
    KEY = "key"  #: a blackboard key, written ``{key}``
    PARAM = "param"  #: a tree parameter, written ``$name``


@dataclass(frozen=True)
class Binding:
    """One port or option value as written: its kind, the value/key/parameter name, and where."""

    kind: BindingKind
    value: Any
    loc: SourceLocation


class NodeKind(enum.Enum):
    """The four kinds of node in a tree file."""

    COMPOSITE = "composite"
    DECORATOR = "decorator"
    LEAF = "leaf"
    SUBTREE = "subtree"


@dataclass(frozen=True)
class ParamSpec:
    """A declared tree parameter: ``type`` is a Python type from :data:`~.ptypes.PARAM_TYPES`."""

    name: str
    data_type: Any
    default: Any
    has_default: bool
    description: str
    loc: SourceLocation


class Direction(enum.Enum):
    """Direction of a subtree interface port, seen from inside the subtree."""

    IN = "in"
    OUT = "out"
    INOUT = "inout"


@dataclass(frozen=True)
class InterfacePort:
    """A port of a subtree file: how the including tree passes data in or takes it out."""

    name: str
    direction: Direction
    data_type: Any
    required: bool
    default: Any
    has_default: bool
    description: str
    loc: SourceLocation


@dataclass(frozen=True)
class RunConfig:
    """The ``run:`` section: defaults for how a tree is run (the CLI overrides each)."""

    backend: str | None = None
    backend_options: dict[str, Any] = field(default_factory=dict)
    tick_period: float | None = None
    max_duration: float | None = None
    loc: SourceLocation | None = None


@dataclass
class NodeSpec:
    """One node as written.

    ``type`` is the composite or decorator keyword (``sequence``, ``retry``...), the
    registered node type for a leaf (``Wait``), or ``subtree``. ``options`` holds composite
    and decorator settings; ``ports`` a leaf's (or a subtree include's) port bindings.
    """

    kind: NodeKind
    type: str
    name: str
    loc: SourceLocation
    options: dict[str, Binding] = field(default_factory=dict)
    ports: dict[str, Binding] = field(default_factory=dict)
    children: list[NodeSpec] = field(default_factory=list)
    subtree: TreeSpec | None = None
    subtree_params: dict[str, Binding] = field(default_factory=dict)
    namespace: str | None = None
    explicit_name: bool = False
    port_locs: dict[str, SourceLocation] = field(default_factory=dict)
    """Where each port's name is written (its binding's ``loc`` is where the value is)."""
    subtree_param_locs: dict[str, SourceLocation] = field(default_factory=dict)
    """Where each subtree parameter's name is written."""


@dataclass
class TreeSpec:
    """A whole tree file: its name, parameters, interface ports, initial blackboard and root."""

    name: str
    file: Path
    description: str = ""
    params: dict[str, ParamSpec] = field(default_factory=dict)
    ports: dict[str, InterfacePort] = field(default_factory=dict)
    blackboard: dict[str, Binding] = field(default_factory=dict)
    run: RunConfig = field(default_factory=RunConfig)
    root: NodeSpec | None = None
    loc: SourceLocation | None = None
