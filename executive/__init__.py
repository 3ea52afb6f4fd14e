"""clutterbt.executive: a behavior-tree runtime on py_trees that knows nothing about robots.

Public API (see the README's "Python API")::

    load_tree, validate_tree, build_tree, run_tree   # trees
    NodeRegistry, Node, PortInformation              # node types
    Runner, RunSettings, RunResult, MockRule         # running
    TreeError, UsageError, Diagnostic                # errors

Importing this package does no I/O; node types and backends are found through entry
points only when a registry is built.
"""

from clutterbt.executive.api import run_tree
from clutterbt.executive.errors import ClutterbtError, Diagnostic, RegistryError, SourceLocation, TreeError, UsageError
from clutterbt.executive.loading.load import LoadedTree, load_tree, validate_tree
from clutterbt.executive.loading.ptypes import one_of
from clutterbt.executive.node import Node
from clutterbt.executive.registry import NodeRegistry
from clutterbt.executive.running.build import BuiltTree, MockRule, build_tree
from clutterbt.executive.running.clock import Clock, VirtualClock, WallClock
from clutterbt.executive.running.runner import Runner, RunResult, RunSettings
from py_trees.ports import PortInformation

__all__ = [
    "BuiltTree",
    "Clock",
    "ClutterbtError",
    "Diagnostic",
    "LoadedTree",
    "MockRule",
    "Node",
    "NodeRegistry",
    "PortInformation",
    "RegistryError",
    "RunResult",
    "RunSettings",
    "Runner",
    "SourceLocation",
    "TreeError",
    "UsageError",
    "VirtualClock",
    "WallClock",
    "build_tree",
    "load_tree",
    "one_of",
    "run_tree",
    "validate_tree",
]
