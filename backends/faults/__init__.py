"""Fault injection at the backend contract: a wrapper backend around any other, and its fault files.

``clutterbt run TREE --backend sim --faults FILE`` runs the tree on ``faults`` wrapping ``sim``
(:mod:`.factory`); tests build :class:`FaultyBackend` around a backend with a :class:`FaultPlan`.
The fault classes are :data:`FAULT_CLASSES` (:mod:`.classes`); docs/faults.md is the guide.
"""

from __future__ import annotations

from .backend import FaultyBackend
from .classes import FAULT_CLASSES, FaultClass
from .file import parse_fault_text, read_fault_file
from .injector import Injected, Injector
from .plan import FaultPlan, FaultSpec

__all__ = ["FAULT_CLASSES", "FaultClass", "FaultPlan", "FaultSpec", "FaultyBackend", "Injected", "Injector", "parse_fault_text", "read_fault_file"]
