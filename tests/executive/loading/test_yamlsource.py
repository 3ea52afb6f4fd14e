"""Safe YAML loading with locations: values, 1-based positions, duplicate keys, unsafe input."""

from __future__ import annotations

import pytest
from clutterbt.executive.errors import Diagnostic, SourceLocation, TreeError
from clutterbt.executive.loading.yamlsource import LocatedList, LocatedMap, load_located


def diagnostics_of(text: str) -> list[str]:
    with pytest.raises(TreeError) as raised:
        load_located(text, "f.yaml")
    return [str(d) for d in raised.value.diagnostics]


def test_values_are_those_of_plain_safe_yaml() -> None:
    document = load_located("a: 1\nb: [x, 2.5, true, null]\nc: {d: e}\n", "f.yaml")
    assert document == {"a": 1, "b": ["x", 2.5, True, None], "c": {"d": "e"}}


def test_mappings_and_sequences_are_located_containers() -> None:
    document = load_located("a:\n  - {b: 1}\n", "f.yaml")
    assert isinstance(document, LocatedMap)
    assert isinstance(document["a"], LocatedList)
    assert isinstance(document["a"][0], LocatedMap)


def test_key_and_value_locations_are_one_based_line_and_column() -> None:
    document = load_located("tree: t\nroot:\n  Wait: {duration: 1}\n", "f.yaml")
    assert document.loc == SourceLocation("f.yaml", 1, 1)
    assert document.key_locs["root"] == SourceLocation("f.yaml", 2, 1)
    assert document.value_locs["tree"] == SourceLocation("f.yaml", 1, 7)
    assert document.value_locs["root"] == SourceLocation("f.yaml", 3, 3)
    body = document["root"]["Wait"]
    assert body.loc == SourceLocation("f.yaml", 3, 9)
    assert body.key_locs["duration"] == SourceLocation("f.yaml", 3, 10)
    assert body.value_locs["duration"] == SourceLocation("f.yaml", 3, 20)


def test_sequence_items_are_located() -> None:
    document = load_located("items:\n  - a\n  -   b\n  - [c, d]\n", "f.yaml")
    items = document["items"]
    assert items.loc == SourceLocation("f.yaml", 2, 3)
    assert items.item_locs == [SourceLocation("f.yaml", 2, 5), SourceLocation("f.yaml", 3, 7), SourceLocation("f.yaml", 4, 5)]
    assert items[2].item_locs == [SourceLocation("f.yaml", 4, 6), SourceLocation("f.yaml", 4, 9)]


def test_locations_name_the_file_given() -> None:
    document = load_located("a: 1\n", "trees/some where.yaml")
    assert str(document.value_locs["a"]) == "trees/some where.yaml:1:4"


def test_an_empty_document_is_none() -> None:
    assert load_located("", "f.yaml") is None
    assert load_located("# only a comment\n", "f.yaml") is None


def test_a_duplicate_key_is_an_error_at_the_second_key_naming_the_first_line() -> None:
    assert diagnostics_of("a: 1\nb: 2\na: 3\n") == ["f.yaml:3:1: duplicate key 'a' (first at line 1)"]


def test_duplicate_keys_are_found_in_nested_and_flow_mappings_and_all_reported() -> None:
    text = "a: 1\nb:\n  c: 2\n  c: 3\nd: {e: 1, e: 2}\na: 4\n"
    assert diagnostics_of(text) == [
        "f.yaml:4:3: duplicate key 'c' (first at line 3)",
        "f.yaml:5:11: duplicate key 'e' (first at line 5)",
        "f.yaml:6:1: duplicate key 'a' (first at line 1)",
    ]


def test_a_non_scalar_mapping_key_is_an_error() -> None:
    assert diagnostics_of("? [a, b]\n: 1\n") == ["f.yaml:1:3: a mapping key must be a scalar"]


def test_a_syntax_error_names_the_line_and_column_of_the_problem() -> None:
    (message,) = diagnostics_of("a: {b: 1\nc: 2\n")
    assert message.startswith("f.yaml:2:2: YAML syntax error")
    assert "',' or '}'" in message


