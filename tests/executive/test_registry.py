"""The node registry: registering node classes, what it rejects, and loading from entry points."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees
import pytest
from clutterbt.executive import registry as registry_module
from clutterbt.executive.errors import RegistryError, TreeError
from clutterbt.executive.loading.load import load_tree
from clutterbt.executive.node import Node
from clutterbt.executive.nodes import BUILTIN_NODES
from clutterbt.executive.registry import NODES_GROUP, NodeRegistry
from py_trees.common import Status
from py_trees.ports import BehaviourWithPorts, PortInformation

BUILTIN_NAMES = {"Wait", "Log", "Set", "Check", "Increment", "Success", "Failure", "Running", "Scripted"}


@pytest.fixture(autouse=True)
def _clean_blackboard(clean_blackboard: None) -> None:
    """Every test here starts and ends with an empty blackboard."""


# Test node classes pass register=False so they stay out of py_trees' global ports registry.


class Pose:
    """A value no YAML literal can express."""


class Grip(Node, register=False):
    """Closes the gripper to `width` metres.

    Second paragraph: not part of the description.
    """

    INPUT_PORTS = {
        "width": PortInformation(float, description="opening in metres"),
        "pose": PortInformation(Pose, required=False, description="where to grip"),
    }
    OUTPUT_PORTS = {"grasped": PortInformation(bool, description="whether it holds something")}

    def update(self) -> Status:
        return Status.SUCCESS


class OtherGrip(Node, register=False):
    """Another class that wants the name Grip."""

    INPUT_PORTS = {}
    OUTPUT_PORTS = {}


class NamePort(Node, register=False):
    """Declares a port called `name`, which is the node's own name in a tree file."""

    INPUT_PORTS = {"name": PortInformation(str)}
    OUTPUT_PORTS = {}


class CamelPort(Node, register=False):
    """Declares a port that is not snake_case."""

    INPUT_PORTS = {"Width": PortInformation(float)}
    OUTPUT_PORTS = {}


class KeywordPort(Node, register=False):
    """Declares a port named after a Python keyword."""

    INPUT_PORTS = {}
    OUTPUT_PORTS = {"from": PortInformation(str)}


class NoPorts(BehaviourWithPorts):
    """A ports behaviour that declares no ports at all (abstract for py_trees)."""


class PlainBehaviour(py_trees.behaviour.Behaviour):
    """A py_trees behaviour without typed ports."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}


class NotABehaviour:
    """Has ports, but is no behaviour."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}


# -- registering ---------------------------------------------------------------------------------


def test_a_node_class_is_registered_under_its_class_name() -> None:
    registry = NodeRegistry()
    assert registry.register(Grip) is Grip
    assert "Grip" in registry
    node_type = registry.get("Grip")
    assert node_type.cls is Grip
    assert node_type.name == "Grip"
    assert set(node_type.input_ports) == {"width", "pose"}
    assert set(node_type.output_ports) == {"grasped"}
    assert node_type.source == "python"


def test_the_description_is_the_first_paragraph_of_the_docstring_unless_given() -> None:
    registry = NodeRegistry()
    registry.register(Grip)
    registry.register(Grip, "GripAgain", description="Grips, again.")
    assert registry.get("Grip").description == "Closes the gripper to `width` metres."
    assert registry.get("GripAgain").description == "Grips, again."


def test_a_node_class_can_be_registered_under_another_camel_case_name() -> None:
    registry = NodeRegistry()
    registry.register(Grip, "Suction_Grip2")
    assert registry.names() == ["Suction_Grip2"]


def test_a_registered_node_type_creates_named_instances() -> None:
    registry = NodeRegistry()
    registry.register(Grip)
    node = registry.get("Grip").create("Close")
    assert isinstance(node, Grip)
    assert node.name == "Close"


def test_registering_the_same_class_twice_under_a_name_is_harmless() -> None:
    registry = NodeRegistry()
    registry.register(Grip)
    registry.register(Grip)
    assert len(registry) == 1


