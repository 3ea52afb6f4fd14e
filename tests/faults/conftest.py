"""Shared fixtures of the fault tests: frames recorded from the sim once per session, for the stub drivers' fake controllers.

The fault tests run the shipped trees on the HIRO and MICO2 stub drivers (fake controllers on a
virtual clock, perception and planning doing their real work on the recorded frames): an episode
takes seconds, and a fault injected at the contract reaches the tree exactly as it would on the sim.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import py_trees
import pytest

BIN_SEED = 2
"""Seed 2's bin holds a cube (model 1) found at P >= 0.9: the HIRO lifts it in its first cycle."""

TABLE_SEED = 3
"""Seed 3's table, target apple: the MICO2 grasps it with no relocation when its fingers stall at its width."""

APPLE_WIDTH = 0.0697
"""The opening the fake's fingers stall at so that CheckGrasp sees the apple perception expects, m."""


@pytest.fixture(autouse=True)
def _clear_blackboard() -> Iterator[None]:
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def _record(world: str, seed: int, folder: Path, **sim_options: object) -> Path:
    from clutterbt.backends.sim.snapshot import record

    record(world, seed, folder, frames=2, sim_options=dict(sim_options))
    return folder


@pytest.fixture(scope="session")
def bin_frames(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two frames of the bin world (seed :data:`BIN_SEED`) from the HIRO's head camera."""
    return _record("bin", BIN_SEED, tmp_path_factory.mktemp("fault_bin_frames"))


@pytest.fixture(scope="session")
def table_frames(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two frames of the table world (seed :data:`TABLE_SEED`, target apple) from the overhead camera."""
    return _record("table", TABLE_SEED, tmp_path_factory.mktemp("fault_table_frames"), target="apple")
