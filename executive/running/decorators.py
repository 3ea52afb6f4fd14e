"""Composites and decorators the tree format needs beyond py_trees' own.

- :class:`ClockTimeout`: py_trees' ``Timeout`` measures wall time (``time.monotonic``);
  this one measures the run's clock, so a timeout means the same in simulation
  (sim time) as on the robot.
- :class:`ConditionGuard`: the eternal guard as a memory-less sequence of the condition
  and the child, so the condition is a real node (rendered, logged, mockable) instead
  of the callable that ``py_trees.decorators.EternalGuard`` takes.
- :class:`Subtree`: a pass-through that marks where an included tree starts, so a subtree
  is one node for renders and mocks.
"""

from __future__ import annotations

from typing import Any

import py_trees
from clutterbt.executive.running.clock import Clock
from py_trees.common import Status


class ClockTimeout(py_trees.decorators.Decorator):
    """Fails, halting the child, once the child has been RUNNING for ``duration`` s of the run's clock."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, duration: float) -> None:
        super().__init__(name=name, child=child)
        self.duration = duration
        self._clock: Clock | None = None
        self._deadline = 0.0

    def setup(self, **kwargs: Any) -> None:
        """Take the run's ``clock``."""
        self._clock = kwargs.get("clock", self._clock)

    def _now(self) -> float:
        if self._clock is None:
            raise RuntimeError(f"timeout '{self.name}': no clock; setup() was not called with clock=")
        return self._clock.now()

    def initialise(self) -> None:
        self._deadline = self._now() + self.duration
        self.feedback_message = ""

    def update(self) -> Status:
        if self.decorated.status is Status.RUNNING and self._now() >= self._deadline - 1e-9:
            self.feedback_message = f"timed out after {self.duration:g} s"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        if self.decorated.status is Status.RUNNING:
            self.feedback_message = f"{self._deadline - self._now():.3f} s left"
        else:
            self.feedback_message = "child finished in time"
        return self.decorated.status


class ConditionGuard(py_trees.composites.Sequence):
    """Ticks ``condition`` before ``child`` on every tick; when it fails the running child is halted."""

    def __init__(self, name: str, condition: py_trees.behaviour.Behaviour, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name=name, memory=False, children=[condition, child])


class Subtree(py_trees.decorators.PassThrough):
    """The root of an included tree file (``tree`` names it); passes its child's status through."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, tree: str) -> None:
        super().__init__(name=name, child=child)
        self.tree = tree
