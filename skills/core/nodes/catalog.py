"""The ``clutterbt.nodes`` entry point of the shared node types (``core``)."""

from __future__ import annotations

from clutterbt.executive.registry import NodeRegistry
from clutterbt.skills.core.nodes.gripper import CheckGrasp, CloseGripper, OpenGripper
from clutterbt.skills.core.nodes.motion import ExecuteTrajectory, PlanHome, PlanRetrace
from clutterbt.skills.core.nodes.suction import CheckSeal, SetSuction

__all__ = ["register"]


def register(registry: NodeRegistry) -> None:
    """Register the task-independent robot node types: arm motion, suction and the two-finger gripper."""
    for node in (ExecuteTrajectory, PlanHome, PlanRetrace, SetSuction, CheckSeal, OpenGripper, CloseGripper, CheckGrasp):
        registry.register(node)
