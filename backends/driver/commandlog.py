"""The command log: every command a driver would send its robot, in the robot's own terms, in order.

A stub driver (``backends/hiro``, ``backends/mico2``) records each call it hands its transport (the
robot's own function, service or action, with its arguments: joint names as the robot names them,
its units) and each command it refused before sending. The records stay in memory
(:attr:`CommandLog.records`) and, once the run folder is known (:meth:`CommandLog.open`), are written
to ``commands.jsonl`` there, one JSON object per line, each line flushed as it is written (a killed
run keeps what was sent)::

    {"seq": 1, "t": 0.0, "robot": "hiro", "device": "hrpsys", "call": "setInterpolationMode", "says": "...", "args": {"mode": "LINEAR"}}
    {"seq": 2, "t": 0.25, "robot": "hiro", "device": "right", "call": "playPatternOfGroup", "says": "rarm: 212 postures ...", "args": {...}}
    {"seq": 9, "t": 7.1, "robot": "hiro", "device": "right", "call": null, "asked": "execute", "refused": "joint RARM_JOINT1: ..."}

Fields, in this order: ``seq`` (1, 2, ...), ``t`` (the driver's clock when it was sent, s), ``robot``,
``device`` (the contract's arm or tool the command is for, or the controller itself), ``call`` (the
robot's call; null for a refusal), ``says`` (one line for a person), ``args`` (the call's arguments,
whole), and for a refusal ``asked`` (the contract call) and ``refused`` (why). Reads (joint states,
sensor values, camera frames) are not commands and are not logged.

No global state: the log is the driver's; :meth:`CommandLog.open` is the only file I/O.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

__all__ = ["COMMANDS_FILE", "CommandLog", "CommandRecord", "read_command_log"]

COMMANDS_FILE = "commands.jsonl"
"""The command log's file name in the run folder."""


@dataclass(frozen=True)
class CommandRecord:
    """One command sent (``call`` set) or refused before sending (``refused`` set); see the module docstring.

    Attributes:
        seq: its number, from 1.
        t: the driver's clock when it was sent or refused, s.
        robot: the robot's name (``hiro``, ``mico2``).
        device: the contract's arm or tool it is for (``right``, ``suction``...), or the controller.
        call: the robot's call (``playPatternOfGroup``...); None for a refusal.
        says: one line for a person.
        args: the call's arguments, JSON-able, whole.
        asked: for a refusal, the contract call that was refused (``execute``, ``suction on``...).
        refused: for a refusal, why.
    """

    seq: int
    t: float
    robot: str
    device: str
    call: str | None
    says: str = ""
    args: Mapping[str, Any] = field(default_factory=dict)
    asked: str = ""
    refused: str = ""

    @property
    def sent(self) -> bool:
        """Whether it was sent (not refused)."""
        return self.call is not None

    def as_json(self) -> dict[str, Any]:
        """The line's object, keys in the documented order (a refusal has ``asked`` and ``refused`` instead of ``args``)."""
        line: dict[str, Any] = {"seq": self.seq, "t": round(self.t, 6), "robot": self.robot, "device": self.device, "call": self.call}
        if self.sent:
            line["says"] = self.says
            line["args"] = dict(self.args)
        else:
            line["asked"] = self.asked
            line["refused"] = self.refused
        return line


class CommandLog:
    """The commands of one driver (see the module docstring).

    Args:
        robot: the robot's name, on every record.
        clock: the driver's clock, s (each record's ``t``).
    """

    def __init__(self, robot: str, clock: Callable[[], float]) -> None:
        self.robot = robot
        self._clock = clock
        self.records: list[CommandRecord] = []
        self._file: IO[str] | None = None
        self.path: Path | None = None

    def sent(self, device: str, call: str, args: Mapping[str, Any], says: str = "") -> CommandRecord:
        """Record ``call`` with ``args`` (JSON-able) as sent to the robot for ``device``; returns the record."""
        return self._add(CommandRecord(len(self.records) + 1, self._clock(), self.robot, device, call, says, dict(args)))

    def refused(self, device: str, asked: str, reason: str) -> CommandRecord:
        """Record that ``asked`` for ``device`` was refused before anything was sent, and ``reason``."""
        return self._add(CommandRecord(len(self.records) + 1, self._clock(), self.robot, device, None, asked=asked, refused=reason))

    def calls(self) -> list[str]:
        """The robot calls sent so far, in order (refusals left out)."""
        return [r.call for r in self.records if r.call is not None]

    def open(self, path: Path) -> None:
        """Write the records so far to ``path`` (a new file) and every later one as it comes; a file already open is closed first.

        Raises:
            OSError: the file cannot be created.
        """
        self.close()
        path.parent.mkdir(parents=True, exist_ok=True)
        self._file = path.open("w", encoding="utf-8")
        self.path = path
        for record in self.records:
            self._write(record)

    def close(self) -> None:
        """Close the file, if one is open; idempotent (the records stay)."""
        if self._file is not None:
            self._file.close()
            self._file = None

    def _add(self, record: CommandRecord) -> CommandRecord:
        self.records.append(record)
        if self._file is not None:
            self._write(record)
        return record

    def _write(self, record: CommandRecord) -> None:
        assert self._file is not None
        self._file.write(json.dumps(record.as_json()) + "\n")
        self._file.flush()


def read_command_log(path: Path) -> tuple[list[dict[str, Any]], list[str]]:
    """The records of a ``commands.jsonl`` file as JSON objects, and a note for each line that could not be read.

    A missing file gives no records and no notes (the run had no driver that logs commands).
    """
    records: list[dict[str, Any]] = []
    notes: list[str] = []
    if not path.is_file():
        return records, notes
    with path.open(encoding="utf-8", errors="replace") as stream:
        for number, raw in enumerate(stream, start=1):
            line = raw.strip()
            if not line:
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as error:
                notes.append(f"{path.name} line {number} skipped: not JSON ({error.msg})")
                continue
            if not isinstance(record, dict):
                notes.append(f"{path.name} line {number} skipped: not an object")
                continue
            records.append(record)
    return records, notes
