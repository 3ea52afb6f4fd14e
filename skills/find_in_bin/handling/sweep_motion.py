"""Arm motions of a chosen sweep (paper A, Sec. IV-B): approach above the start, enter, sweep along the arc, retreat.

:func:`.sweep.choose_sweep` picks *where* to sweep; this module turns a candidate into timed
motions of the sweep arm (HIRO: ``left``, the plate on its hand):

1. approach: OMPL from the current joints to the first plate pose raised by ``clearance_m``,
   collision-checked against the table, the bin and the perceived obstacles;
2. enter: straight down onto the first pose of the arc (at the rim, on the side the sweep starts);
3. sweep: the plate's poses along the arc (:attr:`.sweep.SweepCandidate.poses`), a Cartesian path;
4. retreat: straight up by ``clearance_m`` from the last pose.

The entry, the sweep and the retreat are checked against the *static* geometry only (table, bin):
the plate is meant to push the perceived objects, so they are not obstacles there. Candidates are
tried in the order of the deciding criterion's scores, best first, until one plans
(:func:`plan_sweep_motion`).

Frames: world (z up), metres, radians.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from clutterbt.skills.core.planning.commands import ArmMotion, PlanFailure
from clutterbt.skills.core.planning.kinematics import ArmChain, arm_chain, linear_tool_path, solve_ik
from clutterbt.skills.core.planning.scene import PlanningScene
from clutterbt.skills.core.planning.timing import timed_motion
from clutterbt.skills.find_in_bin.handling.sweep import SweepCandidate, SweepChoice
from numpy.typing import NDArray

__all__ = ["SweepMotion", "SweepMotionParams", "plan_sweep_motion"]

FloatArray = NDArray[np.float64]

UP: FloatArray = np.array([0.0, 0.0, 1.0])
"""World +z."""


@dataclass(frozen=True)
class SweepMotionParams:
    """Thresholds of :func:`plan_sweep_motion`.

    Attributes:
        clearance_m: height of the approach pose above the arc's start, and of the retreat, m.
        max_candidates: most candidates tried.
        planner: OMPL planner of the approach.
        timeout_s: OMPL's budget per approach, s.
        seed: seeds IK restarts and OMPL.
        sweep_scale: velocity and acceleration scale of the sweep itself (pushing blocks).
        thin_tol_rad: joint-space tolerance of the thinned Cartesian paths, rad.
    """

    clearance_m: float = 0.06
    max_candidates: int = 6
    planner: str = "RRTConnect"
    timeout_s: float = 1.0
    seed: int = 0
    sweep_scale: float = 0.5
    thin_tol_rad: float = 0.005


@dataclass(frozen=True)
class SweepMotion:
    """The motions of one sweep.

    Attributes:
        candidate: the sweep executed.
        index: its index in the choice's candidates.
        approach, enter, sweep, retreat: the timed motions, each starting where the last ends.
        tried: candidates tried before, with why each failed.
    """

    candidate: SweepCandidate
    index: int
    approach: ArmMotion
    enter: ArmMotion
    sweep: ArmMotion
    retreat: ArmMotion
    tried: tuple[str, ...] = field(default_factory=tuple)

    @property
    def motions(self) -> tuple[ArmMotion, ...]:
        """The four motions in order."""
        return (self.approach, self.enter, self.sweep, self.retreat)


def _plan_one(
    scene: PlanningScene, cloud: FloatArray, candidate: SweepCandidate, q0: FloatArray, arm: str, chain: ArmChain, params: SweepMotionParams
) -> tuple[tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None, str]:
    poses = np.asarray(candidate.poses, dtype=np.float64)
    above = poses[0].copy()
    above[2, 3] += params.clearance_m
    ik = solve_ik(scene.model, arm, above, q0, chain=chain, seed=params.seed)
    if ik.q is None:
        return None, "approach pose out of reach"
    scene.clear_obstacles()  # entry, sweep and retreat push the objects: static geometry only
    enter, why = scene.checked_cartesian(arm, ik.q, linear_tool_path(above, UP * -1.0, params.clearance_m, 0.01)[1:], params.thin_tol_rad)
    if enter is None:
        return None, f"entry {why}"
    sweep, why = scene.checked_cartesian(arm, enter[-1], poses[1:], params.thin_tol_rad)
    if sweep is None:
        return None, f"sweep {why}"
    retreat, why = scene.checked_cartesian(arm, sweep[-1], linear_tool_path(poses[-1], UP, params.clearance_m, 0.01)[1:], params.thin_tol_rad)
    if retreat is None:
        return None, f"retreat {why}"
    scene.set_obstacles(cloud)
    if not scene.is_valid(arm, ik.q):
        return None, f"approach pose in collision ({', '.join(scene.collisions(arm, ik.q)[:3])})"
    approach = scene.plan(arm, q0, ik.q, planner=params.planner, timeout_s=params.timeout_s, seed=params.seed)
    if approach.path is None:
        return None, f"approach {approach.reason}"
    return (approach.path, enter, sweep, retreat), ""


def plan_sweep_motion(
    scene: PlanningScene,
    cloud: FloatArray,
    choice: SweepChoice,
    q_start: Sequence[float] | FloatArray,
    *,
    arm: str = "left",
    params: SweepMotionParams = SweepMotionParams(),
) -> SweepMotion | PlanFailure:
    """Timed motions for the best plannable candidate of ``choice`` (module docstring).

    Args:
        scene: the planning scene (other joints at the robot's current positions).
        cloud: (N, 3) the perceived cloud (world, m): the approach's obstacles.
        choice: the scored candidates (:func:`.sweep.choose_sweep`).
        q_start: (J,) the sweep arm's current joints, rad.
        arm: the sweep arm.
        params: thresholds.

    Returns:
        A :class:`SweepMotion`, or a :class:`PlanFailure` naming why each candidate failed.
    """
    if choice.chosen is None:
        return PlanFailure(f"sweep: nothing to sweep ({choice.reason})")
    chain = arm_chain(scene.model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    scores = np.nan_to_num(np.asarray(choice.scores, dtype=np.float64), nan=-np.inf)
    order = [choice.chosen] + [int(i) for i in np.argsort(-scores, kind="stable") if int(i) != choice.chosen and scores[int(i)] > 0.0]
    tried: list[str] = []
    for index in order[: params.max_candidates]:
        candidate = choice.candidates[index]
        plan, why = _plan_one(scene, cloud, candidate, q0, arm, chain, params)
        if plan is None:
            tried.append(f"{candidate.label}: {why}")
            continue
        approach, enter, sweep, retreat = plan
        return SweepMotion(
            candidate=candidate,
            index=index,
            approach=timed_motion(scene.model, arm, approach, "approach"),
            enter=timed_motion(scene.model, arm, enter, "enter", params.sweep_scale),
            sweep=timed_motion(scene.model, arm, sweep, "sweep", params.sweep_scale),
            retreat=timed_motion(scene.model, arm, retreat, "retreat"),
            tried=tuple(tried),
        )
    return PlanFailure(f"sweep: none of {len(tried)} candidates could be planned", tuple(tried))
