"""``clutterbt architecture``: the layers' import graph, drawn from the code and checked against the rules.

Every ``import`` and ``from ... import`` in the project's packages (module level, inside functions,
and under ``if TYPE_CHECKING:``: a type-only import is a dependency too) is read with :mod:`ast`
(nothing is imported) and mapped to its layer. The layers and who may import whom:

==========================  ==================================================================
layer                       may import (besides itself, the standard library and third parties)
==========================  ==================================================================
executive                   nothing of the project: it finds the rest through entry points
backends                    executive (its plugin interfaces: the event sink, the errors)
backends.driver             backends, executive (the event sink's and the report's plugin interfaces)
backends.sim                backends, backends.driver, executive
backends.hiro, .mico2       backends, backends.driver, executive
backends.faults             backends, backends.driver, executive
skills.core                 executive, backends, backends.driver
skills.find_in_bin          executive, backends, backends.driver, skills.core
skills.clear_then_grasp     executive, backends, backends.driver, skills.core
bench                       everything: the evaluation layer, the only code besides the backends that
                            may see the simulator's ground truth
trees                       nothing (tree files are data)
==========================  ==================================================================

``backends`` is the contract (protocols, data types, the workspace description in
``backends/workspace/``, robot models, object databases); a backend implementation (``backends.sim``, the stub drivers ``backends.hiro`` and
``backends.mico2``, and the fault-injection wrapper ``backends.faults``) is a layer of its own that may use the contract and the
driver kit, and no other layer may import an implementation. A new package under ``backends/`` or
``skills/`` is an implementation or a paper's package by these rules without editing this table
(a package that belongs to the contract is named in :data:`CONTRACT_PACKAGES`).

``clutterbt architecture`` prints the edges with their counts, writes the graph (``--dot PATH``,
``--svg PATH`` with graphviz), and exits 1 when an edge breaks a rule, naming the file, the line and
the import; ``tests/test_architecture.py`` runs the same check in CI and keeps
``docs/architecture.dot`` current (``make docs`` regenerates it and its SVG).
"""

from __future__ import annotations

import argparse
import ast
import subprocess
import sys
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["COMMAND", "ArchitectureCommand", "Edge", "Import", "Violation", "check", "collect", "data_reads", "edges", "layer_of", "layers", "to_dot"]

PACKAGES: tuple[str, ...] = ("executive", "backends", "skills", "bench", "trees")
"""The project's folders installed as ``clutterbt.<folder>``."""

CONTRACT = "backends"
CONTRACT_PACKAGES: tuple[str, ...] = ("workspace",)
"""Packages under ``backends/`` that are part of the contract, not implementations."""
DRIVER_KIT = "backends.driver"
SKILLS_CORE = "skills.core"

ORDER: tuple[str, ...] = (
    "trees",
    "executive",
    "skills.find_in_bin",
    "skills.clear_then_grasp",
    "skills.core",
    "backends.sim",
    "backends.hiro",
    "backends.mico2",
    "backends.faults",
    "backends.driver",
    "backends",
    "bench",
)
"""Layers in drawing order (others, found in the code, follow in name order)."""


@dataclass(frozen=True)
class Import:
    """One import: the file and line it is on, the importing and the imported module (dotted, ``clutterbt.`` dropped) and their layers."""

    file: str
    line: int
    importer: str
    imported: str
    type_only: bool
    source: str
    target: str


@dataclass(frozen=True)
class Edge:
    """Layer ``source`` imports layer ``target`` ``count`` times (``type_only``: every one of them under TYPE_CHECKING)."""

    source: str
    target: str
    count: int
    type_only: bool


@dataclass(frozen=True)
class Violation:
    """An import that breaks a layer rule, with the rule it breaks."""

    item: Import
    rule: str

    def __str__(self) -> str:
        return f"{self.item.file}:{self.item.line}: {self.item.importer} imports clutterbt.{self.item.imported}: {self.rule}"


def layer_of(module: str, root: Path) -> str:
    """The layer of a project module (dotted, without ``clutterbt.``) in the repository ``root``.

    ``skills.find_in_bin.nodes`` -> ``skills.find_in_bin``; ``backends.sim.arm`` -> ``backends.sim``;
    ``backends.types`` (a module, not a package, under ``backends/``) -> ``backends``.
    """
    parts = module.split(".")
    if parts[0] == "backends" and len(parts) > 1 and parts[1] in CONTRACT_PACKAGES:
        return "backends"
    if parts[0] in ("backends", "skills") and len(parts) > 1 and (root / parts[0] / parts[1]).is_dir():
        return f"{parts[0]}.{parts[1]}"
    return parts[0]


