"""The resolved form of a tree: parameters applied, subtrees inlined, keys absolute.

This is what the validator checks and the builder builds. Every node has a unique
``path`` (``/Main/Lift/Descend``) made of node names, used by the run log, mocks and
replay; every port is either a literal value or an absolute blackboard key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clutterbt.executive.errors import SourceLocation
from clutterbt.executive.loading.spec import NodeKind, RunConfig


@dataclass
class ResolvedPort:
    """A port as it will be wired: an absolute blackboard ``key``, or a literal ``value``.

    ``param`` names the tree parameter the literal came from, for messages.
    """

    name: str
    loc: SourceLocation
    key: str | None = None
    value: Any = None
    param: str | None = None
    name_loc: SourceLocation | None = None

    @property
    def is_literal(self) -> bool:
        """Whether the port carries a literal value rather than a blackboard key."""
        return self.key is None


@dataclass
class Seed:
    """A blackboard value written before the first tick (``blackboard:`` entries, literal subtree inputs)."""

    key: str
    value: Any
    data_type: Any
    loc: SourceLocation
    origin: str


@dataclass
class ResolvedNode:
    """One node of the resolved tree.

    ``reads``/``writes`` list, for a subtree include, the absolute keys its interface
    ports take in and give out (the data-flow check reports at the include's line);
    ``namespace`` is the blackboard namespace the node's private keys live in.
    """

    kind: NodeKind
    type: str
    name: str
    path: str
    loc: SourceLocation
    namespace: str = "/"
    options: dict[str, Any] = field(default_factory=dict)
    option_locs: dict[str, SourceLocation] = field(default_factory=dict)
    ports: dict[str, ResolvedPort] = field(default_factory=dict)
    children: list[ResolvedNode] = field(default_factory=list)
    reads: list[tuple[str, Any, SourceLocation]] = field(default_factory=list)
    writes: list[tuple[str, Any, SourceLocation]] = field(default_factory=list)
    seeds: list[Seed] = field(default_factory=list)

    def walk(self) -> list[ResolvedNode]:
        """This node and its descendants, in pre-order (the order they first tick)."""
        nodes = [self]
        for child in self.children:
            nodes.extend(child.walk())
        return nodes


@dataclass
class ResolvedTree:
    """A tree ready to check and build, with the parameter values it was resolved with."""

    name: str
    file: Path
    root: ResolvedNode
    params: dict[str, Any]
    run: RunConfig
    seeds: list[Seed] = field(default_factory=list)
    provided: list[tuple[str, Any]] = field(default_factory=list)
    """Keys the caller provides (a root file's interface inputs), with their types."""
    missing_inputs: list[str] = field(default_factory=list)
    """Required interface inputs of a root file that no ``--set``/``params`` value gave."""
