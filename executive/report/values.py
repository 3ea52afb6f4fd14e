"""Tolerant readers of logged values: what the page does with a field that is missing or of the wrong type.

A run log can come from an older version, a killed run or a hand edit, so every field the report
reads goes through one of these: a wrong value gives the default, never an exception.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["as_dict", "as_int", "as_list", "as_num"]


def as_num(value: Any, default: float = 0.0) -> float:
    """A finite float from a logged value (logs turn non-finite floats into strings), else ``default``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return default
    return number if math.isfinite(number) else default


def as_int(value: Any, default: int = 0) -> int:
    """An int from a logged value, else ``default``."""
    try:
        return int(value)
    except (TypeError, ValueError):
        return default


def as_dict(value: Any) -> dict[str, Any]:
    """``value`` if it is a mapping (as logged), else an empty one."""
    return value if isinstance(value, dict) else {}


def as_list(value: Any) -> list[Any]:
    """``value`` if it is a list (as logged), else an empty one."""
    return value if isinstance(value, list) else []
