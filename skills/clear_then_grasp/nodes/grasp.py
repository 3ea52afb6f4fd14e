"""Behaviour-tree node types for paper B's grasping: ``PlanGrasp``, ``PlanPlace`` and ``FindInterfering``.

Thin wrappers over :mod:`~clutterbt.skills.clear_then_grasp.grasp` (the candidates, the motions and
the interference check are pure functions of the estimate and the planning scene). Each plans in one
tick in the run's planning scene (:class:`~clutterbt.skills.core.nodes.base.PlannerNode`) and writes
plain trajectories for ``ExecuteTrajectory``; the gripper is the core nodes' (``OpenGripper``,
``CloseGripper``, ``CheckGrasp``). Arms are named by the ``arm`` port, with no default: the tree says
which arm grasps. The gripper's joints (those in no arm group) are checked open for the motions made
with an open hand.

A grasp in a tree::

    PlanGrasp(estimate, object) -> approach, lift, width, grasp
    OpenGripper; ExecuteTrajectory(approach); CloseGripper; ExecuteTrajectory(lift); CheckGrasp(expected_width=width)
    PlanPlace(estimate, grasp, spot) -> carry, lower, retreat      (relocating an obstacle)
    ExecuteTrajectory(carry); ExecuteTrajectory(lower); OpenGripper; ExecuteTrajectory(retreat)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from clutterbt.backends.types import JointTrajectory
from clutterbt.executive.loading.ptypes import one_of
from clutterbt.skills.clear_then_grasp.types import TableEstimate
from clutterbt.skills.core.nodes.base import PlannerNode
from clutterbt.skills.core.planning.commands import PlanFailure
from py_trees.common import Status
from py_trees.ports import PortInformation

if TYPE_CHECKING:
    from clutterbt.skills.clear_then_grasp.grasp.motions import GraspMotionParams, GraspPlan

__all__ = ["RULES", "FindInterfering", "PlanGrasp", "PlanPlace"]

RULES: tuple[str, ...] = ("planning", "paper")
"""``FindInterfering``'s rules: ``planning`` (the planning-scene check, :mod:`~clutterbt.skills.clear_then_grasp.grasp.interference`)
and ``paper`` (close to the target and higher than it, :mod:`~clutterbt.skills.clear_then_grasp.obstacles.interference`)."""


class _GraspPlanner(PlannerNode):
    """What the grasp planners share: the arm check, the open hand's joints, the parameters."""

    def hand_open(self) -> dict[str, float]:
        from clutterbt.skills.clear_then_grasp.grasp.motions import hand_open_positions  # noqa: PLC0415 - loaded when used

        model = self.backend.description
        return hand_open_positions(model.home, {joint for group in model.arms.values() for joint in group.joints})

    def params(self) -> GraspMotionParams:
        from clutterbt.skills.clear_then_grasp.grasp.motions import GraspMotionParams  # noqa: PLC0415

        return GraspMotionParams(seed=int(self.get_input("seed")))

    def held_grasp(self) -> GraspPlan | str:
        """The ``grasp`` input (PlanGrasp's plan of the held object), or why it is not one."""
        from clutterbt.skills.clear_then_grasp.grasp.motions import GraspPlan  # noqa: PLC0415 - loaded when used

        grasp: Any = self.get_input("grasp")
        return grasp if isinstance(grasp, GraspPlan) else f"grasp must be PlanGrasp's grasp (a GraspPlan), got {type(grasp).__name__}"

    def failed_plan(self, failure: PlanFailure) -> Status:
        self.emit("plan_failed", reason=failure.reason, attempts=list(failure.attempts))
        return self.fail(failure.reason)


