"""Generic node types that ship with the executive: waiting, logging, blackboard values, scripts.

They know nothing of robots; skills and backends register theirs the same way, through
the ``clutterbt.nodes`` entry point (see :func:`register`).
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from typing import Any, ClassVar

from clutterbt.executive.loading.ptypes import one_of
from clutterbt.executive.node import Node
from clutterbt.executive.registry import NodeRegistry
from py_trees.common import Status
from py_trees.ports import PortInformation

STATUS_NAMES: dict[str, Status] = {"SUCCESS": Status.SUCCESS, "FAILURE": Status.FAILURE, "RUNNING": Status.RUNNING}


def parse_status(text: str) -> Status:
    """``SUCCESS``/``FAILURE``/``RUNNING`` (any case) as a py_trees status; ``ValueError`` otherwise."""
    try:
        return STATUS_NAMES[text.strip().upper()]
    except KeyError:
        raise ValueError(f"unknown status '{text}': use SUCCESS, FAILURE or RUNNING") from None


class Wait(Node):
    """Stays RUNNING for `duration` seconds of the run's clock (sim time in simulation), then succeeds."""

    INPUT_PORTS = {
        "duration": PortInformation(float, description="seconds to wait on the run's clock"),
    }
    OUTPUT_PORTS = {}

    def initialise(self) -> None:
        self._until = self.clock.now() + float(self.get_input("duration"))

    def update(self) -> Status:
        remaining = self._until - self.clock.now()
        if remaining > 1e-9:
            self.feedback_message = f"{remaining:.3f} s left"
            return Status.RUNNING
        self.feedback_message = f"waited {float(self.get_input('duration')):g} s"
        return Status.SUCCESS


class Log(Node):
    """Writes `message` to the run log (and the console) and succeeds."""

    INPUT_PORTS = {
        "message": PortInformation(str, description="text to log"),
        "level": PortInformation(str, required=False, default_value="info", description="info | warning | error"),
    }
    OUTPUT_PORTS = {}

    def update(self) -> Status:
        message = self.get_input("message")
        self.feedback_message = message
        self.emit("log", level=self.get_input("level"), message=message)
        return Status.SUCCESS


class Set(Node):
    """Writes `value` to its `output` key and succeeds."""

    INPUT_PORTS = {
        "value": PortInformation(object, description="value to write"),
    }
    OUTPUT_PORTS = {
        "output": PortInformation(object, description="where the value goes"),
    }

    def update(self) -> Status:
        self.set_output("output", self.get_input("value"))
        return Status.SUCCESS


_OPERATORS: dict[str, Callable[[Any, Any], Any]] = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "in": lambda value, expected: value in expected,
}


class Check(Node):
    """Succeeds when `value` `op` `expected` holds (op: ==, !=, <, <=, >, >=, in), fails otherwise."""

    INPUT_PORTS = {
        "value": PortInformation(object, description="the value to test, usually a {key}"),
        "expected": PortInformation(object, description="what to compare it with"),
        "op": PortInformation(str, required=False, default_value="==", description="==, !=, <, <=, >, >= or in"),
    }
    OUTPUT_PORTS = {}

    def update(self) -> Status:
        op = self.get_input("op")
        if op not in _OPERATORS:
            return self.fail(f"unknown op '{op}': use one of {' '.join(_OPERATORS)}")
        value, expected = self.get_input("value"), self.get_input("expected")
        try:
            holds = bool(_OPERATORS[op](value, expected))
        except TypeError as error:
            return self.fail(f"cannot compare {value!r} {op} {expected!r}: {error}")
        self.feedback_message = f"{value!r} {op} {expected!r} is {holds}"
        return Status.SUCCESS if holds else Status.FAILURE


class Increment(Node):
    """Writes `value` + `by` to `result` (a counter: bind `value` and `result` to the same key)."""

    INPUT_PORTS = {
        "value": PortInformation(int, description="the current count"),
        "by": PortInformation(int, required=False, default_value=1, description="the step"),
    }
    OUTPUT_PORTS = {
        "result": PortInformation(int, description="value + by"),
    }

    def update(self) -> Status:
        result = self.get_input("value") + self.get_input("by")
        self.set_output("result", result)
        self.feedback_message = f"-> {result}"
        return Status.SUCCESS


class _Constant(Node):
    """A leaf that always returns the same status (subclasses set ``STATUS``)."""

    STATUS: ClassVar[Status]

    def update(self) -> Status:
        return self.STATUS


class Success(_Constant):
    """Always succeeds."""

    INPUT_PORTS = {}
    OUTPUT_PORTS = {}
    STATUS = Status.SUCCESS