def test_a_second_class_under_a_taken_name_is_rejected() -> None:
    registry = NodeRegistry()
    registry.register(Grip)
    with pytest.raises(RegistryError, match="node type 'Grip' is registered twice"):
        registry.register(OtherGrip, "Grip")
    assert registry.get("Grip").cls is Grip


def test_a_port_named_name_is_rejected() -> None:
    with pytest.raises(RegistryError, match="port name 'name' is reserved"):
        NodeRegistry().register(NamePort)


@pytest.mark.parametrize("cls", [CamelPort, KeywordPort])
def test_a_port_name_that_is_not_snake_case_or_is_a_keyword_is_rejected(cls: type) -> None:
    with pytest.raises(RegistryError, match="is reserved or not snake_case"):
        NodeRegistry().register(cls)


@pytest.mark.parametrize("name", ["grip", "my-grip", "Grip node", "2Grip", "_Grip", "sequence", "subtree"])
def test_a_type_name_that_is_not_camel_case_is_rejected(name: str) -> None:
    registry = NodeRegistry()
    with pytest.raises(RegistryError, match="must be CamelCase"):
        registry.register(Grip, name)
    assert len(registry) == 0


@pytest.mark.parametrize("cls", [PlainBehaviour, NotABehaviour])
def test_a_class_that_is_not_a_ports_behaviour_is_rejected(cls: type) -> None:
    with pytest.raises(RegistryError, match=r"must subclass py_trees\.ports\.PortsMixin and py_trees\.behaviour\.Behaviour"):
        NodeRegistry().register(cls)


def test_a_ports_behaviour_without_port_declarations_is_rejected() -> None:
    with pytest.raises(RegistryError, match="declares no INPUT_PORTS/OUTPUT_PORTS"):
        NodeRegistry().register(NoPorts)


def test_an_instance_instead_of_a_class_is_rejected_with_a_registry_error() -> None:
    with pytest.raises(RegistryError, match=r"^register\(\) takes a node class, got the instance "):
        NodeRegistry().register(Grip("g"))  # type: ignore[arg-type]


def test_an_unknown_type_is_a_registry_error_with_a_suggestion() -> None:
    registry = NodeRegistry()
    registry.register(Grip)
    with pytest.raises(RegistryError, match=r"unknown node type 'Gripp' \(did you mean 'Grip'\?\)"):
        registry.get("Gripp")


def test_the_registry_iterates_its_types_sorted_by_name() -> None:
    registry = NodeRegistry()
    registry.register(OtherGrip, "Zed")
    registry.register(Grip, "Alpha")
    assert [t.name for t in registry] == ["Alpha", "Zed"]
    assert registry.names() == ["Alpha", "Zed"]


# -- entry points --------------------------------------------------------------------------------


def test_entry_points_load_the_builtin_node_types(registry: NodeRegistry) -> None:
    assert set(registry.names()) >= BUILTIN_NAMES
    for cls in BUILTIN_NODES:
        node_type = registry.get(cls.__name__)
        assert node_type.cls is cls
        assert node_type.source.startswith("builtin (clutterbt.executive.nodes:register)")
        assert node_type.description


def test_the_builtin_ports_are_the_declared_ones(registry: NodeRegistry) -> None:
    wait = registry.get("Wait")
    assert wait.input_ports["duration"].data_type is float
    assert wait.output_ports == {}
    assert set(registry.get("Increment").output_ports) == {"result"}


def test_a_group_with_no_entry_points_gives_an_empty_registry() -> None:
    assert len(NodeRegistry.from_entry_points("clutterbt.no_such_group")) == 0


@dataclass
class FakeEntryPoint:
    name: str
    value: str
    target: Callable[[], Any]
    group: str = NODES_GROUP

    def load(self) -> Any:
        return self.target()


