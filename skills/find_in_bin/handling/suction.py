"""Suction lift planning (paper A, Sec. IV-A): a normal-aligned nozzle pose, a fixed yaw set, approach, descent, lift.

"The most important condition for a successful lift is that the tip of the suction nozzle is aligned
to the normal of the surface to be lifted. Since there remains an unconstrained degree of freedom
around the normal, we prepare a fixed set of angles for that d.o.f. in advance, and test them by
checking if a collision-free hand motion is generated."

:func:`plan_suction` does exactly that for one estimated object:

1. Surfaces: the object's *planar* surfaces, un-occluded first, then the most upward-facing and the
   largest (a suction cup seals on a flat face; the 30 mm cylinders' curved sides do not seal).
2. Contact point: the centre of the surface's accepted shape fit (its outline's centroid), else the
   centroid of its points — the point farthest from the edges that perception can name (the
   nozzle must be clear of the face's edges to seal).
3. Nozzle pose: the tool frame's +z (out of the nozzle) along the surface's inward normal (-n), its
   x axis the world x projected on the surface, turned by each angle of ``yaw_deg`` about the normal.
   When no yaw of the aligned pose works, the same yaws with the axis tilted ``tilt_deg`` (10 deg)
   from the normal towards the robot, then towards the container's axis when the planning scene's
   workspace has a container (:func:`approach_axes`): beyond
   the paper, which only aligns. Measured: most failed lifts were an aligned pre-contact pose out
   of HIRO's reach or in the neighbours' columns, and a cup's lip seals up to ~15 deg off normal.
4. For each (surface, yaw): IK of the pre-contact pose ``approach_m`` out along the normal (seeded at
   the arm's current joints, then random restarts); a straight descent along -n to ``press_m`` past
   the surface (the cup compresses on contact); a straight lift up (world +z) by ``lift_m``; each
   Cartesian segment densely checked in the planning scene. The obstacles are the estimate's cloud
   with the target object's own points excluded (the nozzle must touch it); the held object is not
   modelled during the short vertical lift (it rises out of its own footprint).
5. The first candidate whose three segments are all valid is joint-space planned from the current
   joints (OMPL, :func:`.motion.plan_joint_path`), and all three are timed by Ruckig
   (:func:`.timing.time_path`; descent and lift slower, ``slow_scale``).

Frames: world (z up), metres, radians; joint vectors in the order of ``model.arms[arm].joints``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from clutterbt.skills.core.planning.commands import ArmMotion, PlanFailure
from clutterbt.skills.core.planning.kinematics import ArmChain, arm_chain, linear_tool_path, solve_ik
from clutterbt.skills.core.planning.scene import PlanningScene
from clutterbt.skills.core.planning.timing import timed_motion
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate, SurfaceIdentity
from numpy.typing import NDArray

__all__ = ["SuctionParams", "SuctionPlan", "approach_axes", "contact_point", "nozzle_column", "nozzle_pose", "plan_suction", "suction_surfaces"]

FloatArray = NDArray[np.float64]

THIN_TOL_RAD = 0.005
"""Joint-space tolerance of the thinned Cartesian paths, rad (about 2 mm at the tool for HIRO's reach)."""


@dataclass(frozen=True)
class SuctionParams:
    """Thresholds of :func:`plan_suction` (SI units).

    Attributes:
        yaw_deg: the fixed set of angles about the surface normal, tried in order, deg (paper: "a
            fixed set of angles"; 8 x 45 deg here).
        tilt_deg: after every yaw of the normal-aligned approach has failed, the approach axis is
            tilted by this much from the normal, towards the robot and then towards the bin's axis,
            and the yaws are tried again, deg: 10 (a suction cup's lip seals up to ~15 deg off the
            normal; the sim models that limit). Empty: aligned only, as the paper.
        approach_m: pre-contact distance out along the normal, m: 6 cm.
        press_m: how far past the detected surface the descent ends, m: 3 mm (depth noise is ~2 mm;
            the cup must touch to seal).
        lift_m: the lift "a little" before the pressure check, m: 4 cm.
        clear_m: the rise after the check, out of the pile, m: 8 cm.
        step_m: Cartesian step of the descent and lift, m.
        clear_radius_m: around the descent axis, cloud points no higher than the contact are not
            obstacles (:func:`nozzle_column`): the nozzle's 10 mm radius plus the scene's 5 mm
            margin and half a 1 cm obstacle cell, m: 2 cm.
        max_surfaces: most surfaces of the object tried.
        min_upward: surfaces whose normal's z component is below this are not tried (the nozzle
            cannot reach under an object): cos 80 deg.
        planner: OMPL planner of the approach.
        timeout_s: OMPL's time budget for the approach, s.
        seed: seeds IK restarts and OMPL.
        slow_scale: velocity and acceleration scale of the descent and lift (a gentle contact).
    """

    yaw_deg: tuple[float, ...] = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)
    tilt_deg: tuple[float, ...] = (10.0,)
    approach_m: float = 0.06
    press_m: float = 0.003
    lift_m: float = 0.04
    clear_m: float = 0.08
    step_m: float = 0.01
    clear_radius_m: float = 0.02
    max_surfaces: int = 3
    min_upward: float = math.cos(math.radians(80.0))
    planner: str = "RRTConnect"
    timeout_s: float = 1.0
    seed: int = 0
    slow_scale: float = 0.3


