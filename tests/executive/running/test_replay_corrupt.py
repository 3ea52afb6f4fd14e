"""Corrupt or truncated run folders given to ``replay`` and to the report: one clear error naming the file, never a traceback."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from clutterbt.executive import UsageError
from clutterbt.executive.api import run_tree
from clutterbt.executive.cli.main import main
from clutterbt.executive.report import write_report
from clutterbt.executive.running.replay import Replay


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    out = tmp_path / "run"
    run_tree("demo", clock="virtual", out_dir=out, render=False)
    return out


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (
            lambda text: text[: len(text.splitlines()[0]) // 2],
            "not a clutterbt run log: the first event must describe the tree (is the file truncated",
        ),
        (lambda text: "", "not a clutterbt run log"),
        (lambda text: text.replace('"tick":', '"tock":'), "not a readable clutterbt run log: KeyError"),
        (lambda text: '{"event": "tree", "nodes": 5}\n', "not a readable clutterbt run log: TypeError"),
    ],
    ids=["cut-in-the-first-line", "empty", "a-field-renamed", "nodes-not-a-list"],
)
def test_a_damaged_events_file_is_one_error_naming_it(run_dir: Path, damage: object, message: str) -> None:
    events = run_dir / "events.jsonl"
    events.write_text(damage(events.read_text(encoding="utf-8")), encoding="utf-8")  # type: ignore[operator]
    with pytest.raises(UsageError) as caught:
        Replay.load(run_dir)
    assert str(caught.value).startswith(f"{events}: ")
    assert message in str(caught.value)


def test_a_binary_events_file_is_one_error_naming_it(run_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (run_dir / "events.jsonl").write_bytes(b"\xff\xfe\x00garbage\x80")
    assert main(["replay", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert f"{run_dir / 'events.jsonl'}: not a readable clutterbt run log: UnicodeDecodeError" in err
    assert "Traceback" not in err


def test_a_torn_last_line_of_a_killed_run_is_skipped(run_dir: Path) -> None:
    events = run_dir / "events.jsonl"
    events.write_text(events.read_text(encoding="utf-8") + '{"event": "status", "tick": 9', encoding="utf-8")
    assert Replay.load(run_dir).last_tick > 0


def test_the_report_of_a_damaged_run_says_which_file_it_could_not_read(run_dir: Path) -> None:
    (run_dir / "summary.json").write_text('{"tree": "demo", "outc', encoding="utf-8")
    events = run_dir / "events.jsonl"
    events.write_text("\n".join(events.read_text(encoding="utf-8").splitlines()[:3]) + '\n{"event": "sta', encoding="utf-8")
    write_report(run_dir)
    page = (run_dir / "report.html").read_text(encoding="utf-8")
    assert "summary.json could not be read (JSONDecodeError)" in page
    assert json.loads(events.read_text(encoding="utf-8").splitlines()[0])["event"] == "tree"