def _entry_points(monkeypatch: pytest.MonkeyPatch, *entry_points: FakeEntryPoint) -> None:
    def fake(*, group: str) -> list[FakeEntryPoint]:
        return [ep for ep in entry_points if ep.group == group]

    monkeypatch.setattr(registry_module.metadata, "entry_points", fake)


def _registers(*classes: type) -> Callable[[], Callable[[NodeRegistry], None]]:
    def register(registry: NodeRegistry) -> None:
        for cls in classes:
            registry.register(cls, "Grip")

    return lambda: register


def test_two_packages_registering_one_name_are_both_named_in_the_error(monkeypatch: pytest.MonkeyPatch) -> None:
    _entry_points(
        monkeypatch,
        FakeEntryPoint("alpha", "alpha.nodes:register", _registers(Grip)),
        FakeEntryPoint("beta", "beta.nodes:register", _registers(OtherGrip)),
    )
    with pytest.raises(RegistryError, match=r"'Grip' is registered twice: by alpha \(alpha.nodes:register\) and by beta \(beta.nodes:register\)"):
        NodeRegistry.from_entry_points()


def test_the_source_of_a_type_is_its_entry_point(monkeypatch: pytest.MonkeyPatch) -> None:
    _entry_points(monkeypatch, FakeEntryPoint("grippers", "grippers:register", _registers(Grip)))
    assert NodeRegistry.from_entry_points().get("Grip").source == "grippers (grippers:register)"


def test_an_entry_point_that_fails_to_import_is_a_registry_error_naming_it(monkeypatch: pytest.MonkeyPatch) -> None:
    def broken() -> Any:
        raise ImportError("no module named 'grippers'")

    _entry_points(monkeypatch, FakeEntryPoint("grippers", "grippers:register", broken))
    with pytest.raises(RegistryError, match=r"cannot load entry point 'grippers' \(grippers:register\) of clutterbt.nodes: ImportError"):
        NodeRegistry.from_entry_points()


def test_an_entry_point_that_is_not_a_function_is_a_registry_error(monkeypatch: pytest.MonkeyPatch) -> None:
    _entry_points(monkeypatch, FakeEntryPoint("grippers", "grippers:NODES", lambda: ["Grip"]))
    with pytest.raises(RegistryError, match="is not a register"):
        NodeRegistry.from_entry_points()


# -- a custom node in a tree -------------------------------------------------------------------


def _custom_registry() -> NodeRegistry:
    registry = NodeRegistry()
    registry.register(Grip)
    return registry


def test_a_custom_node_is_checked_in_a_tree_like_a_builtin_one(tmp_path: Path) -> None:
    tree = tmp_path / "grip.yaml"
    tree.write_text("tree: grip\nroot:\n  Grip: {width: 1, grasped: '{held}'}\n")
    loaded = load_tree(str(tree), registry=_custom_registry())
    (port,) = [p for n in loaded.resolved.root.walk() for name, p in n.ports.items() if name == "width"]
    assert port.value == 1.0
    assert type(port.value) is float


def test_a_custom_port_type_that_no_literal_expresses_must_be_bound_to_a_key(tmp_path: Path) -> None:
    tree = tmp_path / "grip.yaml"
    tree.write_text("tree: grip\nroot:\n  Grip: {width: 0.1, pose: [0, 0, 1]}\n")
    with pytest.raises(TreeError) as raised:
        load_tree(str(tree), registry=_custom_registry())
    (diagnostic,) = raised.value.diagnostics
    assert (diagnostic.location.line, diagnostic.location.col) == (3, 28)
    assert "port 'pose' of Grip takes a Pose, which cannot be written in a tree file: bind it to a blackboard key" in diagnostic.message


def test_a_registry_without_the_builtins_does_not_know_them(tmp_path: Path) -> None:
    tree = tmp_path / "wait.yaml"
    tree.write_text("tree: w\nroot:\n  Wait: {duration: 1}\n")
    with pytest.raises(TreeError, match="unknown node type 'Wait'"):
        load_tree(str(tree), registry=_custom_registry())
