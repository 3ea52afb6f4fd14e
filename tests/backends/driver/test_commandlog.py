"""The command log and the tools' check: what was sent and refused, in order, in a file a person reads; tools the robot does not have."""

from __future__ import annotations

import json
from pathlib import Path

from clutterbt.backends.driver.commandlog import COMMANDS_FILE, CommandLog, read_command_log
from clutterbt.backends.driver.tools import ToolWiring, check_tool_command

TOOLS = (
    ToolWiring("suction", "right hand", "suction_tip", ("on", "off"), "DIO 25, 26"),
    ToolWiring("sweep_plate", "left hand", "sweep_plate_center", (), "none"),
)


def test_records_written_before_and_after_the_file_is_opened_land_in_it_in_order(tmp_path: Path) -> None:
    now = [0.0]
    log = CommandLog("toy", lambda: now[0])
    log.sent("hrpsys", "setInterpolationMode", {"mode": "LINEAR"}, "linear")
    log.open(tmp_path / COMMANDS_FILE)
    now[0] = 1.25
    log.sent("right", "playPatternOfGroup", {"gname": "rarm", "pos": [[0.1, 0.2]], "tm": [0.01]}, "one posture")
    log.refused("right", "execute", "joint RARM_JOINT1: too far")
    lines = (tmp_path / COMMANDS_FILE).read_text().splitlines()
    assert len(lines) == 3
    assert list(json.loads(lines[1])) == ["seq", "t", "robot", "device", "call", "says", "args"]
    assert json.loads(lines[2]) == {
        "seq": 3,
        "t": 1.25,
        "robot": "toy",
        "device": "right",
        "call": None,
        "asked": "execute",
        "refused": "joint RARM_JOINT1: too far",
    }
    records, notes = read_command_log(tmp_path / COMMANDS_FILE)
    assert [r["seq"] for r in records] == [1, 2, 3]
    assert notes == []
    assert log.calls() == ["setInterpolationMode", "playPatternOfGroup"]
    log.close()
    log.close()


def test_a_torn_line_is_a_note_and_a_missing_file_is_nothing(tmp_path: Path) -> None:
    path = tmp_path / COMMANDS_FILE
    path.write_text('{"seq": 1, "call": "x"}\n{"seq": 2, "ca\n')
    records, notes = read_command_log(path)
    assert len(records) == 1
    assert len(notes) == 1
    assert notes[0].startswith(f"{COMMANDS_FILE} line 2 skipped: not JSON")
    assert read_command_log(tmp_path / "none.jsonl") == ([], [])


def test_a_tool_command_the_robot_does_not_have_is_refused_naming_what_it_has() -> None:
    assert check_tool_command("hiro", TOOLS, "suction", "on") is None
    gripper = check_tool_command("hiro", TOOLS, "gripper", "close")
    assert gripper is not None
    assert gripper.code == "unknown_tool"
    assert gripper.message == "the hiro has no tool 'gripper': its tools are suction (right hand: on, off) and sweep_plate (left hand: passive)"
    plate = check_tool_command("hiro", TOOLS, "sweep_plate", "on")
    assert plate is not None
    assert plate.code == "unsupported_tool_command"
    assert plate.message == "tool sweep_plate (left hand) takes no commands: it is passive, not 'on'"
    blow = check_tool_command("hiro", TOOLS, "suction", "blow")
    assert blow is not None
    assert blow.message == "tool suction (right hand) takes on, off, not 'blow'"
