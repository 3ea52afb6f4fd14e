"""Fuzzing the loader: whatever a tree file holds, loading ends in a TreeError or a valid tree.

Two sources of input: (a) random YAML-ish documents (random nested values dumped with
``yaml.safe_dump``, tree-shaped ones made of the format's own words, and random text);
(b) random mutations of every shipped tree (delete, duplicate or re-indent a line, swap two
tokens, replace a value with a random scalar). Any exception other than
:class:`~clutterbt.executive.errors.TreeError` is a bug, and so is a tree that validates but
does not build.

The runs are derandomized (the same examples on every run, so CI is reproducible) and
small; set ``CLUTTERBT_FUZZ_EXAMPLES`` to fuzz longer locally.
"""

from __future__ import annotations

import os
import re
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import py_trees
import pytest
import yaml
from clutterbt.executive.errors import TreeError, UsageError
from clutterbt.executive.loading.load import load_tree
from clutterbt.executive.loading.locate import shipped_trees_dir
from clutterbt.executive.registry import NodeRegistry
from clutterbt.executive.running.build import build_tree
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

EXAMPLES = int(os.environ.get("CLUTTERBT_FUZZ_EXAMPLES", "200"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    # The autouse blackboard fixture runs once per test, not per example: build_tree clears it anyway.
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much, HealthCheck.function_scoped_fixture],
)

SHIPPED = sorted(shipped_trees_dir().glob("*.yaml"))
SHIPPED_TEXT = {path.name: path.read_text(encoding="utf-8") for path in SHIPPED}


