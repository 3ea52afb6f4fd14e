"""The ``faults`` backend's factory: ``clutterbt run TREE --backend sim --faults FILE`` creates it around ``sim``.

Options: ``backend`` (the wrapped backend's name, default ``sim``), ``faults`` (a fault file,
:mod:`.file`; none: no faults, the wrapper is transparent), ``fault_seed`` (overrides the file's
``seed``); every other option goes to the wrapped backend (``seed``, ``world``, ``frames``...). The
plan's seed defaults to the run's ``seed``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from clutterbt.executive.backend import create_backend

from ..protocols import RobotBackend
from .backend import FaultyBackend
from .file import read_fault_file
from .plan import FaultPlan

__all__ = ["create"]


def create(options: Mapping[str, Any]) -> FaultyBackend:
    """Entry point of ``clutterbt.backends`` (see the module docstring).

    Raises:
        TreeError: the fault file is invalid (``FILE:LINE:COL`` diagnostics).
        ValueError: the wrapped backend is ``faults`` itself, or is not a robot backend.
    """
    rest = dict(options)
    name = str(rest.pop("backend", "sim"))
    if name == "faults":
        raise ValueError("the faults backend wraps another backend: give backend=sim, hiro or mico2")
    path = rest.pop("faults", None)
    seed_override = rest.pop("fault_seed", None)
    run_seed = int(rest.get("seed", 0) or 0)
    plan = read_fault_file(Path(str(path)), default_seed=run_seed) if path else FaultPlan(seed=run_seed)
    if seed_override is not None:
        plan = FaultPlan(plan.faults, int(seed_override))
    inner = create_backend(name, rest)
    if not isinstance(inner, RobotBackend):
        inner.close()
        raise ValueError(f"backend '{name}' is not a robot backend: there is nothing to inject faults into")
    return FaultyBackend(inner, plan, name)
