"""Checks of a resolved tree against the node registry, and the static data-flow check.

Reported here: unknown node types (with a did-you-mean), unknown ports, missing required
ports, literals of the wrong type, literals on output ports, and blackboard keys read
before any node writes them (in tick order, i.e. pre-order) or with a type different
from the writer's. Literal values are converted in place to the port's type
(``1`` -> ``1.0`` for a float port), so the builder wires exactly what was checked.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from clutterbt.executive.errors import Diagnostic, SourceLocation
from clutterbt.executive.loading.parse import suggest
from clutterbt.executive.loading.ptypes import TypeMismatch, compatible, conform, is_literal_type, type_name
from clutterbt.executive.loading.resolved import ResolvedNode, ResolvedTree
from clutterbt.executive.loading.spec import NodeKind
from clutterbt.executive.loading.vocabulary import KEYWORDS, SUBTREE
from clutterbt.executive.registry import NodeRegistry


@dataclass
class _Writer:
    data_type: Any
    who: str


def _port_list(names: list[str]) -> str:
    return ", ".join(names) if names else "none"


def check_tree(tree: ResolvedTree, registry: NodeRegistry) -> list[Diagnostic]:
    """Every problem of ``tree`` that needs the registry; converts literal port values in place."""
    diagnostics: list[Diagnostic] = []

    def error(loc: SourceLocation, message: str) -> None:
        diagnostics.append(Diagnostic(loc, message))

    known_types = [*registry.names(), *KEYWORDS, SUBTREE]
    for node in tree.root.walk():
        if node.kind is not NodeKind.LEAF:
            continue
        if node.type not in registry:
            error(node.loc, f"unknown node type '{node.type}'{suggest(node.type, known_types)}")
            continue
        node_type = registry.get(node.type)
        inputs, outputs = node_type.input_ports, node_type.output_ports
        for name, port in node.ports.items():
            if name not in inputs and name not in outputs:
                all_ports = sorted([*inputs, *outputs])
                error(
                    port.name_loc or port.loc, f"unknown port '{name}' of {node.type}{suggest(name, all_ports)}; its ports: {_port_list(all_ports)}"
                )
                continue
            if name in outputs and port.is_literal:
                error(port.loc, f"output port '{name}' of {node.type} must be bound to a blackboard key, e.g. \"{{{name}}}\"")
                continue
            if port.is_literal:
                data_type = inputs[name].data_type
                if not is_literal_type(data_type):
                    error(
                        port.loc,
                        f"port '{name}' of {node.type} takes a {type_name(data_type)}, which cannot be written in a tree file: bind it to a blackboard key",
                    )
                    continue
                origin = f" (from ${port.param})" if port.param else ""
                try:
                    port.value = conform(port.value, data_type, f"port '{name}' of {node.type}{origin}")
                except TypeMismatch as mismatch:
                    error(port.loc, str(mismatch))
        for name, info in inputs.items():
            if info.required and not info.has_default and name not in node.ports:
                described = f": {info.description}" if info.description else ""
                error(node.loc, f"{node.type} needs input port '{name}' ({type_name(info.data_type)}){described}")
    if not diagnostics:
        diagnostics.extend(check_data_flow(tree, registry))
    return diagnostics


def check_data_flow(tree: ResolvedTree, registry: NodeRegistry) -> list[Diagnostic]:
    """Keys read before any earlier node (in tick order) writes them, and type clashes.

    Written at the start: ``blackboard:`` entries, literal subtree inputs and port
    defaults, and a root file's own interface inputs. A node's outputs count as written
    for the nodes after it, whichever branch they are in: this is a static check of
    what *can* have been written, not a proof that it will be.
    """
    diagnostics: list[Diagnostic] = []
    written: dict[str, _Writer] = {}
    reported: set[str] = set()
    for seed in tree.seeds:
        written[seed.key] = _Writer(seed.data_type, seed.origin)
    for key, data_type in tree.provided:
        written[key] = _Writer(data_type, "the tree's caller")

    def read(key: str, data_type: Any, loc: SourceLocation, reader: str) -> None:
        writer = written.get(key)
        if writer is None:
            if key not in reported:
                reported.add(key)
                diagnostics.append(
                    Diagnostic(loc, f"{reader} reads {{{key}}}, which no earlier node writes and no parameter or blackboard entry provides")
                )
            return
        if not compatible(writer.data_type, data_type):
            diagnostics.append(
                Diagnostic(loc, f"{reader} reads {{{key}}} as {type_name(data_type)}, but {writer.who} writes it as {type_name(writer.data_type)}")
            )

    def visit(node: ResolvedNode) -> None:
        for seed in node.seeds:
            written[seed.key] = _Writer(seed.data_type, seed.origin)
        if node.kind is NodeKind.SUBTREE:
            for key, data_type, loc in node.reads:
                read(key, data_type, loc, f"subtree {node.path}")
        if node.kind is NodeKind.LEAF:
            node_type = registry.get(node.type)
            for name, port in node.ports.items():
                if port.key is not None and name in node_type.input_ports:
                    read(port.key, node_type.input_ports[name].data_type, port.loc, f"{node.path} ({node.type}.{name})")
            for name, port in node.ports.items():
                if port.key is not None and name in node_type.output_ports:
                    written[port.key] = _Writer(node_type.output_ports[name].data_type, f"{node.path} ({node.type}.{name})")
        for child in node.children:
            visit(child)
        if node.kind is NodeKind.SUBTREE:
            for key, data_type, loc in node.writes:
                if key not in written:
                    diagnostics.append(Diagnostic(loc, f"subtree port for {{{key}}} is an output, but no node of subtree {node.path} writes it"))
                    written[key] = _Writer(data_type, f"subtree {node.path}")

    visit(tree.root)
    return diagnostics
