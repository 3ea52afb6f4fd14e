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
from clutterbt.executive.errors import Diagnostic, SourceLocation, TreeError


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


# libyaml's parser when PyYAML was built with it (much faster on big trees), else pure Python;
# both run the safe constructor, so no tag can build an arbitrary Python object.
_SafeBase: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _LocatedLoader(_SafeBase):  # type: ignore[valid-type,misc]
    """A safe loader building :class:`LocatedMap`/:class:`LocatedList` and noting duplicate keys."""

    def __init__(self, stream: str, file: str) -> None:
        super().__init__(stream)
        self.file = file
        self.problems: list[Diagnostic] = []

    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        # A scalar the safe constructor rejects (a timestamp like 2001-13-45) is reported at
        # its own line, and loading goes on so the other problems are found too.
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError, OverflowError) as error:
            self.recursive_objects.pop(node, None)
            self.problems.append(Diagnostic(_location(self.file, node.start_mark), f"invalid value {node.value!r}: {error}"))
            return None

    def construct_located_mapping(self, node: yaml.MappingNode) -> LocatedMap:
        own = sum(1 for key_node, _ in node.value if key_node.tag != "tag:yaml.org,2002:merge")
        self.flatten_mapping(node)
        merged = len(node.value) - own  # flatten_mapping puts merged pairs first; own keys override them
        result = LocatedMap()
        result.loc = _location(self.file, node.start_mark)
        result.key_locs = {}
        result.value_locs = {}
        from_merge: set[Any] = set()
        for index, (key_node, value_node) in enumerate(node.value):
            key = self.construct_object(key_node, deep=True)
            where = _location(self.file, key_node.start_mark)
            try:
                hash(key)
            except TypeError:
                self.problems.append(Diagnostic(where, "a mapping key must be a scalar"))
                continue
            if key in result and key not in from_merge:
                self.problems.append(Diagnostic(where, f"duplicate key {key!r} (first at line {result.key_locs[key].line})"))
                continue
            from_merge.discard(key)
            if index < merged:
                from_merge.add(key)
            result[key] = self.construct_object(value_node, deep=True)
            result.key_locs[key] = where
            result.value_locs[key] = _location(self.file, value_node.start_mark)
        return result

    def construct_located_sequence(self, node: yaml.SequenceNode) -> LocatedList:
        result = LocatedList(self.construct_object(child, deep=True) for child in node.value)
        result.loc = _location(self.file, node.start_mark)
        result.item_locs = [_location(self.file, child.start_mark) for child in node.value]
        return result


_LocatedLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _LocatedLoader.construct_located_mapping)
_LocatedLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _LocatedLoader.construct_located_sequence)


def load_located(text: str, file: str) -> Any:
    """Parse one YAML document from ``text`` (named ``file`` in messages).

    Returns:
        The document, with mappings as :class:`LocatedMap` and sequences as
        :class:`LocatedList`; scalars are plain Python values.

    Raises:
        TreeError: on a YAML syntax error, an unsafe tag, a non-scalar or duplicate key,
            or more than one document in the file.
    """
    loader = _LocatedLoader(text, file)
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
    if loader.problems:
        raise TreeError(loader.problems)
    size = expanded_size(document, MAX_VALUES)
    if size > MAX_VALUES:
        raise TreeError([Diagnostic(SourceLocation(file), f"the document expands to more than {MAX_VALUES} values (YAML aliases nested too deep?)")])
    return document


MAX_VALUES = 200_000
"""Most values a tree document may expand to, aliases counted at every use (a guard against alias bombs)."""


def expanded_size(value: Any, limit: int) -> int:
    """How many values ``value`` holds with shared (aliased) parts counted at each use, capped just above ``limit``.

    Computed once per distinct object, so an alias bomb costs time linear in its text.
    """
    memo: dict[int, int] = {}

    def size(item: Any) -> int:
        if not isinstance(item, (dict, list)):
            return 1
        known = memo.get(id(item))
        if known is not None:
            return known
        memo[id(item)] = limit + 1  # a cycle (a recursive alias) counts as too big
        children = item.values() if isinstance(item, dict) else item
        total = 1
        for child in children:
            total += size(child)
            if total > limit:
                break
        memo[id(item)] = min(total, limit + 1)
        return memo[id(item)]

    return size(value)
