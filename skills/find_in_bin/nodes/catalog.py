"""The ``clutterbt.nodes`` entry point of paper A's node types (``find_in_bin``)."""

from __future__ import annotations

from clutterbt.executive.registry import NodeRegistry
from clutterbt.skills.find_in_bin.nodes.handling import PlanPlaceAside, PlanSuction, PlanSweep, SelectLiftable, VerifyHeld
from clutterbt.skills.find_in_bin.nodes.perception import Perceive, TargetFound

__all__ = ["register"]


def register(registry: NodeRegistry) -> None:
    """Register paper A's perception and handling node types."""
    for node in (Perceive, TargetFound, PlanSuction, PlanSweep, PlanPlaceAside, SelectLiftable, VerifyHeld):
        registry.register(node)
