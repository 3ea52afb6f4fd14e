"""The shipped trees: every one validates, and paper A's search trees carry the paper's limits as parameters."""

from __future__ import annotations

from pathlib import Path

import pytest
from clutterbt.executive.loading.load import load_tree

TREES = sorted(p.stem for p in (Path(__file__).parents[2] / "trees").glob("*.yaml"))


@pytest.mark.parametrize("name", TREES)
def test_every_shipped_tree_validates(name: str) -> None:
    assert load_tree(name).resolved.name == name


def test_find_in_bin_defaults_are_the_papers() -> None:
    params = load_tree("find_in_bin").resolved.params
    assert params["threshold"] == 0.9
    assert params["criterion"] == 2
    assert params["max_sweeps"] == 10
    assert params["max_lifts"] == 20


def test_the_simple_baseline_never_sweeps() -> None:
    text = (Path(__file__).parents[2] / "trees" / "find_in_bin_simple.yaml").read_text()
    assert "PlanSweep" not in text
    assert "file: sweep" not in text
