"""Apply parameters, inline subtrees and make every blackboard key absolute.

Scoping rules (docs/trees.md, "Subtrees"): a key ``{k}`` in a tree file names ``/k`` in
the root file and ``/<namespace>/k`` inside an included subtree, except that a subtree's
interface port ``p`` names whatever key the including node bound it to; ``{/k}`` always
names the root-level ``/k``. ``$name`` takes the value of the tree parameter ``name`` of
the file it is written in.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from clutterbt.executive.errors import Diagnostic, SourceLocation
from clutterbt.executive.loading.parse import infer_type, suggest
from clutterbt.executive.loading.ptypes import TypeMismatch, conform, parse_text, type_name
from clutterbt.executive.loading.resolved import ResolvedNode, ResolvedPort, ResolvedTree, Seed
from clutterbt.executive.loading.spec import Binding, BindingKind, Direction, NodeKind, NodeSpec, ParamSpec, TreeSpec
from clutterbt.executive.loading.vocabulary import KEYWORDS, REQUIRED

_UNSAFE = re.compile(r"[^A-Za-z0-9_]+")


def join_key(namespace: str, key: str) -> str:
    """``namespace`` + ``key`` as one absolute blackboard key (``/lift`` + ``pose`` -> ``/lift/pose``)."""
    return f"{namespace.rstrip('/')}/{key}"


def namespace_for(name: str) -> str:
    """A blackboard namespace segment from a node name (``Lift and verify`` -> ``Lift_and_verify``)."""
    segment = _UNSAFE.sub("_", name).strip("_")
    return segment or "subtree"


@dataclass
class _Scope:
    """What names mean inside one tree file's instance."""

    tree: TreeSpec
    namespace: str
    params: dict[str, Any]
    key_map: dict[str, str]
    missing: frozenset[str] = frozenset()
    """Declared parameters that got no value (already reported where the value was due)."""

    def key(self, key: str) -> str:
        if key.startswith("/"):
            return key
        head, _, rest = key.partition("/")
        if head in self.key_map:
            return self.key_map[head] + (f"/{rest}" if rest else "")
        return join_key(self.namespace, key)


