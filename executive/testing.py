"""Helpers for testing node types and trees: what skill tests and failure tests stand on.

- :class:`NodeHarness` / :func:`tick_node`: run one node type with given input values
  (any Python values, not only literals) against a backend or a virtual clock, and read
  what it wrote.
- :func:`mock` / :func:`run_tree`: run a whole tree with nodes whose path matches a glob
  replaced by scripted ones, as ``clutterbt run --mock`` does.

Example::

    result = tick_node("Wait", {"duration": 0.2})
    assert result.status is Status.SUCCESS and result.ticks == 5
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees
from clutterbt.executive.api import run_loaded, settings_of
from clutterbt.executive.errors import SourceLocation, TreeError
from clutterbt.executive.loading.check import check_tree
from clutterbt.executive.loading.load import LoadedTree, load_tree
from clutterbt.executive.loading.resolved import ResolvedNode, ResolvedPort, ResolvedTree, Seed
from clutterbt.executive.loading.spec import NodeKind, RunConfig, TreeSpec
from clutterbt.executive.nodes import parse_status
from clutterbt.executive.registry import NodeRegistry
from clutterbt.executive.resources import RunResources
from clutterbt.executive.running.build import BuiltTree, MockRule, build_tree
from clutterbt.executive.running.clock import Clock, VirtualClock
from clutterbt.executive.running.runner import Runner, RunResult, RunSettings
from py_trees.common import Status

_HERE = SourceLocation("<test>")


@dataclass
class NodeResult:
    """What one node did: final status, ticks taken, outputs written (by port), feedback."""

    status: Status
    ticks: int
    outputs: dict[str, Any] = field(default_factory=dict)
    feedback: str = ""


def _registry_for(node_type: str | type[Any], registry: NodeRegistry | None) -> tuple[NodeRegistry, str]:
    if isinstance(node_type, str):
        return (registry or NodeRegistry.from_entry_points()), node_type
    registry = registry or NodeRegistry()
    if node_type.__name__ not in registry:
        registry.register(node_type)
    return registry, node_type.__name__


class NodeHarness:
    """One node, wired to private keys, ticked by hand.

    Args:
        node_type: a registered name (``"Wait"``) or a node class (registered on the fly).
        inputs: values by input port name, any Python values (checked by the port types).
        backend: the backend to set the node up with (it is also the clock).
        clock: the clock when there is no backend (default: a :class:`VirtualClock`).
        registry: where names are looked up (default: the installed entry points).
    """

    def __init__(
        self,
        node_type: str | type[Any],
        inputs: Mapping[str, Any] | None = None,
        *,
        backend: Any = None,
        clock: Clock | None = None,
        registry: NodeRegistry | None = None,
    ) -> None:
        self.registry, name = _registry_for(node_type, registry)
        declared = self.registry.get(name)
        node = ResolvedNode(NodeKind.LEAF, name, name, f"/{name}", _HERE)
        seeds = []
        for port, value in (inputs or {}).items():
            key = f"/inputs/{port}"
            node.ports[port] = ResolvedPort(port, _HERE, key=key)
            data_type = declared.input_ports[port].data_type if port in declared.input_ports else object
            seeds.append(Seed(key, value, data_type, _HERE, f"input '{port}'"))
        for port in declared.output_ports:
            node.ports[port] = ResolvedPort(port, _HERE, key=f"/outputs/{port}")
        resolved = ResolvedTree(name, Path("<test>"), node, {}, RunConfig(), seeds)
        diagnostics = check_tree(resolved, self.registry)
        if diagnostics:
            raise TreeError(diagnostics)
        spec = TreeSpec(name=name, file=Path("<test>"))
        self.built: BuiltTree = build_tree(LoadedTree(spec, resolved, self.registry, Path("<test>")))
        self.backend = backend
        self.clock: Clock = backend if backend is not None else (clock or VirtualClock())
        self.resources = RunResources()
        self.built.tree.setup(clock=self.clock, backend=backend, resources=self.resources)
        self.ticks = 0

    @property
    def node(self) -> py_trees.behaviour.Behaviour:
        """The node under test."""
        return self.built.root

    def tick(self, dt: float = 0.05) -> Status:
        """Tick once, then let ``dt`` seconds pass on the clock; returns the status after the tick."""
        self.built.tree.tick()
        self.ticks += 1
        status = self.node.status
        if status is Status.RUNNING:
            self.clock.advance(dt)
        return status

    def halt(self) -> None:
        """Pre-empt the node as a parent would (``terminate(INVALID)``)."""
        self.node.stop(Status.INVALID)

    def close(self) -> None:
        """Shut the node down and close the resources it shared (a planning scene); idempotent."""
        self.node.shutdown()
        self.resources.close()

    def __enter__(self) -> NodeHarness:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def outputs(self) -> dict[str, Any]:
        """What the node wrote, by output port."""
        storage = py_trees.blackboard.Blackboard.storage
        return {key.removeprefix("/outputs/"): value for key, value in storage.items() if key.startswith("/outputs/")}


def tick_node(
    node_type: str | type[Any],
    inputs: Mapping[str, Any] | None = None,
    *,
    backend: Any = None,
    clock: Clock | None = None,
    registry: NodeRegistry | None = None,
    dt: float = 0.05,
    max_ticks: int = 10_000,
) -> NodeResult:
    """Tick one node until it stops running (or ``max_ticks``) and report what it did."""
    with NodeHarness(node_type, inputs, backend=backend, clock=clock, registry=registry) as harness:
        status = Status.RUNNING
        while status is Status.RUNNING and harness.ticks < max_ticks:
            status = harness.tick(dt)
        return NodeResult(status, harness.ticks, harness.outputs(), harness.node.feedback_message)


def mock(pattern: str, *statuses: str | Status, delay: float = 0.0, outputs: Mapping[str, Any] | None = None) -> MockRule:
    """A :class:`MockRule`: ``mock("/Main/Grasp", "FAILURE", "SUCCESS")``."""
    parsed = tuple(s if isinstance(s, Status) else parse_status(s) for s in statuses)
    if not parsed:
        raise ValueError("a mock needs at least one status")
    return MockRule(pattern, parsed, delay, dict(outputs or {}))


def run_tree(
    ref: str | Path | LoadedTree,
    *,
    mocks: Sequence[MockRule] = (),
    params: Mapping[str, Any] | None = None,
    backend: Any = None,
    clock: Clock | None = None,
    settings: RunSettings | None = None,
    registry: NodeRegistry | None = None,
) -> tuple[RunResult, Runner]:
    """Load (unless given loaded), build with ``mocks`` and run a tree; a virtual clock by default.

    The same run as :func:`clutterbt.executive.run_tree` (both are :func:`.api.run_loaded`), with
    test defaults: a virtual clock unless a backend or clock is given, no backend unless one is
    given (the tree's ``run.backend`` is not created), and the runner returned too. Without
    ``settings``, the tree's ``run:`` section gives the tick period and maximum duration, as for
    ``clutterbt run``; no run folder is written.
    """
    loaded = ref if isinstance(ref, LoadedTree) else load_tree(ref, registry=registry, params=params)
    return run_loaded(loaded, settings or settings_of(loaded, out_dir=None), backend=backend, clock=clock or VirtualClock(), mocks=mocks)