def _module_name(root: Path, file: Path) -> str:
    relative = file.relative_to(root).with_suffix("")
    parts = list(relative.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _type_checking_lines(tree: ast.AST) -> set[int]:
    """Lines of the statements inside ``if TYPE_CHECKING:`` blocks."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name | ast.Attribute):
            name = node.test.id if isinstance(node.test, ast.Name) else node.test.attr
            if name == "TYPE_CHECKING":
                for child in node.body:
                    for inner in ast.walk(child):
                        if hasattr(inner, "lineno"):
                            lines.add(inner.lineno)
    return lines


def _imports_of(root: Path, file: Path) -> Iterator[Import]:
    module = _module_name(root, file)
    package = module if file.name == "__init__.py" else module.rpartition(".")[0]
    tree = ast.parse(file.read_text(encoding="utf-8"), filename=str(file))
    type_only = _type_checking_lines(tree)
    where = str(file.relative_to(root))
    for node in ast.walk(tree):
        if not isinstance(node, ast.Import | ast.ImportFrom):
            continue
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif node.level:
            base = package.split(".")
            base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
            names = [".".join([*base, node.module] if node.module else base)]
        elif node.module:
            names = [node.module]
        for name in names:
            # a relative import is resolved against the folder names (backends/sim/x.py: ``from ..types`` -> backends.types)
            imported = (
                name.removeprefix("clutterbt.")
                if name.startswith("clutterbt.")
                else name
                if isinstance(node, ast.ImportFrom) and node.level
                else None
            )
            if imported is not None and imported.split(".")[0] in PACKAGES:
                yield Import(where, node.lineno, module, imported, node.lineno in type_only, layer_of(module, root), layer_of(imported, root))


def data_reads(root: Path) -> list[tuple[str, str]]:
    """(layer, package) for each package whose files a layer reads: ``resources.files("clutterbt.<package>")`` in its code."""
    found: set[tuple[str, str]] = set()
    for package in PACKAGES:
        for file in sorted((root / package).rglob("*.py")):
            for node in ast.walk(ast.parse(file.read_text(encoding="utf-8"))):
                func = node.func if isinstance(node, ast.Call) else None
                called = func.attr if isinstance(func, ast.Attribute) else func.id if isinstance(func, ast.Name) else ""
                argument = node.args[0] if isinstance(node, ast.Call) and node.args else None
                if (
                    called == "files"
                    and isinstance(argument, ast.Constant)
                    and isinstance(argument.value, str)
                    and argument.value.startswith("clutterbt.")
                ):
                    target = argument.value.removeprefix("clutterbt.")
                    if target in PACKAGES and target != package:
                        found.add((layer_of(_module_name(root, file), root), target))
    return sorted(found)


def layers(root: Path) -> list[str]:
    """Every layer: the top-level packages and each package directly under ``backends/`` and ``skills/``, in drawing order.

    ``skills`` itself is only the namespace of the skill packages, not a layer.
    """
    found = set(PACKAGES) - {"skills"}
    for parent in ("backends", "skills"):
        found |= {
            f"{parent}.{d.name}"
            for d in (root / parent).iterdir()
            if (d / "__init__.py").is_file() and layer_of(f"{parent}.{d.name}", root) != parent
        }
    return sorted(found, key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))


def collect(root: Path) -> list[Import]:
    """Every import of a project module in the project's packages under ``root`` (the repository)."""
    found: list[Import] = []
    for package in PACKAGES:
        for file in sorted((root / package).rglob("*.py")):
            found.extend(_imports_of(root, file))
    return found


def _rule(source: str, target: str) -> str | None:
    """Why layer ``source`` may not import layer ``target`` (None: it may)."""
    if source in (target, "bench"):
        return None
    if target == "bench":
        return "nothing imports the evaluation layer (bench may import everything, not the reverse)"
    if source == "executive":
        return "the executive knows nothing of robots: it finds skills, backends and benchmarks through entry points"
    if source == "trees":
        return "tree packages hold data only"
    implementation = target.startswith("backends.") and target != DRIVER_KIT
    if implementation:
        return "only the evaluation layer may import a backend implementation: skills see the contract and the driver kit"
    if source == CONTRACT:
        return None if target == "executive" else "the contract imports no implementation"
    if source.startswith("backends."):
        return (
            None
            if target in ("executive", CONTRACT, DRIVER_KIT)
            else "a backend uses the contract, the driver kit and the executive's plugin interfaces only"
        )
    if source.startswith("skills."):
        if target in ("executive", CONTRACT, DRIVER_KIT):
            return None
        if source == SKILLS_CORE:
            return "the shared core knows neither paper's package"
        if target == SKILLS_CORE:
            return None
        if target.startswith("skills."):
            return "one paper's skills do not import the other's: share through skills.core"
    return None if target in ("executive", CONTRACT) else f"{source} may not import {target}"


def check(imports: Sequence[Import]) -> list[Violation]:
    """The imports that break a rule (:func:`_rule`), in file order."""
    violations = []
    for item in imports:
        rule = _rule(item.source, item.target)
        if rule is not None:
            violations.append(Violation(item, rule))
    return violations


def edges(imports: Sequence[Import]) -> list[Edge]:
    """Layer-to-layer edges with their import counts, in drawing order."""
    counts: Counter[tuple[str, str]] = Counter()
    typed: Counter[tuple[str, str]] = Counter()
    for item in imports:
        key = (item.source, item.target)
        if key[0] != key[1]:
            counts[key] += 1
            typed[key] += int(item.type_only)
    rank = {name: i for i, name in enumerate(ORDER)}
    ordered = sorted(counts, key=lambda k: (rank.get(k[0], len(ORDER)), k[0], rank.get(k[1], len(ORDER)), k[1]))
    return [Edge(s, t, counts[(s, t)], typed[(s, t)] == counts[(s, t)]) for s, t in ordered]


def to_dot(imports: Sequence[Import], violations: Sequence[Violation] = (), nodes: Sequence[str] = (), reads: Sequence[tuple[str, str]] = ()) -> str:
    """The layer graph in graphviz's dot language: an arrow per importing pair, labelled with its count.

    Allowed edges are grey (dashed when every import is type-only), forbidden ones red; ``reads``
    (a layer reading another package's files) dotted. ``nodes``: layers to draw even without edges.
    """
    bad = {(v.item.source, v.item.target) for v in violations}
    found = set(nodes) | {i.source for i in imports} | {i.target for i in imports}
    names = sorted(found, key=lambda n: (ORDER.index(n) if n in ORDER else len(ORDER), n))
    lines = [
        "// generated by `clutterbt architecture --dot docs/architecture.dot`; do not edit",
        "digraph layers {",
        '  graph [rankdir=TB, fontname="Helvetica", nodesep=0.5, ranksep=0.6];',
        '  node [shape=box, style="rounded,filled", fillcolor="#f4f6fb", fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize=10, color="#7a8294"];',
    ]
    lines += [f'  "{name}";' for name in names]
    for edge in edges(imports):
        style = ", style=dashed" if edge.type_only else ""
        colour = ', color="#d62728", fontcolor="#d62728", penwidth=2' if (edge.source, edge.target) in bad else ""
        lines.append(f'  "{edge.source}" -> "{edge.target}" [label="{edge.count}"{style}{colour}];')
    lines += [f'  "{source}" -> "{target}" [label="reads files", style=dotted, arrowhead=open];' for source, target in reads]
    lines.append("}")
    return "\n".join(lines) + "\n"


class ArchitectureCommand:
    """``clutterbt architecture``: print the layer edges and any violation; write the graph where asked; exit 1 on a forbidden edge."""

    name = "architecture"
    help = "the layers' import graph, checked against the layer rules (docs/architecture.md)"

    def configure(self, parser: argparse.ArgumentParser) -> None:
        """``--root``, ``--dot PATH``, ``--svg PATH``."""
        parser.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent, help="the repository (default: this installation's)")
        parser.add_argument("--dot", type=Path, help="write the graph in graphviz's dot language here")
        parser.add_argument("--svg", type=Path, help="draw the graph as SVG here (needs graphviz's dot)")

    def run(self, args: argparse.Namespace) -> int:
        """Check and draw; 0 when no edge breaks a rule, 1 otherwise, 2 when the SVG cannot be drawn."""
        imports = collect(args.root)
        violations = check(imports)
        for edge in edges(imports):
            print(f"{edge.source:>24} -> {edge.target:<24} {edge.count:4d} import(s){' (type-only)' if edge.type_only else ''}")
        dot = to_dot(imports, violations, layers(args.root), data_reads(args.root))
        if args.dot is not None:
            args.dot.write_text(dot, encoding="utf-8")
        if args.svg is not None:
            try:
                subprocess.run(["dot", "-Tsvg", "-o", str(args.svg)], input=dot, text=True, check=True)
            except (OSError, subprocess.CalledProcessError) as error:
                print(f"clutterbt architecture: cannot draw {args.svg}: {error}", file=sys.stderr)
                return 2
        for violation in violations:
            print(f"forbidden: {violation}", file=sys.stderr)
        print(f"{len(imports)} imports between the project's layers and within them, {len(violations)} forbidden")
        return 1 if violations else 0


COMMAND = ArchitectureCommand()
"""The ``clutterbt.commands`` entry point ``architecture``."""