@pytest.fixture(autouse=True)
def _clean_blackboard(clean_blackboard: None) -> None:
    """Every test here starts and ends with an empty blackboard."""


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A directory holding a copy of every shipped tree, so mutated trees find their subtrees."""
    directory = tmp_path_factory.mktemp("fuzz")
    for path in SHIPPED:
        shutil.copy(path, directory / path.name)
    yield directory
    py_trees.blackboard.Blackboard.clear()


def check_diagnostics(error: TreeError, path: Path) -> None:
    """Every diagnostic has a message and a 1-based location inside the file it names."""
    assert error.diagnostics, "a TreeError without diagnostics"
    # splitlines() knows every YAML line break (\r, \x85, \u2028...) and a few more: a safe bound.
    line_count = len(path.read_text(encoding="utf-8").splitlines()) + 1
    for diagnostic in error.diagnostics:
        assert diagnostic.message.strip(), f"empty message at {diagnostic.location}"
        assert diagnostic.location.line >= 1
        assert diagnostic.location.col >= 1
        if diagnostic.location.file == str(path):
            assert diagnostic.location.line <= line_count + 1, f"{diagnostic} points past the end of the file"


def load_or_tree_error(path: Path, registry: NodeRegistry, search_paths: list[Path]) -> None:
    """Load ``path``: a TreeError must explain itself; a tree that loads must build, or say which ports it needs.

    A subtree file (lift_and_verify.yaml) declares required input ports its includer gives: built
    alone it refuses with a UsageError naming them.
    """
    try:
        loaded = load_tree(str(path), registry=registry, search_paths=search_paths)
    except TreeError as error:
        check_diagnostics(error, path)
        return
    refusal = ""
    try:
        build_tree(loaded)
    except UsageError as error:
        refusal = str(error)
    assert refusal == "" or "takes input ports a parent tree normally gives" in refusal, refusal


# -- (a) random documents ------------------------------------------------------------------------

WORDS = [
    # sections and fields of the format
    "tree",
    "description",
    "params",
    "ports",
    "blackboard",
    "run",
    "root",
    "type",
    "default",
    "direction",
    "required",
    "backend",
    "backend_options",
    "tick_period",
    "max_duration",
    "name",
    "children",
    "child",
    "condition",
    "memory",
    "policy",
    "synchronise",
    "selected",
    "attempts",
    "count",
    "duration",
    "subtree",
    "file",
    "namespace",
    # keywords and node types
    "sequence",
    "selector",
    "parallel",
    "retry",
    "repeat",
    "timeout",
    "inverter",
    "force_success",
    "force_failure",
    "one_shot",
    "guard",
    "Wait",
    "Log",
    "Set",
    "Check",
    "Increment",
    "Success",
    "Failure",
    "Running",
    "Scripted",
    # ports of the builtin nodes
    "message",
    "level",
    "value",
    "output",
    "expected",
    "op",
    "by",
    "result",
    "statuses",
    "delay",
    # values the format gives a meaning to
    "in",
    "out",
    "inout",
    "float",
    "int",
    "bool",
    "str",
    "list[float]",
    "dict[str, int]",
    "any",
    "success_on_all",
    "success_on_selected",
    "on_success",
    "SUCCESS",
    "RUNNING",
    "FAILURE",
    "{x}",
    "{/x}",
    "{a/b}",
    "{bad key}",
    "$x",
    "$attempts",
    "$$x",
    "$ x",
    "main",
    "main.yaml",
    "../main.yaml",
    *[path.stem for path in SHIPPED],
]

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(alphabet=st.characters(codec="utf-8"), max_size=12),
    st.sampled_from(WORDS),
)
keys = st.one_of(st.sampled_from(WORDS), st.text(alphabet=st.characters(codec="utf-8"), max_size=8), st.integers(-3, 3), st.booleans(), st.none())
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(keys, inner, max_size=4)),
    max_leaves=25,
)
LEAF_TYPES = ["Wait", "Log", "Set", "Check", "Increment", "Success", "Failure", "Running", "Scripted", "Wiat"]
PORT_NAMES = ["duration", "message", "level", "value", "output", "expected", "op", "by", "result", "statuses", "delay", "name", "nope"]
port_values = st.one_of(scalars, st.sampled_from(["{x}", "{y}", "{/x}", "{n}", "$p", "$q", "[SUCCESS]"]), st.lists(scalars, max_size=3))
option_values = st.one_of(
    st.booleans(),
    st.integers(-2, 4),
    st.floats(-1, 5),
    st.sampled_from(["success_on_all", "success_on_one", "success_on_selected", "on_success", "$p", "{x}"]),
    st.lists(st.sampled_from(["Success", "Wait", "A"]), max_size=2),
    scalars,
)
names = st.sampled_from(["A", "B", "Success", "Step#2", "a/b", ""])
leaves = st.one_of(
    st.sampled_from(LEAF_TYPES),
    st.dictionaries(st.sampled_from(LEAF_TYPES), st.dictionaries(st.sampled_from(PORT_NAMES), port_values, max_size=3), min_size=1, max_size=1),
)


DECORATOR_OPTIONS = {
    "retry": ["attempts"],
    "repeat": ["count"],
    "timeout": ["duration"],
    "inverter": [],
    "force_success": [],
    "force_failure": [],
    "one_shot": ["policy"],
    "guard": [],
}


def tree_nodes(children: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    """Composites, decorators and subtree includes of ``children``, with plausible and odd options."""
    composite = st.builds(
        lambda keyword, options, kids: {keyword: {**options, "children": kids}},
        st.sampled_from(["sequence", "selector", "parallel"]),
        st.fixed_dictionaries({"memory": st.booleans()}, optional={"policy": option_values, "selected": option_values, "name": names}),
        st.lists(children, min_size=1, max_size=3),
    )
    decorator = st.one_of(
        *[
            st.builds(
                lambda keyword, options, kid, condition: {
                    keyword: {**options, "child": kid, **({"condition": condition} if keyword == "guard" else {})}
                },
                st.just(keyword),
                st.fixed_dictionaries({}, optional=dict.fromkeys(options, option_values)),
                children,
                children,
            )
            for keyword, options in DECORATOR_OPTIONS.items()
        ]
    )
    subtree = st.builds(
        lambda file, fields: {"subtree": {"file": file, **fields}},
        st.sampled_from(["main", "main.yaml", "nothere", "sub/x.yaml", *[path.stem for path in SHIPPED]]),
        st.dictionaries(
            st.sampled_from(["ports", "params", "name", "namespace"]),
            st.one_of(st.dictionaries(st.sampled_from(["x", "p", "attempts", "pause"]), port_values, max_size=2), scalars),
            max_size=2,
        ),
    )
    return st.one_of(composite, decorator, subtree, leaves)


tree_root = st.recursive(leaves, tree_nodes, max_leaves=12)
tree_like = st.fixed_dictionaries(
    {"tree": st.sampled_from(["t", "t", "t", "main", "x y"]), "root": st.one_of(tree_root, tree_root, tree_root, values)},
    optional={
        "params": st.fixed_dictionaries({"p": scalars}, optional={"q": st.one_of(scalars, values)}),
        "blackboard": st.fixed_dictionaries({"x": scalars}, optional={"n": st.integers(0, 3), "y": values}),
        "ports": st.one_of(
            st.dictionaries(
                st.sampled_from(["x", "y"]),
                st.fixed_dictionaries(
                    {"direction": st.sampled_from(["in", "out", "inout", "up"])},
                    optional={"type": st.sampled_from(["int", "float", "any", "list[int]", "x"]), "default": scalars, "required": scalars},
                ),
                max_size=2,
            ),
            values,
        ),
        "run": st.fixed_dictionaries({}, optional={"tick_period": scalars, "max_duration": scalars, "backend": scalars}),
    },
)


def dump(document: Any, flow: bool) -> str:
    return yaml.safe_dump(document, sort_keys=False, default_flow_style=flow, allow_unicode=True)


documents = st.one_of(
    st.builds(dump, values, st.booleans()),
    st.builds(dump, tree_like, st.booleans()),
    st.text(alphabet=st.characters(codec="utf-8"), max_size=200),
    st.builds(lambda a, b: a + b, st.builds(dump, tree_like, st.booleans()), st.text(alphabet=st.characters(codec="utf-8"), max_size=30)),
)


@FUZZ
@given(text=documents)
def test_random_documents_load_or_raise_only_tree_errors(text: str, workdir: Path, registry: NodeRegistry) -> None:
    path = workdir / "main.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        load_or_tree_error(path, registry, [workdir])
    finally:
        path.unlink()


# -- (b) mutations of the shipped trees --------------------------------------------------------

TOKEN = re.compile(r"\{[^{}\s]*\}|\$?[A-Za-z_][\w]*|-?\d+(?:\.\d+)?|[^\s\w]")
VALUE = re.compile(r"(?<=:)[ \t]+([^\s#][^#\n]*?)(?=[ \t]*(?:#|$|,|\}))", re.MULTILINE)


def scalar_text(value: Any) -> str:
    """``value`` as YAML scalar text (without the document end marker)."""
    text = yaml.safe_dump(value, default_flow_style=True, allow_unicode=True)
    return text.removesuffix("\n...\n").strip()


replacement_scalars = st.one_of(
    st.builds(scalar_text, scalars),
    st.sampled_from(WORDS),
    st.text(alphabet=st.characters(codec="utf-8", exclude_characters="\n\r"), max_size=10),
)


@st.composite
def mutated_trees(draw: st.DrawFn) -> tuple[str, str]:
    name = draw(st.sampled_from(sorted(SHIPPED_TEXT)))
    text = SHIPPED_TEXT[name]
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        lines = text.splitlines(keepends=True) or ["\n"]
        index = draw(st.integers(min_value=0, max_value=len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "indent", "swap", "replace"]))
        if kind == "delete":
            del lines[index]
            text = "".join(lines)
        elif kind == "duplicate":
            lines.insert(index, lines[index])
            text = "".join(lines)
        elif kind == "indent":
            line = lines[index]
            body = line.lstrip(" ")
            indent = len(line) - len(body)
            lines[index] = " " * max(0, indent + draw(st.sampled_from([-4, -2, -1, 1, 2, 4]))) + body
            text = "".join(lines)
        elif kind == "swap":
            tokens = list(TOKEN.finditer(text))
            if len(tokens) >= 2:
                i, j = sorted(draw(st.lists(st.integers(0, len(tokens) - 1), min_size=2, max_size=2, unique=True)))
                first, second = tokens[i], tokens[j]
                text = text[: first.start()] + second.group() + text[first.end() : second.start()] + first.group() + text[second.end() :]
        else:
            found = list(VALUE.finditer(text))
            if found:
                match = draw(st.sampled_from(found))
                text = text[: match.start(1)] + draw(replacement_scalars) + text[match.end(1) :]
    return name, text


@pytest.mark.skipif(not SHIPPED, reason="no shipped trees")
@FUZZ
@given(case=mutated_trees())
def test_mutated_shipped_trees_load_or_raise_only_tree_errors(case: tuple[str, str], workdir: Path, registry: NodeRegistry) -> None:
    name, text = case
    path = workdir / name
    path.write_text(text, encoding="utf-8")
    try:
        load_or_tree_error(path, registry, [workdir])
    finally:
        path.write_text(SHIPPED_TEXT[name], encoding="utf-8")


@pytest.mark.parametrize("name", sorted(SHIPPED_TEXT))
def test_the_mutation_patterns_find_values_and_tokens_in_each_shipped_tree(name: str) -> None:
    """Guards the fuzzer itself: on a shipped tree the value and token patterns must match."""
    text = SHIPPED_TEXT[name]
    assert list(VALUE.finditer(text)), "the value pattern finds nothing to replace"
    assert len(list(TOKEN.finditer(text))) >= 2
