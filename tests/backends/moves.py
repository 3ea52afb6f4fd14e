"""Timed joint moves for the backend tests, with no simulator (the driver kit's tests use them too)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt
from clutterbt.backends.robot_model import JointLimits
from clutterbt.backends.types import JointTrajectory

Array = npt.NDArray[np.float64]

__all__ = ["smooth_move"]


def smooth_move(
    names: Sequence[str], q0: Array, q1: Array, limits: Mapping[str, JointLimits], scale: float = 0.8, rate: float = 100.0
) -> JointTrajectory:
    """A raised-cosine move q0 -> q1 timed so that every joint stays at ``scale`` of its limits."""
    lims = dict(limits)
    d = np.asarray(q1, dtype=float) - np.asarray(q0, dtype=float)
    duration = 0.05
    for name, dj in zip(names, d, strict=True):
        duration = max(
            duration, abs(dj) * math.pi / (2 * scale * lims[name].velocity), math.sqrt(abs(dj) * math.pi**2 / (2 * scale * lims[name].acceleration))
        )
    t = np.linspace(0.0, duration, max(2, math.ceil(duration * rate) + 1))
    s = (1 - np.cos(math.pi * t / duration)) / 2
    sd = math.pi / (2 * duration) * np.sin(math.pi * t / duration)
    sdd = math.pi**2 / (2 * duration**2) * np.cos(math.pi * t / duration)
    return JointTrajectory(tuple(names), t, np.asarray(q0) + s[:, None] * d, sd[:, None] * d, sdd[:, None] * d)
