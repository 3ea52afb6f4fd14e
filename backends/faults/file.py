"""Fault files: the YAML a run's ``--faults FILE`` names, read and checked like a tree file.

```yaml
seed: 7                       # optional: the draws' seed (default: the run's --seed)
faults:
  - fault: suction_never_seals            # every lift's vacuum: probability 1 by default
  - fault: protective_stop
    device: right                         # only the right arm's motions count
    at_call: 2                            # its second motion
    at: 0.4                               # the class's parameter: stop at 40 % of it
  - fault: frame_dropped
    probability: 0.1
controller: "blocked:left@30"   # optional: the stub drivers' fake-controller faults (backends/driver/fake.py)
```

Each entry takes ``fault`` (a class of :data:`~.classes.FAULT_CLASSES`), the trigger keys of
:class:`~.plan.FaultSpec` (``probability``, ``at_call``, ``at_time``, ``device``, ``times``) and the
class's own parameters. Every problem is a :class:`~clutterbt.executive.errors.Diagnostic` at its
``FILE:LINE:COL`` (an unknown class or key with a did-you-mean, a probability outside 0..1, a value
of the wrong type); all of them are reported together as one
:class:`~clutterbt.executive.errors.TreeError`, which the CLI prints with exit code 2.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from clutterbt.executive.errors import Diagnostic, SourceLocation, TreeError
from clutterbt.executive.loading.parse import suggest
from clutterbt.executive.loading.yamlsource import LocatedList, LocatedMap, load_located

from ..driver.fake import parse_faults
from .classes import FAULT_CLASSES
from .plan import FaultPlan, FaultSpec

__all__ = ["TOP_KEYS", "TRIGGER_KEYS", "parse_fault_text", "read_fault_file"]

TOP_KEYS = ("seed", "faults", "controller")
TRIGGER_KEYS = ("fault", "probability", "at_call", "at_time", "device", "times")


def read_fault_file(path: Path, default_seed: int = 0) -> FaultPlan:
    """The plan in the fault file ``path``; ``default_seed`` when it gives none.

    Raises:
        TreeError: the file cannot be read or is invalid (every problem, located).
    """
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise TreeError([Diagnostic(SourceLocation(str(path)), f"cannot read the fault file: {error.__class__.__name__}: {error}")]) from None
    return parse_fault_text(text, str(path), default_seed)


def parse_fault_text(text: str, file: str, default_seed: int = 0) -> FaultPlan:
    """The plan in ``text`` (named ``file`` in messages); see :func:`read_fault_file`."""
    document = load_located(text, file)
    problems: list[Diagnostic] = []
    if not isinstance(document, LocatedMap):
        where = document.loc if isinstance(document, LocatedList) else SourceLocation(file)
        raise TreeError([Diagnostic(where, "a fault file is a mapping with 'faults:' (a list) and optionally 'seed:'")])
    for key in document:
        if key not in TOP_KEYS:
            problems.append(
                Diagnostic(document.key_locs[key], f"unknown key {key!r}{suggest(str(key), TOP_KEYS)}; a fault file has {', '.join(TOP_KEYS)}")
            )
    seed = default_seed
    if "seed" in document:
        value = document["seed"]
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            problems.append(Diagnostic(document.value_locs["seed"], f"seed must be an integer >= 0, got {_shown(value)}"))
        else:
            seed = value
    controller = ""
    if "controller" in document:
        value = document["controller"]
        try:
            if not isinstance(value, str):
                raise ValueError(f"it must be text, got {_shown(value)}")
            parse_faults(value)
            controller = value
        except ValueError as error:
            problems.append(
                Diagnostic(document.value_locs["controller"], f"controller: the fake controller's faults are KIND[:DEVICE][@SECONDS],...: {error}")
            )
    specs: list[FaultSpec] = []
    entries = document.get("faults")
    if "faults" not in document:
        problems.append(Diagnostic(document.loc, "a fault file needs 'faults:', a list of faults (it may be empty: 'faults: []')"))
    elif not isinstance(entries, LocatedList):
        problems.append(Diagnostic(document.value_locs["faults"], f"'faults' must be a list, got {_shown(entries)}"))
    else:
        for entry, where in zip(entries, entries.item_locs, strict=True):
            spec = _entry(entry, where, problems)
            if spec is not None:
                specs.append(spec)
    if problems:
        raise TreeError(problems)
    return FaultPlan(tuple(specs), seed, controller)


def _shown(value: Any) -> str:
    """``float 1.5``, ``mapping {'a': 1}``: a value and its YAML kind, for messages."""
    kind = "mapping" if isinstance(value, dict) else "list" if isinstance(value, list) else type(value).__name__
    plain = dict(value) if isinstance(value, dict) else list(value) if isinstance(value, list) else value
    return f"{kind} {plain!r}"


def _entry(entry: Any, where: SourceLocation, problems: list[Diagnostic]) -> FaultSpec | None:
    """One list item as a :class:`FaultSpec`, or None after adding its problems."""
    if not isinstance(entry, LocatedMap):
        problems.append(Diagnostic(where, f"a fault is a mapping with 'fault: CLASS' and its trigger, got {_shown(entry)}"))
        return None
    before = len(problems)
    name = entry.get("fault")
    if "fault" not in entry:
        problems.append(Diagnostic(entry.loc, f"a fault needs 'fault: CLASS' (classes: {', '.join(FAULT_CLASSES)})"))
        return None
    if not isinstance(name, str) or name not in FAULT_CLASSES:
        problems.append(
            Diagnostic(
                entry.value_locs["fault"],
                f"unknown fault class {name!r}{suggest(str(name), list(FAULT_CLASSES))}; classes: {', '.join(FAULT_CLASSES)}",
            )
        )
        return None
    declared = FAULT_CLASSES[name].params
    allowed = (*TRIGGER_KEYS, *declared)
    for key in entry:
        if key not in allowed:
            problems.append(Diagnostic(entry.key_locs[key], f"{name} has no key {key!r}{suggest(str(key), allowed)}; its keys: {', '.join(allowed)}"))
    fields: dict[str, Any] = {}
    params: dict[str, float] = {}

    def number(key: str, kind: type, check: str, test: Any) -> None:
        if key not in entry:
            return
        value = entry[key]
        ok = not isinstance(value, bool) and isinstance(value, (int, float) if kind is float else int)
        if ok and kind is float:
            value = float(value)
            ok = math.isfinite(value)
        if not ok or not test(value):
            problems.append(Diagnostic(entry.value_locs[key], f"{name}: {key} must be {check}, got {_shown(entry[key])}"))
            return
        if key in declared:
            params[key] = value
        else:
            fields[key] = value

    number("probability", float, "a number between 0 and 1", lambda p: 0.0 <= p <= 1.0)
    number("at_call", int, "an integer >= 1 (the first call is 1)", lambda n: n >= 1)
    number("at_time", float, "a number of seconds >= 0", lambda t: t >= 0.0)
    number("times", int, "an integer >= 0 (0: no limit)", lambda n: n >= 0)
    for key, param in declared.items():
        number(
            key,
            float,
            f"a number between {param.minimum:g} and {param.maximum:g} ({param.description})",
            lambda v, p=param: p.minimum <= v <= p.maximum,
        )
    if "device" in entry:
        device = entry["device"]
        if not isinstance(device, str) or not device.strip():
            problems.append(Diagnostic(entry.value_locs["device"], f"{name}: device must name an arm, a tool or a camera, got {_shown(device)}"))
        else:
            fields["device"] = device.strip()
    if len(problems) > before:
        return None
    try:
        return FaultSpec(name, params=params, **fields)
    except ValueError as error:  # the spec's own checks, should a rule be added there first
        problems.append(Diagnostic(entry.loc, f"{name}: {error}"))
        return None
