"""Task functions for the executor tests: importable by name, so spawned workers can run them."""

from __future__ import annotations

import os
import signal
from pathlib import Path


def square(n: int) -> int:
    return n * n


def fail_on_three(n: int) -> int:
    if n == 3:
        raise ValueError("three is not allowed")
    return n


def die_once(task: tuple[int, str]) -> int:
    """Kill this worker the first time (no marker file yet), answer the second."""
    n, marker = task
    path = Path(marker)
    if not path.exists():
        path.write_text("died once", encoding="utf-8")
        os.kill(os.getpid(), signal.SIGKILL)
    return n * 10


def always_die(n: int) -> int:
    os.kill(os.getpid(), signal.SIGKILL)
    return n
