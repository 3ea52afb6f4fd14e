"""Tree files to :class:`~.spec.TreeSpec`: structure, bindings, and subtree includes.

This stage checks what can be checked without the node registry: the YAML, the shape of
every section and node, binding syntax, parameter declarations, and subtree files
(missing ones and include cycles). Every problem becomes a :class:`~.errors.Diagnostic`;
parsing goes on after an error so one run reports as many as it can.
"""

from __future__ import annotations

import difflib
import math
import re
import types
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from clutterbt.executive.errors import Diagnostic, SourceLocation, TreeError
from clutterbt.executive.loading.locate import display_path, find_tree
from clutterbt.executive.loading.ptypes import PARAM_TYPES, TypeMismatch, conform, one_of
from clutterbt.executive.loading.spec import Binding, BindingKind, Direction, InterfacePort, NodeKind, NodeSpec, ParamSpec, RunConfig, TreeSpec
from clutterbt.executive.loading.vocabulary import KEYWORDS, NODE_NAME_KEY, REQUIRED, SUBTREE
from clutterbt.executive.loading.yamlsource import LocatedList, LocatedMap, load_located

KEY_PATTERN = r"/?[A-Za-z_][A-Za-z0-9_]*(?:/[A-Za-z_][A-Za-z0-9_]*)*"
_KEY_RE = re.compile(rf"^\{{({KEY_PATTERN})\}}$")
_KEY_NAME_RE = re.compile(rf"^{KEY_PATTERN}$")
_PARAM_RE = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)$")
_IDENT_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_GENERIC_RE = re.compile(r"^(list|dict)\[\s*(\w+)\s*(?:,\s*(\w+)\s*)?\]$")

TOP_LEVEL_KEYS = ("tree", "description", "params", "ports", "blackboard", "run", "root")
RUN_KEYS = ("backend", "backend_options", "tick_period", "max_duration")


