"""A tree's structure as plain data, and its statuses as indented text.

The same structure is written as the first line of ``events.jsonl``, so a replay draws
exactly what the live run drew, from the log alone.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

GLYPHS = {"SUCCESS": "✔", "FAILURE": "✕", "RUNNING": "*", "INVALID": "-"}


@dataclass(frozen=True)
class ShapeNode:
    """One node of a tree's structure: where it is, what it is, its parent's path."""

    path: str
    name: str
    kind: str
    type: str
    parent: str | None

    def to_json(self) -> dict[str, Any]:
        """As written in the ``tree`` event."""
        return {"path": self.path, "name": self.name, "kind": self.kind, "type": self.type, "parent": self.parent}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ShapeNode:
        """From a ``tree`` event's entry."""
        return cls(str(data["path"]), str(data["name"]), str(data["kind"]), str(data["type"]), data.get("parent"))


def depth_of(node: ShapeNode, by_path: Mapping[str, ShapeNode]) -> int:
    """How many ancestors ``node`` has."""
    depth, parent = 0, node.parent
    while parent is not None:
        depth += 1
        parent = by_path[parent].parent
    return depth


def text_tree(shape: Sequence[ShapeNode], statuses: Mapping[str, str], feedback: Mapping[str, str] | None = None) -> str:
    """The tree as indented lines, each ``[glyph] name (type)`` and any feedback message.

    ``shape`` is in pre-order; ``statuses`` maps paths to ``SUCCESS``/``FAILURE``/
    ``RUNNING``/``INVALID`` (missing means ``INVALID``).
    """
    feedback = feedback or {}
    by_path = {node.path: node for node in shape}
    lines = []
    for node in shape:
        status = statuses.get(node.path, "INVALID")
        indent = "    " * depth_of(node, by_path)
        line = f"{indent}[{GLYPHS.get(status, '?')}] {node.name} ({node.type})"
        message = feedback.get(node.path, "")
        if message:
            line += f" -- {message}"
        lines.append(line)
    return "\n".join(lines) + "\n"