@dataclass(frozen=True)
class SuctionPlan:
    """A planned suction lift of one object.

    Attributes:
        object_id: the estimate's object id.
        surface: the surface the nozzle seals on.
        contact_pose: ``world_T_tool`` 4x4 at the end of the descent.
        yaw_deg: the angle about the normal that worked.
        axis: how the nozzle axis met the surface: ``aligned`` (the inward normal) or ``tilted 10
            deg towards the robot`` / ``... the bin axis`` (:func:`approach_axes`).
        approach: from the current joints to the pre-contact pose (joint space, collision-free).
        descend: straight along -normal to the contact.
        lift: straight up by ``lift_m``.
        clear: further straight up by ``clear_m`` after the seal check, so the object leaves the pile
            vertically before any sideways motion drags it through its neighbours.
        tried: the candidates tried before this one, each with why it failed.
    """

    object_id: int
    surface: SurfaceIdentity
    contact_pose: FloatArray
    yaw_deg: float
    approach: ArmMotion
    descend: ArmMotion
    lift: ArmMotion
    clear: ArmMotion
    tried: tuple[str, ...] = field(default_factory=tuple)
    axis: str = "aligned"


def suction_surfaces(obj: ObjectEstimate, params: SuctionParams = SuctionParams()) -> list[SurfaceIdentity]:
    """The object's surfaces worth trying, best first (module docstring, step 1)."""
    planar = [s for s in obj.surfaces if s.surface.kind == "plane" and float(s.surface.normal[2]) >= params.min_upward]
    planar.sort(key=lambda s: (s.occluded, -float(s.surface.normal[2]) * math.sqrt(len(s.surface.points))))
    return planar[: params.max_surfaces]


def contact_point(surface: SurfaceIdentity) -> FloatArray:
    """(3,) world m: the centre of the accepted fit's outline, projected on the surface's plane; else its points' centroid."""
    centroid = np.asarray(surface.surface.centroid, dtype=np.float64)
    if surface.fit is None or len(surface.fit.outline) < 3:
        return centroid
    centre = np.asarray(surface.fit.outline, dtype=np.float64).mean(axis=0)
    normal = np.asarray(surface.surface.normal, dtype=np.float64)
    out: FloatArray = centre - float((centre - centroid) @ normal) * normal
    return out


def nozzle_column(cloud: FloatArray, point: FloatArray, normal: FloatArray, params: SuctionParams = SuctionParams()) -> FloatArray:
    """The cloud's points (K, 3) the descent onto ``point`` may touch: near its axis, no higher than the contact.

    Near: within ``clear_radius_m`` of the descent axis; no higher: at most ``press_m`` out along the
    normal. They are the target's own unsegmented edge pixels (or what the cup presses on); anything higher on
    the axis would really be hit, and stays an obstacle.
    """
    pts = np.asarray(cloud, dtype=np.float64).reshape(-1, 3)
    n = np.asarray(normal, dtype=np.float64) / float(np.linalg.norm(normal))
    rel = pts - np.asarray(point, dtype=np.float64)
    along = rel @ n
    radial = np.linalg.norm(rel - np.outer(along, n), axis=1)
    out: FloatArray = pts[(radial <= params.clear_radius_m) & (along <= params.press_m)]
    return out


def nozzle_pose(point: FloatArray, normal: FloatArray, yaw_rad: float) -> FloatArray:
    """``world_T_tool`` 4x4 with the tool at ``point`` (3,), its +z along ``-normal`` and turned by ``yaw_rad`` about it.

    The yaw reference is the world x axis projected on the surface (world y where x is nearly normal).
    """
    z = -np.asarray(normal, dtype=np.float64) / float(np.linalg.norm(normal))
    ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x0 = ref - float(ref @ z) * z
    x0 /= float(np.linalg.norm(x0))
    y0 = np.cross(z, x0)
    x = math.cos(yaw_rad) * x0 + math.sin(yaw_rad) * y0
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, np.cross(z, x), z, point
    return pose


def approach_axes(point: FloatArray, normal: FloatArray, towards: Sequence[FloatArray], tilt_deg: Sequence[float]) -> list[tuple[str, FloatArray]]:
    """The approach axes to try at ``point`` (3,): the surface ``normal`` (3,), then tilted towards each of ``towards``.

    An axis points out of the surface, from the contact to where the arm comes from. Each tilted
    axis turns the normal by each angle of ``tilt_deg`` (deg) in the plane of the normal and the
    direction to a target point (3,) of ``towards`` (the robot's base, a point on the bin's axis),
    so the arm's side of the nozzle leans towards the target; a target straight along the normal
    gives no tilted axis. Returns (label, unit axis) pairs, the normal first.
    """
    n = np.asarray(normal, dtype=np.float64) / float(np.linalg.norm(normal))
    axes: list[tuple[str, FloatArray]] = [("aligned", n)]
    for name, target in zip(("robot", "bin axis"), towards, strict=False):
        d = np.asarray(target, dtype=np.float64) - np.asarray(point, dtype=np.float64)
        d -= float(d @ n) * n
        length = float(np.linalg.norm(d))
        if length < 1e-6:
            continue
        d /= length
        for tilt in tilt_deg:
            t = math.radians(tilt)
            axes.append((f"tilted {tilt:g} deg towards the {name}", math.cos(t) * n + math.sin(t) * d))
    return axes