def suggest(word: str, candidates: Sequence[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest candidate, or an empty string."""
    close = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in candidates}
        if word.lower() in lowered:
            close = [lowered[word.lower()]]
    return f" (did you mean '{close[0]}'?)" if close else ""


def plain(value: Any) -> Any:
    """``value`` with located containers turned back into plain ``dict``/``list``."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


def infer_type(value: Any) -> Any:
    """The parameter type a default value implies (``0.5`` -> float)."""
    for data_type in (bool, int, float, str, list, dict):
        if isinstance(value, data_type):
            return data_type
    return object


def parse_type_name(text: Any) -> Any | None:
    """A parameter/port type from its name (``float``, ``list[float]``), or ``None``."""
    if not isinstance(text, str):
        return None
    text = text.strip()
    if text in PARAM_TYPES:
        return PARAM_TYPES[text]
    match = _GENERIC_RE.match(text)
    if not match:
        return None
    outer, first, second = match.groups()
    if first not in PARAM_TYPES or (second is not None and second not in PARAM_TYPES):
        return None
    if outer == "list" and second is None:
        return types.GenericAlias(list, (PARAM_TYPES[first],))
    if outer == "dict" and second is not None:
        return types.GenericAlias(dict, (PARAM_TYPES[first], PARAM_TYPES[second]))
    return None


class _Parser:
    """Parses one root file and, recursively, the subtree files it includes."""

    def __init__(self, search_paths: Sequence[Path]) -> None:
        self.search_paths = list(search_paths)
        self.diagnostics: list[Diagnostic] = []
        self.cache: dict[Path, TreeSpec | None] = {}

    def error(self, loc: SourceLocation, message: str) -> None:
        self.diagnostics.append(Diagnostic(loc, message))

    # -- files -----------------------------------------------------------------------------

    def parse_file(self, path: Path, stack: tuple[Path, ...], shown: str | None = None) -> TreeSpec | None:
        path = path.resolve()
        if path in self.cache:
            return self.cache[path]
        file = shown if shown is not None else display_path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as error:
            self.error(SourceLocation(file), f"cannot read tree file: {error}")
            return None
        try:
            document = load_located(text, file)
        except TreeError as error:
            self.diagnostics.extend(error.diagnostics)
            self.cache[path] = None
            return None
        spec = self.parse_document(document, path, file, (*stack, path))
        self.cache[path] = spec
        return spec

    def parse_document(self, document: Any, path: Path, file: str, stack: tuple[Path, ...]) -> TreeSpec | None:
        start = SourceLocation(file)
        if not isinstance(document, LocatedMap):
            self.error(getattr(document, "loc", start), "a tree file is a mapping with at least 'tree' and 'root'")
            return None
        for key in document:
            if key not in TOP_LEVEL_KEYS:
                self.error(
                    document.key_locs[key], f"unknown section '{key}'{suggest(str(key), TOP_LEVEL_KEYS)}; sections are {', '.join(TOP_LEVEL_KEYS)}"
                )
        name = document.get("tree")
        if not isinstance(name, str) or not _IDENT_RE.match(name):
            where = document.value_locs.get("tree", document.loc)
            self.error(where, "'tree' must name the tree: a word of letters, digits and underscores")
            name = path.stem
        description = document.get("description", "")
        if not isinstance(description, str):
            self.error(document.value_locs["description"], "'description' must be text")
            description = ""
        spec = TreeSpec(name=name, file=path, description=description, loc=document.loc)
        spec.params = self.parse_params(document.get("params"), document.value_locs.get("params", start))
        spec.ports = self.parse_interface(document.get("ports"), document.value_locs.get("ports", start))
        spec.blackboard = self.parse_blackboard(document.get("blackboard"), document.value_locs.get("blackboard", start))
        spec.run = self.parse_run(document.get("run"), document.value_locs.get("run", start))
        if "root" not in document:
            self.error(document.loc, "missing 'root': the tree's top node")
        else:
            spec.root = self.parse_node(document["root"], document.value_locs["root"], path, stack)
        return spec

    # -- sections --------------------------------------------------------------------------

    def parse_params(self, section: Any, loc: SourceLocation) -> dict[str, ParamSpec]:
        params: dict[str, ParamSpec] = {}
        if section is None:
            return params
        if not isinstance(section, LocatedMap):
            self.error(loc, "'params' must map parameter names to {type, default, description}")
            return params
        for name, body in section.items():
            where = section.key_locs[name]
            if not isinstance(name, str) or not _IDENT_RE.match(name):
                self.error(where, f"parameter name {name!r} must be a word of letters, digits and underscores")
                continue
            if not isinstance(body, LocatedMap):
                # Shorthand: `name: 0.5` declares a float parameter defaulting to 0.5.
                if body is None:
                    self.error(section.value_locs[name], f"parameter '{name}' needs a type or a default")
                    continue
                params[name] = ParamSpec(name, infer_type(body), plain(body), True, "", where)
                continue
            for field_name in body:
                if field_name not in ("type", "default", "description", "choices"):
                    self.error(
                        body.key_locs[field_name],
                        f"unknown field '{field_name}' of parameter '{name}'{suggest(str(field_name), ('type', 'default', 'description', 'choices'))}",
                    )
            has_default = "default" in body
            default = plain(body.get("default"))
            if "choices" in body:
                closed = self._choices(body, f"parameter '{name}'")
                if closed is None:
                    continue
                data_type = closed
            elif "type" in body:
                data_type = parse_type_name(body["type"])
                if data_type is None:
                    self.error(
                        body.value_locs["type"],
                        f"unknown type {body['type']!r} of parameter '{name}'; types are {', '.join(PARAM_TYPES)}, list[T], dict[K, V]",
                    )
                    continue
            elif has_default:
                data_type = infer_type(default)
            else:
                self.error(body.loc, f"parameter '{name}' needs a type or a default")
                continue
            if has_default:
                try:
                    default = conform(default, data_type, f"default of parameter '{name}'")
                except TypeMismatch as error:
                    self.error(body.value_locs["default"], str(error))
                    continue
            description = body.get("description", "")
            params[name] = ParamSpec(name, data_type, default, has_default, str(description), where)
        return params

    def parse_interface(self, section: Any, loc: SourceLocation) -> dict[str, InterfacePort]:
        ports: dict[str, InterfacePort] = {}
        if section is None:
            return ports
        if not isinstance(section, LocatedMap):
            self.error(loc, "'ports' must map port names to {direction, type, required, default, description}")
            return ports
        fields = ("direction", "type", "required", "default", "description", "choices")
        for name, body in section.items():
            where = section.key_locs[name]
            if not isinstance(name, str) or not _IDENT_RE.match(name):
                self.error(where, f"port name {name!r} must be a word of letters, digits and underscores")
                continue
            if not isinstance(body, LocatedMap):
                self.error(section.value_locs[name], f"port '{name}' must be a mapping with at least 'direction'")
                continue
            for field_name in body:
                if field_name not in fields:
                    self.error(body.key_locs[field_name], f"unknown field '{field_name}' of port '{name}'{suggest(str(field_name), fields)}")
            try:
                direction = Direction(body.get("direction"))
            except ValueError:
                self.error(body.value_locs.get("direction", body.loc), f"port '{name}' needs 'direction': in, out or inout")
                continue
            if "choices" in body:
                data_type = self._choices(body, f"port '{name}'")
            else:
                data_type = parse_type_name(body.get("type", "any"))
                if data_type is None:
                    self.error(body.value_locs["type"], f"unknown type {body['type']!r} of port '{name}'")
                    continue
            if data_type is None:
                continue
            has_default = "default" in body
            default = plain(body.get("default"))
            if has_default:
                try:
                    default = conform(default, data_type, f"default of port '{name}'")
                except TypeMismatch as error:
                    self.error(body.value_locs["default"], str(error))
                    continue
            required = body.get("required", direction is not Direction.OUT and not has_default)
            if not isinstance(required, bool):
                self.error(body.value_locs["required"], f"'required' of port '{name}' must be true or false")
                required = True
            ports[name] = InterfacePort(name, direction, data_type, required, default, has_default, str(body.get("description", "")), where)
        return ports

    def _choices(self, body: LocatedMap, what: str) -> Any:
        """The ``one_of`` type of a declaration's ``choices`` (a list of text; ``type``, if given, must be ``str``), or None after an error."""
        raw = body["choices"]
        if not isinstance(raw, list) or not raw or not all(isinstance(c, str) for c in raw):
            self.error(body.value_locs["choices"], f"'choices' of {what} must be a list of text, e.g. [apf, random, nearest]")
            return None
        if "type" in body and body["type"] != "str":
            self.error(body.value_locs["type"], f"{what} has choices, so its type is str, not {body['type']!r}")
            return None
        return one_of(*(str(c) for c in raw))

    def parse_blackboard(self, section: Any, loc: SourceLocation) -> dict[str, Binding]:
        entries: dict[str, Binding] = {}
        if section is None:
            return entries
        if not isinstance(section, LocatedMap):
            self.error(loc, "'blackboard' must map keys to their initial values")
            return entries
        for key, value in section.items():
            if not isinstance(key, str) or not _KEY_NAME_RE.match(key):
                self.error(section.key_locs[key], f"invalid blackboard key {key!r}: words separated by '/'")
                continue
            binding = self.parse_binding(value, section.value_locs[key])
            if binding is not None:
                if binding.kind is BindingKind.KEY:
                    self.error(binding.loc, f"initial value of '{key}' cannot be another key")
                    continue
                entries[key] = binding
        return entries

    def parse_run(self, section: Any, loc: SourceLocation) -> RunConfig:
        if section is None:
            return RunConfig()
        if not isinstance(section, LocatedMap):
            self.error(loc, "'run' must be a mapping of " + ", ".join(RUN_KEYS))
            return RunConfig()
        for key in section:
            if key not in RUN_KEYS:
                self.error(section.key_locs[key], f"unknown run setting '{key}'{suggest(str(key), RUN_KEYS)}")
        backend = section.get("backend")
        if backend is not None and not isinstance(backend, str):
            self.error(section.value_locs["backend"], "'backend' must be a backend name")
            backend = None
        options = section.get("backend_options", {})
        if not isinstance(options, dict):
            self.error(section.value_locs["backend_options"], "'backend_options' must be a mapping")
            options = {}
        numbers: dict[str, float | None] = {}
        for key in ("tick_period", "max_duration"):
            value = section.get(key)
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0):
                self.error(section.value_locs[key], f"'{key}' must be a number of seconds > 0")
                value = None
            numbers[key] = None if value is None else float(value)
        return RunConfig(backend, plain(options), numbers["tick_period"], numbers["max_duration"], section.loc)

    # -- bindings --------------------------------------------------------------------------

    def parse_binding(self, value: Any, loc: SourceLocation) -> Binding | None:
        if isinstance(value, str):
            match = _PARAM_RE.match(value)
            if match:
                return Binding(BindingKind.PARAM, match.group(1), loc)
            if value.startswith("$$"):
                return Binding(BindingKind.LITERAL, value[1:], loc)
            if value.startswith("$"):
                self.error(loc, f"invalid parameter reference {value!r}: '$' and a name (write '$$' for a literal '$')")
                return None
            match = _KEY_RE.match(value)
            if match:
                return Binding(BindingKind.KEY, match.group(1), loc)
            if value.startswith("{") and value.endswith("}") and "\n" not in value and ":" not in value:
                self.error(loc, f"invalid blackboard key {value!r}: words of letters, digits and '_' separated by '/'")
                return None
        # `{scene}` unquoted is YAML for the mapping {scene: null}: read it as the key it means.
        if isinstance(value, LocatedMap) and len(value) == 1:
            ((key, inner),) = value.items()
            if inner is None and isinstance(key, str) and _KEY_NAME_RE.match(key):
                return Binding(BindingKind.KEY, key, loc)
        return Binding(BindingKind.LITERAL, plain(value), loc)

    # -- nodes -----------------------------------------------------------------------------

    def parse_node(self, value: Any, loc: SourceLocation, path: Path, stack: tuple[Path, ...]) -> NodeSpec | None:
        if isinstance(value, str):
            node_type, body, body_loc, type_loc = value, None, loc, loc
        elif isinstance(value, LocatedMap) and len(value) == 1:
            ((node_type, body),) = value.items()
            body_loc, type_loc = value.value_locs[node_type], value.key_locs[node_type]
        elif isinstance(value, LocatedMap) and value:
            keys = ", ".join(str(k) for k in value)
            self.error(
                value.loc, f"a node is a mapping with one key, its type ('Type: {{ports}}'); found keys {keys} — check the indentation of its fields"
            )
            return None
        else:
            self.error(getattr(value, "loc", loc), "expected a node: 'Type: {ports}', a composite, a decorator or a subtree")
            return None
        if not isinstance(node_type, str) or not node_type:
            self.error(type_loc, f"node type must be a name, got {node_type!r}")
            return None
        if node_type == SUBTREE:
            return self.parse_subtree(body, body_loc, type_loc, path, stack)
        keyword = KEYWORDS.get(node_type)
        if keyword is not None:
            return self.parse_keyword(node_type, body, body_loc, type_loc, path, stack)
        return self.parse_leaf(node_type, body, body_loc, type_loc)

    def node_name(self, body: LocatedMap, default: str) -> str:
        if NODE_NAME_KEY not in body:
            return default
        name = body[NODE_NAME_KEY]
        where = body.value_locs[NODE_NAME_KEY]
        if isinstance(name, bool):
            self.error(where, f"a node's 'name' must be text; YAML read this name as the boolean {name}: quote it")
            return default
        if not isinstance(name, str) or not name.strip() or "/" in name or "#" in name:
            self.error(where, "a node's 'name' must be non-empty text without '/' or '#' (they are reserved for paths)")
            return default
        return name

    def parse_leaf(self, node_type: str, body: Any, body_loc: SourceLocation, type_loc: SourceLocation) -> NodeSpec | None:
        if body is None:
            return NodeSpec(NodeKind.LEAF, node_type, node_type, type_loc)
        if not isinstance(body, LocatedMap):
            self.error(body_loc, f"the body of {node_type} must map its ports to values, e.g. '{node_type}: {{port: value}}'")
            return None
        node = NodeSpec(NodeKind.LEAF, node_type, self.node_name(body, node_type), type_loc, explicit_name=NODE_NAME_KEY in body)
        for port, raw in body.items():
            if port == NODE_NAME_KEY:
                continue
            if not isinstance(port, str):
                self.error(body.key_locs[port], f"port name must be text, got {port!r}")
                continue
            binding = self.parse_binding(raw, body.value_locs[port])
            if binding is not None:
                node.ports[port] = binding
                node.port_locs[port] = body.key_locs[port]
        return node

    def parse_keyword(
        self, node_type: str, body: Any, body_loc: SourceLocation, type_loc: SourceLocation, path: Path, stack: tuple[Path, ...]
    ) -> NodeSpec | None:
        keyword = KEYWORDS[node_type]
        structural = ("children",) if keyword.kind is NodeKind.COMPOSITE else keyword.child_fields
        allowed = (NODE_NAME_KEY, *structural, *keyword.options)
        if not isinstance(body, LocatedMap):
            self.error(body_loc, f"'{node_type}' needs a mapping with {', '.join(f for f in allowed if f != NODE_NAME_KEY)}")
            return None
        default_name = node_type.replace("_", " ").title().replace(" ", "")
        node = NodeSpec(keyword.kind, node_type, self.node_name(body, default_name), type_loc, explicit_name=NODE_NAME_KEY in body)
        for field_name, raw in body.items():
            if field_name not in allowed:
                self.error(
                    body.key_locs[field_name],
                    f"unknown field '{field_name}' of {node_type}{suggest(str(field_name), allowed)}; fields are {', '.join(allowed)}",
                )
            elif field_name in keyword.options:
                binding = self.parse_binding(raw, body.value_locs[field_name])
                if binding is not None and binding.kind is BindingKind.KEY:
                    self.error(
                        binding.loc, f"'{field_name}' of {node_type} is fixed when the tree is built: a literal or a $parameter, not a blackboard key"
                    )
                elif binding is not None:
                    node.options[field_name] = binding
        for option, option_spec in keyword.options.items():
            if option_spec.default is REQUIRED and option not in body:
                self.error(body.loc, f"{node_type} needs '{option}' ({option_spec.description})")
        if keyword.kind is NodeKind.COMPOSITE:
            children = body.get("children")
            if not isinstance(children, LocatedList) or not children:
                self.error(body.value_locs.get("children", body.loc), f"{node_type} needs 'children': a non-empty list of nodes")
            else:
                for child, child_loc in zip(children, children.item_locs, strict=True):
                    parsed = self.parse_node(child, child_loc, path, stack)
                    if parsed is not None:
                        node.children.append(parsed)
        else:
            for field_name in keyword.child_fields:
                if field_name not in body:
                    self.error(body.loc, f"{node_type} needs '{field_name}': one node")
                    continue
                if isinstance(body[field_name], LocatedList):
                    self.error(body.value_locs[field_name], f"'{field_name}' of {node_type} is one node, not a list")
                    continue
                parsed = self.parse_node(body[field_name], body.value_locs[field_name], path, stack)
                if parsed is not None:
                    node.children.append(parsed)
        return node

    def parse_subtree(self, body: Any, body_loc: SourceLocation, type_loc: SourceLocation, path: Path, stack: tuple[Path, ...]) -> NodeSpec | None:
        fields = ("file", NODE_NAME_KEY, "namespace", "ports", "params")
        if isinstance(body, str):
            body_map = LocatedMap(file=body)
            body_map.loc, body_map.key_locs, body_map.value_locs = body_loc, {"file": body_loc}, {"file": body_loc}
            body = body_map
        if not isinstance(body, LocatedMap) or not isinstance(body.get("file"), str):
            self.error(body_loc, "a subtree needs 'file': a tree stem or a path relative to this file")
            return None
        for field_name in body:
            if field_name not in fields:
                self.error(
                    body.key_locs[field_name],
                    f"unknown field '{field_name}' of subtree{suggest(str(field_name), fields)}; fields are {', '.join(fields)}",
                )
        ref: str = body["file"]
        target = find_tree(ref, relative_to=path.parent, search_paths=self.search_paths)
        if target is None:
            self.error(
                body.value_locs["file"],
                f"subtree file '{ref}' not found (looked beside {display_path(path)}, in the search paths and in the shipped trees)",
            )
            return None
        if target in stack:
            chain = " -> ".join(display_path(p) for p in (*stack[stack.index(target) :], target))
            self.error(body.value_locs["file"], f"subtree include cycle: {chain}")
            return None
        included = self.parse_file(target, stack)
        if included is None:
            return None
        node = NodeSpec(
            NodeKind.SUBTREE, SUBTREE, self.node_name(body, included.name), type_loc, subtree=included, explicit_name=NODE_NAME_KEY in body
        )
        namespace = body.get("namespace")
        if namespace is not None:
            if not isinstance(namespace, str) or not _KEY_NAME_RE.match(namespace) or namespace.startswith("/"):
                self.error(body.value_locs["namespace"], "'namespace' must be words separated by '/', without a leading '/'")
            else:
                node.namespace = namespace
        for section, target_dict, key_locs in (("ports", node.ports, node.port_locs), ("params", node.subtree_params, node.subtree_param_locs)):
            raw_section = body.get(section)
            if raw_section is None:
                continue
            if not isinstance(raw_section, LocatedMap):
                self.error(body.value_locs[section], f"'{section}' of a subtree must be a mapping")
                continue
            for name, raw in raw_section.items():
                binding = self.parse_binding(raw, raw_section.value_locs[name])
                if binding is not None:
                    target_dict[str(name)] = binding
                    key_locs[str(name)] = raw_section.key_locs[name]
        return node


def parse_tree(path: Path, *, search_paths: Sequence[Path] = (), shown: str | None = None) -> tuple[TreeSpec | None, list[Diagnostic]]:
    """Parse the tree file at ``path`` and every subtree it includes.

    Returns:
        The spec (``None`` when the file could not be read as a tree at all) and the
        diagnostics found, in the order found (:class:`~.errors.TreeError` sorts them).
    """
    parser = _Parser(search_paths)
    spec = parser.parse_file(path, (), shown)
    return spec, parser.diagnostics
