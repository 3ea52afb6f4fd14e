"""Shared fixtures of the loading and validation tests: a registry and a scratch tree directory."""

from __future__ import annotations

import textwrap
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees
import pytest
from clutterbt.executive.errors import Diagnostic, TreeError
from clutterbt.executive.loading.load import LoadedTree, load_tree, validate_tree
from clutterbt.executive.registry import NodeRegistry


@pytest.fixture(scope="session")
def registry() -> NodeRegistry:
    """Every installed node type (built once: entry points are loaded only here)."""
    return NodeRegistry.from_entry_points()


@dataclass
class TreeFiles:
    """Tree files written to a scratch directory that is also the working directory.

    Because the directory is the working directory, diagnostics name files as written
    (``main.yaml``, ``sub/c.yaml``), so tests can compare ``file:line:col`` exactly.
    """

    root: Path
    registry: NodeRegistry

    def write(self, name: str, text: str) -> Path:
        path = self.root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
        return path

    def diagnostics(self, text: str, *, name: str = "main.yaml", **kwargs: Any) -> list[Diagnostic]:
        self.write(name, text)
        return validate_tree(name, registry=self.registry, **kwargs)

    def load(self, text: str, *, name: str = "main.yaml", **kwargs: Any) -> LoadedTree:
        self.write(name, text)
        return load_tree(name, registry=self.registry, **kwargs)

    def error(self, text: str, *, name: str = "main.yaml", **kwargs: Any) -> Diagnostic:
        """The one diagnostic of ``text`` (fails the test when there is not exactly one)."""
        self.write(name, text)
        with pytest.raises(TreeError) as raised:
            load_tree(name, registry=self.registry, **kwargs)
        found = raised.value.diagnostics
        assert len(found) == 1, "expected one diagnostic, got:\n" + "\n".join(map(str, found))
        return found[0]


@pytest.fixture
def trees(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, registry: NodeRegistry) -> TreeFiles:
    monkeypatch.chdir(tmp_path)
    return TreeFiles(tmp_path, registry)


@pytest.fixture
def clean_blackboard() -> Iterator[None]:
    """An empty py_trees blackboard before and after the test."""
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
