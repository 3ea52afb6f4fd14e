"""Loading a tree: find the file, parse, resolve parameters, check against the registry.

:func:`load_tree` is the one entry point; it raises :class:`~.errors.TreeError` with
every diagnostic found, so nothing is built from a tree that has any error.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from clutterbt.executive.errors import Diagnostic, SourceLocation, TreeError
from clutterbt.executive.loading.check import check_tree
from clutterbt.executive.loading.locate import find_tree, looks_like_path, shipped_tree_stems
from clutterbt.executive.loading.parse import parse_tree, suggest
from clutterbt.executive.loading.resolve import resolve
from clutterbt.executive.loading.resolved import ResolvedTree
from clutterbt.executive.loading.spec import TreeSpec
from clutterbt.executive.registry import NodeRegistry


@dataclass
class LoadedTree:
    """A checked tree: the parsed spec, its resolution with the given parameters, and the registry."""

    spec: TreeSpec
    resolved: ResolvedTree
    registry: NodeRegistry
    path: Path

    @property
    def name(self) -> str:
        """The tree's name (its ``tree:`` field)."""
        return self.spec.name

    @property
    def params(self) -> dict[str, Any]:
        """The parameter values in force (defaults, overridden by the caller)."""
        return dict(self.resolved.params)


def locate_tree(ref: str | Path, search_paths: Sequence[Path] = ()) -> Path:
    """The file a tree reference names: a path, or a stem of a shipped tree or one in ``search_paths``.

    Raises:
        TreeError: when there is no such file (the message lists the shipped trees).
    """
    text = str(ref)
    path = find_tree(text, search_paths=search_paths)
    if path is not None:
        return path
    if looks_like_path(text):
        message = "tree file not found"
    else:
        stems = shipped_tree_stems()
        message = f"no tree named '{text}'{suggest(text, stems)}; shipped trees: {', '.join(stems) or 'none'}"
    raise TreeError([Diagnostic(SourceLocation(text), message)])


def load_tree(
    ref: str | Path,
    *,
    registry: NodeRegistry | None = None,
    params: Mapping[str, Any] | None = None,
    set_text: Mapping[str, str] | None = None,
    search_paths: Sequence[Path] = (),
) -> LoadedTree:
    """Load and completely check the tree ``ref`` (a path or a stem).

    Args:
        ref: ``trees/find_in_bin.yaml``, or a stem such as ``find_in_bin``.
        registry: node types to check against; default: every installed entry point.
        params: parameter values as Python values.
        set_text: parameter values as command-line text (``--set name=value``).
        search_paths: extra directories where stems (and subtree stems) are looked up.

    Raises:
        TreeError: with every diagnostic, each naming ``file:line:col``.
    """
    registry = registry if registry is not None else NodeRegistry.from_entry_points()
    path = locate_tree(ref, search_paths)
    shown = str(ref) if looks_like_path(str(ref)) else None
    spec, diagnostics = parse_tree(path, search_paths=search_paths, shown=shown)
    if spec is None or diagnostics:
        raise TreeError(diagnostics)
    resolved, diagnostics = resolve(spec, params=params, set_text=set_text)
    if resolved is None or diagnostics:
        raise TreeError(diagnostics)
    diagnostics = check_tree(resolved, registry)
    if diagnostics:
        raise TreeError(diagnostics)
    return LoadedTree(spec, resolved, registry, path)


def validate_tree(
    ref: str | Path,
    *,
    registry: NodeRegistry | None = None,
    params: Mapping[str, Any] | None = None,
    set_text: Mapping[str, str] | None = None,
    search_paths: Sequence[Path] = (),
) -> list[Diagnostic]:
    """Every diagnostic of the tree ``ref`` (empty when it is valid)."""
    try:
        load_tree(ref, registry=registry, params=params, set_text=set_text, search_paths=search_paths)
    except TreeError as error:
        return list(error.diagnostics)
    return []
