"""Value types of ports and parameters: conform, parse_text, compatible, type_name, is_literal_type."""

from __future__ import annotations

from typing import Any, Optional

import pytest
from clutterbt.executive.loading.ptypes import TypeMismatch, compatible, conform, is_literal_type, one_of, parse_text, type_name


class Opaque:
    """A type no YAML literal can express."""


# -- conform ---------------------------------------------------------------------------------


def test_conform_converts_an_int_to_a_float_for_a_float_type() -> None:
    value = conform(3, float)
    assert value == 3.0
    assert type(value) is float


@pytest.mark.parametrize("value", [True, "1.0", None, [1.0]])
def test_conform_rejects_non_numbers_and_bools_for_a_float(value: Any) -> None:
    with pytest.raises(TypeMismatch, match="must be float"):
        conform(value, float)


def test_conform_never_takes_a_bool_for_an_int() -> None:
    with pytest.raises(TypeMismatch, match="port 'n' must be int, got bool True"):
        conform(True, int, "port 'n'")


def test_conform_does_not_truncate_a_float_to_an_int() -> None:
    with pytest.raises(TypeMismatch, match=r"must be int, got float 2\.5"):
        conform(2.5, int)


def test_conform_keeps_exact_types_as_they_are() -> None:
    assert conform("x", str) == "x"
    assert conform(False, bool) is False
    assert conform(7, int) == 7


def test_conform_does_not_turn_numbers_into_text() -> None:
    with pytest.raises(TypeMismatch, match="must be str, got int 5"):
        conform(5, str)


def test_conform_checks_list_items_and_names_the_bad_index() -> None:
    assert conform([1, 2.5], list[float]) == [1.0, 2.5]
    with pytest.raises(TypeMismatch, match=r"xs\[1\] must be float, got str 'a'"):
        conform([1.0, "a"], list[float], "xs")


def test_conform_reads_a_list_as_a_tuple_of_the_declared_length() -> None:
    assert conform([1, 2, 3], tuple[float, float, float]) == (1.0, 2.0, 3.0)
    assert conform([1, 2], tuple[int, ...]) == (1, 2)
    with pytest.raises(TypeMismatch, match="needs 3 items, got 2"):
        conform([1, 2], tuple[float, float, float])


def test_conform_checks_dict_keys_and_values() -> None:
    assert conform({"a": 1}, dict[str, float]) == {"a": 1.0}
    with pytest.raises(TypeMismatch, match=r"d\['a'\] must be int"):
        conform({"a": "x"}, dict[str, int], "d")
    with pytest.raises(TypeMismatch, match="d key must be str"):
        conform({1: 1}, dict[str, int], "d")


def test_conform_tries_each_member_of_a_union_in_order() -> None:
    assert conform(None, Optional[float]) is None  # noqa: UP045 (typing.Optional is a different origin than X | None)
    assert conform(2, float | None) == 2.0
    assert conform("a", int | str) == "a"
    with pytest.raises(TypeMismatch, match=r"must be int \| str"):
        conform(1.5, int | str)


def test_conform_takes_anything_for_any() -> None:
    marker = Opaque()
    assert conform(marker, object) is marker
    assert conform(marker, Any) is marker


def test_conform_checks_instances_of_other_classes() -> None:
    marker = Opaque()
    assert conform(marker, Opaque) is marker
    with pytest.raises(TypeMismatch, match="must be Opaque, got int 1"):
        conform(1, Opaque)


def test_conform_returns_a_new_container_rather_than_the_input() -> None:
    original = [1, 2]
    converted = conform(original, list[float])
    assert converted is not original
    assert original == [1, 2]


def test_a_mismatch_shortens_a_long_value() -> None:
    with pytest.raises(TypeMismatch) as raised:
        conform("x" * 200, int)
    assert len(str(raised.value)) < 100
    assert str(raised.value).endswith("...")


# -- parse_text --------------------------------------------------------------------------------


def test_parse_text_takes_text_verbatim_for_a_str_type() -> None:
    assert parse_text("007", str) == "007"
    assert parse_text("true", str) == "true"
    assert parse_text("", str) == ""


@pytest.mark.parametrize(
    ("text", "data_type", "expected"),
    [
        ("0.5", float, 0.5),
        ("2", float, 2.0),
        ("-3", int, -3),
        ("true", bool, True),
        ("False", bool, False),
        ("[1, 2]", list, [1, 2]),
        ("[1, 2]", list[float], [1.0, 2.0]),
        ("{model: 4, colour: yellow}", dict, {"model": 4, "colour": "yellow"}),
        ("null", object, None),
    ],
)
def test_parse_text_reads_yaml_scalars_and_flow_collections(text: str, data_type: Any, expected: Any) -> None:
    value = parse_text(text, data_type)
    assert value == expected
    assert type(value) is type(expected)


@pytest.mark.parametrize(("text", "data_type"), [("fast", float), ("2.5", int), ("1", bool), ("x", list), ("[1]", dict), ("", int)])
def test_parse_text_rejects_text_of_another_type(text: str, data_type: Any) -> None:
    with pytest.raises(TypeMismatch, match="--set speed must be"):
        parse_text(text, data_type, "--set speed")