def _straight(
    scene: PlanningScene, arm: str, chain: ArmChain, q: FloatArray, direction: FloatArray, distance: float, step: float
) -> tuple[FloatArray | None, str]:
    return scene.checked_cartesian(arm, q, linear_tool_path(chain.fk(q), direction, distance, step)[1:], THIN_TOL_RAD)


def plan_suction(
    scene: PlanningScene,
    estimate: SceneEstimate,
    obj: ObjectEstimate,
    q_start: Sequence[float] | FloatArray,
    *,
    arm: str = "right",
    params: SuctionParams = SuctionParams(),
) -> SuctionPlan | PlanFailure:
    """Plan the suction lift of ``obj`` (module docstring); the scene's obstacles are reset from ``estimate``.

    Args:
        scene: the planning scene (its other joints at the robot's current positions); its
            workspace's container, if any, is the bin whose axis a tilted approach leans towards.
        estimate: the perception result the object comes from (its cloud is the obstacles).
        obj: the object to lift.
        q_start: (J,) the arm's current joints, rad.
        arm: the suction arm (HIRO: ``right``).
        params: thresholds.

    Returns:
        A :class:`SuctionPlan`, or a :class:`PlanFailure` whose reason names the object and why
        every candidate failed.
    """
    model = scene.model
    chain = arm_chain(model, arm)
    q0 = np.asarray(q_start, dtype=np.float64).reshape(chain.dof)
    tried: list[str] = []
    surfaces = suction_surfaces(obj, params)
    if not surfaces:
        return PlanFailure(f"suction: object {obj.id} shows no flat upward surface to seal on")
    own = np.concatenate([s.surface.points for s in obj.surfaces], axis=0)
    container = scene.workspace.container  # the bin's axis at its rim, when there is a bin
    towards = [model.base_pose[:3, 3]] + ([np.array([*container.center_xy, container.rim_z])] if container is not None else [])
    for surface in surfaces:
        point = contact_point(surface)
        surface_normal = np.asarray(surface.surface.normal, dtype=np.float64)
        # the column the nozzle descends through is the aligned one's: a 10 deg tilt stays within its 2 cm radius
        scene.set_obstacles(estimate.cloud, exclude=np.concatenate([own, nozzle_column(estimate.cloud, point, surface_normal, params)]))
        for label, normal in approach_axes(point, surface_normal, towards, params.tilt_deg):
            for k, yaw in enumerate(params.yaw_deg):
                tag = f"surface {surface.surface.id} yaw {yaw:g}" + ("" if label == "aligned" else f" {label}")
                contact = nozzle_pose(point - params.press_m * normal, normal, math.radians(yaw))
                pre = contact.copy()
                pre[:3, 3] += (params.approach_m + params.press_m) * normal
                ik = solve_ik(model, arm, pre, q0, chain=chain, seed=params.seed + k)
                if ik.q is None:
                    tried.append(f"{tag}: pre-contact pose out of reach")
                    continue
                if not scene.is_valid(arm, ik.q):
                    tried.append(f"{tag}: pre-contact pose in collision ({', '.join(scene.collisions(arm, ik.q)[:3])})")
                    continue
                descend, why = _straight(scene, arm, chain, ik.q, -normal, params.approach_m + params.press_m, params.step_m)
                if descend is None:
                    tried.append(f"{tag}: descent {why}")
                    continue
                lift, why = _straight(scene, arm, chain, descend[-1], np.array([0.0, 0.0, 1.0]), params.lift_m, params.step_m)
                if lift is None:
                    tried.append(f"{tag}: lift {why}")
                    continue
                clear, why = _straight(scene, arm, chain, lift[-1], np.array([0.0, 0.0, 1.0]), params.clear_m, params.step_m)
                if clear is None:
                    tried.append(f"{tag}: rise out of the pile {why}")
                    continue
                approach = scene.plan(arm, q0, ik.q, planner=params.planner, timeout_s=params.timeout_s, seed=params.seed)
                if approach.path is None:
                    tried.append(f"{tag}: approach {approach.reason}")
                    continue
                return SuctionPlan(
                    object_id=obj.id,
                    surface=surface,
                    contact_pose=contact,
                    yaw_deg=yaw,
                    approach=timed_motion(model, arm, approach.path, "approach"),
                    descend=timed_motion(model, arm, descend, "descend", params.slow_scale),
                    lift=timed_motion(model, arm, lift, "lift", params.slow_scale),
                    clear=timed_motion(model, arm, clear, "clear", params.slow_scale),
                    tried=tuple(tried),
                    axis=label,
                )
    return PlanFailure(f"suction: no collision-free approach, descent and lift for object {obj.id} ({len(tried)} candidates)", tuple(tried))
