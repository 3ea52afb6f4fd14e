"""The ``clutterbt plan-sweep`` command: one simulated capture, its pictures and summary; bad input is a UsageError.

The command object is run in-process (its entry point is registered in pyproject by the lead).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest
from clutterbt.bench.plan_sweep import COMMAND, FILES
from clutterbt.executive.errors import UsageError


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> list[str]:
    parser = argparse.ArgumentParser(prog="clutterbt plan-sweep")
    COMMAND.configure(parser)
    assert COMMAND.run(parser.parse_args(list(argv))) == 0
    return capsys.readouterr().out.split()


def test_plan_sweep_writes_pictures_and_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert _run(capsys, "--world", "bin", "--seed", "1", "-o", str(out)) == [str(out / name) for name in FILES]
    import cv2

    for name in FILES[:3]:
        image = cv2.imread(str(out / name))
        assert image is not None
        assert image.size > 0
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["candidates"]
    assert {c["direction"] for c in summary["candidates"]} == {1, -1}
    for criterion in ("1", "2"):
        chosen = summary["chosen"][criterion]
        assert chosen["index"] is not None, chosen["reason"]
        best = summary["candidates"][chosen["index"]]
        key = f"criterion{criterion}_m3"
        assert best[key] == max(c[key] for c in summary["candidates"])


def test_plan_sweep_bad_world(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(UsageError, match="unknown world"):
        _run(capsys, "--world", "table", "-o", str(tmp_path / "o"))
