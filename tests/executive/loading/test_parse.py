"""Tree files to TreeSpec: sections, nodes, bindings, parameter and port declarations, parse errors."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest
from clutterbt.executive.errors import SourceLocation
from clutterbt.executive.loading.parse import infer_type, parse_tree, parse_type_name, suggest
from clutterbt.executive.loading.spec import Binding, BindingKind, Direction, NodeKind, NodeSpec, TreeSpec

if TYPE_CHECKING:
    from conftest import TreeFiles


def parse(trees: TreeFiles, text: str) -> TreeSpec:
    """The spec of ``text``, which must parse without diagnostics."""
    path = trees.write("main.yaml", text)
    spec, diagnostics = parse_tree(path, shown="main.yaml")
    assert diagnostics == [], "\n".join(map(str, diagnostics))
    assert spec is not None
    return spec


def errors(trees: TreeFiles, text: str) -> list[str]:
    """The parse diagnostics of ``text`` as ``file:line:col: message``, sorted by location."""
    path = trees.write("main.yaml", text)
    _, diagnostics = parse_tree(path, shown="main.yaml")
    return [str(d) for d in sorted(diagnostics, key=lambda d: d.location)]


def root_of(spec: TreeSpec) -> NodeSpec:
    assert spec.root is not None
    return spec.root


def at(line: int, col: int) -> SourceLocation:
    return SourceLocation("main.yaml", line, col)


# -- sections ------------------------------------------------------------------------------------


def test_a_tree_file_gives_its_name_description_and_root(trees: TreeFiles) -> None:
    spec = parse(trees, "tree: pick\ndescription: Picks a block.\nroot: Success\n")
    assert spec.name == "pick"
    assert spec.description == "Picks a block."
    assert spec.file == (trees.root / "main.yaml").resolve()
    assert root_of(spec).type == "Success"


def test_the_run_section_gives_backend_options_and_times_as_floats(trees: TreeFiles) -> None:
    spec = parse(trees, "tree: t\nrun: {backend: sim, backend_options: {gui: false}, tick_period: 1, max_duration: 30}\nroot: Success\n")
    assert spec.run.backend == "sim"
    assert spec.run.backend_options == {"gui": False}
    assert spec.run.tick_period == 1.0
    assert spec.run.max_duration == 30.0


@pytest.mark.parametrize("value", ["0", "-1", "soon", "true"])
def test_run_times_must_be_positive_numbers(trees: TreeFiles, value: str) -> None:
    assert errors(trees, f"tree: t\nrun:\n  tick_period: {value}\nroot: Success\n") == [
        "main.yaml:3:16: 'tick_period' must be a number of seconds > 0"
    ]


def test_run_times_must_not_be_nan(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nrun:\n  tick_period: .nan\nroot: Success\n") == ["main.yaml:3:16: 'tick_period' must be a number of seconds > 0"]


@pytest.mark.parametrize(("key", "value"), [("max_duration", ".nan"), ("max_duration", ".inf"), ("tick_period", ".inf")])
def test_run_times_must_be_finite(trees: TreeFiles, key: str, value: str) -> None:
    col = len(f"  {key}: ") + 1
    assert errors(trees, f"tree: t\nrun:\n  {key}: {value}\nroot: Success\n") == [f"main.yaml:3:{col}: '{key}' must be a number of seconds > 0"]


def test_an_unknown_run_setting_is_an_error_with_a_suggestion(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nrun:\n  tick_perod: 1\nroot: Success\n") == [
        "main.yaml:3:3: unknown run setting 'tick_perod' (did you mean 'tick_period'?)"
    ]


def test_the_tree_name_must_be_a_word(trees: TreeFiles) -> None:
    assert errors(trees, "tree: my tree\nroot: Success\n") == ["main.yaml:1:7: 'tree' must name the tree: a word of letters, digits and underscores"]


def test_a_file_without_root_is_an_error(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\n") == ["main.yaml:1:1: missing 'root': the tree's top node"]


@pytest.mark.parametrize("text", ["", "- tree: t\n", "just text\n"])
def test_a_file_that_is_not_a_mapping_is_an_error(trees: TreeFiles, text: str) -> None:
    (message,) = errors(trees, text)
    assert message.startswith("main.yaml:1:1: a tree file is a mapping with at least 'tree' and 'root'")


def test_an_unreadable_file_is_an_error_naming_it(trees: TreeFiles) -> None:
    path = trees.root / "main.yaml"
    path.write_bytes(b"tree: t\nroot: \xff\n")
    _, diagnostics = parse_tree(path, shown="main.yaml")
    (diagnostic,) = diagnostics
    assert str(diagnostic).startswith("main.yaml:1:1: cannot read tree file")


def alias_bomb(levels: int) -> str:
    """A tree whose blackboard nests ``levels`` lists of ten aliases: about 10**levels values."""
    lines = ["tree: t", "blackboard:", "  a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"  a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, levels)]
    return "\n".join([*lines, "root: Success", ""])


@pytest.mark.parametrize("levels", [6, 9])
def test_an_alias_bomb_is_rejected_rather_than_expanded(trees: TreeFiles, levels: int) -> None:
    assert errors(trees, alias_bomb(levels)) == ["main.yaml:1:1: the document expands to more than 200000 values (YAML aliases nested too deep?)"]


def test_aliases_expanding_to_fewer_than_200000_values_are_accepted(trees: TreeFiles) -> None:
    assert errors(trees, alias_bomb(5)) == [], "about 124000 values: under the limit"


def test_parsing_goes_on_after_an_error_and_reports_every_one(trees: TreeFiles) -> None:
    text = """\
        tree: t
        rn: {}
        params:
          speed: {type: number}
        root:
          sequence: {memory: true, children: [{Wait: {name: a/b}}]}
        """
    assert errors(trees, text) == [
        "main.yaml:2:1: unknown section 'rn' (did you mean 'run'?); sections are tree, description, params, ports, blackboard, run, root",
        "main.yaml:4:17: unknown type 'number' of parameter 'speed'; types are str, int, float, bool, list, dict, any, list[T], dict[K, V]",
        "main.yaml:6:53: a node's 'name' must be non-empty text without '/' or '#' (they are reserved for paths)",
    ]


# -- nodes ---------------------------------------------------------------------------------------


def test_composites_decorators_and_leaves_parse_into_node_specs(trees: TreeFiles) -> None:
    text = """\
        tree: t
        root:
          selector:
            name: Main
            memory: false
            children:
              - retry:
                  attempts: 2
                  child:
                    Wait: {duration: 1}
              - Success
        """
    root = root_of(parse(trees, text))
    assert (root.kind, root.type, root.name, root.explicit_name) == (NodeKind.COMPOSITE, "selector", "Main", True)
    assert root.options == {"memory": Binding(BindingKind.LITERAL, False, at(5, 13))}
    retry, success = root.children
    assert (retry.kind, retry.type, retry.name) == (NodeKind.DECORATOR, "retry", "Retry")
    assert retry.options["attempts"].value == 2
    (wait,) = retry.children
    assert (wait.kind, wait.type, wait.name, wait.explicit_name) == (NodeKind.LEAF, "Wait", "Wait", False)
    assert wait.loc == at(10, 13)
    assert (success.kind, success.type, success.ports) == (NodeKind.LEAF, "Success", {})
    assert success.loc == at(11, 9)


@pytest.mark.parametrize(("keyword", "name"), [("force_success", "ForceSuccess"), ("one_shot", "OneShot"), ("inverter", "Inverter")])
def test_a_decorator_is_named_after_its_keyword_by_default(trees: TreeFiles, keyword: str, name: str) -> None:
    assert root_of(parse(trees, f"tree: t\nroot:\n  {keyword}: {{child: Success}}\n")).name == name


def test_a_guard_has_its_condition_then_its_child(trees: TreeFiles) -> None:
    root = root_of(parse(trees, "tree: t\nroot:\n  guard: {condition: Success, child: Running}\n"))
    assert [c.type for c in root.children] == ["Success", "Running"]


def test_a_decorator_child_must_be_one_node_not_a_list(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nroot:\n  retry: {attempts: 1, child: [Success]}\n") == ["main.yaml:3:31: 'child' of retry is one node, not a list"]


def test_a_decorator_without_its_child_is_an_error(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nroot:\n  guard: {child: Success}\n") == ["main.yaml:3:10: guard needs 'condition': one node"]


def test_a_composite_needs_a_non_empty_list_of_children(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nroot:\n  sequence: {memory: true, children: []}\n") == [
        "main.yaml:3:38: sequence needs 'children': a non-empty list of nodes"
    ]


def test_an_unknown_field_of_a_composite_is_an_error_with_a_suggestion(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nroot:\n  sequence: {memory: true, chldren: [Success]}\n") == [
        "main.yaml:3:13: sequence needs 'children': a non-empty list of nodes",
        "main.yaml:3:28: unknown field 'chldren' of sequence (did you mean 'children'?); fields are name, children, memory",
    ]


def test_an_option_cannot_be_a_blackboard_key(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nroot:\n  sequence: {memory: '{m}', children: [Success]}\n") == [
        "main.yaml:3:22: 'memory' of sequence is fixed when the tree is built: a literal or a $parameter, not a blackboard key"
    ]


def test_a_leaf_body_must_be_a_mapping_of_ports(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nroot:\n  Wait: 1\n") == [
        "main.yaml:3:9: the body of Wait must map its ports to values, e.g. 'Wait: {port: value}'"
    ]


@pytest.mark.parametrize("child", ["1", "[Success]", "null"])
def test_a_child_that_is_not_a_node_is_an_error(trees: TreeFiles, child: str) -> None:
    (message,) = errors(trees, f"tree: t\nroot:\n  sequence:\n    memory: true\n    children:\n      - {child}\n")
    assert message.startswith("main.yaml:6:")
    assert "expected a node" in message


# -- bindings ------------------------------------------------------------------------------------


def ports_of(trees: TreeFiles, body: str) -> dict[str, Binding]:
    return root_of(parse(trees, f"tree: t\nroot:\n  Check: {body}\n")).ports


@pytest.mark.parametrize(
    ("written", "kind", "value"),
    [
        ('"{scene}"', BindingKind.KEY, "scene"),
        ("{scene}", BindingKind.KEY, "scene"),
        ('"{/lift/pose}"', BindingKind.KEY, "/lift/pose"),
        ("$speed", BindingKind.PARAM, "speed"),
        ("$$5", BindingKind.LITERAL, "$5"),
        ("3", BindingKind.LITERAL, 3),
        ("[1, {a: 2}]", BindingKind.LITERAL, [1, {"a": 2}]),
        ("{a: 1}", BindingKind.LITERAL, {"a": 1}),
        ('"{a: 1}"', BindingKind.LITERAL, "{a: 1}"),
    ],
)
def test_a_port_value_is_a_key_a_parameter_or_a_literal(trees: TreeFiles, written: str, kind: BindingKind, value: Any) -> None:
    binding = ports_of(trees, f"{{value: {written}}}")["value"]
    assert (binding.kind, binding.value) == (kind, value)
    assert binding.loc == at(3, 18)


def test_literal_containers_are_plain_dicts_and_lists(trees: TreeFiles) -> None:
    value = ports_of(trees, "{value: [1, {a: [2]}]}")["value"].value
    assert type(value) is list
    assert type(value[1]) is dict
    assert type(value[1]["a"]) is list


@pytest.mark.parametrize(
    ("written", "problem"), [("'{bad key}'", "invalid blackboard key '{bad key}'"), ("$ speed", "invalid parameter reference '$ speed'")]
)
def test_a_malformed_key_or_parameter_reference_is_an_error(trees: TreeFiles, written: str, problem: str) -> None:
    (message,) = errors(trees, f"tree: t\nroot:\n  Check: {{value: {written}}}\n")
    assert message.startswith(f"main.yaml:3:18: {problem}")


# -- parameters ----------------------------------------------------------------------------------


def test_parameters_are_declared_with_type_default_and_description(trees: TreeFiles) -> None:
    text = """\
        tree: t
        params:
          speed: {type: float, default: 1, description: metres per second}
          tries: {type: int}
          points: {type: "list[float]", default: [1, 2]}
          weights: {type: "dict[str, float]", default: {a: 1}}
        root: Success
        """
    params = parse(trees, text).params
    speed = params["speed"]
    assert (speed.data_type, speed.default, speed.has_default, speed.description) == (float, 1.0, True, "metres per second")
    assert type(speed.default) is float
    assert speed.loc == at(3, 3)
    assert (params["tries"].data_type, params["tries"].has_default) == (int, False)
    assert (params["points"].data_type, params["points"].default) == (list[float], [1.0, 2.0])
    assert (params["weights"].data_type, params["weights"].default) == (dict[str, float], {"a": 1.0})


@pytest.mark.parametrize(
    ("written", "data_type", "default"),
    [("0.5", float, 0.5), ("3", int, 3), ("true", bool, True), ("hello", str, "hello"), ("[1, 2]", list, [1, 2])],
)
def test_a_parameter_declared_by_its_default_alone_takes_the_default_type(trees: TreeFiles, written: str, data_type: type, default: Any) -> None:
    param = parse(trees, f"tree: t\nparams:\n  p: {written}\nroot: Success\n").params["p"]
    assert (param.data_type, param.default, param.has_default) == (data_type, default, True)


def test_a_type_can_be_inferred_from_a_default_without_a_type(trees: TreeFiles) -> None:
    param = parse(trees, "tree: t\nparams:\n  p: {default: 2.5}\nroot: Success\n").params["p"]
    assert param.data_type is float


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("{type: int, default: 1.5}", "main.yaml:3:27: default of parameter 'p' must be int, got float 1.5"),
        ("{type: int, defualt: 1}", "main.yaml:3:18: unknown field 'defualt' of parameter 'p' (did you mean 'default'?)"),
        ("{description: no type}", "main.yaml:3:6: parameter 'p' needs a type or a default"),
        ("null", "main.yaml:3:6: parameter 'p' needs a type or a default"),
    ],
)
def test_a_bad_parameter_declaration_is_an_error(trees: TreeFiles, body: str, message: str) -> None:
    assert errors(trees, f"tree: t\nparams:\n  p: {body}\nroot: Success\n") == [message]


def test_a_parameter_name_must_be_a_word(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nparams:\n  top speed: 1\nroot: Success\n") == [
        "main.yaml:3:3: parameter name 'top speed' must be a word of letters, digits and underscores"
    ]


# -- interface ports and the blackboard section ------------------------------------------------


def test_interface_ports_have_direction_type_and_requiredness(trees: TreeFiles) -> None:
    text = """\
        tree: t
        ports:
          target: {direction: in, type: int, description: the block}
          speed: {direction: in, type: float, default: 1}
          found: {direction: out, type: bool}
          count: {direction: inout, type: int, required: false}
        root: Success
        """
    ports = parse(trees, text).ports
    assert (ports["target"].direction, ports["target"].data_type, ports["target"].required) == (Direction.IN, int, True)
    assert (ports["speed"].required, ports["speed"].default) == (False, 1.0)
    assert (ports["found"].direction, ports["found"].required) == (Direction.OUT, False)
    assert (ports["count"].direction, ports["count"].required) == (Direction.INOUT, False)


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("{type: int}", "main.yaml:3:6: port 'p' needs 'direction': in, out or inout"),
        ("{direction: sideways}", "main.yaml:3:18: port 'p' needs 'direction': in, out or inout"),
        ("{direction: in, type: integer}", "main.yaml:3:28: unknown type 'integer' of port 'p'"),
        ("{direction: in, type: int, default: x}", "main.yaml:3:42: default of port 'p' must be int, got str 'x'"),
        ("{direction: in, required: maybe}", "main.yaml:3:32: 'required' of port 'p' must be true or false"),
        ("in", "main.yaml:3:6: port 'p' must be a mapping with at least 'direction'"),
    ],
)
def test_a_bad_interface_port_is_an_error(trees: TreeFiles, body: str, message: str) -> None:
    assert errors(trees, f"tree: t\nports:\n  p: {body}\nroot: Success\n") == [message]


def test_the_blackboard_section_holds_literals_and_parameters_but_not_keys(trees: TreeFiles) -> None:
    spec = parse(trees, "tree: t\nparams: {n: 1}\nblackboard:\n  count: 0\n  start: $n\nroot: Success\n")
    assert spec.blackboard["count"] == Binding(BindingKind.LITERAL, 0, at(4, 10))
    assert spec.blackboard["start"] == Binding(BindingKind.PARAM, "n", at(5, 10))
    assert errors(trees, "tree: t\nblackboard:\n  a: '{b}'\nroot: Success\n") == ["main.yaml:3:6: initial value of 'a' cannot be another key"]


def test_a_blackboard_key_must_be_words_separated_by_slashes(trees: TreeFiles) -> None:
    assert errors(trees, "tree: t\nblackboard:\n  a b: 1\nroot: Success\n") == ["main.yaml:3:3: invalid blackboard key 'a b': words separated by '/'"]


# -- subtree includes ----------------------------------------------------------------------------


def test_a_subtree_include_parses_the_included_file_once(trees: TreeFiles) -> None:
    trees.write("c.yaml", "tree: c\nroot: Success\n")
    text = """\
        tree: t
        root:
          sequence:
            memory: true
            children:
              - subtree: c
              - subtree: {file: c.yaml, name: Again, namespace: again/here}
        """
    first, second = root_of(parse(trees, text)).children
    assert first.kind is NodeKind.SUBTREE
    assert first.name == "c"
    assert first.subtree is not None
    assert first.subtree is second.subtree
    assert (second.name, second.namespace) == ("Again", "again/here")


@pytest.mark.parametrize("namespace", ["/abs", "a b", "1x"])
def test_a_subtree_namespace_must_be_relative_words(trees: TreeFiles, namespace: str) -> None:
    trees.write("c.yaml", "tree: c\nroot: Success\n")
    assert errors(trees, f"tree: t\nroot:\n  subtree: {{file: c, namespace: '{namespace}'}}\n") == [
        "main.yaml:3:33: 'namespace' must be words separated by '/', without a leading '/'"
    ]


def test_an_unknown_field_of_a_subtree_include_is_an_error(trees: TreeFiles) -> None:
    trees.write("c.yaml", "tree: c\nroot: Success\n")
    assert errors(trees, "tree: t\nroot:\n  subtree: {file: c, port: {}}\n") == [
        "main.yaml:3:22: unknown field 'port' of subtree (did you mean 'ports'?); fields are file, name, namespace, ports, params"
    ]


def test_an_error_in_an_included_file_names_that_file(trees: TreeFiles) -> None:
    trees.write("sub/c.yaml", "tree: c\nroot:\n  Wait: {name: ''}\n")
    assert errors(trees, "tree: t\nroot:\n  subtree: sub/c.yaml\n") == [
        "sub/c.yaml:3:16: a node's 'name' must be non-empty text without '/' or '#' (they are reserved for paths)",
    ]


# -- helpers -------------------------------------------------------------------------------------


def test_suggest_offers_the_closest_name_or_a_case_insensitive_match() -> None:
    assert suggest("Wiat", ["Wait", "Log"]) == " (did you mean 'Wait'?)"
    assert suggest("SEQUENCE", ["sequence"]) == " (did you mean 'sequence'?)"
    assert suggest("zzz", ["Wait", "Log"]) == ""


@pytest.mark.parametrize(
    ("text", "data_type"),
    [("float", float), ("any", object), ("list[int]", list[int]), ("dict[str, float]", dict[str, float]), (" list[ str ] ", list[str])],
)
def test_parameter_type_names_are_read(text: str, data_type: Any) -> None:
    assert parse_type_name(text) == data_type


@pytest.mark.parametrize("text", ["number", "list[int, int]", "dict[str]", "list[number]", "tuple[int]", 3, None])
def test_unknown_parameter_type_names_give_none(text: Any) -> None:
    assert parse_type_name(text) is None


@pytest.mark.parametrize(("value", "data_type"), [(True, bool), (1, int), (1.5, float), ("a", str), ([], list), ({}, dict), (None, object)])
def test_a_default_implies_its_type(value: Any, data_type: type) -> None:
    assert infer_type(value) is data_type


def test_the_parsed_file_is_the_one_given(trees: TreeFiles) -> None:
    path = trees.write("deep/er/main.yaml", textwrap.dedent("tree: t\nroot: Success\n"))
    spec, diagnostics = parse_tree(Path("deep/er/main.yaml"))
    assert diagnostics == []
    assert spec is not None
    assert spec.file == path.resolve()
