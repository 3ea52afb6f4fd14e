"""Value types of ports and tree parameters: naming, checking and parsing.

py_trees' :func:`py_trees.ports_utils.is_instance_of_type` checks values against a port's
``data_type`` but raises ``NotImplementedError`` for ``dict[...]``/``tuple[...]`` generics
and treats ``True`` as an ``int``; its string conversion (used for its ``__const_`` literal
keys) cannot express mappings. This module wraps those two gaps narrowly: it checks a
YAML literal against a declared type (an ``int`` is accepted for a ``float`` and converted,
a ``bool`` is never an ``int``), and parses ``--set name=value`` text as a YAML scalar or
flow collection.
"""

from __future__ import annotations

import types
import typing
from typing import Any

import yaml

#: Parameter type names accepted in a tree file's ``params:`` section.
PARAM_TYPES: dict[str, Any] = {
    "str": str,
    "int": int,
    "float": float,
    "bool": bool,
    "list": list,
    "dict": dict,
    "any": object,
}


class TypeMismatch(ValueError):
    """A value does not have the declared type."""


class OneOfMeta(type):
    """The metaclass of :func:`one_of` types: ``isinstance(value, T)`` is membership in ``T.choices``."""

    choices: tuple[str, ...]

    def __instancecheck__(cls, value: Any) -> bool:
        return isinstance(value, str) and value in cls.choices


def one_of(*choices: str) -> type[str]:
    """A port type that takes only ``choices`` (a detector's classes, a policy's names): ``PortInformation(one_of("a", "b"))``.

    It is a class whose instance check is membership, so py_trees' own port checks (the default
    value, every read and write) and the loader's (a literal or ``$parameter`` outside the set is
    an error at load time, with its file and line) both hold it. (``typing.Literal`` would say the
    same to a type checker, but py_trees' checks cannot take it.)
    """
    if not choices or not all(isinstance(c, str) for c in choices):
        raise ValueError(f"one_of needs one or more strings, got {choices!r}")
    made = OneOfMeta(f"one_of({', '.join(repr(c) for c in choices)})", (str,), {"choices": tuple(choices), "__module__": __name__})
    return typing.cast(type[str], made)


def type_name(data_type: Any) -> str:
    """A short readable name for a port or parameter type, e.g. ``float`` or ``list[float]``."""
    if data_type is object or data_type is Any:
        return "any"
    origin = typing.get_origin(data_type)
    if origin is typing.Union or origin is types.UnionType:
        return " | ".join(type_name(arg) for arg in typing.get_args(data_type))
    choices = getattr(data_type, "choices", None)
    if isinstance(data_type, OneOfMeta) and choices is not None:
        return "one of " + ", ".join(repr(c) for c in choices)
    if origin is not None:
        args = ", ".join(type_name(arg) for arg in typing.get_args(data_type))
        return f"{getattr(origin, '__name__', str(origin))}[{args}]"
    if data_type is type(None):
        return "None"
    return getattr(data_type, "__name__", str(data_type))


def is_literal_type(data_type: Any) -> bool:
    """Whether a YAML literal can express values of ``data_type`` (scalars and containers)."""
    if data_type is object or data_type is Any:
        return True
    origin = typing.get_origin(data_type)
    if origin is typing.Union or origin is types.UnionType:
        return all(is_literal_type(arg) for arg in typing.get_args(data_type))
    if origin in (list, dict, tuple):
        return all(is_literal_type(arg) for arg in typing.get_args(data_type))
    if isinstance(data_type, OneOfMeta):
        return True
    return data_type in (str, int, float, bool, list, dict, tuple, type(None))


