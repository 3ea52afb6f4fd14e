"""Paper A's search end to end on the simulated HIRO: a short seeded episode ends holding the target.

Seed 2, target "a cube": perception finds one at P >= 0.9, the lift seals, the two-view verification
names it, and the tree ends SUCCESS. The oracle (not the robot) checks what the nozzle holds.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import py_trees
import pytest
from clutterbt.executive.load import load_tree
from clutterbt.executive.testing import run_tree


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def test_a_short_episode_ends_success_holding_the_target() -> None:
    from clutterbt.backends.sim.factory import create

    backend: Any = create({"world": "bin", "seed": 2})
    try:
        result, _ = run_tree(load_tree("find_in_bin", params={"target": {"model": 1}}), backend=backend)
        held = backend.suction_attached()
        model = next((o.model for o in backend.scene.objects if o.body_id == held), None)
    finally:
        backend.close()
    assert result.outcome == "SUCCESS", result.reason
    assert model == 1  # the nozzle holds a cube
