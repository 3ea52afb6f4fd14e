"""Node types that move an arm, whatever the task: ``ExecuteTrajectory``, ``PlanHome`` and ``PlanRetrace``.

``ExecuteTrajectory`` runs a timed joint trajectory without blocking (an :class:`~.base.ActionNode`);
``PlanHome`` plans a collision-free way back to the arm's home pose in the run's planning scene;
``PlanRetrace`` gives the way back along a trajectory the arm has just run (a lift undone).
"""

from __future__ import annotations

import numpy as np
from clutterbt.backends.protocols import ActionHandle
from clutterbt.backends.types import ActionStatus, JointTrajectory
from clutterbt.skills.core.nodes.base import ActionNode, PlannerNode, RobotNode
from py_trees.common import Status
from py_trees.ports import PortInformation

__all__ = ["RETRACE_TOLERANCE_RAD", "ExecuteTrajectory", "PlanHome", "PlanRetrace"]

RETRACE_TOLERANCE_RAD = 0.01
"""How far (rad, any joint) the arm may be from a trajectory's end for ``PlanRetrace`` to take it back along it."""


class PlanHome(PlannerNode):
    """Plans a collision-free joint-space motion of `arm` back to its home pose (out of the camera's view).

    Checked against the workspace's fixed geometry and the robot itself, not the perceived cloud:
    after a sweep or a put-aside the cloud is stale (the arm has just moved objects), and home is
    above them all.
    """

    INPUT_PORTS = {
        "arm": PortInformation(str, description="the arm to bring home"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds OMPL"),
    }
    OUTPUT_PORTS = {"trajectory": PortInformation(JointTrajectory, description="current joints -> home")}

    def update(self) -> Status:
        from clutterbt.skills.core.planning.timing import time_path  # noqa: PLC0415 - loaded when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        planning = self.planning_scene()
        planning.clear_obstacles()
        model = self.backend.description
        joints = model.arms[arm].joints
        home = np.array([model.home[j] for j in joints])
        start = self.arm_q(arm)
        if float(np.max(np.abs(start - home))) < 1e-3:
            self.set_output("trajectory", JointTrajectory(joint_names=joints, times=np.zeros(1), positions=start[None, :]))
            return Status.SUCCESS
        plan = planning.plan(arm, start, home, seed=int(self.get_input("seed")))
        if plan.path is None:
            return self.fail(f"no way home for arm {arm}: {plan.reason}")
        self.set_output("trajectory", time_path(plan.path, joints, model.joint_limits))
        return Status.SUCCESS


class PlanRetrace(RobotNode):
    """Plans the way back along `trajectory`, which `arm` has just run: its end to its start, in the same time.

    The path is the one already checked for collisions and timed within the limits
    (:func:`~clutterbt.skills.core.planning.timing.reverse_trajectory`), so nothing is planned: it
    undoes a lift to put an object back down where it stood, or an approach to withdraw. FAILURE when
    the arm is not at the trajectory's end (within :data:`RETRACE_TOLERANCE_RAD` on every joint) or
    the trajectory is not the arm's.
    """

    INPUT_PORTS = {
        "arm": PortInformation(str, description="the arm that ran the trajectory"),
        "trajectory": PortInformation(JointTrajectory, description="what the arm has just run"),
    }
    OUTPUT_PORTS = {"back": PortInformation(JointTrajectory, description="the trajectory's end -> its start, reversed in time")}

    def update(self) -> Status:
        from clutterbt.skills.core.planning.timing import reverse_trajectory  # noqa: PLC0415 - loaded when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        trajectory: JointTrajectory = self.get_input("trajectory")
        joints = self.backend.description.arms[arm].joints
        if tuple(trajectory.joint_names) != tuple(joints):
            return self.fail(f"the trajectory moves {', '.join(trajectory.joint_names)}, not arm {arm}'s {', '.join(joints)}")
        off = np.abs(self.arm_q(arm) - trajectory.positions[-1])
        if float(off.max()) > RETRACE_TOLERANCE_RAD:
            worst = int(np.argmax(off))
            return self.fail(
                f"arm {arm} is not where the trajectory ended: {joints[worst]} is {off[worst]:.3f} rad off (at most {RETRACE_TOLERANCE_RAD})"
            )
        self.set_output("back", reverse_trajectory(trajectory))
        return Status.SUCCESS


class ExecuteTrajectory(ActionNode):
    """Runs `trajectory` on `arm` without blocking: RUNNING while it moves, cancelled when pre-empted.

    SUCCESS when the arm reaches the end; FAILURE with the driver's reason (refused command, blocked
    motion, goal not reached). A one-sample trajectory is already there: SUCCESS at once.
    """

    INPUT_PORTS = {
        "arm": PortInformation(str, description="the arm's name"),
        "trajectory": PortInformation(JointTrajectory, description="the timed joint trajectory"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def start(self) -> ActionHandle | Status:
        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        trajectory: JointTrajectory = self.get_input("trajectory")
        if len(trajectory.times) <= 1:
            return Status.SUCCESS
        return self.arm(arm).execute(trajectory)

    def failed(self, handle: ActionHandle, status: ActionStatus) -> Status:
        return self.fail(f"arm {self.get_input('arm')}: {status.name.lower()}: {handle.reason}")
