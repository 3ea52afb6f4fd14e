"""Two-finger grasp and relocation motions, checked in the shared planning scene, planned with OMPL and timed with Ruckig.

The scene's perceived obstacles are the estimate's objects, **one named group per object**
(``object 3``: :meth:`~clutterbt.skills.core.planning.scene.PlanningScene.add_obstacles`), so every
collision names the object it is with. The object being grasped is left out of its own approach,
closing and lift checks (the fingers straddle it; its fit between the pads is :mod:`.candidates`'
geometry) and is an obstacle of the transit to the pre-grasp.

A candidate (:func:`check_candidate`) is checked in four parts, each a list of joint states densely
interpolated (at most ``max_step_rad`` apart):

- **closing volume**: the box between the open pads from their roots to their tips
  (:meth:`.hand.HandGeometry.closing_box`), attached to the tool at the grasp pose — what the fingers
  sweep when they close; an obstacle in it would be squeezed with the target;
- **pre-grasp**: ``approach_m`` back along the approach from the grasp pose (IK, seeded at the arm's joints);
- **approach**: the straight line from the pre-grasp to the grasp pose (a Cartesian path);
- **lift**: straight up ``lift_m`` from the grasp (the held object rises out of its own column and is
  not modelled).

A collision with a perceived object is a **blocker** of the candidate (which object, which part, which
link); any other failure (IK, a joint jump, the table, the robot itself) makes the candidate infeasible
whatever is moved. :func:`plan_grasp` takes the first candidate in rank order with no blocker, plans
the transit to its pre-grasp with OMPL (the target in the scene) and times everything with Ruckig
(approach and lift at ``slow_scale``). :func:`plan_place` carries a held object to a spot on the table:
the object is a box hanging from the tool (:meth:`~clutterbt.skills.core.planning.scene.PlanningScene.attach`),
OMPL from the arm's joints to ``lower_m`` above the spot, a straight lowering (checked for the hand,
the held box left out: it goes down into a spot checked free in x-y), and after the tree's release a
straight retreat back along the grasp's approach, with the fingers open.

The gripper's joints (those in no arm group) are set to ``hand_open`` (their home: open) for the
checks of motions made with an open hand, and restored after.

Frames: world (z up), metres, radians; joint vectors in the order of ``model.arms[arm].joints``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field

import numpy as np
from clutterbt.backends.types import JointTrajectory
from clutterbt.skills.clear_then_grasp.grasp.candidates import CandidateSet, GraspCandidate, GraspParams, column_samples, grasp_candidates
from clutterbt.skills.clear_then_grasp.grasp.hand import DEFAULT_HAND, HandGeometry
from clutterbt.skills.clear_then_grasp.types import TableEstimate, TableObject
from clutterbt.skills.core.planning.commands import ArmMotion, PlanFailure
from clutterbt.skills.core.planning.kinematics import ArmChain, arm_chain, cartesian_path, linear_tool_path, solve_ik
from clutterbt.skills.core.planning.paths import thin_path
from clutterbt.skills.core.planning.scene import PAIR_SEPARATOR, PlanningScene
from clutterbt.skills.core.planning.timing import timed_motion
from numpy.typing import NDArray

__all__ = [
    "DEFAULT_PARAMS",
    "Blocker",
    "CandidateCheck",
    "GraspMotionParams",
    "GraspPlan",
    "PlacePlan",
    "candidates_for",
    "check_candidate",
    "concatenate",
    "hand_open_positions",
    "load_objects",
    "object_id",
    "object_name",
    "plan_grasp",
    "plan_place",
]

FloatArray = NDArray[np.float64]

UP: FloatArray = np.array([0.0, 0.0, 1.0])
"""World +z."""

THIN_TOL_RAD = 0.01
"""Joint-space tolerance of the thinned Cartesian paths, rad: a 10 cm straight MICO2 motion keeps 6 of its 25
waypoints and stays within 0.7 mm of the line (0.005 rad kept 14, and each via is a stop: 9 s instead of 5)."""

_OBJECT_PREFIX = "object "


@dataclass(frozen=True)
class GraspMotionParams:
    """Thresholds of the grasp and place motions (SI units).

    Attributes:
        approach_m: the pre-grasp's distance back along the approach, m: 10 cm.
        lift_m: the straight lift after the close, m: 10 cm.
        lower_m: the carry ends this far above the place pose; the lowering is straight down, m.
        retreat_m: straight back along the grasp's approach after the release, m.
        drop_m: the held object's bottom is released this far above where it stood, m.
        spot_clearance_m: another object's point this close to the held object's footprint at the
            spot makes the spot taken, m.
        step_m: Cartesian step of the straight motions, m.
        max_step_rad: joint-space spacing of the states checked along a path, rad.
        closing_shrink_m: the closing box is this much smaller on every side than the space
            between the pads and the palm, so it touches none of them, m.
        held_inset_m: the carried object's box is this much narrower on each side across the
            fingers than its points, so the pads holding it do not collide with it, m.
        max_candidates: at most this many candidates get the (IK and collision) checks.
        planner, timeout_s, seed: OMPL's (the seed also seeds IK restarts).
        slow_scale: velocity and acceleration scale of the approach, lift, lowering and retreat.
        holding_scale: the carry's (it holds the object).
        grasp: the candidates' thresholds.
        hand: the hand's geometry.
    """

    approach_m: float = 0.10
    lift_m: float = 0.10
    lower_m: float = 0.10
    retreat_m: float = 0.10
    drop_m: float = 0.005
    spot_clearance_m: float = 0.01
    step_m: float = 0.01
    max_step_rad: float = 0.02
    closing_shrink_m: float = 0.0015
    held_inset_m: float = 0.004
    max_candidates: int = 24
    planner: str = "RRTConnect"
    timeout_s: float = 1.0
    seed: int = 0
    slow_scale: float = 0.5
    holding_scale: float = 0.5
    grasp: GraspParams = field(default_factory=GraspParams)
    hand: HandGeometry = DEFAULT_HAND


DEFAULT_PARAMS = GraspMotionParams()
"""The default thresholds."""


@dataclass(frozen=True)
class Blocker:
    """One perceived object in a candidate's way.

    Attributes:
        object_id: the estimate's object id.
        part: ``closing volume``, ``pre-grasp``, ``approach`` or ``lift``.
        link: the robot link that touches it (``closing volume`` for the volume itself).
    """

    object_id: int
    part: str
    link: str

    def __str__(self) -> str:
        return f"{self.part} ({self.link})" if self.link != self.part else self.part


@dataclass(frozen=True)
class CandidateCheck:
    """What :func:`check_candidate` found for one candidate.

    Attributes:
        candidate: the candidate.
        reason: why it cannot be executed whatever obstacles are moved (IK, a joint jump, the table,
            the robot itself), or "" when only perceived objects are in its way (or nothing).
        blockers: the perceived objects in its way (every one when checked with ``collect_all``,
            else at least the first).
        q_pregrasp: (J,) the pre-grasp joints, or None.
        approach: (N, J) the thinned approach path, pre-grasp to grasp, or None.
        lift: (M, J) the thinned lift path, or None.
    """

    candidate: GraspCandidate
    reason: str = ""
    blockers: tuple[Blocker, ...] = ()
    q_pregrasp: FloatArray | None = None
    approach: FloatArray | None = None
    lift: FloatArray | None = None

    @property
    def feasible(self) -> bool:
        """True when moving the objects in its way would let it be executed (no other failure)."""
        return not self.reason and self.approach is not None

    @property
    def free(self) -> bool:
        """True when it can be executed as things are."""
        return self.feasible and not self.blockers

    @property
    def blocking_ids(self) -> frozenset[int]:
        """The ids of the objects in its way."""
        return frozenset(b.object_id for b in self.blockers)

    def describe(self) -> str:
        """One line: the label and why it cannot be executed, or what is in its way."""
        if self.reason:
            return f"{self.candidate.label}: {self.reason}"
        if self.blockers:
            return f"{self.candidate.label}: blocked by " + "; ".join(f"object {b.object_id} ({b})" for b in self.blockers)
        return f"{self.candidate.label}: free"


@dataclass(frozen=True)
class GraspPlan:
    """A planned two-finger grasp of one object.

    Attributes:
        object_id: the estimate's object id.
        candidate: the grasp (its pose, width and label).
        transit: from the arm's joints to the pre-grasp (OMPL, the target an obstacle).
        approach: straight in along the approach, to the grasp pose.
        lift: straight up ``lift_m`` after the tree closes the gripper.
        tried: the candidates tried before it, each with why it failed (geometric rejections first).
    """

    object_id: int
    candidate: GraspCandidate
    transit: ArmMotion
    approach: ArmMotion
    lift: ArmMotion
    tried: tuple[str, ...] = ()

    @property
    def width_m(self) -> float:
        """Where the closing pads should stall (the object's width across them), m."""
        return self.candidate.width_m

    @property
    def reach(self) -> JointTrajectory:
        """The transit and the approach as one trajectory (at rest at the pre-grasp)."""
        return concatenate((self.transit, self.approach)).trajectory


@dataclass(frozen=True)
class PlacePlan:
    """A planned relocation of a held object to a spot on the table.

    Attributes:
        object_id: the estimate's id of the held object.
        spot: (2,) where its footprint's centre goes, world x-y, m.
        place_pose: ``world_T_tool`` (4, 4) at the release.
        carry: from the arm's joints to ``lower_m`` above the release (OMPL, the held object a box on the tool).
        lower: straight down to the release pose.
        retreat: after the tree's release, straight back along the grasp's approach, the fingers open.
    """

    object_id: int
    spot: FloatArray
    place_pose: FloatArray
    carry: ArmMotion
    lower: ArmMotion
    retreat: ArmMotion


# ----------------------------------------------------------------------------------------------
# Small helpers (pure)
# ----------------------------------------------------------------------------------------------


def object_name(object_id: int) -> str:
    """The planning scene's name of a perceived object's obstacle group: ``object 3``."""
    return f"{_OBJECT_PREFIX}{object_id}"


def object_id(name: str) -> int | None:
    """The object id of a group name from :func:`object_name`, else None (the table, the robot...)."""
    if name.startswith(_OBJECT_PREFIX) and name[len(_OBJECT_PREFIX) :].isdigit():
        return int(name[len(_OBJECT_PREFIX) :])
    return None


def hand_open_positions(model_home: Mapping[str, float], arm_joints: Collection[str]) -> dict[str, float]:
    """The joints in no arm group (a gripper's fingers) at their home positions (open): what :func:`plan_grasp` checks an open hand with."""
    return {name: float(value) for name, value in model_home.items() if name not in arm_joints}


def concatenate(motions: tuple[ArmMotion, ...], label: str = "") -> ArmMotion:
    """One :class:`ArmMotion` of ``motions`` (each starting where the previous one ends, at rest), in order.

    Raises ValueError for no motions, different arms or joints, or a motion that does not start where the previous one ends.
    """
    if not motions:
        raise ValueError("concatenate: no motions")
    first = motions[0]
    times, positions, velocities, accelerations, paths = [first.trajectory.times], [first.trajectory.positions], [], [], [first.path]
    velocities.append(first.trajectory.velocities)
    accelerations.append(first.trajectory.accelerations)
    offset = first.trajectory.duration
    for motion in motions[1:]:
        if motion.arm != first.arm or motion.trajectory.joint_names != first.trajectory.joint_names:
            raise ValueError(f"concatenate: {motion.label!r} moves other joints than {first.label!r}")
        if float(np.max(np.abs(motion.start - positions[-1][-1]))) > 1e-6:
            raise ValueError(f"concatenate: {motion.label!r} does not start where the previous motion ends")
        trajectory = motion.trajectory
        if len(trajectory.times) > 1:
            times.append(trajectory.times[1:] + offset)
            positions.append(trajectory.positions[1:])
            velocities.append(trajectory.velocities[1:])
            accelerations.append(trajectory.accelerations[1:])
            offset += trajectory.duration
        paths.append(motion.path[1:])
    joined = JointTrajectory(
        joint_names=first.trajectory.joint_names,
        times=np.concatenate(times),
        positions=np.vstack(positions),
        velocities=np.vstack(velocities),
        accelerations=np.vstack(accelerations),
    )
    return ArmMotion(first.arm, joined, np.vstack(paths), label or "+".join(m.label for m in motions))


def _densified(path: FloatArray, max_step_rad: float) -> FloatArray:
    """``path`` (N, J) with states inserted so consecutive ones are at most ``max_step_rad`` apart per joint (the first row included)."""
    rows = [path[:1]]
    for a, b in itertools.pairwise(path):
        steps = max(1, math.ceil(float(np.max(np.abs(b - a))) / max_step_rad))
        t = np.arange(1, steps + 1)[:, None] / steps
        rows.append(a + (b - a) * t)
    return np.vstack(rows)


def _tool_name(link: str) -> str:
    return "closing volume" if link == "attached" else link


# ----------------------------------------------------------------------------------------------
# The planning scene
# ----------------------------------------------------------------------------------------------


def load_objects(scene: PlanningScene, estimate: TableEstimate, leave_out: Collection[int] = ()) -> tuple[str, ...]:
    """Make the estimate's objects the scene's perceived obstacles, one group per object (:func:`object_name`), but those in ``leave_out``.

    Replaces the scene's perceived obstacles (the workspace's fixed geometry stays); returns the names added.
    """
    scene.clear_obstacles()
    names: list[str] = []
    for obj in estimate.objects:
        if obj.id in leave_out or len(obj.points) == 0:
            continue
        scene.add_obstacles(obj.points, name=object_name(obj.id))
        names.append(object_name(obj.id))
    return tuple(names)


def _sweep(
    scene: PlanningScene, arm: str, part: str, states: FloatArray, collect_all: bool, mover_only: str | None = None
) -> tuple[str, list[Blocker]]:
    """Check ``states`` (M, J): (the first non-object collision or "", the object blockers met); ``mover_only``: only that body's contacts count."""
    blockers: list[Blocker] = []
    seen: set[tuple[int, str]] = set()
    for q in states:
        if scene.is_valid(arm, q):
            continue
        for pair in scene.collisions(arm, q):
            if PAIR_SEPARATOR not in pair:
                return f"{part}: {pair}", blockers
            mover, other = pair.split(PAIR_SEPARATOR, 1)
            if mover_only is not None and mover != mover_only:
                continue
            hit = object_id(other)
            if hit is None:
                return f"{part}: {_tool_name(mover)} touches {other}", blockers
            if (hit, mover) not in seen:
                seen.add((hit, mover))
                blockers.append(Blocker(hit, part, _tool_name(mover)))
        if blockers and not collect_all:
            return "", blockers
    return "", blockers


def check_candidate(
    scene: PlanningScene,
    arm: str,
    candidate: GraspCandidate,
    q_start: FloatArray,
    *,
    chain: ArmChain | None = None,
    params: GraspMotionParams = DEFAULT_PARAMS,
    collect_all: bool = False,
) -> CandidateCheck:
    """Check ``candidate`` in ``scene`` as it is (module docstring): its closing volume, pre-grasp, approach and lift.

    The scene's obstacles must already be loaded (:func:`load_objects`, the grasped object left out),
    the hand open. ``collect_all``: every blocker of every part (for the interference check), else stop
    at the first part with one.
    """
    model = scene.model
    chain = chain if chain is not None else arm_chain(model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    pose, approach_dir = candidate.pose, candidate.approach
    pre = pose.copy()
    pre[:3, 3] -= params.approach_m * approach_dir
    ik = solve_ik(model, arm, pre, q0, chain=chain, seed=params.seed)
    if ik.q is None:
        return CandidateCheck(candidate, "pre-grasp out of reach")
    inward = cartesian_path(model, arm, ik.q, linear_tool_path(pre, approach_dir, params.approach_m, params.step_m)[1:], chain=chain)
    if inward.path is None:
        return CandidateCheck(candidate, f"approach: {inward.reason}", q_pregrasp=ik.q)
    approach = thin_path(inward.path, THIN_TOL_RAD)
    upward = cartesian_path(model, arm, approach[-1], linear_tool_path(pose, UP, params.lift_m, params.step_m)[1:], chain=chain)
    if upward.path is None:
        return CandidateCheck(candidate, f"lift: {upward.reason}", q_pregrasp=ik.q)
    lift = thin_path(upward.path, THIN_TOL_RAD)
    blockers: list[Blocker] = []
    half, centre = params.hand.closing_box(params.closing_shrink_m)
    box_pose = np.eye(4)
    box_pose[:3, 3] = centre
    scene.attach(arm, half, box_pose)
    try:
        why, found = _sweep(scene, arm, "closing volume", approach[-1:], collect_all, mover_only="attached")  # the hand itself: the approach's
    finally:
        scene.detach()
    blockers += found
    parts = (
        ("pre-grasp", ik.q[None, :]),
        ("approach", _densified(approach, params.max_step_rad)[1:]),
        ("lift", _densified(lift, params.max_step_rad)[1:]),
    )
    for part, states in parts:
        if why or (blockers and not collect_all):
            break
        why, found = _sweep(scene, arm, part, states, collect_all)
        blockers += found
    return CandidateCheck(candidate, why, tuple(blockers), ik.q, approach, lift)


def candidates_for(
    scene: PlanningScene, estimate: TableEstimate, obj: TableObject, chain: ArmChain, q_start: FloatArray, params: GraspMotionParams = DEFAULT_PARAMS
) -> CandidateSet:
    """:func:`.candidates.grasp_candidates` of ``obj`` for the scene's robot: tilted approaches from its base, yaw signs from its tool's x at ``q_start``."""
    robot_xy = scene.model.base_pose[:2, 3]
    return grasp_candidates(obj, estimate.table_z, robot_xy, reference_x=chain.fk(q_start)[:3, 0], hand=params.hand, params=params.grasp)


def _object(estimate: TableEstimate, wanted: int) -> TableObject | None:
    return next((o for o in estimate.objects if o.id == wanted), None)


def plan_grasp(
    scene: PlanningScene,
    estimate: TableEstimate,
    target: int,
    q_start: FloatArray,
    *,
    arm: str,
    hand_open: Mapping[str, float] | None = None,
    params: GraspMotionParams = DEFAULT_PARAMS,
) -> GraspPlan | PlanFailure:
    """Plan the two-finger grasp of object ``target`` of ``estimate`` (module docstring).

    Args:
        scene: the planning scene (the robot at its measured joints); its perceived obstacles are
            replaced by the estimate's objects.
        estimate: the perceived objects.
        target: the id of the object to grasp.
        q_start: (J,) the arm's joints now, rad.
        arm: the arm (no default: the tree names it).
        hand_open: the gripper's joint positions when open (:func:`hand_open_positions`); None: the scene's.
        params: thresholds.

    Returns:
        A :class:`GraspPlan`, or a :class:`PlanFailure` whose attempts say why every candidate failed.
    """
    obj = _object(estimate, target)
    if obj is None:
        return PlanFailure(f"grasp: no object {target} in the estimate (objects {[o.id for o in estimate.objects]})")
    model = scene.model
    chain = arm_chain(model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    candidates = candidates_for(scene, estimate, obj, chain, q0, params)
    tried = list(candidates.rejected)
    if not candidates.candidates:
        return PlanFailure(f"grasp: no two-finger grasp of object {target} fits the hand ({len(tried)} rejected)", tuple(tried))
    if hand_open:
        scene.set_joint_positions(hand_open)
    load_objects(scene, estimate, leave_out=(obj.id,))
    for candidate in candidates.candidates[: params.max_candidates]:
        check = check_candidate(scene, arm, candidate, q0, chain=chain, params=params)
        if not check.free:
            tried.append(check.describe())
            continue
        assert check.q_pregrasp is not None
        assert check.approach is not None
        assert check.lift is not None
        scene.add_obstacles(obj.points, name=object_name(obj.id))  # the transit goes round the target
        try:
            if not scene.is_valid(arm, check.q_pregrasp):
                tried.append(f"{candidate.label}: pre-grasp touches the target ({', '.join(scene.collisions(arm, check.q_pregrasp)[:3])})")
                continue
            transit = scene.plan(arm, q0, check.q_pregrasp, planner=params.planner, timeout_s=params.timeout_s, seed=params.seed)
        finally:
            scene.remove_obstacles(object_name(obj.id))
        if transit.path is None:
            tried.append(f"{candidate.label}: transit {transit.reason}")
            continue
        return GraspPlan(
            object_id=obj.id,
            candidate=candidate,
            transit=timed_motion(model, arm, transit.path, "transit"),
            approach=timed_motion(model, arm, check.approach, "approach", params.slow_scale),
            lift=timed_motion(model, arm, check.lift, "lift", params.slow_scale),
            tried=tuple(tried),
        )
    return PlanFailure(f"grasp: no collision-free approach, close and lift for object {target} ({len(tried)} candidates)", tuple(tried))


def _held_box(obj: TableObject, grasp_pose: FloatArray, table_z: float, params: GraspMotionParams) -> tuple[FloatArray, FloatArray]:
    """The held object as a box in the tool frame: (half extents (3,), ``tool_T_box`` (4, 4)), from its column samples.

    ``held_inset_m`` narrower across the fingers (the tool's x) than its points: the closed pads touch
    it, and the scene checks a held box against the hand's links too (only the tool frame itself is
    rigid with it), so a box as wide as the object would collide with the pads holding it.
    """
    samples = column_samples(obj.points, table_z, cell_m=params.grasp.cell_m, step_m=params.grasp.step_m)
    local = (samples - grasp_pose[:3, 3]) @ grasp_pose[:3, :3]
    lo, hi = local.min(axis=0), local.max(axis=0)
    box = np.eye(4)
    box[:3, 3] = (lo + hi) / 2.0
    half = (hi - lo) / 2.0
    half[0] -= params.held_inset_m
    return np.maximum(half, 0.005), box


def plan_place(
    scene: PlanningScene,
    estimate: TableEstimate,
    grasp: GraspPlan,
    spot_xy: FloatArray,
    q_start: FloatArray,
    *,
    arm: str,
    hand_open: Mapping[str, float] | None = None,
    params: GraspMotionParams = DEFAULT_PARAMS,
) -> PlacePlan | PlanFailure:
    """Plan carrying the object held by ``grasp`` to ``spot_xy`` (2,) on the table, lowering it and retreating (module docstring).

    The object keeps its orientation: the tool moves by the translation that takes the object's
    footprint centre (its ``position``) to the spot, its bottom ``drop_m`` above the table.

    Args:
        scene: the planning scene (the robot at its measured joints, the gripper closed on the object).
        estimate: the perceived objects; the held one (``grasp.object_id``) is where it was grasped
            and is not an obstacle, the others are.
        grasp: the grasp that holds it.
        spot_xy: (2,) where its footprint's centre goes, world, m.
        q_start: (J,) the arm's joints now (after the lift), rad.
        arm: the arm.
        hand_open: the gripper's joints when open, for the retreat's check; None: the scene's.
        params: thresholds.
    """
    obj = _object(estimate, grasp.object_id)
    if obj is None:
        return PlanFailure(f"place: the held object {grasp.object_id} is not in the estimate")
    model = scene.model
    chain = arm_chain(model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    spot = np.asarray(spot_xy, dtype=np.float64).reshape(2)
    tag = f"place object {obj.id} at ({spot[0]:.3f}, {spot[1]:.3f})"
    shift = spot - obj.position
    footprint = obj.points[:, :2] + shift
    for other in estimate.objects:
        if other.id == obj.id or len(other.points) == 0:
            continue
        gap = float(np.min(np.linalg.norm(other.points[:, None, :2] - footprint[None, ::4], axis=2)))
        if gap < params.spot_clearance_m:
            return PlanFailure(f"{tag}: the spot is taken by object {other.id} ({gap * 1e3:.0f} mm from the object's footprint there)")
    place = grasp.candidate.pose.copy()
    place[:3, 3] += np.array([shift[0], shift[1], params.drop_m])
    above = place.copy()
    above[2, 3] += params.lower_m
    ik = solve_ik(model, arm, above, q0, chain=chain, seed=params.seed)
    if ik.q is None:
        return PlanFailure(f"{tag}: the pose {params.lower_m * 100:.0f} cm above the spot is out of reach", out_of_reach=True)
    down = cartesian_path(model, arm, ik.q, linear_tool_path(above, -UP, params.lower_m, params.step_m)[1:], chain=chain)
    if down.path is None:
        return PlanFailure(f"{tag}: lowering: {down.reason}")
    lower = thin_path(down.path, THIN_TOL_RAD)
    back = cartesian_path(model, arm, lower[-1], linear_tool_path(place, -grasp.candidate.approach, params.retreat_m, params.step_m)[1:], chain=chain)
    if back.path is None:
        return PlanFailure(f"{tag}: retreat: {back.reason}")
    retreat = thin_path(back.path, THIN_TOL_RAD)
    load_objects(scene, estimate, leave_out=(obj.id,))
    half, tool_t_box = _held_box(obj, grasp.candidate.pose, estimate.table_z, params)
    scene.attach(arm, half, tool_t_box)
    try:
        if not scene.is_valid(arm, q0):
            return PlanFailure(f"{tag}: the held object starts in collision ({', '.join(scene.collisions(arm, q0)[:3])})")
        if not scene.is_valid(arm, ik.q):
            return PlanFailure(f"{tag}: above the spot, the held object collides ({', '.join(scene.collisions(arm, ik.q)[:3])})")
        carry = scene.plan(arm, q0, ik.q, planner=params.planner, timeout_s=params.timeout_s, seed=params.seed)
    finally:
        scene.detach()
    if carry.path is None:
        return PlanFailure(f"{tag}: carry: {carry.reason}")
    why, blockers = _sweep(scene, arm, "lowering", _densified(lower, params.max_step_rad)[1:], collect_all=False)
    if why or blockers:
        return PlanFailure(f"{tag}: {why or 'lowering: ' + '; '.join(f'object {b.object_id} ({b.link})' for b in blockers)}")
    if hand_open:
        scene.set_joint_positions(hand_open)  # the retreat follows the release (the scene keeps them: planner nodes reset the joints)
    why, blockers = _sweep(scene, arm, "retreat", _densified(retreat, params.max_step_rad)[1:], collect_all=False)
    if why or blockers:
        return PlanFailure(f"{tag}: {why or 'retreat: ' + '; '.join(f'object {b.object_id} ({b.link})' for b in blockers)}")
    return PlacePlan(
        object_id=obj.id,
        spot=spot,
        place_pose=place,
        carry=timed_motion(model, arm, carry.path, "carry", params.holding_scale),
        lower=timed_motion(model, arm, lower, "lower", params.slow_scale),
        retreat=timed_motion(model, arm, retreat, "retreat", params.slow_scale),
    )