def conform(value: Any, data_type: Any, what: str = "value") -> Any:
    """Return ``value`` as ``data_type``, or raise :class:`TypeMismatch` naming ``what``.

    An ``int`` becomes a ``float`` where a float is declared; a list becomes a tuple where
    a tuple is declared; containers are checked element by element. Nothing else is coerced.
    """
    if data_type is object or data_type is Any:
        return value
    origin = typing.get_origin(data_type)
    args = typing.get_args(data_type)
    if origin is typing.Union or origin is types.UnionType:
        for arg in args:
            try:
                return conform(value, arg, what)
            except TypeMismatch:
                continue
        raise _mismatch(value, data_type, what)
    if origin is list or data_type is list:
        if not isinstance(value, list):
            raise _mismatch(value, data_type, what)
        if args:
            return [conform(item, args[0], f"{what}[{i}]") for i, item in enumerate(value)]
        return list(value)
    if origin is tuple or data_type is tuple:
        if not isinstance(value, (list, tuple)):
            raise _mismatch(value, data_type, what)
        if args and not (len(args) == 2 and args[1] is Ellipsis) and len(args) != len(value):
            raise TypeMismatch(f"{what} needs {len(args)} items, got {len(value)}")
        if args:
            item_types = [args[0]] * len(value) if args[-1] is Ellipsis else list(args)
            return tuple(conform(v, t, f"{what}[{i}]") for i, (v, t) in enumerate(zip(value, item_types, strict=True)))
        return tuple(value)
    if origin is dict or data_type is dict:
        if not isinstance(value, dict):
            raise _mismatch(value, data_type, what)
        if args:
            key_type, value_type = args
            return {conform(k, key_type, f"{what} key"): conform(v, value_type, f"{what}[{k!r}]") for k, v in value.items()}
        return dict(value)
    if data_type is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _mismatch(value, data_type, what)
        return float(value)
    if data_type is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise _mismatch(value, data_type, what)
        return value
    if isinstance(data_type, type):
        if not isinstance(value, data_type):
            raise _mismatch(value, data_type, what)
        return value
    raise TypeMismatch(f"{what}: cannot check against type {data_type!r}")


def _mismatch(value: Any, data_type: Any, what: str) -> TypeMismatch:
    shown = repr(value)
    if len(shown) > 60:
        shown = shown[:57] + "..."
    return TypeMismatch(f"{what} must be {type_name(data_type)}, got {type_name(type(value))} {shown}")


def parse_text(text: str, data_type: Any, what: str = "value") -> Any:
    """Parse command-line text as a value of ``data_type``.

    A ``str`` type takes the text verbatim; every other type reads it as a YAML scalar or
    flow collection (``0.5``, ``true``, ``[1, 2]``, ``{model: 4, colour: yellow}``) with the
    safe loader, then checks it with :func:`conform`.
    """
    if data_type is str:
        return text
    if isinstance(data_type, OneOfMeta):
        return conform(text, data_type, what)
    if data_type is float:
        # YAML 1.1 reads "1e-3" as text; Python's float() reads every usual spelling of a number.
        try:
            return float(text)
        except ValueError:
            pass
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise TypeMismatch(f"{what}: cannot read {text!r} as {type_name(data_type)}: {error}") from None
    return conform(value, data_type, what)


def compatible(written: Any, read: Any) -> bool:
    """Whether a value written as type ``written`` may be read from a port of type ``read``."""
    if read is object or read is Any or written is object or written is Any:
        return True
    if written == read:
        return True
    if written is bool and read is int:
        return False  # as in conform(): a bool is never an int
    if read is float and written is int:
        return True
    read_origin = typing.get_origin(read) or read
    written_origin = typing.get_origin(written) or written
    if isinstance(read, OneOfMeta) or isinstance(written, OneOfMeta):
        # A closed set's values are strings: a str written may be read from a one_of port (the value
        # itself is checked where it is known: at load for a literal, when the node reads it at run time).
        return (str if isinstance(written, OneOfMeta) else written) is str or written is read
    if read_origin is typing.Union or read_origin is types.UnionType:
        return any(compatible(written, arg) for arg in typing.get_args(read))
    if written_origin is typing.Union or written_origin is types.UnionType:
        return all(compatible(arg, read) for arg in typing.get_args(written))
    if not (isinstance(written_origin, type) and isinstance(read_origin, type) and issubclass(written_origin, read_origin)):
        return False
    written_args, read_args = typing.get_args(written), typing.get_args(read)
    if not written_args or not read_args:
        return True  # an unparametrised container on either side: only the container is known
    if len(written_args) != len(read_args):
        return False
    return all(compatible(w, r) for w, r in zip(written_args, read_args, strict=True))
