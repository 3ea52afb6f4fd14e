"""Shared fixtures of the perception tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.skills.find_in_bin.perception.stage import Stage


@pytest.fixture(scope="module")
def stage() -> Iterator[Stage]:
    """The hidden-blocks bin world (see :class:`Stage`), one per test module."""
    s = Stage()
    try:
        yield s
    finally:
        s.backend.close()