class _Resolver:
    def __init__(self) -> None:
        self.diagnostics: list[Diagnostic] = []
        self.namespaces: dict[str, str] = {}

    def error(self, loc: SourceLocation, message: str) -> None:
        self.diagnostics.append(Diagnostic(loc, message))

    def param_value(self, binding: Binding, scope: _Scope, what: str) -> tuple[bool, Any]:
        """The value of a literal or ``$param`` binding; ``(False, None)`` after an error."""
        if binding.kind is BindingKind.LITERAL:
            return True, binding.value
        if binding.kind is BindingKind.PARAM:
            if binding.value in scope.params:
                return True, scope.params[binding.value]
            if binding.value in scope.missing:
                return False, None
            names = list(scope.tree.params)
            known = f"; parameters of '{scope.tree.name}' are {', '.join(names)}" if names else f"; '{scope.tree.name}' declares no parameters"
            self.error(binding.loc, f"{what}: unknown parameter ${binding.value}{suggest(binding.value, names)}{known}")
            return False, None
        self.error(binding.loc, f"{what} cannot be a blackboard key")
        return False, None

    def port(self, name: str, binding: Binding, scope: _Scope, name_loc: SourceLocation | None) -> ResolvedPort | None:
        if binding.kind is BindingKind.KEY:
            return ResolvedPort(name, binding.loc, key=scope.key(binding.value), name_loc=name_loc)
        ok, value = self.param_value(binding, scope, f"port '{name}'")
        if not ok:
            return None
        param = binding.value if binding.kind is BindingKind.PARAM else None
        return ResolvedPort(name, binding.loc, value=value, param=param, name_loc=name_loc)

    def node(self, spec: NodeSpec, scope: _Scope, parent_path: str) -> ResolvedNode:
        path = f"{parent_path.rstrip('/')}/{spec.name}"
        node = ResolvedNode(spec.kind, spec.type, spec.name, path, spec.loc, namespace=scope.namespace)
        if spec.kind is NodeKind.LEAF:
            for name, binding in spec.ports.items():
                resolved = self.port(name, binding, scope, spec.port_locs.get(name))
                if resolved is not None:
                    node.ports[name] = resolved
        elif spec.kind in (NodeKind.COMPOSITE, NodeKind.DECORATOR):
            self.options(spec, node, scope)
        if spec.kind is NodeKind.SUBTREE:
            assert spec.subtree is not None
            inner = self.subtree(spec, node, scope)
            if inner is not None:
                node.children.append(inner)
            return node
        names: dict[str, int] = {}
        for child in spec.children:
            unique = child
            if child.name in names:
                if child.explicit_name:
                    self.error(child.loc, f"two children of {path} are named '{child.name}': names must differ among siblings")
                names[child.name] += 1
                unique = replace(child, name=f"{child.name}#{names[child.name]}")
            else:
                names[child.name] = 1
            node.children.append(self.node(unique, scope, path))
        if spec.type == "parallel":
            known = {c.name for c in node.children}
            for selected in node.options.get("selected", []):
                if selected not in known:
                    self.error(
                        node.option_locs.get("selected", spec.loc),
                        f"'selected' names '{selected}', which is not a child of {path}{suggest(selected, sorted(known))}",
                    )
            if node.options.get("policy") == "success_on_selected" and not node.options.get("selected"):
                self.error(spec.loc, "policy success_on_selected needs 'selected': the names of the children that must succeed")
        return node

    def options(self, spec: NodeSpec, node: ResolvedNode, scope: _Scope) -> None:
        for option, option_spec in KEYWORDS[spec.type].options.items():
            binding = spec.options.get(option)
            if binding is None:
                if option_spec.default is not REQUIRED:
                    node.options[option] = option_spec.default
                continue
            node.option_locs[option] = binding.loc
            ok, value = self.param_value(binding, scope, f"'{option}' of {spec.type}")
            if not ok:
                continue
            try:
                value = conform(value, option_spec.data_type, f"'{option}' of {spec.type}")
            except TypeMismatch as error:
                self.error(binding.loc, str(error))
                continue
            problem = option_spec.check(value) if option_spec.check is not None else None
            if problem is not None:
                self.error(binding.loc, f"'{option}' of {spec.type} {problem}, got {value!r}")
                continue
            node.options[option] = value

    def subtree(self, spec: NodeSpec, node: ResolvedNode, scope: _Scope) -> ResolvedNode | None:
        tree = spec.subtree
        assert tree is not None
        namespace = join_key(scope.namespace, spec.namespace or namespace_for(spec.name))
        values: dict[str, Any] = {}
        for name, binding in spec.subtree_params.items():
            if name not in tree.params:
                self.error(
                    spec.subtree_param_locs.get(name, binding.loc),
                    f"subtree '{tree.name}' has no parameter '{name}'{suggest(name, list(tree.params))}",
                )
                continue
            ok, value = self.param_value(binding, scope, f"parameter '{name}' of subtree '{tree.name}'")
            if ok:
                try:
                    values[name] = conform(value, tree.params[name].data_type, f"parameter '{name}' of subtree '{tree.name}'")
                except TypeMismatch as error:
                    self.error(binding.loc, str(error))
        params = self.complete_params(tree.params, values, spec.loc, f"subtree '{tree.name}'")
        if namespace in self.namespaces:
            self.error(
                spec.loc,
                f"subtree {node.path} would share the blackboard namespace {namespace} with {self.namespaces[namespace]}: give one a different 'name' or 'namespace'",
            )
        self.namespaces.setdefault(namespace, node.path)
        key_map: dict[str, str] = {}
        for name, binding in spec.ports.items():
            if name not in tree.ports:
                ports = ", ".join(tree.ports) or "none"
                self.error(
                    spec.port_locs.get(name, binding.loc),
                    f"subtree '{tree.name}' has no port '{name}'{suggest(name, list(tree.ports))}; its ports: {ports}",
                )
        for name, port in tree.ports.items():
            bound = spec.ports.get(name)
            if bound is None:
                own = join_key(namespace, name)
                key_map[name] = own
                if port.has_default:
                    node.seeds.append(Seed(own, port.default, port.data_type, port.loc, f"default of port '{name}' of subtree '{tree.name}'"))
                elif port.required:
                    self.error(
                        spec.loc,
                        f"subtree '{tree.name}' needs port '{name}' ({port.direction.value}, {type_name(port.data_type)}){': ' + port.description if port.description else ''}",
                    )
                continue
            if bound.kind is BindingKind.KEY:
                absolute = scope.key(bound.value)
                key_map[name] = absolute
                if port.direction in (Direction.IN, Direction.INOUT):
                    node.reads.append((absolute, port.data_type, bound.loc))
                if port.direction in (Direction.OUT, Direction.INOUT):
                    node.writes.append((absolute, port.data_type, port.loc))
                continue
            if port.direction is not Direction.IN:
                self.error(bound.loc, f"port '{name}' of subtree '{tree.name}' is an {port.direction.value} port: bind it to a blackboard key")
                continue
            ok, value = self.param_value(bound, scope, f"port '{name}' of subtree '{tree.name}'")
            if not ok:
                continue
            try:
                value = conform(value, port.data_type, f"port '{name}' of subtree '{tree.name}'")
            except TypeMismatch as error:
                self.error(bound.loc, str(error))
                continue
            own = join_key(namespace, name)
            key_map[name] = own
            node.seeds.append(Seed(own, value, port.data_type, bound.loc, f"port '{name}' of subtree '{tree.name}'"))
        if tree.root is None:
            return None
        inner_scope = _Scope(tree, namespace, params, key_map, frozenset(tree.params) - set(params))
        self.blackboard_seeds(tree, inner_scope, node.seeds)
        return self.node(tree.root, inner_scope, node.path)

    def blackboard_seeds(self, tree: TreeSpec, scope: _Scope, into: list[Seed]) -> None:
        for key, binding in tree.blackboard.items():
            ok, value = self.param_value(binding, scope, f"initial value of '{key}'")
            if ok:
                into.append(Seed(scope.key(key), value, infer_type(value), binding.loc, f"blackboard entry '{key}' of '{tree.name}'"))

    def complete_params(self, specs: Mapping[str, ParamSpec], given: Mapping[str, Any], loc: SourceLocation, owner: str) -> dict[str, Any]:
        values: dict[str, Any] = {}
        for name, param in specs.items():
            if name in given:
                values[name] = given[name]
            elif param.has_default:
                values[name] = param.default
            else:
                self.error(
                    loc, f"{owner} needs parameter '{name}' ({type_name(param.data_type)}){': ' + param.description if param.description else ''}"
                )
        return values


