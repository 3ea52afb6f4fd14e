"""Loading and validating trees: every class of error with its file:line:col, subtrees, parameters.

Each error test writes a small tree to a scratch directory (the working directory, so
files are named as written) and checks the one diagnostic it must produce: where it
points and what it says.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import py_trees
import pytest
from clutterbt.executive.errors import TreeError, UsageError
from clutterbt.executive.loading.load import LoadedTree, load_tree, validate_tree
from clutterbt.executive.loading.resolved import ResolvedNode
from clutterbt.executive.registry import NodeRegistry
from clutterbt.executive.running.build import build_tree

if TYPE_CHECKING:
    from conftest import TreeFiles


@pytest.fixture(autouse=True)
def _clean_blackboard(clean_blackboard: None) -> None:
    """Every test here starts and ends with an empty blackboard."""


def node_at(loaded: LoadedTree, path: str) -> ResolvedNode:
    for node in loaded.resolved.root.walk():
        if node.path == path:
            return node
    paths = [n.path for n in loaded.resolved.root.walk()]
    raise AssertionError(f"no node {path}; paths: {paths}")


def seeds_of(loaded: LoadedTree) -> dict[str, Any]:
    """Every blackboard value written before the first tick, by absolute key."""
    seeds = {seed.key: seed.value for seed in loaded.resolved.seeds}
    for node in loaded.resolved.root.walk():
        seeds.update({seed.key: seed.value for seed in node.seeds})
    return seeds


# == one test per class of error ==================================================================


def test_a_yaml_syntax_error_names_the_line_and_column_where_parsing_failed(trees: TreeFiles) -> None:
    diagnostic = trees.error(
        """\
        tree: t
        root:
          Log: {message: "hi"
          Wait: {duration: 1}
        """
    )
    assert str(diagnostic.location) == "main.yaml:4:3"
    assert diagnostic.message.startswith("YAML syntax error")
    assert "',' or '}'" in diagnostic.message


def test_a_duplicate_key_is_reported_at_the_second_occurrence(trees: TreeFiles) -> None:
    diagnostic = trees.error(
        """\
        tree: t
        root:
          Log:
            message: a
            message: b
        """
    )
    assert str(diagnostic) == "main.yaml:5:5: duplicate key 'message' (first at line 4)"


def test_an_unknown_top_level_section_is_reported_with_a_suggestion(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nparms: {speed: 1.0}\nroot: Success\n")
    assert str(diagnostic.location) == "main.yaml:2:1"
    assert diagnostic.message.startswith("unknown section 'parms' (did you mean 'params'?); sections are tree, description, params")


def test_an_unknown_node_type_is_reported_with_a_suggestion(trees: TreeFiles) -> None:
    diagnostic = trees.error(
        """\
        tree: t
        root:
          sequence:
            memory: true
            children:
              - Wiat: {duration: 1}
        """
    )
    assert str(diagnostic) == "main.yaml:6:9: unknown node type 'Wiat' (did you mean 'Wait'?)"


def test_a_miscapitalised_keyword_is_an_unknown_type_suggesting_the_keyword(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nroot:\n  Sequence: {memory: true, children: [Success]}\n")
    assert str(diagnostic) == "main.yaml:3:3: unknown node type 'Sequence' (did you mean 'sequence'?)"


def test_an_unknown_port_is_reported_with_a_suggestion_and_the_ports_there_are(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nroot:\n  Log: {message: hi, levle: warning}\n")
    assert str(diagnostic) == "main.yaml:3:22: unknown port 'levle' of Log (did you mean 'level'?); its ports: level, message"


def test_an_unknown_port_is_reported_at_its_name_when_its_value_is_on_the_next_line(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nroot:\n  Log:\n    message: hi\n    levle:\n      - warning\n")
    assert str(diagnostic.location) == "main.yaml:5:5"


def test_a_missing_required_port_is_reported_at_the_node(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nroot:\n  Wait: {}\n")
    assert str(diagnostic) == "main.yaml:3:3: Wait needs input port 'duration' (float): seconds to wait on the run's clock"


def test_a_bare_leaf_missing_a_required_port_is_reported_at_its_name(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nroot:\n  sequence:\n    memory: true\n    children:\n      - Success\n      - Wait\n")
    assert str(diagnostic.location) == "main.yaml:7:9"
    assert diagnostic.message.startswith("Wait needs input port 'duration'")


def test_an_optional_port_with_a_default_may_be_left_out(trees: TreeFiles) -> None:
    loaded = trees.load("tree: t\nroot:\n  Log: {message: hi}\n")
    assert set(node_at(loaded, "/Log").ports) == {"message"}


def test_a_literal_of_the_wrong_type_is_reported_at_the_value(trees: TreeFiles) -> None:
    diagnostic = trees.error('tree: t\nroot:\n  Wait: {duration: "soon"}\n')
    assert str(diagnostic) == "main.yaml:3:20: port 'duration' of Wait must be float, got str 'soon'"


def test_a_bool_literal_is_not_taken_for_an_int_port(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nroot:\n  Increment: {value: true, result: '{n}'}\n")
    assert str(diagnostic) == "main.yaml:3:22: port 'value' of Increment must be int, got bool True"


def test_an_int_literal_is_accepted_and_converted_for_a_float_port(trees: TreeFiles) -> None:
    loaded = trees.load("tree: t\nroot:\n  Wait: {duration: 2}\n")
    value = node_at(loaded, "/Wait").ports["duration"].value
    assert value == 2.0
    assert type(value) is float


def test_a_literal_bound_to_an_output_port_is_reported(trees: TreeFiles) -> None:
    diagnostic = trees.error("tree: t\nroot:\n  Set: {value: 1, output: 3}\n")
    assert str(diagnostic) == "main.yaml:3:27: output port 'output' of Set must be bound to a blackboard key, e.g. \"{output}\""


class TestStaticDataFlow:
    """A key read must have been written by an earlier node (tick order) or provided at the start."""

    def test_a_key_no_earlier_node_writes_is_reported_at_the_reading_port(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(
            """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - Check: {value: "{ready}", expected: true}
                  - Set: {value: true, output: "{ready}"}
            """
        )
        assert str(diagnostic) == (
            "main.yaml:6:24: /Sequence/Check (Check.value) reads {/ready}, which no earlier node writes and no parameter or blackboard entry provides"
        )

    def test_a_node_reading_and_writing_one_key_needs_an_earlier_writer(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  Increment: {value: '{n}', result: '{n}'}\n")
        assert str(diagnostic.location) == "main.yaml:3:22"
        assert "reads {/n}, which no earlier node writes" in diagnostic.message

    def test_a_key_written_by_an_earlier_node_may_be_read(self, trees: TreeFiles) -> None:
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - Set: {value: true, output: "{ready}"}
                  - Check: {value: "{ready}", expected: true}
            """
        assert trees.diagnostics(text) == []

    def test_a_key_written_in_an_earlier_branch_counts_as_written(self, trees: TreeFiles) -> None:
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - selector:
                      memory: false
                      children:
                        - Failure
                        - Set: {value: 1, output: "{n}"}
                  - Increment: {value: "{n}", result: "{n}"}
            """
        assert trees.diagnostics(text) == []

    def test_a_key_of_the_blackboard_section_may_be_read(self, trees: TreeFiles) -> None:
        assert trees.diagnostics("tree: t\nblackboard:\n  n: 0\nroot:\n  Increment: {value: '{n}', result: '{n}'}\n") == []

    def test_a_blackboard_entry_has_the_type_of_its_literal(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nblackboard:\n  count: \"three\"\nroot:\n  Increment: {value: '{count}', result: '{count}'}\n")
        assert str(diagnostic) == (
            "main.yaml:5:22: /Increment (Increment.value) reads {/count} as int, but blackboard entry 'count' of 't' writes it as str"
        )

    def test_a_bool_blackboard_entry_is_not_read_as_an_int(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nblackboard:\n  n: true\nroot:\n  Increment: {value: '{n}', result: '{m}'}\n")
        assert str(diagnostic) == "main.yaml:5:22: /Increment (Increment.value) reads {/n} as int, but blackboard entry 'n' of 't' writes it as bool"

    def test_an_int_blackboard_entry_may_feed_a_float_reader(self, trees: TreeFiles) -> None:
        assert trees.diagnostics("tree: t\nblackboard:\n  n: 2\nroot:\n  Wait: {duration: '{n}'}\n") == []

    def test_a_key_seeded_from_a_parameter_may_be_read(self, trees: TreeFiles) -> None:
        loaded = trees.load("tree: t\nparams:\n  start: 5\nblackboard:\n  n: $start\nroot:\n  Increment: {value: '{n}', result: '{n}'}\n")
        assert seeds_of(loaded) == {"/n": 5}

    def test_a_key_written_by_a_node_fed_by_a_parameter_may_be_read(self, trees: TreeFiles) -> None:
        text = """\
            tree: t
            params:
              greeting: hello
            root:
              sequence:
                memory: true
                children:
                  - Set: {value: $greeting, output: "{text}"}
                  - Log: {message: "{text}"}
            """
        loaded = trees.load(text)
        assert node_at(loaded, "/Sequence/Set").ports["value"].value == "hello"

    def test_an_input_port_of_the_root_tree_is_provided_by_the_caller(self, trees: TreeFiles) -> None:
        assert trees.diagnostics("tree: t\nports:\n  goal: {direction: in, type: float}\nroot:\n  Wait: {duration: '{goal}'}\n") == []


class TestRootInputPorts:
    """A subtree file run on its own: its interface input ports are given like parameters."""

    ALONE = (
        "tree: alone\nports:\n  goal: {direction: in, type: float}\n  done: {direction: out, type: bool, required: false}\n"
        "root:\n  sequence: {memory: true, children: [{Wait: {duration: '{goal}'}}, {Set: {value: true, output: '{done}'}}]}\n"
    )

    def test_an_input_port_takes_a_set_value_parsed_by_its_type(self, trees: TreeFiles) -> None:
        loaded = trees.load(self.ALONE, set_text={"goal": "1e-1"})
        assert [(seed.key, seed.value, seed.data_type) for seed in loaded.resolved.seeds] == [("/goal", 0.1, float)]
        assert loaded.resolved.missing_inputs == []
        assert loaded.params == {}, "a port is not a parameter"
        build_tree(loaded)
        assert py_trees.blackboard.Blackboard.get("/goal") == 0.1

    def test_an_input_port_takes_a_python_value_converted_to_its_type(self, trees: TreeFiles) -> None:
        loaded = trees.load(self.ALONE, params={"goal": 2})
        (seed,) = loaded.resolved.seeds
        assert (seed.key, seed.value, type(seed.value)) == ("/goal", 2.0, float)

    def test_a_required_input_port_without_a_value_validates_but_does_not_build(self, trees: TreeFiles) -> None:
        assert trees.diagnostics(self.ALONE) == []
        loaded = trees.load(self.ALONE)
        assert loaded.resolved.missing_inputs == ["goal"]
        with pytest.raises(UsageError) as raised:
            build_tree(loaded)
        assert str(raised.value) == "tree 'alone' takes input ports a parent tree normally gives; to run it alone give --set goal=<float>"

    def test_every_missing_required_input_port_is_named(self, trees: TreeFiles) -> None:
        text = self.ALONE.replace("ports:\n", "ports:\n  label: {direction: inout, type: str}\n")
        with pytest.raises(UsageError) as raised:
            build_tree(trees.load(text))
        assert str(raised.value).endswith("to run it alone give --set label=<str>, --set goal=<float>")

    def test_an_input_port_with_a_default_or_not_required_needs_no_value(self, trees: TreeFiles) -> None:
        with_default = self.ALONE.replace("{direction: in, type: float}", "{direction: in, type: float, default: 0.5}")
        loaded = trees.load(with_default)
        assert [(seed.key, seed.value) for seed in loaded.resolved.seeds] == [("/goal", 0.5)]
        build_tree(loaded)
        optional = self.ALONE.replace("{direction: in, type: float}", "{direction: in, type: float, required: false}")
        assert trees.load(optional).resolved.missing_inputs == []

    def test_a_set_value_overrides_the_port_default(self, trees: TreeFiles) -> None:
        with_default = self.ALONE.replace("{direction: in, type: float}", "{direction: in, type: float, default: 0.5}")
        loaded = trees.load(with_default, set_text={"goal": "2"})
        assert [(seed.key, seed.value) for seed in loaded.resolved.seeds] == [("/goal", 2.0)]

    def test_a_value_of_the_wrong_type_is_reported_at_the_port_declaration(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(self.ALONE, set_text={"goal": "soon"})
        assert str(diagnostic) == "main.yaml:3:3: --set goal must be float, got str 'soon' (declared here)"

    def test_an_out_port_cannot_be_given(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(self.ALONE, set_text={"done": "true", "goal": "1"})
        assert str(diagnostic) == "main.yaml:1:1: --set: tree 'alone' has no parameter 'done'; its parameters and input ports are goal"

    def test_a_reader_of_another_type_than_the_writer_is_reported(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(
            """\
            tree: t
            blackboard:
              n: 0
            root:
              sequence:
                memory: true
                children:
                  - Increment: {value: "{n}", result: "{count}"}
                  - Log: {message: "{count}"}
            """
        )
        assert (
            str(diagnostic)
            == "main.yaml:9:24: /Sequence/Log (Log.message) reads {/count} as str, but /Sequence/Increment (Increment.result) writes it as int"
        )

    def test_an_int_writer_may_feed_a_float_reader(self, trees: TreeFiles) -> None:
        text = """\
            tree: t
            blackboard:
              n: 0
            root:
              sequence:
                memory: true
                children:
                  - Increment: {value: "{n}", result: "{count}"}
                  - Wait: {duration: "{count}"}
            """
        assert trees.diagnostics(text) == []


class TestSubtreeErrors:
    def test_an_include_cycle_is_reported_at_the_include_that_closes_it(self, trees: TreeFiles) -> None:
        trees.write("b.yaml", "tree: b\nroot:\n  subtree: a\n")
        diagnostic = trees.error("tree: a\nroot:\n  subtree: b\n", name="a.yaml")
        assert str(diagnostic) == "b.yaml:3:12: subtree include cycle: a.yaml -> b.yaml -> a.yaml"

    def test_a_tree_including_itself_is_a_cycle(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: a\nroot:\n  subtree: {file: a.yaml}\n", name="a.yaml")
        assert str(diagnostic) == "a.yaml:3:19: subtree include cycle: a.yaml -> a.yaml"

    def test_including_one_file_twice_is_not_a_cycle(self, trees: TreeFiles) -> None:
        trees.write("c.yaml", "tree: c\nroot: Success\n")
        assert trees.diagnostics("tree: t\nroot:\n  sequence: {memory: true, children: [{subtree: c}, {subtree: c}]}\n") == []

    def test_a_missing_subtree_file_is_reported_at_its_reference(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  subtree: {file: nothere}\n")
        assert str(diagnostic.location) == "main.yaml:3:19"
        assert diagnostic.message.startswith("subtree file 'nothere' not found (looked beside main.yaml")

    def test_a_missing_subtree_path_is_reported_at_its_reference(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  subtree: sub/nothere.yaml\n")
        assert str(diagnostic.location) == "main.yaml:3:12"
        assert "subtree file 'sub/nothere.yaml' not found" in diagnostic.message

    def test_an_unknown_subtree_port_is_reported_with_a_suggestion(self, trees: TreeFiles) -> None:
        trees.write("c.yaml", "tree: c\nports:\n  target: {direction: in, type: int, default: 0}\nroot:\n  Check: {value: '{target}', expected: 1}\n")
        diagnostic = trees.error("tree: t\nroot:\n  subtree: {file: c, ports: {targte: 1}}\n")
        assert str(diagnostic) == "main.yaml:3:30: subtree 'c' has no port 'targte' (did you mean 'target'?); its ports: target"

    def test_a_missing_required_subtree_port_is_reported_at_the_include(self, trees: TreeFiles) -> None:
        trees.write(
            "c.yaml",
            "tree: c\nports:\n  target: {direction: in, type: int, description: the block to find}\nroot:\n  Check: {value: '{target}', expected: 1}\n",
        )
        diagnostic = trees.error("tree: t\nroot:\n  sequence:\n    memory: true\n    children:\n      - subtree: c\n")
        assert str(diagnostic) == "main.yaml:6:9: subtree 'c' needs port 'target' (in, int): the block to find"

    def test_an_output_subtree_port_must_be_bound_to_a_key(self, trees: TreeFiles) -> None:
        trees.write("c.yaml", "tree: c\nports:\n  found: {direction: out, type: bool}\nroot:\n  Set: {value: true, output: '{found}'}\n")
        diagnostic = trees.error("tree: t\nroot:\n  subtree: {file: c, ports: {found: true}}\n")
        assert str(diagnostic) == "main.yaml:3:37: port 'found' of subtree 'c' is an out port: bind it to a blackboard key"

    def test_an_output_port_no_node_of_the_subtree_writes_is_reported_at_its_declaration(self, trees: TreeFiles) -> None:
        trees.write("c.yaml", "tree: c\nports:\n  found: {direction: out, type: bool}\nroot: Success\n")
        diagnostic = trees.error("tree: t\nroot:\n  subtree: {file: c, ports: {found: '{ok}'}}\n")
        assert str(diagnostic) == "c.yaml:3:3: subtree port for {/ok} is an output, but no node of subtree /c writes it"

    def test_a_literal_of_the_wrong_type_for_a_subtree_port_is_reported(self, trees: TreeFiles) -> None:
        trees.write("c.yaml", "tree: c\nports:\n  target: {direction: in, type: int}\nroot:\n  Check: {value: '{target}', expected: 1}\n")
        diagnostic = trees.error("tree: t\nroot:\n  subtree: {file: c, ports: {target: blue}}\n")
        assert str(diagnostic) == "main.yaml:3:38: port 'target' of subtree 'c' must be int, got str 'blue'"

    def test_an_error_inside_a_subtree_names_the_subtree_file(self, trees: TreeFiles) -> None:
        trees.write("sub/c.yaml", "tree: c\nroot:\n  Wait: {duration: soon}\n")
        diagnostic = trees.error("tree: t\nroot:\n  subtree: sub/c.yaml\n")
        assert str(diagnostic) == "sub/c.yaml:3:20: port 'duration' of Wait must be float, got str 'soon'"


class TestParameterErrors:
    TREE = "tree: t\nparams:\n  speed: {type: float, default: 1.0}\nroot:\n  Wait: {duration: $speed}\n"

    def test_an_unknown_parameter_given_with_set_is_reported_with_a_suggestion(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(self.TREE, set_text={"sped": "2"})
        assert str(diagnostic) == "main.yaml:1:1: --set: tree 't' has no parameter 'sped' (did you mean 'speed'?); its parameters are speed"

    def test_a_set_value_of_the_wrong_type_is_reported(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(self.TREE, set_text={"speed": "fast"})
        assert str(diagnostic) == "main.yaml:3:3: --set speed must be float, got str 'fast' (declared here)", "at the declaration of speed"

    def test_a_parameter_given_from_python_is_checked_against_its_type(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(self.TREE, params={"speed": "fast"})
        assert str(diagnostic) == "main.yaml:3:3: parameter speed must be float, got str 'fast' (declared here)", "at the declaration of speed"

    def test_a_parameter_for_a_tree_without_parameters_is_reported(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot: Success\n", set_text={"speed": "1"})
        assert str(diagnostic) == "main.yaml:1:1: --set: tree 't' has no parameter 'speed'; it declares no parameters"

    def test_an_unknown_parameter_reference_is_reported_at_the_reference(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nparams:\n  speed: 1.0\nroot:\n  Wait: {duration: $sped}\n")
        assert str(diagnostic) == "main.yaml:5:20: port 'duration': unknown parameter $sped (did you mean 'speed'?); parameters of 't' are speed"

    REQUIRED = "tree: t\nparams:\n  speed: {type: float, description: metres per second}\nroot:\n  Wait: {duration: $speed}\n"

    def test_a_parameter_without_a_default_must_be_given(self, trees: TreeFiles) -> None:
        messages = [str(d) for d in trees.diagnostics(self.REQUIRED)]
        assert messages[0] == "main.yaml:1:1: tree 't' needs parameter 'speed' (float): metres per second"

    def test_a_missing_parameter_is_not_also_reported_as_unknown_where_it_is_used(self, trees: TreeFiles) -> None:
        messages = [str(d) for d in trees.diagnostics(self.REQUIRED)]
        assert messages == ["main.yaml:1:1: tree 't' needs parameter 'speed' (float): metres per second"]

    def test_a_parameter_value_of_the_wrong_type_for_a_port_names_the_parameter(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nparams:\n  speed: fast\nroot:\n  Wait: {duration: $speed}\n")
        assert str(diagnostic) == "main.yaml:5:20: port 'duration' of Wait (from $speed) must be float, got str 'fast'"


class TestCompositeAndDecoratorOptions:
    def test_a_composite_without_memory_is_reported(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  sequence:\n    children: [Success]\n")
        assert str(diagnostic) == (
            "main.yaml:4:5: sequence needs 'memory' (resume at the running child (true) or restart from the first each tick (false))"
        )

    def test_memory_must_be_a_bool(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  selector: {memory: 'yes', children: [Success]}\n")
        assert str(diagnostic) == "main.yaml:3:22: 'memory' of selector must be bool, got str 'yes'"

    def test_retry_without_attempts_says_what_attempts_counts(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  retry: {child: Success}\n")
        assert (
            str(diagnostic) == "main.yaml:3:10: retry needs 'attempts' (tries the child gets (>= 1): it may fail attempts-1 times and still succeed)"
        )

    def test_retry_needs_at_least_one_attempt(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  retry: {attempts: 0, child: Success}\n")
        assert str(diagnostic) == "main.yaml:3:21: 'attempts' of retry must be >= 1, got 0"

    def test_a_timeout_must_be_positive(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  timeout: {duration: -1, child: Success}\n")
        assert str(diagnostic) == "main.yaml:3:23: 'duration' of timeout must be > 0, got -1.0"

    def test_a_parallel_policy_must_be_a_known_one(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  parallel: {policy: success_on_some, children: [Success]}\n")
        assert (
            str(diagnostic)
            == "main.yaml:3:22: 'policy' of parallel must be one of success_on_all, success_on_one, success_on_selected, got 'success_on_some'"
        )

    def test_a_selected_child_of_a_parallel_must_exist(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  parallel: {policy: success_on_selected, selected: [Sucess], children: [Success, Running]}\n")
        assert str(diagnostic) == "main.yaml:3:53: 'selected' names 'Sucess', which is not a child of /Parallel (did you mean 'Success'?)"

    def test_success_on_selected_needs_the_selected_children(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nroot:\n  parallel: {policy: success_on_selected, children: [Success]}\n")
        assert str(diagnostic) == "main.yaml:3:3: policy success_on_selected needs 'selected': the names of the children that must succeed"

    def test_an_option_from_a_parameter_is_checked_like_a_literal(self, trees: TreeFiles) -> None:
        diagnostic = trees.error("tree: t\nparams:\n  tries: 0\nroot:\n  retry: {attempts: $tries, child: Success}\n")
        assert str(diagnostic) == "main.yaml:5:21: 'attempts' of retry must be >= 1, got 0"

    @pytest.mark.parametrize("count", [1, -1])
    def test_repeat_takes_a_positive_count_or_minus_one_for_ever(self, trees: TreeFiles, count: int) -> None:
        loaded = trees.load(f"tree: t\nroot:\n  repeat: {{count: {count}, child: Success}}\n")
        assert node_at(loaded, "/Repeat").options["count"] == count

    def test_options_left_out_take_their_defaults(self, trees: TreeFiles) -> None:
        loaded = trees.load("tree: t\nroot:\n  parallel: {children: [Success]}\n")
        assert node_at(loaded, "/Parallel").options == {"policy": "success_on_all", "synchronise": True, "selected": []}


class TestNodeShape:
    def test_a_node_whose_fields_are_not_indented_under_its_type_is_reported(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(
            """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - Log:
                    message: hi
            """
        )
        assert str(diagnostic.location) == "main.yaml:6:9"
        assert diagnostic.message.startswith("a node is a mapping with one key, its type ('Type: {ports}'); found keys Log, message")
        assert "indentation" in diagnostic.message

    def test_two_siblings_with_the_same_explicit_name_are_reported(self, trees: TreeFiles) -> None:
        diagnostic = trees.error(
            """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - Success: {name: Step}
                  - Failure: {name: Step}
            """
        )
        assert str(diagnostic) == "main.yaml:7:9: two children of /Sequence are named 'Step': names must differ among siblings"

    def test_siblings_with_the_same_default_name_are_numbered(self, trees: TreeFiles) -> None:
        loaded = trees.load("tree: t\nroot:\n  sequence: {memory: true, children: [Success, Success, Success]}\n")
        assert [n.path for n in loaded.resolved.root.walk()] == ["/Sequence", "/Sequence/Success", "/Sequence/Success#2", "/Sequence/Success#3"]

    def test_the_same_name_in_different_parents_is_fine(self, trees: TreeFiles) -> None:
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - inverter: {name: A, child: {Failure: {name: Step}}}
                  - inverter: {name: B, child: {Failure: {name: Step}}}
            """
        loaded = trees.load(text)
        assert [n.path for n in loaded.resolved.root.walk() if n.name == "Step"] == ["/Sequence/A/Step", "/Sequence/B/Step"]

    def test_a_name_may_not_contain_the_hash_of_auto_numbered_paths(self, trees: TreeFiles) -> None:
        text = "tree: t\nroot:\n  sequence: {memory: true, children: [Success, Success, {Success: {name: 'Success#2'}}]}\n"
        diagnostic = trees.error(text)
        assert str(diagnostic) == "main.yaml:3:74: a node's 'name' must be non-empty text without '/' or '#' (they are reserved for paths)"

    @pytest.mark.parametrize(("written", "read_as"), [("No", False), ("yes", True), ("on", True)])
    def test_a_name_yaml_reads_as_a_boolean_must_be_quoted(self, trees: TreeFiles, written: str, read_as: bool) -> None:
        diagnostic = trees.error(f"tree: t\nroot:\n  Success: {{name: {written}}}\n")
        assert str(diagnostic) == f"main.yaml:3:19: a node's 'name' must be text; YAML read this name as the boolean {read_as}: quote it"

    def test_a_quoted_name_yaml_would_read_as_a_boolean_is_text(self, trees: TreeFiles) -> None:
        loaded = trees.load("tree: t\nroot:\n  Success: {name: 'No'}\n")
        assert loaded.resolved.root.path == "/No"


def test_every_diagnostic_of_a_stage_is_reported_together_in_file_order(trees: TreeFiles) -> None:
    text = """\
        tree: t
        root:
          sequence:
            memory: true
            children:
              - Wiat: {duration: 1}
              - Log: {mesage: hi}
              - Wait: {duration: soon}
        """
    assert [str(d) for d in trees.diagnostics(text)] == [
        "main.yaml:6:9: unknown node type 'Wiat' (did you mean 'Wait'?)",
        "main.yaml:7:9: Log needs input port 'message' (str): text to log",
        "main.yaml:7:15: unknown port 'mesage' of Log (did you mean 'message'?); its ports: level, message",
        "main.yaml:8:26: port 'duration' of Wait must be float, got str 'soon'",
    ]


def test_a_tree_that_is_not_found_is_a_tree_error(trees: TreeFiles) -> None:
    with pytest.raises(TreeError, match="no tree named 'nosuchtree'"):
        load_tree("nosuchtree", registry=trees.registry)
    with pytest.raises(TreeError, match="tree file not found"):
        load_tree("nowhere/x.yaml", registry=trees.registry)


def test_the_shipped_demo_tree_validates(registry: NodeRegistry) -> None:
    assert validate_tree("demo", registry=registry) == []


# == subtrees =====================================================================================


INNER = """\
tree: inner
params:
  speed: 1.0
ports:
  target: {direction: in, type: int}
  found: {direction: out, type: bool, required: false}
root:
  sequence:
    memory: true
    children:
      - Check: {name: IsTarget, value: "{target}", expected: 3}
      - Set: {name: Remember, value: $speed, output: "{seen}"}
      - Set: {name: Report, value: true, output: "{found}"}
"""


class TestSubtrees:
    def test_a_subtree_is_included_by_stem_from_beside_the_including_file(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        loaded = trees.load("tree: t\nroot:\n  subtree: {file: inner, ports: {target: 3}}\n")
        include = node_at(loaded, "/inner")
        assert include.type == "subtree"
        assert [c.path for c in include.children] == ["/inner/Sequence"]

    def test_a_subtree_is_included_by_a_path_relative_to_the_including_file(self, trees: TreeFiles) -> None:
        trees.write("lib/inner.yaml", INNER)
        trees.write("lib/wrapper.yaml", "tree: wrapper\nroot:\n  subtree: {file: ../lib/./inner.yaml, ports: {target: 3}}\n")
        loaded = trees.load("tree: t\nroot:\n  subtree: lib/wrapper.yaml\n")
        node_at(loaded, "/wrapper/inner/Sequence/IsTarget")

    def test_a_subtree_stem_is_also_looked_up_in_the_search_paths(self, trees: TreeFiles) -> None:
        trees.write("elsewhere/inner.yaml", INNER)
        loaded = trees.load("tree: t\nroot:\n  subtree: {file: inner, ports: {target: 3}}\n", search_paths=[trees.root / "elsewhere"])
        node_at(loaded, "/inner/Sequence/IsTarget")

    def test_a_subtree_port_bound_to_a_key_names_the_including_trees_key(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        text = """\
            tree: t
            blackboard:
              goal: 3
            root:
              sequence:
                memory: true
                children:
                  - subtree: {file: inner, ports: {target: "{goal}", found: "{done}"}}
                  - Check: {value: "{done}", expected: true}
            """
        loaded = trees.load(text)
        assert node_at(loaded, "/Sequence/inner/Sequence/IsTarget").ports["value"].key == "/goal"
        assert node_at(loaded, "/Sequence/inner/Sequence/Report").ports["output"].key == "/done"

    def test_an_unbound_subtree_input_read_inside_is_a_data_flow_error_of_the_subtree(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER.replace("{direction: in, type: int}", "{direction: in, type: int, required: false}"))
        diagnostic = trees.error("tree: t\nroot:\n  subtree: inner\n")
        assert str(diagnostic.location) == "inner.yaml:11:40"
        assert "reads {/inner/target}, which no earlier node writes" in diagnostic.message

    def test_a_subtrees_private_key_lands_under_its_explicit_namespace(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        loaded = trees.load("tree: t\nroot:\n  subtree: {file: inner, namespace: lift/left, ports: {target: 3}}\n")
        assert node_at(loaded, "/inner/Sequence/Remember").ports["output"].key == "/lift/left/seen"
        assert node_at(loaded, "/inner/Sequence/IsTarget").namespace == "/lift/left"

    def test_without_a_namespace_private_keys_land_under_the_include_name(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - subtree: {file: inner, ports: {target: 3}}
                  - subtree: {file: inner, name: Lift and verify, ports: {target: 3}}
            """
        loaded = trees.load(text)
        assert node_at(loaded, "/Sequence/inner/Sequence/Remember").ports["output"].key == "/inner/seen"
        assert node_at(loaded, "/Sequence/Lift and verify/Sequence/Remember").ports["output"].key == "/Lift_and_verify/seen"

    def test_two_includes_of_one_tree_get_separate_namespaces(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        loaded = trees.load(
            "tree: t\nroot:\n  sequence: {memory: true, children: [{subtree: {file: inner, ports: {target: 3}}}, {subtree: {file: inner, ports: {target: 3}}}]}\n"
        )
        first = node_at(loaded, "/Sequence/inner/Sequence/Remember").ports["output"].key
        second = node_at(loaded, "/Sequence/inner#2/Sequence/Remember").ports["output"].key
        assert first != second

    def test_sibling_includes_whose_names_give_one_namespace_are_an_error_at_the_second(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - subtree: {file: inner, name: Lift and verify, ports: {target: 3}}
                  - subtree: {file: inner, name: Lift-and-verify, ports: {target: 3}}
            """
        diagnostic = trees.error(text)
        assert str(diagnostic) == (
            "main.yaml:7:9: subtree /Sequence/Lift-and-verify would share the blackboard namespace /Lift_and_verify with "
            "/Sequence/Lift and verify: give one a different 'name' or 'namespace'"
        )

    def test_includes_anywhere_in_the_tree_may_not_share_a_namespace(self, trees: TreeFiles) -> None:
        trees.write("leaf.yaml", "tree: leaf\nroot:\n  Set: {value: 1, output: '{n}'}\n")
        trees.write("middle.yaml", "tree: middle\nroot:\n  subtree: {file: leaf, namespace: low}\n")
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - subtree: {file: middle, namespace: high}
                  - subtree: {file: leaf, namespace: high/low}
            """
        diagnostic = trees.error(text)
        assert str(diagnostic) == (
            "main.yaml:7:9: subtree /Sequence/leaf would share the blackboard namespace /high/low with "
            "/Sequence/middle/leaf: give one a different 'name' or 'namespace'"
        )

    def test_an_explicit_namespace_makes_sibling_includes_of_one_name_distinct(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - subtree: {file: inner, name: Lift and verify, ports: {target: 3}}
                  - subtree: {file: inner, name: Lift-and-verify, namespace: lift2, ports: {target: 3}}
            """
        loaded = trees.load(text)
        assert node_at(loaded, "/Sequence/Lift and verify/Sequence/Remember").ports["output"].key == "/Lift_and_verify/seen"
        assert node_at(loaded, "/Sequence/Lift-and-verify/Sequence/Remember").ports["output"].key == "/lift2/seen"

    def test_nested_subtrees_nest_their_namespaces(self, trees: TreeFiles) -> None:
        trees.write("leaf.yaml", "tree: leaf\nroot:\n  Set: {value: 1, output: '{deep}'}\n")
        trees.write("middle.yaml", "tree: middle\nroot:\n  subtree: {file: leaf, namespace: low}\n")
        loaded = trees.load("tree: t\nroot:\n  subtree: {file: middle, namespace: high}\n")
        assert node_at(loaded, "/middle/leaf/Set").ports["output"].key == "/high/low/deep"

    def test_an_absolute_key_inside_a_subtree_names_the_root_level_key(self, trees: TreeFiles) -> None:
        trees.write("leaf.yaml", "tree: leaf\nroot:\n  Set: {value: 1, output: '{/shared/count}'}\n")
        loaded = trees.load("tree: t\nroot:\n  subtree: {file: leaf, namespace: deep}\n")
        assert node_at(loaded, "/leaf/Set").ports["output"].key == "/shared/count"

    def test_subtree_parameters_are_given_by_the_include_or_take_their_defaults(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        text = """\
            tree: t
            root:
              sequence:
                memory: true
                children:
                  - subtree: {file: inner, name: Fast, ports: {target: 3}, params: {speed: 2}}
                  - subtree: {file: inner, name: Slow, ports: {target: 3}}
            """
        loaded = trees.load(text)
        fast = node_at(loaded, "/Sequence/Fast/Sequence/Remember").ports["value"].value
        assert (fast, type(fast)) == (2.0, float)
        assert node_at(loaded, "/Sequence/Slow/Sequence/Remember").ports["value"].value == 1.0

    def test_a_subtree_parameter_may_come_from_a_parameter_of_the_including_tree(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        text = "tree: t\nparams:\n  pace: 4.5\nroot:\n  subtree: {file: inner, ports: {target: 3}, params: {speed: $pace}}\n"
        loaded = trees.load(text, set_text={"pace": "0.25"})
        assert node_at(loaded, "/inner/Sequence/Remember").ports["value"].value == 0.25

    def test_an_unknown_or_mistyped_subtree_parameter_is_reported(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        diagnostics = trees.diagnostics("tree: t\nroot:\n  subtree: {file: inner, ports: {target: 3}, params: {sped: 1, speed: fast}}\n")
        assert [str(d) for d in diagnostics] == [
            "main.yaml:3:55: subtree 'inner' has no parameter 'sped' (did you mean 'speed'?)",
            "main.yaml:3:71: parameter 'speed' of subtree 'inner' must be float, got str 'fast'",
        ]

    def test_a_literal_input_to_a_subtree_port_is_seeded_under_its_namespace(self, trees: TreeFiles) -> None:
        trees.write("inner.yaml", INNER)
        loaded = trees.load("tree: t\nroot:\n  subtree: {file: inner, namespace: find, ports: {target: 3}}\n")
        assert node_at(loaded, "/inner/Sequence/IsTarget").ports["value"].key == "/find/target"
        assert seeds_of(loaded) == {"/find/target": 3}
        build_tree(loaded)
        assert py_trees.blackboard.Blackboard.get("/find/target") == 3

    def test_a_parameter_input_to_a_subtree_port_is_seeded_and_converted(self, trees: TreeFiles) -> None:
        trees.write("leaf.yaml", "tree: leaf\nports:\n  pause: {direction: in, type: float}\nroot:\n  Wait: {duration: '{pause}'}\n")
        loaded = trees.load("tree: t\nparams:\n  p: 2\nroot:\n  subtree: {file: leaf, ports: {pause: $p}}\n")
        value = seeds_of(loaded)["/leaf/pause"]
        assert (value, type(value)) == (2.0, float)

    def test_a_subtree_port_default_is_seeded_when_the_port_is_not_bound(self, trees: TreeFiles) -> None:
        trees.write("leaf.yaml", "tree: leaf\nports:\n  pause: {direction: in, type: float, default: 1}\nroot:\n  Wait: {duration: '{pause}'}\n")
        loaded = trees.load("tree: t\nroot:\n  subtree: leaf\n")
        assert seeds_of(loaded) == {"/leaf/pause": 1.0}

    def test_the_blackboard_section_of_a_subtree_is_seeded_in_its_namespace(self, trees: TreeFiles) -> None:
        trees.write("leaf.yaml", "tree: leaf\nblackboard:\n  n: 0\nroot:\n  Increment: {value: '{n}', result: '{n}'}\n")
        loaded = trees.load("tree: t\nroot:\n  subtree: {file: leaf, namespace: counter}\n")
        assert seeds_of(loaded) == {"/counter/n": 0}


# == parameters ===================================================================================


PARAMS = """\
tree: t
params:
  speed: {type: float, default: 0.5}
  tries: {type: int, default: 3}
  verbose: {type: bool, default: false}
  points: {type: list, default: []}
  weights: {type: "list[float]", default: [1]}
  target: {type: dict, default: {model: 1}}
  label: {type: str, default: none}
  pause: 0.25
root:
  Success
"""


class TestParameters:
    def test_parameters_take_their_defaults(self, trees: TreeFiles) -> None:
        loaded = trees.load(PARAMS)
        assert loaded.params == {
            "speed": 0.5,
            "tries": 3,
            "verbose": False,
            "points": [],
            "weights": [1.0],
            "target": {"model": 1},
            "label": "none",
            "pause": 0.25,
        }

    @pytest.mark.parametrize(
        ("name", "text", "value"),
        [
            ("speed", "2", 2.0),
            ("speed", "0.75", 0.75),
            ("speed", "1e-3", 0.001),
            ("tries", "5", 5),
            ("verbose", "true", True),
            ("verbose", "no", False),
            ("points", "[1, two, 3.5]", [1, "two", 3.5]),
            ("weights", "[1, 2.5]", [1.0, 2.5]),
            ("target", "{model: 4, colour: yellow}", {"model": 4, "colour": "yellow"}),
            ("label", "true", "true"),
            ("label", "{not: parsed}", "{not: parsed}"),
            ("pause", "1", 1.0),
        ],
    )
    def test_set_text_is_parsed_by_the_declared_type(self, trees: TreeFiles, name: str, text: str, value: Any) -> None:
        loaded = trees.load(PARAMS, set_text={name: text})
        assert loaded.params[name] == value
        assert type(loaded.params[name]) is type(value)

    @pytest.mark.parametrize(
        ("name", "text", "problem"),
        [
            ("tries", "2.5", "--set tries must be int, got float 2.5"),
            ("verbose", "1", "--set verbose must be bool, got int 1"),
            ("weights", "[1, x]", "--set weights[1] must be float, got str 'x'"),
            ("target", "[1]", "--set target must be dict, got list [1]"),
            ("points", "[1,", "--set points: cannot read '[1,' as list"),
        ],
    )
    def test_set_text_of_another_type_is_reported(self, trees: TreeFiles, name: str, text: str, problem: str) -> None:
        diagnostic = trees.error(PARAMS, set_text={name: text})
        assert diagnostic.message.startswith(problem)

    def test_a_shorthand_declaration_takes_its_type_from_its_default(self, trees: TreeFiles) -> None:
        loaded = trees.load(PARAMS)
        pause = loaded.spec.params["pause"]
        assert (pause.data_type, pause.default, pause.has_default) == (float, 0.25, True)

    def test_python_values_are_checked_and_converted_like_set_text(self, trees: TreeFiles) -> None:
        loaded = trees.load(PARAMS, params={"speed": 3, "points": [1]})
        assert loaded.params["speed"] == 3.0
        assert type(loaded.params["speed"]) is float
        assert loaded.params["points"] == [1]

    def test_parameters_reach_ports_and_options(self, trees: TreeFiles) -> None:
        text = "tree: t\nparams:\n  tries: 2\n  pause: 0.5\nroot:\n  retry: {attempts: $tries, child: {Wait: {duration: $pause}}}\n"
        loaded = trees.load(text, set_text={"tries": "4", "pause": "1"})
        assert node_at(loaded, "/Retry").options["attempts"] == 4
        port = node_at(loaded, "/Retry/Wait").ports["duration"]
        assert (port.value, port.param) == (1.0, "pause")

    def test_a_parameter_without_a_default_can_be_given_with_set(self, trees: TreeFiles) -> None:
        loaded = trees.load("tree: t\nparams:\n  speed: {type: float}\nroot:\n  Wait: {duration: $speed}\n", set_text={"speed": "2"})
        assert loaded.params == {"speed": 2.0}

    def test_a_dollar_is_written_twice_for_a_literal_dollar(self, trees: TreeFiles) -> None:
        loaded = trees.load("tree: t\nroot:\n  Log: {message: $$HOME}\n")
        assert node_at(loaded, "/Log").ports["message"].value == "$HOME"


# == a closed set of values (one_of ports) ========================================================


def test_a_parameter_bound_to_a_one_of_port_is_checked_at_load_with_its_file_and_line(trees: TreeFiles) -> None:
    from clutterbt.executive.loading.ptypes import one_of
    from clutterbt.executive.node import Node
    from py_trees.common import Status
    from py_trees.ports import PortInformation

    class Pick(Node):
        """Picks one of the known fruits."""

        INPUT_PORTS = {"fruit": PortInformation(one_of("apple", "banana"), description="which")}
        OUTPUT_PORTS: dict[str, PortInformation] = {}

        def update(self) -> Status:
            return Status.SUCCESS

    trees.registry.register(Pick)
    text = """\
        tree: t
        params:
          fruit: {type: str, default: apple}
        root:
          Pick: {fruit: $fruit}
        """
    assert trees.load(text).resolved.name == "t"
    diagnostic = trees.error(text, params={"fruit": "pear"})
    assert str(diagnostic.location).startswith("main.yaml:5:")
    assert "must be one of 'apple', 'banana', got str 'pear'" in diagnostic.message


def test_choices_close_a_parameter_and_a_subtree_port_to_a_set_of_values(trees: TreeFiles) -> None:
    trees.write(
        "sub.yaml",
        """\
        tree: sub
        ports:
          mode: {direction: in, choices: [fast, careful], default: careful}
        root:
          Log: {message: "{mode}"}
        """,
    )
    text = """\
        tree: t
        params:
          speed: {choices: [fast, careful], default: fast}
        root:
          subtree: {file: sub, name: Sub, ports: {mode: $speed}}
        """
    assert trees.load(text).resolved.params["speed"] == "fast"
    wrong = trees.error(text, params={"speed": "reckless"})
    assert str(wrong.location) == "main.yaml:3:3"
    assert wrong.message.endswith("must be one of 'fast', 'careful', got str 'reckless' (declared here)")
    literal = trees.error(text.replace("$speed", "sloppy"))
    assert "must be one of 'fast', 'careful', got str 'sloppy'" in literal.message
    bad = trees.error(text.replace("choices: [fast, careful]", "choices: fast"))
    assert bad.message == "'choices' of parameter 'speed' must be a list of text, e.g. [apf, random, nearest]"
