"""The example scripts run as a user runs them: in a fresh interpreter, from the repository root."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def run_example(name: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=ROOT, capture_output=True, text=True, check=False, timeout=120)


def test_run_tree_runs_the_demo_into_a_run_folder(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = run_example("run_tree.py", str(out))
    assert done.returncode == 0, done.stderr
    assert "SUCCESS: /Demo/Done: demo finished" in done.stdout
    assert "'pause': 0.2" in done.stdout
    assert f"run folder: {out}" in done.stdout
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["outcome"] == "SUCCESS"
    assert summary["params"]["pause"] == 0.2
    assert summary["backend"]["clock"] == "VirtualClock"
    assert (out / "events.jsonl").is_file()
    assert (out / "tree.txt").is_file()


def test_custom_node_runs_the_countdown_tree() -> None:
    done = run_example("custom_node.py")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "ticks=3: SUCCESS: /Launch/Announce: liftoff (4 ticks, 0.15 s)" in lines
    assert "/Launch/Bounded/Countdown wrote 'liftoff' to /launch" in done.stdout
    assert "ticks=30: FAILURE: /Launch/Bounded: timed out after 1 s" in done.stdout
    assert "halted with 9 to go" in done.stdout
