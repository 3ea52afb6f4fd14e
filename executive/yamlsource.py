"""Safe YAML loading that remembers where every key and value came from.

PyYAML's ``SafeLoader`` constructs plain Python values and forgets positions; the
validator needs them to report ``file:line:col``. :func:`load_located` returns the same
values, except that mappings are :class:`LocatedMap` and sequences :class:`LocatedList`,
which carry the location of themselves, of each key and of each value. Only the safe
loader is used: YAML tags that construct Python objects are rejected by it.
Duplicate keys, which PyYAML silently collapses, are reported as errors.
"""

from __future__ import annotations

from typing import Any

import yaml

from .errors import Diagnostic, SourceLocation, TreeError


class LocatedMap(dict[Any, Any]):
    """A ``dict`` that knows its own location and those of its keys and values."""

    loc: SourceLocation
    key_locs: dict[Any, SourceLocation]
    value_locs: dict[Any, SourceLocation]


class LocatedList(list[Any]):
    """A ``list`` that knows its own location and those of its items."""

    loc: SourceLocation
    item_locs: list[SourceLocation]


def _location(file: str, mark: yaml.Mark | None) -> SourceLocation:
    if mark is None:
        return SourceLocation(file)
    return SourceLocation(file, mark.line + 1, mark.column + 1)


def _make_loader(file: str, text: str) -> yaml.SafeLoader:
    duplicates: list[Diagnostic] = []

    def construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> LocatedMap:
        loader.flatten_mapping(node)
        result = LocatedMap()
        result.loc = _location(file, node.start_mark)
        result.key_locs = {}
        result.value_locs = {}
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                duplicates.append(Diagnostic(_location(file, key_node.start_mark), "a mapping key must be a scalar"))
                continue
            if key in result:
                duplicates.append(
                    Diagnostic(
                        _location(file, key_node.start_mark),
                        f"duplicate key {key!r} (first at line {result.key_locs[key].line})",
                    )
                )
                continue
            result[key] = loader.construct_object(value_node, deep=True)
            result.key_locs[key] = _location(file, key_node.start_mark)
            result.value_locs[key] = _location(file, value_node.start_mark)
        return result

    def construct_sequence(loader: yaml.SafeLoader, node: yaml.SequenceNode) -> LocatedList:
        result = LocatedList(loader.construct_object(child, deep=True) for child in node.value)
        result.loc = _location(file, node.start_mark)
        result.item_locs = [_location(file, child.start_mark) for child in node.value]
        return result

    # Registered on this loader instance's class copy so no global loader state changes.
    loader_class = type("_LocatedSafeLoader", (yaml.SafeLoader,), {})
    loader_class.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct_mapping)
    loader_class.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, construct_sequence)
    loader = loader_class(text)
    loader.clutterbt_duplicates = duplicates  # type: ignore[attr-defined]
    return loader


def load_located(text: str, file: str) -> Any:
    """Parse one YAML document from ``text`` (named ``file`` in messages).

    Returns:
        The document, with mappings as :class:`LocatedMap` and sequences as
        :class:`LocatedList`; scalars are plain Python values.

    Raises:
        TreeError: on a YAML syntax error, an unsafe tag, a non-scalar or duplicate key,
            or more than one document in the file.
    """
    loader = _make_loader(file, text)
    try:
        document = loader.get_single_data()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        problem = error.problem or error.context or "invalid YAML"
        raise TreeError([Diagnostic(_location(file, mark), f"YAML syntax error: {problem}")]) from None
    except yaml.YAMLError as error:
        raise TreeError([Diagnostic(SourceLocation(file), f"YAML error: {error}")]) from None
    except (ValueError, TypeError, RecursionError) as error:
        # Constructors of the safe loader can still raise these on odd scalars (e.g. timestamps).
        raise TreeError([Diagnostic(SourceLocation(file), f"YAML error: {error}")]) from None
    finally:
        loader.dispose()
    duplicates: list[Diagnostic] = loader.clutterbt_duplicates  # type: ignore[attr-defined]
    if duplicates:
        raise TreeError(duplicates)
    return document
