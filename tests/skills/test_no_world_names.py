"""Skills build from the backend's workspace, never from a world's name: no branch on "bin" or "table" comes back.

Parsed, not grepped as text: docstrings and messages may say "the bin"; code may not compare anything
with a world's name, nor read a ``world`` attribute (``backend.world`` and ``scene.world`` are gone).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SKILLS = Path(__file__).resolve().parents[2] / "skills"
WORLD_NAMES = frozenset({"bin", "table"})


def _names_a_world(node: ast.expr) -> bool:
    """A world's name as a literal, or a tuple/list/set holding one."""
    if isinstance(node, ast.Constant):
        return node.value in WORLD_NAMES
    if isinstance(node, ast.Tuple | ast.List | ast.Set):
        return any(_names_a_world(e) for e in node.elts)
    return False


def world_branches(source: str, filename: str = "<source>") -> list[str]:
    """``file:line: what`` for every comparison with a world's name, ``match`` case on one, and ``.world`` read in ``source``."""
    found: list[str] = []
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Compare) and any(_names_a_world(operand) for operand in [node.left, *node.comparators]):
            found.append(f"{filename}:{node.lineno}: compares with a world's name: {ast.unparse(node)}")
        elif isinstance(node, ast.MatchValue) and _names_a_world(node.value):
            found.append(f"{filename}:{node.lineno}: matches a world's name: {ast.unparse(node.value)}")
        elif isinstance(node, ast.Attribute) and node.attr == "world":
            found.append(f"{filename}:{node.lineno}: reads .world: {ast.unparse(node)}")
    return found


def test_no_skill_branches_on_a_world_s_name() -> None:
    files = sorted(SKILLS.rglob("*.py"))
    assert len(files) > 20, "the skills were found"
    found = [hit for path in files for hit in world_branches(path.read_text(), str(path.relative_to(SKILLS.parent)))]
    assert found == [], "\n".join(found)


@pytest.mark.parametrize(
    "code",
    [
        'if workspace_name == "bin":\n    pass',
        'x = 1 if world != "table" else 2',
        'ok = kind in ("bin", "table")',
        'match name:\n    case "bin":\n        pass',
        "name = backend.world",
    ],
)
def test_the_check_finds_each_kind_of_branch(code: str) -> None:
    assert len(world_branches(code)) == 1


def test_the_check_leaves_words_in_strings_alone() -> None:
    assert world_branches('"""Put it beside the bin, on the table."""\nmessage = "the bin is full"\nif kind == "plane":\n    pass') == []