class Failure(_Constant):
    """Always fails, with `message` (if given) as the reason: how a tree says why it gives up."""

    INPUT_PORTS = {"message": PortInformation(str, required=False, default_value="", description="the reason, shown as feedback")}
    OUTPUT_PORTS = {}
    STATUS = Status.FAILURE

    def update(self) -> Status:
        message = str(self.get_input("message"))
        if message:
            self.feedback_message = message
        return self.STATUS


class Conclude(Node):
    """Ends with `status` (SUCCESS or FAILURE) and `message` as the reason, its `{a}`, `{b}`, `{c}` filled from the ports of those names.

    How a tree states its outcome in the task's words: ``message: "holding the target after {a} lifts
    and {b} sweeps"``, ``a: "{lifts}"``, ``b: "{sweeps}"``. Fields follow Python's ``str.format``
    (``{a[colour]}`` reads an item of a mapping); a field that cannot be filled leaves the message
    as written, with what went wrong after it, so a reason is never lost.
    """

    INPUT_PORTS = {
        "status": PortInformation(one_of("SUCCESS", "FAILURE"), description="SUCCESS or FAILURE (checked when the tree is loaded)"),
        "message": PortInformation(str, description="the reason, with optional {a}, {b}, {c} fields"),
        "a": PortInformation(object, required=False, default_value="", description="the value of {a}"),
        "b": PortInformation(object, required=False, default_value="", description="the value of {b}"),
        "c": PortInformation(object, required=False, default_value="", description="the value of {c}"),
    }
    OUTPUT_PORTS = {}

    def update(self) -> Status:
        status = parse_status(str(self.get_input("status")))
        template = str(self.get_input("message"))
        try:
            message = template.format(a=self.get_input("a"), b=self.get_input("b"), c=self.get_input("c"))
        except (KeyError, IndexError, ValueError, AttributeError, TypeError) as error:
            message = f"{template} (could not fill it: {type(error).__name__}: {error})"
        self.feedback_message = message
        return status


class Running(_Constant):
    """Always running (until halted)."""

    INPUT_PORTS = {}
    OUTPUT_PORTS = {}
    STATUS = Status.RUNNING


class ScriptedBase(Node):
    """Returns a scripted sequence of statuses, one per tick (the last repeats).

    With a ``delay``, each scripted status is held back for that many seconds of the run's
    clock (the node is RUNNING meanwhile). This is what ``--mock`` puts in place of a node.
    The script carries on across re-entries, so ``FAILURE,SUCCESS`` under a retry fails
    once and then succeeds.
    """

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._script: list[Status] | None = None
        self._delay: float | None = None
        self._outputs: dict[str, Any] = {}
        self._index = 0
        self._entry_started: float | None = None
        self.terminated: list[Status] = []

    def script(self, statuses: list[Status], delay: float = 0.0, outputs: dict[str, Any] | None = None) -> None:
        """Fix the script in code (mocks), instead of reading the ``statuses``/``delay`` ports."""
        if not statuses:
            raise ValueError("a script needs at least one status")
        self._script, self._delay, self._outputs = list(statuses), delay, dict(outputs or {})

    def _statuses(self) -> tuple[list[Status], float]:
        if self._script is not None:
            return self._script, self._delay or 0.0
        return [parse_status(s) for s in self.get_input("statuses")], float(self.get_input("delay"))

    def update(self) -> Status:
        statuses, delay = self._statuses()
        if delay > 0:
            now = self.clock.now()
            if self._entry_started is None:
                self._entry_started = now
            if now - self._entry_started < delay - 1e-9:
                self.feedback_message = f"scripted: waiting {delay - (now - self._entry_started):.3f} s"
                return Status.RUNNING
            self._entry_started = None
        status = statuses[min(self._index, len(statuses) - 1)]
        self._index += 1
        self.feedback_message = f"scripted {status.value} ({self._index}/{len(statuses)})"
        if status is Status.SUCCESS:
            for port, value in self._outputs.items():
                self.set_output(port, value)
        return status

    def terminate(self, new_status: Status) -> None:
        self.terminated.append(new_status)
        if new_status is Status.INVALID:
            self._entry_started = None


class Scripted(ScriptedBase):
    """Returns the statuses in `statuses`, one per tick, the last repeating; `delay` holds each back."""

    INPUT_PORTS = {
        "statuses": PortInformation(list[str], description="e.g. [RUNNING, FAILURE, SUCCESS]"),
        "delay": PortInformation(float, required=False, default_value=0.0, description="seconds of the run's clock before each status"),
    }
    OUTPUT_PORTS = {}


BUILTIN_NODES: tuple[type[Node], ...] = (Wait, Log, Set, Check, Increment, Success, Failure, Conclude, Running, Scripted)


def register(registry: NodeRegistry) -> None:
    """Entry point of ``clutterbt.nodes``: the executive's own node types."""
    for cls in BUILTIN_NODES:
        registry.register(cls)
