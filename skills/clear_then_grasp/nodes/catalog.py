"""The ``clutterbt.nodes`` entry point of paper B's node types (``clear_then_grasp``)."""

from __future__ import annotations

from clutterbt.executive.registry import NodeRegistry
from clutterbt.skills.clear_then_grasp.nodes.grasp import FindInterfering, PlanGrasp, PlanPlace
from clutterbt.skills.clear_then_grasp.nodes.perception import PerceiveTable
from clutterbt.skills.clear_then_grasp.nodes.relocation import PlanRelocation

__all__ = ["register"]


def register(registry: NodeRegistry) -> None:
    """Register paper B's node types: table perception, grasp and place planning, the interference check, relocation."""
    for node in (PerceiveTable, FindInterfering, PlanGrasp, PlanPlace, PlanRelocation):
        registry.register(node)
