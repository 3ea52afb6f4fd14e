"""The bases of the skills' node types: a robot node, an action node and a planner node.

- :class:`RobotNode`: a :class:`~clutterbt.executive.node.Node` whose ``backend`` is typed as the
  contract's :class:`~clutterbt.backends.protocols.RobotBackend`, so mypy checks every use a skill
  makes of it; setting one up with a backend that is not a robot backend is a
  :class:`~clutterbt.executive.node.SetupError`. A device error the backend raises while the node
  works (:class:`~clutterbt.backends.errors.BackendFailure`) is the node's FAILURE, with the error as
  its feedback, so that the tree recovers (vacuum off, arm home) as from any other failure; a
  disconnect (:class:`~clutterbt.backends.errors.BackendDisconnected`) is not: nothing can be done
  through a robot that is gone, and it ends the run (FAILURE, exit code 1).
- :class:`ActionNode`: the non-blocking action lifecycle of the design, written once. ``start()``
  (called from ``initialise()``) begins a backend action and returns its
  :class:`~clutterbt.backends.protocols.ActionHandle` (or a final status when there is nothing to
  do or it cannot start); ``update()`` polls it, RUNNING with its progress as feedback;
  ``finished()`` is told when it succeeded and may start the next action of a multi-step node;
  ``terminate()`` cancels a running action when the node is pre-empted.
- :class:`PlannerNode`: a robot node that plans in the run's one planning scene (created on the
  run's first plan from the backend's robot description and workspace, shared by every planner
  node through the run's resources, closed by the runner at the end). A backend that injects
  planning faults (:class:`~clutterbt.backends.protocols.PlanningFaults`) is asked first: a planner
  timeout or an IK failure it reports is the node's FAILURE ("planning failed: ...").

Heavy libraries are not imported here: the planning scene (pybullet) is imported on first use,
so registering the node types stays light (``tests/skills/test_light_imports.py``).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from clutterbt.backends.errors import BackendDisconnected, BackendFailure
from clutterbt.backends.protocols import ActionHandle, Arm, PlanningFaults, RobotBackend
from clutterbt.backends.types import ActionStatus
from clutterbt.executive.node import Node, SetupError
from numpy.typing import NDArray
from py_trees.behaviour import Behaviour
from py_trees.common import Status

if TYPE_CHECKING:
    from clutterbt.skills.core.planning.scene import PlanningScene

__all__ = ["PLANNING_SCENE", "ActionNode", "PlannerNode", "RobotNode"]

PLANNING_SCENE = "clutterbt.skills.core.planning_scene"
"""The run resource holding the run's :class:`~clutterbt.skills.core.planning.scene.PlanningScene`."""


class RobotNode(Node):
    """A node that uses the run's robot (see the module docstring)."""

    def tick(self) -> Iterator[Behaviour]:
        # py_trees' own tick, with a device error turned into this node's FAILURE (see the module docstring).
        try:
            yield from super().tick()
        except BackendDisconnected:
            raise
        except BackendFailure as error:
            self.feedback_message = f"the robot failed: {error}"
            self.stop(Status.FAILURE)
            self.status = Status.FAILURE
            yield self

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        given = kwargs.get("backend")
        if given is not None and not isinstance(given, RobotBackend):
            raise SetupError(f"{self.path}: backend {type(given).__name__} is not a robot backend (clutterbt.backends.protocols.RobotBackend)")

    @property
    def backend(self) -> RobotBackend:
        """The run's robot backend; raises :class:`SetupError` when the run has none."""
        return cast(RobotBackend, super().backend)

    def check_arm(self, arm: str) -> str:
        """Empty when the robot has ``arm``, else why not (for :meth:`fail`)."""
        arms = self.backend.arms
        return "" if arm in arms else f"unknown arm '{arm}': the backend has {', '.join(sorted(arms))}"

    def arm(self, name: str) -> Arm:
        """The arm ``name`` (call :meth:`check_arm` first)."""
        return self.backend.arms[name]

    def arm_q(self, arm: str) -> NDArray[np.float64]:
        """The measured joint positions (J,) of ``arm``, in its joint order, rad (m)."""
        return np.asarray(self.backend.arms[arm].state().positions, dtype=np.float64)

    def joint_positions(self) -> dict[str, float]:
        """Every arm's measured joint positions by joint name."""
        positions: dict[str, float] = {}
        for arm in self.backend.arms.values():
            positions.update(arm.state().as_dict())
        return positions