def resolve(
    spec: TreeSpec,
    *,
    params: Mapping[str, Any] | None = None,
    set_text: Mapping[str, str] | None = None,
) -> tuple[ResolvedTree | None, list[Diagnostic]]:
    """Resolve ``spec`` with parameter values.

    Args:
        spec: the parsed root tree.
        params: values by parameter name, as Python values (the API).
        set_text: values by parameter name, as command-line text (``--set name=value``),
            parsed by each parameter's declared type.

    A root file that declares interface ``ports`` (a subtree file run alone) takes its
    input ports' values the same way, by port name.

    Returns:
        The resolved tree (``None`` when the spec has no root) and the diagnostics.
    """
    resolver = _Resolver()
    where = spec.loc or SourceLocation(str(spec.file))
    given: dict[str, Any] = {}
    inputs: dict[str, Any] = {}
    settable = {name: (p.data_type, p.loc) for name, p in spec.params.items()}
    settable.update({name: (p.data_type, p.loc) for name, p in spec.ports.items() if p.direction is not Direction.OUT and name not in settable})
    for source, items, from_text in (("parameter", params or {}, False), ("--set", set_text or {}, True)):
        for name, raw in items.items():
            if name not in settable:
                names = list(settable)
                what = "parameters and input ports" if len(settable) > len(spec.params) else "parameters"
                known = f"; its {what} are {', '.join(names)}" if names else "; it declares no parameters"
                resolver.error(where, f"{source}: tree '{spec.name}' has no parameter '{name}'{suggest(name, names)}{known}")
                continue
            data_type, declared_at = settable[name]
            try:
                value = parse_text(raw, data_type, f"{source} {name}") if from_text else conform(raw, data_type, f"{source} {name}")
            except TypeMismatch as error:
                resolver.error(declared_at, f"{error} (declared here)")
                continue
            (given if name in spec.params else inputs)[name] = value
    values = resolver.complete_params(spec.params, given, where, f"tree '{spec.name}'")
    if spec.root is None:
        return None, resolver.diagnostics
    scope = _Scope(spec, "/", values, {name: f"/{name}" for name in spec.ports}, frozenset(spec.params) - set(values))
    seeds: list[Seed] = []
    provided: list[tuple[str, Any]] = []
    missing: list[str] = []
    for name, port in spec.ports.items():
        if name in inputs:
            seeds.append(Seed(f"/{name}", inputs[name], port.data_type, port.loc, f"input port '{name}' given by the caller"))
        elif port.has_default:
            seeds.append(Seed(f"/{name}", port.default, port.data_type, port.loc, f"default of port '{name}'"))
        elif port.direction is not Direction.OUT:
            provided.append((f"/{name}", port.data_type))
            if port.required:
                missing.append(name)
    resolver.blackboard_seeds(spec, scope, seeds)
    root = resolver.node(spec.root, scope, "/")
    tree = ResolvedTree(spec.name, spec.file, root, values, spec.run, seeds, provided, missing)
    return tree, resolver.diagnostics
