"""Which obstacles interfere with the target's grasp, decided in the planning scene (this project's default rule).

Paper B, Sec. III: "some obstacles are very close to the target object, which will affect the direct
grasping". The paper's own test is distance and height (close and higher: its ``paper`` rule, built
elsewhere). This one asks the question the robot cares about — **can the target's grasp be executed
with this obstacle where it is?** — by checking the target's grasp candidates
(:mod:`.candidates`) in the planning scene, every perceived object in its own named group
(:func:`.motions.load_objects`):

1. Each candidate (the first ``max_candidates`` in rank order) is checked with
   :func:`.motions.check_candidate` collecting **every** blocker: each obstacle its closing volume
   (the box swept between the open pads down to the grasp depth), its pre-grasp, its straight
   approach or its lift touches, and with which link. A candidate that fails for another reason
   (out of reach, a joint jump, the table, the robot itself) is *infeasible*: moving obstacles would
   not help it, and it decides nothing.
2. If some feasible candidate has no blocker, the target can be grasped as things are: **no obstacle
   interferes** (whatever the paper's rule says about the ones close by).
3. Otherwise obstacle k **interferes** when removing it alone frees a candidate (k is that
   candidate's only blocker), or when it blocks the best-ranked feasible candidate (the grasp the
   robot would make). An obstacle that only blocks some far-down-the-list candidate that others
   block too does not: moving it would not make the grasp possible and is not what the robot would
   try first. Each verdict says why: which candidate, which part (closing volume, approach...), which link.

**Which set to move** (:meth:`InterferenceReport.must_move`): a candidate becomes executable exactly
when all its blockers are moved (away, to a spot that blocks nothing: the potential field's job),
so the smallest set that makes *some* grasp possible is the smallest blocker set over the feasible
candidates — found exactly by looking at each candidate, no set cover or greedy search needed (the
candidates are a few dozen; the sets are over them, not over subsets of obstacles). That is the
default, ``fewest``: fewest relocations, ties broken by the candidates' rank (the better grasp).
``best`` moves what blocks the best-ranked feasible candidate instead (the grasp the ranking
prefers, possibly at the price of more moves); ``all`` every interfering obstacle. Either way the
obstacles come in the order to move them: nearest the robot's base first (the arm does not reach
over one obstacle to get another), and the tree re-perceives and re-checks after each move anyway
(Fig. 7: "the robot first moves these two cups away in sequence").

Limits, stated: the transit to the pre-grasp is not part of the check (OMPL routes it through the
free space above the table); the held object during the lift is not modelled (it rises out of its
own column); the verdicts are as good as the candidate set — an obstacle that blocks every grasp the
candidates offer interferes, even if a grasp outside the set would pass it.

Frames: world (z up), metres.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from clutterbt.skills.clear_then_grasp.grasp.motions import (
    DEFAULT_PARAMS,
    CandidateCheck,
    GraspMotionParams,
    candidates_for,
    check_candidate,
    load_objects,
)
from clutterbt.skills.clear_then_grasp.types import TableEstimate
from clutterbt.skills.core.planning.kinematics import arm_chain
from clutterbt.skills.core.planning.scene import PlanningScene
from numpy.typing import NDArray

__all__ = ["POLICIES", "InterferenceReport", "ObstacleVerdict", "Policy", "find_interfering", "movable_obstacles"]

FloatArray = NDArray[np.float64]

Policy = Literal["fewest", "best", "all"]
POLICIES: tuple[Policy, ...] = ("fewest", "best", "all")
"""The ways :meth:`InterferenceReport.must_move` picks the obstacles to move (module docstring)."""


@dataclass(frozen=True)
class ObstacleVerdict:
    """Whether one obstacle interferes with the target's grasp, and why.

    Attributes:
        object_id: the obstacle's id in the estimate.
        interferes: the verdict (module docstring, step 3).
        reason: one line saying why (or why not).
        blocks: the candidates it is in the way of, each with the part and link (``top-down yaw 30:
            closing volume; approach (mico_link_finger_1)``), best-ranked first.
        frees: the candidates that become executable when it alone is removed.
        distance_to_robot_m: its position's distance from the robot's base (x-y), m: the moving order.
    """

    object_id: int
    interferes: bool
    reason: str
    blocks: tuple[str, ...] = ()
    frees: tuple[str, ...] = ()
    distance_to_robot_m: float = 0.0


@dataclass(frozen=True)
class InterferenceReport:
    """The interference check's outcome for one target.

    Attributes:
        target: the target's object id.
        graspable: a candidate can be executed with every obstacle where it is.
        free: that candidate's label ("" when none).
        verdicts: one per obstacle, in the estimate's order.
        checks: every checked candidate (rank order), with its blockers or why it is infeasible.
        rejected: the candidates' geometric rejections (:func:`.candidates.grasp_candidates`).
    """

    target: int
    graspable: bool
    free: str
    verdicts: tuple[ObstacleVerdict, ...]
    checks: tuple[CandidateCheck, ...]
    rejected: tuple[str, ...] = ()

    @property
    def feasible(self) -> tuple[CandidateCheck, ...]:
        """The checked candidates that moving obstacles could free (or that are free), rank order."""
        return tuple(c for c in self.checks if c.feasible)

    @property
    def interfering(self) -> tuple[int, ...]:
        """The ids of the interfering obstacles, in the order to move them (nearest the robot first)."""
        return self._ordered(v.object_id for v in self.verdicts if v.interferes)

    def verdict(self, object_id: int) -> ObstacleVerdict:
        """The verdict on obstacle ``object_id`` (KeyError when it is not an obstacle of this check)."""
        for v in self.verdicts:
            if v.object_id == object_id:
                return v
        raise KeyError(f"object {object_id} is not an obstacle of target {self.target}'s check")

    def must_move(self, policy: Policy = "fewest", movable: Collection[int] | None = None) -> tuple[int, ...]:
        """The obstacles to move so that the target can be grasped, in the order to move them (module docstring).

        Empty when the target is graspable already, and when no candidate is feasible (moving
        obstacles cannot help: see :attr:`checks` for why). ``movable``: the obstacles the robot can
        move (:func:`movable_obstacles`); only candidates whose blockers are all movable count, so a
        block that cannot be grasped is worked around rather than tried again and again (None:
        every obstacle is movable).
        """
        if policy not in POLICIES:
            raise ValueError(f"unknown policy {policy!r}; expected one of {', '.join(POLICIES)}")
        allowed = None if movable is None else set(movable)
        feasible = tuple(c for c in self.feasible if allowed is None or c.blocking_ids <= allowed)
        if self.graspable or not feasible:
            return ()
        if policy == "all":
            return tuple(i for i in self.interfering if allowed is None or i in allowed)
        if policy == "best":
            return self._ordered(feasible[0].blocking_ids)
        fewest = min(feasible, key=lambda c: len(c.blocking_ids))  # min keeps the first (best-ranked) of equals
        return self._ordered(fewest.blocking_ids)

    @property
    def blockers(self) -> frozenset[int]:
        """Every obstacle that blocks some feasible candidate (what might have to be moved)."""
        return frozenset().union(*(c.blocking_ids for c in self.feasible)) if self.feasible else frozenset()

    def _ordered(self, ids: Iterable[int]) -> tuple[int, ...]:
        wanted = set(ids)
        distance = {v.object_id: v.distance_to_robot_m for v in self.verdicts}
        return tuple(sorted(wanted, key=lambda i: (distance.get(i, 0.0), i)))


def _verdicts(estimate: TableEstimate, target: int, checks: tuple[CandidateCheck, ...], robot_xy: FloatArray) -> tuple[ObstacleVerdict, ...]:
    feasible = [c for c in checks if c.feasible]
    free = next((c for c in feasible if not c.blockers), None)
    best = feasible[0] if feasible else None
    verdicts: list[ObstacleVerdict] = []
    for obj in estimate.objects:
        if obj.id == target:
            continue
        distance = float(np.linalg.norm(obj.position - robot_xy))
        blocks = tuple(
            f"{c.candidate.label}: " + "; ".join(str(b) for b in c.blockers if b.object_id == obj.id) for c in feasible if obj.id in c.blocking_ids
        )
        frees = tuple(c.candidate.label for c in feasible if c.blocking_ids == {obj.id})
        if free is not None:
            reason = f"not interfering: the target can be grasped as things are ({free.candidate.label})"
            if blocks:
                reason += f"; it is in the way of {len(blocks)} other candidate(s) only"
            verdicts.append(ObstacleVerdict(obj.id, False, reason, blocks, frees, distance))
            continue
        if best is None:
            verdicts.append(ObstacleVerdict(obj.id, False, "not interfering: no grasp of the target is feasible whatever is moved", (), (), distance))
            continue
        in_best = obj.id in best.blocking_ids
        if frees:
            reason = f"interferes: removing it alone frees {frees[0]}" + (f" (and {len(frees) - 1} more)" if len(frees) > 1 else "")
            if in_best:
                reason += f"; it blocks the best grasp, {blocks[0]}"
        elif in_best:
            reason = f"interferes: it blocks the best grasp, {blocks[0]}"
        elif blocks:
            reason = f"not interfering: it blocks only candidates that others block too ({len(blocks)}), not the best one"
        else:
            reason = "not interfering: it is in no candidate's way"
        verdicts.append(ObstacleVerdict(obj.id, bool(frees) or in_best, reason, blocks, frees, distance))
    return tuple(verdicts)


def find_interfering(
    scene: PlanningScene,
    estimate: TableEstimate,
    q_start: FloatArray,
    *,
    arm: str,
    target: int | None = None,
    hand_open: Mapping[str, float] | None = None,
    params: GraspMotionParams = DEFAULT_PARAMS,
) -> InterferenceReport:
    """Check which obstacles interfere with the grasp of ``target`` (module docstring).

    Args:
        scene: the planning scene (the robot at its measured joints); its perceived obstacles are
            replaced by the estimate's objects (the target left out).
        estimate: the perceived objects.
        q_start: (J,) the arm's joints now, rad (seeds the IK).
        arm: the arm.
        target: the target's object id; None: the estimate's target.
        hand_open: the gripper's joints when open (:func:`.motions.hand_open_positions`); None: the scene's.
        params: thresholds (the candidates', the motions').

    Raises:
        ValueError: no target given and the estimate has none, or the id is not one of its objects.
    """
    chosen = estimate.target if target is None else target
    obj = next((o for o in estimate.objects if o.id == chosen), None)
    if chosen is None or obj is None:
        raise ValueError(f"interference: no target object {chosen!r} in the estimate (objects {[o.id for o in estimate.objects]})")
    model = scene.model
    chain = arm_chain(model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    candidates = candidates_for(scene, estimate, obj, chain, q0, params)
    if hand_open:
        scene.set_joint_positions(hand_open)
    load_objects(scene, estimate, leave_out=(obj.id,))
    checks = tuple(
        check_candidate(scene, arm, c, q0, chain=chain, params=params, collect_all=True) for c in candidates.candidates[: params.max_candidates]
    )
    free = next((c for c in checks if c.free), None)
    verdicts = _verdicts(estimate, obj.id, checks, model.base_pose[:2, 3])
    return InterferenceReport(obj.id, free is not None, free.candidate.label if free else "", verdicts, checks, candidates.rejected)


def movable_obstacles(
    scene: PlanningScene,
    estimate: TableEstimate,
    ids: Iterable[int],
    q_start: FloatArray,
    *,
    arm: str,
    hand_open: Mapping[str, float] | None = None,
    params: GraspMotionParams = DEFAULT_PARAMS,
) -> frozenset[int]:
    """Which of the obstacles ``ids`` the robot can pick up now: one of its grasp candidates is feasible and blocked by nothing.

    The same check as the target's (:func:`.motions.check_candidate` on the obstacle's own
    candidates, every other object, the target included, an obstacle), stopping at the first free
    candidate. An obstacle no grasp reaches (too wide for the fingers, out of reach, wedged in) is
    not movable, and :meth:`InterferenceReport.must_move` then looks for a set without it.
    """
    model = scene.model
    chain = arm_chain(model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    movable: set[int] = set()
    for object_id in ids:
        obj = next((o for o in estimate.objects if o.id == object_id), None)
        if obj is None:
            continue
        candidates = candidates_for(scene, estimate, obj, chain, q0, params)
        if hand_open:
            scene.set_joint_positions(hand_open)
        load_objects(scene, estimate, leave_out=(obj.id,))
        for candidate in candidates.candidates[: params.max_candidates]:
            if check_candidate(scene, arm, candidate, q0, chain=chain, params=params).free:
                movable.add(object_id)
                break
    return frozenset(movable)