class ActionNode(RobotNode):
    """A node that runs backend actions without blocking (see the module docstring).

    Subclasses implement :meth:`start`; multi-step nodes also :meth:`finished`. The handle of the
    running action is the node's only state across ticks besides what a subclass keeps for its
    steps, and it is dropped when the node is pre-empted.
    """

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._handle: ActionHandle | None = None
        self._outcome: Status | None = None

    # -- what subclasses implement ---------------------------------------------------------------

    def start(self) -> ActionHandle | Status:
        """Begin the node's (first) action and return its handle, or a final status (SUCCESS: nothing to do)."""
        raise NotImplementedError

    def finished(self, handle: ActionHandle) -> ActionHandle | Status:
        """``handle`` succeeded: return the next action's handle, or the node's status (default SUCCESS)."""
        return Status.SUCCESS

    def failed(self, handle: ActionHandle, status: ActionStatus) -> Status:
        """``handle`` ended other than SUCCEEDED: the node's status (default FAILURE with the action's reason)."""
        return self.fail(f"{status.name.lower()}: {handle.reason}")

    def progress_feedback(self, handle: ActionHandle) -> str | None:
        """The feedback message while ``handle`` runs (None: leave it); default its progress in percent."""
        return f"{100.0 * handle.progress():.0f} %"

    # -- the lifecycle ----------------------------------------------------------------------------

    def initialise(self) -> None:
        self._handle, self._outcome = None, None
        begun = self.start()
        if isinstance(begun, Status):
            self._outcome = begun
        else:
            self._handle = begun

    def update(self) -> Status:
        if self._outcome is not None:
            return self._outcome
        handle = self._handle
        if handle is None:  # ticked without initialise (a harness's misuse): nothing runs
            return self.fail("no action was started")
        status = handle.status()
        if status is ActionStatus.RUNNING:
            message = self.progress_feedback(handle)
            if message is not None:
                self.feedback_message = message
            return Status.RUNNING
        self._handle = None
        step = self.finished(handle) if status is ActionStatus.SUCCEEDED else self.failed(handle, status)
        if isinstance(step, Status):
            self._outcome = step
            return step
        self._handle = step
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self._handle is not None and self._handle.status() is ActionStatus.RUNNING:
            self._handle.cancel()
        if new_status is Status.INVALID:
            self._handle, self._outcome = None, None

    @property
    def running_action(self) -> ActionHandle | None:
        """The handle of the action running now, if any."""
        return self._handle


class _PlanningFault(Exception):
    """A planning fault the backend reported: ends the planner node's tick as FAILURE."""


class PlannerNode(RobotNode):
    """A robot node that plans in the run's planning scene (see the module docstring)."""

    def tick(self) -> Iterator[Behaviour]:
        # The robot node's tick, with a planning fault the backend reported turned into this node's FAILURE.
        try:
            yield from super().tick()
        except _PlanningFault as fault:
            self.feedback_message = f"planning failed: {fault}"
            self.stop(Status.FAILURE)
            self.status = Status.FAILURE
            yield self

    def planning_scene(self) -> PlanningScene:
        """The run's planning scene with the robot at its measured joint positions.

        Raises:
            _PlanningFault: the backend reports a planning fault for this node type (handled by :meth:`tick`).
        """
        backend = self.backend
        if isinstance(backend, PlanningFaults) and (why := backend.planning_fault(type(self).__name__)):
            raise _PlanningFault(why)
        scene = self.shared(PLANNING_SCENE, self._create_planning_scene)
        scene.set_joint_positions(self.joint_positions())
        return scene

    def _create_planning_scene(self) -> PlanningScene:
        from clutterbt.skills.core.planning.scene import PlanningScene  # noqa: PLC0415 - pybullet is loaded on the first plan, not by the catalog

        backend = self.backend
        return PlanningScene.create(backend.description, backend.workspace)
