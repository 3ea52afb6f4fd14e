"""The workspace description: what a backend knows of its fixed surroundings, as data.

A backend describes the table, the container (if there is one), fixed obstacles and where its
cameras are mounted as a :class:`Workspace` (``RobotBackend.workspace``); perception and planning
build from it, never from a world's name. The shipped worlds are files
(``backends/workspaces/bin.yaml``, ``table.yaml``), read by :func:`shipped_workspace`; a new cell
is a new file, read by :func:`load_workspace`.

World frame: z up, x away from the robot, y to its left; metres (the shipped worlds: origin on the
table top below the robot's base).
"""

from .files import SHIPPED, WORKSPACES_DIR, load_workspace, parse_workspace, shipped_workspace
from .geometry import BinGeometry, CameraMount, FixedBox, TableGeometry, Workspace, WorkspaceError

__all__ = [
    "SHIPPED",
    "WORKSPACES_DIR",
    "BinGeometry",
    "CameraMount",
    "FixedBox",
    "TableGeometry",
    "Workspace",
    "WorkspaceError",
    "load_workspace",
    "parse_workspace",
    "shipped_workspace",
]
