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
    assert params["method"] == "paper", "the project's method is chosen, never the default yet"


def test_the_simple_baseline_never_sweeps() -> None:
    text = (Path(__file__).parents[2] / "trees" / "find_in_bin_simple.yaml").read_text()
    assert "PlanSweep" not in text
    assert "file: sweep" not in text


def test_clear_then_grasp_takes_only_the_detectors_classes_and_known_policies_at_load() -> None:
    from clutterbt.executive.errors import TreeError
    from clutterbt.skills.clear_then_grasp.types import CLASSES

    for target in CLASSES:
        assert load_tree("clear_then_grasp", params={"target": target}).resolved.params["target"] == target
    with pytest.raises(TreeError) as raised:
        load_tree("clear_then_grasp", params={"target": "pear"})
    diagnostics = raised.value.diagnostics
    assert len(diagnostics) == 2  # both PerceiveTable nodes (the cycle's, the grasp retry's) take $target
    for diagnostic in diagnostics:
        assert "clear_then_grasp.yaml:" in str(diagnostic.location)
        assert "port 'target' of PerceiveTable (from $target) must be one of 'apple', 'banana', 'cup', 'bottle', got str 'pear'" in diagnostic.message
    with pytest.raises(TreeError, match="must be one of 'apf', 'random', 'nearest', got str 'middle'"):
        load_tree("clear_then_grasp", params={"placement": "middle"})