class PlanGrasp(_GraspPlanner):
    """Plans the two-finger grasp of `object` (default the estimate's target): `approach` and `lift` trajectories and the grasp `width`.

    Candidates from the object's perceived points (top-down, tilted and side approaches, yaws across
    its narrow extent, ranked), the first whose approach, closing volume and lift are collision-free
    in the planning scene (the other objects as obstacles) is taken; OMPL plans the way to its
    pre-grasp and Ruckig times it all. FAILURE with every candidate's reason when none works.
    """

    INPUT_PORTS = {
        "estimate": PortInformation(TableEstimate, description="the perceived table (the objects and the target)"),
        "object": PortInformation(int, required=False, default_value=-1, description="the id of the object to grasp (-1: the estimate's target)"),
        "arm": PortInformation(str, description="the arm that grasps"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds IK restarts and OMPL"),
    }
    OUTPUT_PORTS = {
        "approach": PortInformation(JointTrajectory, description="current joints -> pre-grasp -> straight in to the grasp (the gripper open)"),
        "lift": PortInformation(JointTrajectory, description="straight up 10 cm after the close"),
        "width": PortInformation(float, description="the object's width across the fingers: where they should stall, m"),
        "grasp": PortInformation(object, description="the GraspPlan (for PlanPlace and the log)"),
    }

    def update(self) -> Status:
        from clutterbt.skills.clear_then_grasp.grasp.motions import plan_grasp  # noqa: PLC0415 - planning loads pybullet/ompl/ruckig when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        estimate: TableEstimate = self.get_input("estimate")
        wanted = int(self.get_input("object"))
        target = estimate.target if wanted < 0 else wanted
        if target is None:
            return self.fail("no object to grasp: the estimate has no target and no object id was given")
        plan = plan_grasp(self.planning_scene(), estimate, target, self.arm_q(arm), arm=arm, hand_open=self.hand_open(), params=self.params())
        if isinstance(plan, PlanFailure):
            return self.failed_plan(plan)
        self.set_output("approach", plan.reach)
        self.set_output("lift", plan.lift.trajectory)
        self.set_output("width", plan.width_m)
        self.set_output("grasp", plan)
        candidate = plan.candidate
        self.emit(
            "grasp_plan", object=target, grasp=candidate.label, width_m=candidate.width_m, centre=candidate.centre.tolist(), tried=len(plan.tried)
        )
        self.feedback_message = f"object {target}: {candidate.label}, {candidate.width_m * 1e3:.0f} mm wide"
        return Status.SUCCESS


class PlanPlace(_GraspPlanner):
    """Plans relocating the object held by `grasp` to `spot` (x, y) on the table: `carry`, `lower` and `retreat` trajectories.

    The object keeps its orientation and is carried as a box on the tool (OMPL, the other objects as
    obstacles) to 10 cm above the spot, lowered straight down until its bottom is 5 mm above the
    table, and after the tree opens the gripper the hand retreats straight back along its approach.
    FAILURE with the reason when the spot is taken, out of reach, or no collision-free carry exists.
    """

    INPUT_PORTS = {
        "estimate": PortInformation(TableEstimate, description="the perceived table (before the grasp: the held object where it stood)"),
        "grasp": PortInformation(object, description="the GraspPlan that holds the object (PlanGrasp's grasp)"),
        "spot": PortInformation(object, description="where the object's centre goes: (x, y), world, m"),
        "arm": PortInformation(str, description="the arm holding it"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds IK restarts and OMPL"),
    }
    OUTPUT_PORTS = {
        "carry": PortInformation(JointTrajectory, description="current joints -> 10 cm above the spot, holding the object"),
        "lower": PortInformation(JointTrajectory, description="straight down to the release"),
        "retreat": PortInformation(JointTrajectory, description="after the release, straight back along the grasp's approach"),
    }

    def update(self) -> Status:
        from clutterbt.skills.clear_then_grasp.grasp.motions import plan_place  # noqa: PLC0415 - loaded when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        grasp = self.held_grasp()
        if isinstance(grasp, str):
            return self.fail(grasp)
        spot = _xy(self.get_input("spot"))
        if spot is None:
            return self.fail(f"spot must be (x, y) in metres, got {self.get_input('spot')!r}")
        estimate: TableEstimate = self.get_input("estimate")
        plan = plan_place(self.planning_scene(), estimate, grasp, spot, self.arm_q(arm), arm=arm, hand_open=self.hand_open(), params=self.params())
        if isinstance(plan, PlanFailure):
            return self.failed_plan(plan)
        self.set_output("carry", plan.carry.trajectory)
        self.set_output("lower", plan.lower.trajectory)
        self.set_output("retreat", plan.retreat.trajectory)
        self.emit("place_plan", object=plan.object_id, spot=plan.spot.tolist())
        self.feedback_message = f"object {plan.object_id} to ({plan.spot[0]:.3f}, {plan.spot[1]:.3f})"
        return Status.SUCCESS


class FindInterfering(_GraspPlanner):
    """Writes the obstacles in the way of the target's grasp: `interfering` ids in the order to move them, with `reasons`.

    Rule ``planning`` (the default): the target's grasp candidates are checked in the planning scene
    with every obstacle as its own group; an obstacle interferes when no candidate can be executed
    as things are and removing it alone frees one, or it blocks the best candidate (its approach or
    the fingers' closing volume). `select` picks which to move: ``fewest`` (the smallest set that
    frees some grasp), ``best`` (what blocks the best grasp) or ``all`` (every interfering one);
    nearest the robot first. SUCCESS with an empty list when the target can be grasped as things are.
    """

    INPUT_PORTS = {
        "estimate": PortInformation(TableEstimate, description="the perceived table (the target and the obstacles)"),
        "arm": PortInformation(str, description="the arm that would grasp"),
        "rule": PortInformation(
            one_of(*RULES),
            required=False,
            default_value="planning",
            description="planning (the planning-scene check) or paper (close and higher)",
        ),
        "select": PortInformation(str, required=False, default_value="fewest", description="which to move: fewest, best or all"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds the IK restarts"),
    }
    OUTPUT_PORTS = {
        "interfering": PortInformation(list, description="object ids to move, in order (empty: the target can be grasped)"),
        "reasons": PortInformation(list, description="why each of them interferes (same order)"),
        "first": PortInformation(int, description="the first id to move, -1 when none"),
        "report": PortInformation(object, description="the InterferenceReport: every obstacle's verdict and every candidate's check"),
    }

    def update(self) -> Status:
        from clutterbt.skills.clear_then_grasp.grasp.interference import POLICIES, find_interfering, movable_obstacles  # noqa: PLC0415 - loaded when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        rule, select = str(self.get_input("rule")), str(self.get_input("select"))
        if rule not in RULES:
            return self.fail(f"unknown rule {rule!r}: expected one of {', '.join(RULES)}")
        if select not in POLICIES:
            return self.fail(f"unknown select {select!r}: expected one of {', '.join(POLICIES)}")
        estimate: TableEstimate = self.get_input("estimate")
        if estimate.target is None:
            return self.fail("no target in the estimate: nothing to check the obstacles against")
        if rule == "paper":
            return self._paper(estimate)
        scene, q0 = self.planning_scene(), self.arm_q(arm)
        report = find_interfering(scene, estimate, q0, arm=arm, hand_open=self.hand_open(), params=self.params())
        movable = (
            movable_obstacles(scene, estimate, report.blockers, q0, arm=arm, hand_open=self.hand_open(), params=self.params())
            if not report.graspable
            else None
        )
        ids = list(report.must_move(select, movable))  # narrowed to a Policy by the check above
        if not report.graspable and not ids:
            stuck = sorted(report.blockers - (movable or frozenset()))
            why = f"the obstacles {stuck} that block it cannot be picked up" if stuck else "no candidate grasp of the target is feasible"
            self.emit("interference", target=report.target, graspable=False, move=[], verdicts={str(v.object_id): v.reason for v in report.verdicts})
            return self.fail(f"the target's grasp is blocked and moving obstacles cannot free it: {why}")
        reasons = [report.verdict(i).reason for i in ids]
        self.set_output("interfering", ids)
        self.set_output("reasons", reasons)
        self.set_output("first", ids[0] if ids else -1)
        self.set_output("report", report)
        self.emit(
            "interference",
            target=report.target,
            graspable=report.graspable,
            move=ids,
            verdicts={str(v.object_id): v.reason for v in report.verdicts},
        )
        if report.graspable:
            self.feedback_message = f"nothing in the way: {report.free}"
        elif ids:
            self.feedback_message = f"move {', '.join(map(str, ids))} ({select})"
        else:
            self.feedback_message = "no grasp of the target is feasible, whatever is moved"
        return Status.SUCCESS

    def _paper(self, estimate: TableEstimate) -> Status:
        """The paper's rule: every obstacle close to the target and higher than it, nearest first (``select`` does not apply)."""
        from clutterbt.skills.clear_then_grasp.obstacles.interference import paper_interference  # noqa: PLC0415 - loaded when used

        target = estimate.target_object
        assert target is not None  # checked by the caller
        verdicts = [v for v in paper_interference(target, estimate.obstacles) if v.interferes]
        ids = [v.obstacle for v in verdicts]
        reasons = [f"{v.gap_m * 100:.1f} cm from the target and {v.height_excess_m * 100:.1f} cm higher" for v in verdicts]
        self.set_output("interfering", ids)
        self.set_output("reasons", reasons)
        self.set_output("first", ids[0] if ids else -1)
        self.set_output("report", None)
        self.emit(
            "interference",
            target=estimate.target,
            graspable=not ids,
            move=ids,
            verdicts={str(i): r for i, r in zip(ids, reasons, strict=True)},
            rule="paper",
        )
        self.feedback_message = f"move {', '.join(map(str, ids))} (paper's rule)" if ids else "nothing close and higher (paper's rule)"
        return Status.SUCCESS


def _xy(value: Any) -> np.ndarray[Any, np.dtype[np.float64]] | None:
    """(2,) float array of an (x, y) spot, or None when ``value`` is not two finite numbers."""
    try:
        xy = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        return None
    return xy if xy.shape == (2,) and bool(np.all(np.isfinite(xy))) else None
