"""Node types that move an arm, whatever the task: ``ExecuteTrajectory`` and ``PlanHome``.

``ExecuteTrajectory`` runs a timed joint trajectory without blocking (an :class:`~.base.ActionNode`);
``PlanHome`` plans a collision-free way back to the arm's home pose in the run's planning scene.
"""

from __future__ import annotations

import numpy as np
from clutterbt.backends.protocols import ActionHandle
from clutterbt.backends.types import ActionStatus, JointTrajectory
from clutterbt.skills.core.nodes.base import ActionNode, PlannerNode
from py_trees.common import Status
from py_trees.ports import PortInformation

__all__ = ["ExecuteTrajectory", "PlanHome"]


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
