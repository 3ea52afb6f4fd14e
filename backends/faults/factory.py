"""The ``faults`` backend's factory: ``clutterbt run TREE --backend sim --faults FILE`` creates it around ``sim``.

Options: ``backend`` (the wrapped backend's name, default ``sim``), ``faults`` (a fault file,
:mod:`.file`; none: no faults, the wrapper is transparent), ``fault_seed`` (overrides the file's
``seed``); every other option goes to the wrapped backend (``seed``, ``world``, ``frames``...). The
plan's seed defaults to the run's ``seed``. The file's ``controller`` faults go to the wrapped stub
driver's ``faults`` option (its fake controller has them).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from clutterbt.executive.backend import create_backend
from clutterbt.executive.errors import UsageError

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
        plan = FaultPlan(plan.faults, int(seed_override), plan.controller)
    if plan.controller:
        # The fake controller's own faults are the wrapped driver's option: merged with any given there.
        rest["faults"] = ", ".join(part for part in (str(rest.get("faults", "") or ""), plan.controller) if part)
    try:
        inner = create_backend(name, rest)
    except UsageError as error:
        if plan.controller and "faults" in str(error):
            raise UsageError(f"the fault file's 'controller' faults need a stub driver's fake controller (hiro, mico2): {error}") from None
        raise
    if not isinstance(inner, RobotBackend):
        inner.close()
        raise ValueError(f"backend '{name}' is not a robot backend: there is nothing to inject faults into")
    return FaultyBackend(inner, plan, name)