def test_a_tab_used_for_indentation_is_a_syntax_error_on_its_line() -> None:
    (message,) = diagnostics_of("a:\n\tb: 1\n")
    assert message.startswith("f.yaml:2:1: YAML syntax error")


def test_tags_that_construct_python_objects_are_rejected_without_running_them(tmp_path) -> None:
    marker = tmp_path / "ran"
    text = f'a: !!python/object/apply:os.system ["touch {marker}"]\n'
    (message,) = diagnostics_of(text)
    assert message.startswith("f.yaml:1:4: YAML syntax error")
    assert "python/object/apply" in message
    assert not marker.exists()


def test_more_than_one_document_is_an_error() -> None:
    (message,) = diagnostics_of("a: 1\n---\nb: 2\n")
    assert message.startswith("f.yaml:2:1: YAML syntax error")
    assert "another document" in message


def test_a_recursive_alias_is_an_error_not_an_endless_structure() -> None:
    (message,) = diagnostics_of("a: &x [*x]\n")
    assert message.startswith("f.yaml:1:")
    assert "recursive" in message


def test_an_undefined_alias_is_a_syntax_error() -> None:
    (message,) = diagnostics_of("a: *nowhere\n")
    assert message.startswith("f.yaml:1:4: YAML syntax error")


def test_an_invalid_timestamp_is_a_tree_error_not_a_value_error() -> None:
    (message,) = diagnostics_of("a: 1\nb: 2001-13-45\n")
    assert "month must be in 1..12" in message


def test_an_invalid_timestamp_is_reported_at_its_line() -> None:
    (message,) = diagnostics_of("a: 1\nb: 2001-13-45\n")
    assert message == "f.yaml:2:4: invalid value '2001-13-45': month must be in 1..12"


def test_loading_goes_on_after_an_invalid_value_and_reports_the_other_problems() -> None:
    assert diagnostics_of("a: 1\nb: 2001-13-45\nc: 2001-02-30\nc: 1\n") == [
        "f.yaml:2:4: invalid value '2001-13-45': month must be in 1..12",
        "f.yaml:3:4: invalid value '2001-02-30': day is out of range for month",
        "f.yaml:4:1: duplicate key 'c' (first at line 3)",
    ]


def test_aliases_and_merge_keys_give_the_merged_values() -> None:
    document = load_located("base: &b {x: 1, y: 2}\nd:\n  <<: *b\n  z: 3\ne: *b\n", "f.yaml")
    assert document["d"] == {"x": 1, "y": 2, "z": 3}
    assert document["e"] == {"x": 1, "y": 2}


@pytest.mark.parametrize("text", ["base: &b {x: 1, y: 2}\nd:\n  <<: *b\n  x: 5\n", "base: &b {x: 1, y: 2}\nd:\n  x: 5\n  <<: *b\n"])
def test_a_key_may_override_one_merged_in_with_a_merge_key(text: str) -> None:
    document = load_located(text, "f.yaml")
    assert document["d"] == {"x": 5, "y": 2}
    assert document["d"].key_locs["x"].line == (4 if text.endswith("x: 5\n") else 3), "located at the overriding key"


def test_a_key_written_twice_beside_a_merge_key_is_still_a_duplicate() -> None:
    assert diagnostics_of("base: &b {x: 1, y: 2}\nd:\n  <<: *b\n  x: 5\n  x: 6\n") == ["f.yaml:5:3: duplicate key 'x' (first at line 4)"]


def test_of_several_merged_maps_the_first_gives_a_shared_key() -> None:
    document = load_located("a: &a {x: 1}\nb: &b {x: 2, y: 3}\nd:\n  <<: [*a, *b]\n", "f.yaml")
    assert document["d"] == {"x": 1, "y": 3}


def test_diagnostics_print_as_file_line_col_message_and_a_tree_error_sorts_them() -> None:
    late = Diagnostic(SourceLocation("f.yaml", 9, 2), "late")
    early = Diagnostic(SourceLocation("f.yaml", 2, 7), "early")
    error = TreeError([late, early])
    assert error.diagnostics == (early, late)
    assert str(error) == "f.yaml:2:7: early\nf.yaml:9:2: late"
