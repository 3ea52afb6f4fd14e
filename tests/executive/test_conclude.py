"""``Conclude``: a tree states its outcome in the task's words, and that message alone is the run's reason."""

from __future__ import annotations

from pathlib import Path

import pytest
from clutterbt.executive.api import run_tree
from clutterbt.executive.errors import TreeError


def _tree(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "t.yaml"
    path.write_text(f"tree: t\nblackboard:\n  count: 3\n  target: {{model: 4, colour: yellow}}\nroot:\n{body}", encoding="utf-8")
    return path


def test_the_message_is_filled_from_its_ports_and_is_the_whole_reason(tmp_path: Path) -> None:
    path = _tree(tmp_path, '  Conclude: {status: FAILURE, message: "no seal on {a} lifts, target {b[colour]}", a: "{count}", b: "{target}"}\n')
    result = run_tree(path, clock="virtual", render=False)
    assert (result.outcome, result.reason) == ("FAILURE", "no seal on 3 lifts, target yellow")


def test_a_success_is_concluded_the_same_way(tmp_path: Path) -> None:
    path = _tree(tmp_path, '  sequence:\n    memory: true\n    children:\n      - Success\n      - Conclude: {status: SUCCESS, message: "done"}\n')
    assert run_tree(path, clock="virtual", render=False).reason == "done"


def test_a_field_that_cannot_be_filled_keeps_the_message_and_says_why(tmp_path: Path) -> None:
    path = _tree(tmp_path, '  Conclude: {status: FAILURE, message: "held {a[size]}", a: "{target}"}\n')
    assert run_tree(path, clock="virtual", render=False).reason == "held {a[size]} (could not fill it: KeyError: 'size')"


def test_a_status_other_than_success_or_failure_is_refused_at_load(tmp_path: Path) -> None:
    with pytest.raises(TreeError, match="port 'status' of Conclude must be one of 'SUCCESS', 'FAILURE', got str 'RUNNING'"):
        run_tree(_tree(tmp_path, '  Conclude: {status: RUNNING, message: "x"}\n'), clock="virtual", render=False)
