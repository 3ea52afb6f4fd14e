"""Shared fixtures of the backend tests: frame folders recorded from the sim once per session (what the stub drivers play)."""

from __future__ import annotations

from pathlib import Path

import pytest

BIN_SEED = 2
"""The bin world the HIRO's frames are recorded in: seed 2 (28 blocks), where a cube (model 1) is found at P >= 0.9."""

TABLE_SEED = 3
"""The table world the MICO2's frames are recorded in, with an apple as the target (clear_then_grasp's default)."""


def _record(world: str, seed: int, folder: Path, frames: int, **sim_options: object) -> Path:
    from clutterbt.backends.sim.snapshot import record

    record(world, seed, folder, frames=frames, sim_options=dict(sim_options))
    return folder


@pytest.fixture(scope="session")
def bin_frames(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two frames of the bin world (seed :data:`BIN_SEED`), from the HIRO's head camera at home."""
    return _record("bin", BIN_SEED, tmp_path_factory.mktemp("bin_frames"), 2)


@pytest.fixture(scope="session")
def table_frames(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two frames of the table world (seed :data:`TABLE_SEED`, target apple), from the overhead camera."""
    return _record("table", TABLE_SEED, tmp_path_factory.mktemp("table_frames"), 2, target="apple")
