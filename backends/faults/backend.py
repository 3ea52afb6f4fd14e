"""The fault-injection wrapper: any :class:`~clutterbt.backends.protocols.RobotBackend`, with planned faults at its contract.

Every arm, tool and camera of the wrapped backend is handed out wrapped (:mod:`.arm`,
:mod:`.tools`, :mod:`.camera`); the clock, the robot's description and workspace are the wrapped
backend's own. Faults that play out over time (a seal lost after a second, a protective stop
midway, a slip) happen in :meth:`FaultyBackend.advance`, after the wrapped backend has advanced.
A skill cannot tell the wrapper from a faulty robot: that is the point.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from ..invariants import end_of_run_invariants, settle
from ..protocols import Arm, Camera, Gripper, RobotBackend, Suction
from ..types import Fault
from .arm import FaultyArm
from .camera import FaultyCamera
from .injector import Injector
from .plan import FaultPlan
from .tools import FaultyGripper, FaultySuction

if TYPE_CHECKING:
    from clutterbt.executive.backend import EventSink

    from ..robot_model import RobotModel
    from ..workspace import Workspace

__all__ = ["FaultyBackend"]


class FaultyBackend:
    """``inner`` with the faults of ``plan`` injected (see the module docstring). Closing it closes ``inner``.

    Args:
        inner: the wrapped backend (sim, hiro, mico2, ...).
        plan: the faults and their seed.
        inner_name: the wrapped backend's name, for ``info()``.
    """

    def __init__(self, inner: RobotBackend, plan: FaultPlan, inner_name: str = "") -> None:
        self.inner = inner
        self.plan = plan
        self._inner_name = inner_name
        self.injector = Injector(plan, inner.now)
        self.injector.on_disconnect = self._watchdog
        # Wrapping reads only the wrapped backend's mappings (no I/O): the tools are built when first asked for.
        self._arms: dict[str, FaultyArm] | None = None
        self._suction: FaultySuction | None = None
        self._gripper: FaultyGripper | None = None
        self._cameras: dict[str, FaultyCamera] | None = None
        self._open_width: float | None = None

    # -- the contract ------------------------------------------------------------------------------

    @property
    def description(self) -> RobotModel:
        return self.inner.description

    @property
    def workspace(self) -> Workspace:
        return self.inner.workspace

    @property
    def arms(self) -> Mapping[str, Arm]:
        return MappingProxyType(self._faulty_arms())

    @property
    def suction(self) -> Suction | None:
        if self._suction is None and self.inner.suction is not None:
            self._suction = FaultySuction(self.inner.suction, self.injector)
        return self._suction

    @property
    def gripper(self) -> Gripper | None:
        if self._gripper is None and self.inner.gripper is not None:
            self._gripper = FaultyGripper(self.inner.gripper, self.injector)
        return self._gripper

    @property
    def cameras(self) -> Mapping[str, Camera]:
        if self._cameras is None:
            self._cameras = {name: FaultyCamera(camera, self.injector) for name, camera in self.inner.cameras.items()}
        return MappingProxyType(self._cameras)

    def faults(self) -> list[Fault]:
        return self.inner.faults()

    def now(self) -> float:
        return self.inner.now()

    def advance(self, dt: float) -> None:
        """Let ``dt`` s pass on the wrapped backend, then let the faults that play out over time happen."""
        self.inner.advance(dt)
        now = self.inner.now()
        for arm in self._faulty_arms().values():
            arm.update(now)
        if self._suction is not None:
            self._suction.update(now)
        if self._gripper is not None:
            self._gripper.update(now)

    def attach_event_sink(self, sink: EventSink) -> None:
        """Report to ``sink``: the wrapped backend's events and every injected fault; note the gripper's opening at the start."""
        self.inner.attach_event_sink(sink)
        self.injector.attach(sink)
        if self.inner.gripper is not None and self._open_width is None:
            self._open_width = self.inner.gripper.width()

    def info(self) -> dict[str, Any]:
        """The wrapped backend's info, under ``inner``; the plan; the faults injected so far."""
        inner = self.inner.info()
        return {
            "name": f"faults({inner.get('name', self._inner_name)})",
            "seed": inner.get("seed"),
            "inner": inner,
            "fault_seed": self.plan.seed,
            "fault_plan": [spec.describe() for spec in self.plan.faults],
            "controller_faults": self.plan.controller,
            "injected": [item.to_json() for item in self.injector.injected],
        }

    def close(self) -> None:
        self.inner.close()

    def planning_fault(self, planner: str) -> str:
        """The planning fault that strikes the node type ``planner`` now (:class:`~clutterbt.backends.protocols.PlanningFaults`); empty: none."""
        spec = self.injector.strike("plan", planner)
        if spec is None:
            return ""
        if spec.fault == "planner_timeout":
            return f"{planner}: the planner found no path within its time budget (injected planner_timeout)"
        return f"{planner}: no inverse-kinematics solution for the goal (injected ik_failure)"

    # -- end of run ----------------------------------------------------------------------------------

    def end_checks(self, success: bool) -> list[dict[str, Any]]:
        """The robot's end-of-run invariants (:mod:`clutterbt.backends.invariants`), read through the wrapper with faults suspended.

        What the tree commanded is what is checked (a vacuum commanded on that never sealed is on);
        after a disconnect the robot is read as it is, the way a reconnected driver would read it.
        """
        with self.injector.suspended():
            settle(self)
            return [check.to_json() for check in end_of_run_invariants(self, success, self._open_width)]

    # -- internals -------------------------------------------------------------------------------------

    def _faulty_arms(self) -> dict[str, FaultyArm]:
        if self._arms is None:
            self._arms = {name: FaultyArm(arm, self.injector) for name, arm in self.inner.arms.items()}
        return self._arms

    def _watchdog(self) -> None:
        for arm in self._faulty_arms().values():
            arm.watchdog_stop()
