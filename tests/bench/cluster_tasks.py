"""An episode whose worker is killed mid-way the first time it runs (for the executor tests)."""

from __future__ import annotations

import os
import signal
import threading
from dataclasses import dataclass
from pathlib import Path

from clutterbt.bench.find_in_bin import EpisodeRecord, EpisodeTask, run_episode

KILL_AFTER_S = 1.5
"""Wall seconds into the first attempt at which its worker is killed (or at its end, if sooner)."""


@dataclass(frozen=True)
class DoomedTask:
    """An episode and a marker file: absent, the worker kills itself mid-episode (and leaves the marker)."""

    episode: EpisodeTask
    marker: str


def killed_once(task: DoomedTask) -> EpisodeRecord | None:
    marker = Path(task.marker)
    if not marker.exists():
        marker.write_text("killed mid-episode", encoding="utf-8")
        threading.Timer(KILL_AFTER_S, os.kill, (os.getpid(), signal.SIGKILL)).start()
        run_episode(task.episode)
        # A fast machine may finish the episode before the timer: the worker still dies before its
        # result is reported, which is what the executor sees of a death mid-task either way.
        os.kill(os.getpid(), signal.SIGKILL)
    return run_episode(task.episode)
