"""A robot's tools as data, and the check a tool command passes before it is sent.

A driver declares how its robot's tools are wired (:class:`ToolWiring`: the HIRO's suction nozzle
on the right hand and its passive sweep plate on the left; the MICO2's two-finger gripper) and
sends every tool command through :func:`check_tool_command`. A command for a tool the robot does
not have, or one the tool does not take (a passive plate switched on), is a :class:`ToolRejection`
naming the tool, the command and what the robot has; nothing is sent. Pure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["ToolRejection", "ToolWiring", "check_tool_command", "describe_tools"]


@dataclass(frozen=True)
class ToolWiring:
    """One tool of a robot and how the robot drives it.

    Attributes:
        name: the tool's name (``suction``, ``gripper``, ``sweep_plate``): the contract's tool, or a passive one.
        mount: where it is (``right hand``), for people.
        link: the URDF frame of its working point (``suction_tip``).
        commands: the commands it takes (``on``, ``off``; ``open``, ``close``); empty for a passive tool.
        wiring: how the robot drives it and what reads it back, for people (``DIO 25 draw-in, DIO 26 blow-off``).
    """

    name: str
    mount: str
    link: str
    commands: tuple[str, ...]
    wiring: str


@dataclass(frozen=True)
class ToolRejection:
    """Why a tool command was refused: a fault ``code`` (``unknown_tool``, ``unsupported_tool_command``) and a message."""

    code: str
    message: str


def describe_tools(tools: Sequence[ToolWiring]) -> str:
    """``suction (right hand: on, off) and sweep_plate (left hand: passive)``."""
    parts = [f"{t.name} ({t.mount}: {', '.join(t.commands) if t.commands else 'passive'})" for t in tools]
    if not parts:
        return "none"
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def check_tool_command(robot: str, tools: Sequence[ToolWiring], tool: str, command: str) -> ToolRejection | None:
    """None when ``robot`` has ``tool`` and it takes ``command``; else why not.

    Messages: ``the mico2 has no tool 'suction': its tools are gripper (hand: open, close)`` and
    ``tool sweep_plate (left hand) takes no commands: it is passive`` or
    ``tool suction (right hand) takes on, off, not 'blow'``.
    """
    by_name = {t.name: t for t in tools}
    wiring = by_name.get(tool)
    if wiring is None:
        return ToolRejection("unknown_tool", f"the {robot} has no tool {tool!r}: its tools are {describe_tools(tools)}")
    if command not in wiring.commands:
        if not wiring.commands:
            return ToolRejection("unsupported_tool_command", f"tool {tool} ({wiring.mount}) takes no commands: it is passive, not {command!r}")
        return ToolRejection("unsupported_tool_command", f"tool {tool} ({wiring.mount}) takes {', '.join(wiring.commands)}, not {command!r}")
    return None
