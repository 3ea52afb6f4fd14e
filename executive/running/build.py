"""Building py_trees behaviours from a checked tree, with optional mocks.

Ports are wired through py_trees' own :meth:`~py_trees.ports.PortsMixin.setup_ports`
with absolute remappings. Literal values are written to a private blackboard key per
node and port (``/_literal/<path>/<port>``) and the port remapped to it: py_trees'
``__const_`` string encoding cannot carry mappings or lists of mappings, so typed values
go through the blackboard instead. Building clears the py_trees blackboard first: a
process runs one tree at a time.
"""

from __future__ import annotations

import fnmatch
import math
import re
import types
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import py_trees
from clutterbt.executive.errors import UsageError
from clutterbt.executive.loading.load import LoadedTree
from clutterbt.executive.loading.ptypes import type_name
from clutterbt.executive.loading.resolved import ResolvedNode, ResolvedTree
from clutterbt.executive.loading.spec import NodeKind
from clutterbt.executive.loading.vocabulary import SUBTREE
from clutterbt.executive.node import Node
from clutterbt.executive.nodes import ScriptedBase, parse_status
from clutterbt.executive.registry import NodeRegistry
from clutterbt.executive.running.decorators import ClockTimeout, ConditionGuard, Subtree
from py_trees.common import OneShotPolicy, ParallelPolicy, Status
from py_trees.ports import PortInformation, PortsMixin

_SEGMENT = re.compile(r"[^A-Za-z0-9_]+")


@dataclass(frozen=True)
class MockRule:
    """Replace every node whose path matches ``pattern`` (``fnmatch`` glob) by a scripted node.

    ``statuses`` are returned one per tick, the last repeating; ``delay`` holds each back
    for that many seconds of the run's clock; ``outputs`` are written (by port name) when the
    mock succeeds, so nodes after it find what the real node would have written.
    """

    pattern: str
    statuses: tuple[Status, ...]
    delay: float = 0.0
    outputs: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def parse(cls, text: str) -> MockRule:
        """``PATH_GLOB=STATUS[,STATUS...][@DELAY]``, as given to ``--mock``.

        Raises:
            UsageError: for a malformed rule.
        """
        pattern, sep, script = text.partition("=")
        if not sep or not pattern.strip() or not script.strip():
            raise UsageError(f"--mock '{text}': expected PATH_GLOB=STATUS[,STATUS...][@DELAY], e.g. '/Main/Grasp=FAILURE,SUCCESS'")
        script, _, delay_text = script.partition("@")
        try:
            statuses = tuple(parse_status(s) for s in script.split(","))
            delay = float(delay_text) if delay_text else 0.0
        except ValueError as error:
            raise UsageError(f"--mock '{text}': {error}") from None
        if not math.isfinite(delay) or delay < 0:
            raise UsageError(f"--mock '{text}': the delay must be a number of seconds >= 0")
        return cls(pattern.strip(), statuses, delay)

    def matches(self, path: str) -> bool:
        """Whether this rule replaces the node at ``path``."""
        return fnmatch.fnmatchcase(path, self.pattern)


@dataclass
class BuiltTree:
    """A built tree: the py_trees ``BehaviourTree``, and each node by path in tick (pre-)order."""

    tree: py_trees.trees.BehaviourTree
    nodes: list[tuple[str, py_trees.behaviour.Behaviour]]
    resolved: ResolvedTree
    kinds: dict[str, str]
    types: dict[str, str]
    mocked: list[str]

    @property
    def root(self) -> py_trees.behaviour.Behaviour:
        """The root behaviour."""
        return self.tree.root

    def node(self, path: str) -> py_trees.behaviour.Behaviour:
        """The behaviour at ``path``; ``KeyError`` naming the known paths otherwise."""
        for candidate, behaviour in self.nodes:
            if candidate == path:
                return behaviour
        raise KeyError(f"no node at {path}; paths: {', '.join(p for p, _ in self.nodes)}")


def literal_key(path: str, port: str) -> str:
    """The private blackboard key holding a literal port value of the node at ``path``."""
    segments = [_SEGMENT.sub("_", s) or "_" for s in path.strip("/").split("/")]
    return "/_literal/" + "/".join(segments) + "/" + port


def _mock_class(outputs: dict[str, PortInformation]) -> type[ScriptedBase]:
    ports = {name: PortInformation(info.data_type, required=False, description=info.description) for name, info in outputs.items()}

    def body(namespace: dict[str, Any]) -> None:
        namespace["INPUT_PORTS"] = {}
        namespace["OUTPUT_PORTS"] = ports
        namespace["__doc__"] = ScriptedBase.__doc__

    cls: type[ScriptedBase] = types.new_class("Mock", (ScriptedBase,), {"register": False}, body)
    return cls


