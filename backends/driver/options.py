"""Reading a backend's options: values typed on a command line (strings) or already parsed from YAML.

A factory gets ``options`` from ``--backend-opt key=value`` and a tree's ``run.backend_options``;
these helpers read one option each, with its default, and raise a ``ValueError`` naming the option
and what it accepts (the executive reports it as ``backend 'NAME': ...``, exit code 2).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, overload

__all__ = ["boolean", "check_known", "choice", "integer", "number", "text"]

_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0")


def check_known(options: Mapping[str, Any], accepted: Sequence[str]) -> None:
    """ValueError naming every option not in ``accepted`` (and listing those)."""
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise ValueError(f"unknown option{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} (accepted: {', '.join(accepted)})")


def _given(options: Mapping[str, Any], name: str) -> bool:
    return name in options and options[name] is not None


@overload
def choice(options: Mapping[str, Any], name: str, accepted: Sequence[str], default: str) -> str: ...
@overload
def choice(options: Mapping[str, Any], name: str, accepted: Sequence[str], default: None) -> str | None: ...
def choice(options: Mapping[str, Any], name: str, accepted: Sequence[str], default: str | None) -> str | None:
    """One of ``accepted`` (case-insensitive), or ``default`` when unset (None: no default, the caller decides)."""
    if not _given(options, name):
        return default
    value = options[name]
    word = value.strip().lower() if isinstance(value, str) else value
    if word not in accepted:
        raise ValueError(f"option {name} must be one of {', '.join(accepted)}, got {value!r}")
    return str(word)


def integer(options: Mapping[str, Any], name: str, default: int) -> int:
    """An integer, or ``default`` when unset."""
    if not _given(options, name):
        return default
    value = options[name]
    if isinstance(value, int) and not isinstance(value, bool):
        return value
    if isinstance(value, str):
        try:
            return int(value.strip())
        except ValueError:
            pass
    raise ValueError(f"option {name} must be an integer, got {value!r}")


def number(options: Mapping[str, Any], name: str, default: float, low: float, high: float) -> float:
    """A finite number in ``low..high``, or ``default`` when unset."""
    if not _given(options, name):
        return default
    value = options[name]
    parsed: float | None = None
    if isinstance(value, int | float) and not isinstance(value, bool):
        parsed = float(value)
    elif isinstance(value, str):
        try:
            parsed = float(value.strip())
        except ValueError:
            parsed = None
    if parsed is None or not math.isfinite(parsed) or not low <= parsed <= high:
        raise ValueError(f"option {name} must be a number in {low:g}..{high:g}, got {value!r}")
    return parsed


def boolean(options: Mapping[str, Any], name: str, default: bool) -> bool:
    """true/false, yes/no, on/off, 1/0, or ``default`` when unset."""
    if not _given(options, name):
        return default
    value = options[name]
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in _TRUE + _FALSE:
        return value.strip().lower() in _TRUE
    raise ValueError(f"option {name} must be a boolean (true/false, yes/no, 1/0), got {value!r}")


def text(options: Mapping[str, Any], name: str, what: str, default: str | None = None) -> str | None:
    """A non-empty string (a path, a list), stripped; ``default`` when unset; ``what`` describes it in the error."""
    if not _given(options, name):
        return default
    value = options[name]
    if not isinstance(value, str) or not value.strip():
        raise ValueError(f"option {name} must be {what}, got {value!r}")
    return value.strip()
