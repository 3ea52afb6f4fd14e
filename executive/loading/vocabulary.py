"""The tree format's own keywords: composites, decorators and their options.

Each option is declared once here, with its type, default and a check of its value,
so the parser, the validator, the builder and docs/trees.md agree.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from clutterbt.executive.loading.spec import NodeKind

REQUIRED = object()
"""Marker: an option with no default that must be given."""


@dataclass(frozen=True)
class OptionSpec:
    """One composite/decorator option: its type, default (or :data:`REQUIRED`) and constraint."""

    data_type: Any
    default: Any
    description: str
    check: Callable[[Any], str | None] | None = None


def _positive(value: Any) -> str | None:
    return None if value > 0 else "must be > 0"


def _at_least_one(value: Any) -> str | None:
    return None if value >= 1 else "must be >= 1"


def _count(value: Any) -> str | None:
    return None if value >= 1 or value == -1 else "must be >= 1, or -1 to repeat forever"


def _one_of(*choices: str) -> Callable[[Any], str | None]:
    def check(value: Any) -> str | None:
        return None if value in choices else f"must be one of {', '.join(choices)}"

    return check


@dataclass(frozen=True)
class Keyword:
    """A composite or decorator keyword of the format."""

    kind: NodeKind
    description: str
    options: dict[str, OptionSpec]
    child_fields: tuple[str, ...] = ()  #: decorator fields holding one node each


PARALLEL_POLICIES = ("success_on_all", "success_on_one", "success_on_selected")
ONE_SHOT_POLICIES = ("on_completion", "on_success")

KEYWORDS: dict[str, Keyword] = {
    "sequence": Keyword(
        NodeKind.COMPOSITE,
        "Ticks children in order; fails on the first failure, succeeds when all succeed.",
        {"memory": OptionSpec(bool, REQUIRED, "resume at the running child (true) or restart from the first each tick (false)")},
    ),
    "selector": Keyword(
        NodeKind.COMPOSITE,
        "Ticks children in order; succeeds on the first success, fails when all fail.",
        {"memory": OptionSpec(bool, REQUIRED, "resume at the running child (true) or re-check from the first each tick (false)")},
    ),
    "parallel": Keyword(
        NodeKind.COMPOSITE,
        "Ticks every child each tick; the policy decides success, any child failure is failure.",
        {
            "policy": OptionSpec(str, "success_on_all", "success_on_all | success_on_one | success_on_selected", _one_of(*PARALLEL_POLICIES)),
            "synchronise": OptionSpec(bool, True, "stop ticking children that already succeeded (success_on_all/selected)"),
            "selected": OptionSpec(list[str], [], "child names whose success is required (success_on_selected)"),
        },
    ),
    "retry": Keyword(
        NodeKind.DECORATOR,
        "Re-runs a failing child; fails when the child has failed `attempts` times.",
        {"attempts": OptionSpec(int, REQUIRED, "tries the child gets (>= 1): it may fail attempts-1 times and still succeed", _at_least_one)},
        ("child",),
    ),
    "repeat": Keyword(
        NodeKind.DECORATOR,
        "Re-runs a succeeding child `count` times (-1: forever); fails on the child's failure.",
        {"count": OptionSpec(int, REQUIRED, "successes needed (>= 1, or -1 forever)", _count)},
        ("child",),
    ),
    "timeout": Keyword(
        NodeKind.DECORATOR,
        "Fails and halts the child when it runs longer than `duration` seconds of the run's clock.",
        {"duration": OptionSpec(float, REQUIRED, "seconds on the run's clock (sim time in simulation)", _positive)},
        ("child",),
    ),
    "inverter": Keyword(NodeKind.DECORATOR, "Swaps the child's SUCCESS and FAILURE.", {}, ("child",)),
    "force_success": Keyword(NodeKind.DECORATOR, "Turns the child's FAILURE into SUCCESS.", {}, ("child",)),
    "force_failure": Keyword(NodeKind.DECORATOR, "Turns the child's SUCCESS into FAILURE.", {}, ("child",)),
    "one_shot": Keyword(
        NodeKind.DECORATOR,
        "Runs the child to completion once, then keeps returning that result.",
        {
            "policy": OptionSpec(
                str, "on_completion", "on_completion (success or failure) | on_success (retry until it succeeds)", _one_of(*ONE_SHOT_POLICIES)
            )
        },
        ("child",),
    ),
    "guard": Keyword(
        NodeKind.DECORATOR,
        "Eternal guard: ticks `condition` before the child on every tick; when it fails the running child is halted.",
        {},
        ("condition", "child"),
    ),
}

SUBTREE = "subtree"
NODE_NAME_KEY = "name"
