"""The report's "Robot commands" section: a run folder's commands.jsonl listed, refusals marked; no file, no section."""

from __future__ import annotations

from pathlib import Path

from clutterbt.backends.driver.commandlog import COMMANDS_FILE, CommandLog
from clutterbt.backends.driver.report import contribute
from clutterbt.executive.report import ReportPage, load_run
from clutterbt.executive.runlog import EventLog


def test_the_section_lists_every_command_and_marks_refusals(tmp_path: Path) -> None:
    log = CommandLog("hiro", lambda: 2.5)
    log.open(tmp_path / COMMANDS_FILE)
    log.sent("right", "playPatternOfGroup", {"gname": "rarm"}, "rarm: 3 postures <over> 0.03 s")
    log.refused("right", "execute", "joint RARM_JOINT1: beyond the upper limit")
    log.close()
    page = ReportPage("commands")
    contribute(load_run(tmp_path), page)
    (section,) = page.sections
    assert section.title == "Robot commands"
    assert "playPatternOfGroup" in section.body
    assert "rarm: 3 postures &lt;over&gt; 0.03 s" in section.body  # escaped
    assert "refused before sending: execute: joint RARM_JOINT1: beyond the upper limit" in section.body
    assert page.tiles == {"robot commands": 1, "commands refused": 1}


def test_a_run_without_a_command_log_gets_no_section(tmp_path: Path) -> None:
    page = ReportPage("commands")
    contribute(load_run(tmp_path), page)
    assert page.sections == []
    assert page.tiles == {}


def test_the_run_log_tells_plugins_its_folder(tmp_path: Path) -> None:
    assert EventLog(tmp_path / "run" / "events.jsonl").run_folder == tmp_path / "run"
    assert EventLog(None).run_folder is None