def test_parse_text_reports_unreadable_text_as_a_mismatch() -> None:
    with pytest.raises(TypeMismatch, match=r"--set xs: cannot read '\[1,' as list"):
        parse_text("[1,", list, "--set xs")


def test_parse_text_does_not_construct_python_objects() -> None:
    with pytest.raises(TypeMismatch, match="cannot read"):
        parse_text("!!python/object/apply:os.getcwd []", object)


@pytest.mark.parametrize(("text", "value"), [("1e-3", 0.001), ("2E3", 2000.0), ("1.5e+2", 150.0), ("3", 3.0)])
def test_parse_text_reads_exponent_notation_for_a_float(text: str, value: float) -> None:
    parsed = parse_text(text, float)
    assert (parsed, type(parsed)) == (value, float)


def test_parse_text_still_rejects_a_non_number_for_a_float() -> None:
    with pytest.raises(TypeMismatch, match="--set pause must be float, got bool True"):
        parse_text("true", float, "--set pause")


# -- compatible --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("written", "read"),
    [
        (float, float),
        (int, float),
        (str, object),
        (object, int),
        (Any, str),
        (list[float], list),
        (list, list[float]),
        (list[int], list[float]),
        (int, int | None),
        (bool, bool | str),
    ],
)
def test_compatible_accepts_what_the_reader_can_use(written: Any, read: Any) -> None:
    assert compatible(written, read)


@pytest.mark.parametrize(
    ("written", "read"),
    [
        (float, int),
        (str, float),
        (int, str),
        (int | None, int),
        (dict, list),
        (list[float], tuple[float, float]),
        (list[int], list[str]),
        (list[str], list[int]),
        (dict[str, int], dict[str, str]),
        (bool, int),
        (bool, int | None),
        (list[bool], list[int]),
    ],
)
def test_compatible_rejects_what_the_reader_cannot_use(written: Any, read: Any) -> None:
    assert not compatible(written, read)


def test_compatible_takes_a_subclass_for_its_base() -> None:
    class Special(Opaque):
        pass

    assert compatible(Special, Opaque)
    assert not compatible(Opaque, Special)


def test_compatible_compares_the_item_types_of_lists() -> None:
    assert not compatible(list[int], list[str])


def test_compatible_never_takes_a_bool_for_an_int_as_conform_does() -> None:
    assert not compatible(bool, int)


# -- type_name, is_literal_type ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("data_type", "name"),
    [
        (float, "float"),
        (object, "any"),
        (Any, "any"),
        (list[float], "list[float]"),
        (dict[str, int], "dict[str, int]"),
        (int | None, "int | None"),
        (Optional[str], "str | None"),  # noqa: UP045
        (Opaque, "Opaque"),
    ],
)
def test_type_name_is_short_and_readable(data_type: Any, name: str) -> None:
    assert type_name(data_type) == name


@pytest.mark.parametrize(
    "data_type", [str, int, float, bool, list, dict, tuple, object, list[float], dict[str, list[int]], int | None, tuple[float, float]]
)
def test_scalars_and_containers_of_them_are_literal_types(data_type: Any) -> None:
    assert is_literal_type(data_type)


@pytest.mark.parametrize("data_type", [Opaque, list[Opaque], dict[str, Opaque], Opaque | None])
def test_other_classes_are_not_literal_types(data_type: Any) -> None:
    assert not is_literal_type(data_type)


# -- one_of: a closed set of values -----------------------------------------------------------

Fruit = one_of("apple", "banana")


def test_a_one_of_type_takes_only_its_values_and_names_them_when_it_refuses() -> None:
    assert conform("apple", Fruit) == "apple"
    assert isinstance("banana", Fruit)
    assert not isinstance("pear", Fruit)
    with pytest.raises(TypeMismatch, match=r"--set target must be one of 'apple', 'banana', got str 'pear'"):
        conform("pear", Fruit, "--set target")
    with pytest.raises(TypeMismatch):
        conform(1, Fruit)


def test_a_one_of_type_parses_command_line_text_verbatim() -> None:
    assert parse_text("banana", Fruit) == "banana"
    with pytest.raises(TypeMismatch):
        parse_text("yes", Fruit)  # YAML would read it as a bool; as text it is still not a fruit


def test_a_one_of_type_is_a_literal_type_readable_from_a_str_and_named_readably() -> None:
    assert is_literal_type(Fruit)
    assert compatible(str, Fruit)
    assert compatible(Fruit, str)
    assert not compatible(int, Fruit)
    assert type_name(Fruit) == "one of 'apple', 'banana'"


def test_one_of_needs_strings() -> None:
    with pytest.raises(ValueError, match="one or more strings"):
        one_of()


def test_py_trees_port_checks_hold_a_one_of_type() -> None:
    from py_trees.ports import PortInformation

    assert PortInformation(Fruit, default_value="apple").default_value == "apple"
    with pytest.raises(TypeError):
        PortInformation(Fruit, default_value="pear")