class _Builder:
    def __init__(self, registry: NodeRegistry, mocks: Sequence[MockRule]) -> None:
        self.registry = registry
        self.mocks = list(mocks)
        self.nodes: list[tuple[str, py_trees.behaviour.Behaviour]] = []
        self.kinds: dict[str, str] = {}
        self.types: dict[str, str] = {}
        self.mocked: list[str] = []

    def build(self, node: ResolvedNode) -> py_trees.behaviour.Behaviour:
        for rule in self.mocks:
            if rule.matches(node.path):
                return self.mock(node, rule)
        index = len(self.nodes)
        self.nodes.append((node.path, py_trees.behaviours.Dummy("placeholder")))
        self.kinds[node.path] = node.kind.value
        self.types[node.path] = node.type
        for seed in node.seeds:
            py_trees.blackboard.Blackboard.set(seed.key, seed.value)
        behaviour = self.make(node)
        self.nodes[index] = (node.path, behaviour)
        return behaviour

    def make(self, node: ResolvedNode) -> py_trees.behaviour.Behaviour:
        options = node.options
        if node.kind is NodeKind.LEAF:
            return self.leaf(node)
        children = [self.build(child) for child in node.children]
        if node.type == "sequence":
            return py_trees.composites.Sequence(node.name, memory=options["memory"], children=children)
        if node.type == "selector":
            return py_trees.composites.Selector(node.name, memory=options["memory"], children=children)
        if node.type == "parallel":
            return py_trees.composites.Parallel(node.name, policy=self.parallel_policy(options, children), children=children)
        if node.type == SUBTREE:
            tree_name = node.children[0].name if node.children else node.name
            return Subtree(node.name, children[0], tree=tree_name)
        child = children[-1]
        if node.type == "retry":
            return py_trees.decorators.Retry(node.name, child, num_failures=options["attempts"])
        if node.type == "repeat":
            return py_trees.decorators.Repeat(node.name, child, num_success=options["count"])
        if node.type == "timeout":
            return ClockTimeout(node.name, child, duration=options["duration"])
        if node.type == "inverter":
            return py_trees.decorators.Inverter(node.name, child)
        if node.type == "force_success":
            return py_trees.decorators.FailureIsSuccess(node.name, child)
        if node.type == "force_failure":
            return py_trees.decorators.SuccessIsFailure(node.name, child)
        if node.type == "one_shot":
            policy = OneShotPolicy.ON_SUCCESSFUL_COMPLETION if options["policy"] == "on_success" else OneShotPolicy.ON_COMPLETION
            return py_trees.decorators.OneShot(node.name, child, policy=policy)
        if node.type == "guard":
            return ConditionGuard(node.name, condition=children[0], child=children[1])
        raise AssertionError(f"unhandled node type {node.type}")  # the vocabulary and this builder disagree

    @staticmethod
    def parallel_policy(options: dict[str, Any], children: list[py_trees.behaviour.Behaviour]) -> ParallelPolicy.Base:
        if options["policy"] == "success_on_one":
            return ParallelPolicy.SuccessOnOne()
        if options["policy"] == "success_on_selected":
            selected = [c for c in children if c.name in options["selected"]]
            return ParallelPolicy.SuccessOnSelected(children=selected, synchronise=options["synchronise"])
        return ParallelPolicy.SuccessOnAll(synchronise=options["synchronise"])

    def leaf(self, node: ResolvedNode) -> py_trees.behaviour.Behaviour:
        behaviour = self.registry.get(node.type).create(node.name)
        self.wire(behaviour, node)
        return behaviour

    def wire(self, behaviour: py_trees.behaviour.Behaviour, node: ResolvedNode) -> None:
        assert isinstance(behaviour, PortsMixin)
        remappings: dict[str, str] = {}
        declared = {**behaviour.input_ports(), **behaviour.output_ports()}
        for name, port in node.ports.items():
            if name not in declared:
                continue
            if port.is_literal:
                key = literal_key(node.path, name)
                py_trees.blackboard.Blackboard.set(key, port.value)
                remappings[name] = key
            else:
                assert port.key is not None
                remappings[name] = port.key
        behaviour.setup_ports(port_remappings=remappings, subtree_namespace=node.namespace)
        if isinstance(behaviour, Node):
            behaviour.path = node.path

    def mock(self, node: ResolvedNode, rule: MockRule) -> py_trees.behaviour.Behaviour:
        outputs: dict[str, PortInformation] = {}
        if node.kind is NodeKind.LEAF and node.type in self.registry:
            outputs = self.registry.get(node.type).output_ports
        unknown = set(rule.outputs) - set(outputs)
        if unknown:
            raise UsageError(f"mock of {node.path}: {node.type} has no output port {', '.join(sorted(unknown))}")
        behaviour = _mock_class(outputs)(node.name)
        behaviour.script(list(rule.statuses), rule.delay, rule.outputs)
        self.nodes.append((node.path, behaviour))
        self.kinds[node.path] = "mock"
        self.types[node.path] = f"mock of {node.type}"
        self.mocked.append(node.path)
        wired = ResolvedNode(node.kind, node.type, node.name, node.path, node.loc, node.namespace)
        wired.ports = {name: port for name, port in node.ports.items() if name in outputs}
        self.wire(behaviour, wired)
        return behaviour


def build_tree(loaded: LoadedTree, *, mocks: Sequence[MockRule] = (), registry: NodeRegistry | None = None) -> BuiltTree:
    """Build ``loaded`` into py_trees behaviours (clearing the blackboard first).

    Raises:
        UsageError: when a mock rule matches no node (the message lists the paths), or a
            required input port of a root subtree file has no value.
    """
    missing = loaded.resolved.missing_inputs
    if missing:
        ports = loaded.spec.ports
        wanted = ", ".join(f"--set {name}=<{type_name(ports[name].data_type)}>" for name in missing)
        raise UsageError(f"tree '{loaded.name}' takes input ports a parent tree normally gives; to run it alone give {wanted}")
    py_trees.blackboard.Blackboard.clear()
    builder = _Builder(registry or loaded.registry, mocks)
    all_paths = [node.path for node in loaded.resolved.root.walk()]
    unused = [rule.pattern for rule in mocks if not any(rule.matches(path) for path in all_paths)]
    if unused:
        paths = ", ".join(all_paths)
        raise UsageError(f"--mock pattern {', '.join(repr(u) for u in unused)} matches no node; node paths: {paths}")
    for seed in loaded.resolved.seeds:
        py_trees.blackboard.Blackboard.set(seed.key, seed.value)
    root = builder.build(loaded.resolved.root)
    tree = py_trees.trees.BehaviourTree(root)
    return BuiltTree(tree, builder.nodes, loaded.resolved, builder.kinds, builder.types, builder.mocked)
