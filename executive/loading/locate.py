"""Finding tree files: by path, or by stem among the shipped trees and the search paths."""

from __future__ import annotations

import os
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

TREE_SUFFIXES = (".yaml", ".yml")


def shipped_trees_dir() -> Path:
    """The directory of the trees shipped with clutterbt (package ``clutterbt.trees``)."""
    return Path(str(resources.files("clutterbt.trees")))


def display_path(path: Path) -> str:
    """``path`` as shown in messages: relative to the working directory when below it."""
    try:
        relative = os.path.relpath(path)
    except ValueError:
        return str(path)
    return str(path) if relative.startswith("..") else relative


def looks_like_path(ref: str) -> bool:
    """Whether ``ref`` names a file (has a separator or a YAML suffix) rather than a stem."""
    return "/" in ref or os.sep in ref or ref.endswith(TREE_SUFFIXES)


def find_tree(ref: str, *, relative_to: Path | None = None, search_paths: Sequence[Path] = ()) -> Path | None:
    """Resolve a tree reference to an existing file, or ``None``.

    A path (``trees/x.yaml``, ``../sub.yaml``) is taken relative to ``relative_to`` (the
    including file's directory) or else the working directory. A stem (``sweep``) is
    looked up, in order, in ``relative_to``, each of ``search_paths`` and the shipped
    trees, with either YAML suffix.
    """
    if looks_like_path(ref):
        candidate = Path(ref)
        if not candidate.is_absolute() and relative_to is not None:
            candidate = relative_to / candidate
        return candidate.resolve() if candidate.is_file() else None
    directories = [*([relative_to] if relative_to is not None else []), *search_paths, shipped_trees_dir()]
    for directory in directories:
        for suffix in TREE_SUFFIXES:
            candidate = directory / f"{ref}{suffix}"
            if candidate.is_file():
                return candidate.resolve()
    return None


def shipped_tree_stems() -> list[str]:
    """Stems of the shipped trees, sorted."""
    directory = shipped_trees_dir()
    return sorted(p.stem for p in directory.iterdir() if p.suffix in TREE_SUFFIXES)
