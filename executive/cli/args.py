"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from clutterbt.executive.errors import UsageError


def assignments(items: Sequence[str] | None, flag: str) -> dict[str, str]:
    """``["a=1", "b=x"]`` -> ``{"a": "1", "b": "x"}``; :class:`UsageError` naming ``flag`` otherwise."""
    result: dict[str, str] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise UsageError(f"{flag} '{item}': expected NAME=VALUE")
        result[name.strip()] = value
    return result


def typed_assignments(items: Sequence[str] | None, flag: str) -> dict[str, Any]:
    """Like :func:`assignments`, each value read as a YAML scalar (``3`` -> 3, ``true`` -> True)."""
    result: dict[str, Any] = {}
    for name, text in assignments(items, flag).items():
        try:
            result[name] = yaml.safe_load(text) if text else ""
        except yaml.YAMLError:
            result[name] = text
    return result


def add_set_argument(parser: argparse.ArgumentParser) -> None:
    """``--set NAME=VALUE`` (repeatable): tree parameter overrides."""
    parser.add_argument(
        "--set",
        dest="set",
        action="append",
        metavar="NAME=VALUE",
        help="override a tree parameter (repeatable); the value is read by the parameter's type",
    )


def output_directory(path: Path) -> Path:
    """``path``, created if needed; :class:`UsageError` when it cannot be made or is not a directory."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError(f"cannot create the output directory {path}: {error.strerror or error}") from None
    if not path.is_dir():
        raise UsageError(f"the output path {path} is not a directory")
    return path


def positive_float(text: str) -> float:
    """An argparse type: a number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"'{text}' must be > 0")
    return value
