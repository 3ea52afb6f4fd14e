"""The ``clutterbt.nodes`` entry point of paper B's node types (``clear_then_grasp``)."""

from __future__ import annotations

from clutterbt.executive.registry import NodeRegistry
from clutterbt.skills.clear_then_grasp.nodes.grasp import FindInterfering, PlanGrasp, PlanPlace

__all__ = ["register"]


def register(registry: NodeRegistry) -> None:
    """Register paper B's grasping node types: grasp and place planning, the interference check."""
    for node in (PlanGrasp, PlanPlace, FindInterfering):
        registry.register(node)
