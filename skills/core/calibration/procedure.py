"""The calibration run on a backend: move the target through the views, capture, detect, solve.

:func:`calibrate_camera` works on any backend with an arm carrying the target and a fixed camera
(:class:`~clutterbt.backends.protocols.RobotBackend`); it reads only what a real robot has: colour
frames, the arm's measured joints and tool pose (forward kinematics), the robot's description and
the workspace. Never the simulator's ground truth.

1. One frame of the camera: its colour pinhole model, and the pose the robot believes the camera
   has (the frame's ``T_world_camera``: the workspace's nominal mount, or a previous calibration),
   used only to choose where the target should be seen, with margins.
2. A planning scene (:class:`~clutterbt.skills.core.planning.scene.PlanningScene`, ``margin_m``
   clearance): the robot, the workspace, the target's plate as a box held by the tool, and the
   objects on the table from that frame's depth (:func:`obstacle_points`: the points above the
   table, less those within :data:`SELF_FILTER_M` of the robot's links or the plate, since the
   robot sees itself; and none higher than :data:`MAX_OBJECT_HEIGHT_M`). Every later frame adds
   its points: what the arm and the plate hid at the start (measured: an object under the plate
   at home, struck by the third motion) is in the scene once a view has shown it. A frame whose
   points would put the arm where it stands in collision is the robot seeing itself (a point
   the self filter missed makes a column down to the table): its points are left out.
3. The views (:func:`.views.plan_views`); for each: a collision-free joint path
   (:meth:`PlanningScene.plan`), timed (:func:`~clutterbt.skills.core.planning.timing.timed_motion`
   at ``speed_scale``), executed and waited for through the backend's clock, ``settle_s`` of
   stillness, then a capture, the measured tool pose, and the target's detection
   (:func:`.detect.detect_target`). A view whose motion cannot be planned, or whose target is not
   detected well, is recorded with its reason and skipped. At the end the arm goes back to where it started.
4. :func:`.handeye.solve_eye_to_hand` on the views kept.

Raises :class:`~.handeye.CalibrationError` (one line: what is missing and what to change) when no
view can be planned, too few are usable, the motion is degenerate, or the arm fails.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from clutterbt.backends.calibration_target import CharucoTarget
from clutterbt.backends.protocols import Arm, RobotBackend
from clutterbt.backends.robot_model import RobotModel, forward_kinematics, parse_urdf
from clutterbt.backends.types import ActionStatus, RGBDFrame
from clutterbt.skills.core.planning.scene import PlanningScene
from clutterbt.skills.core.planning.timing import timed_motion
from numpy.typing import NDArray

from .detect import DetectionParams, detect_target
from .handeye import CalibrationError, EyeToHandSolution, HandEyeView, solve_eye_to_hand
from .views import ViewParams, plan_views

__all__ = ["MAX_OBJECT_HEIGHT_M", "SELF_FILTER_M", "CalibrationRun", "CalibrationSettings", "ViewRecord", "calibrate_camera", "obstacle_points"]

FloatArray = NDArray[np.float64]

SELF_FILTER_M = 0.12
"""Depth points this close to a segment between two of the robot's link frames, or to the plate, are the robot's own, m
(the links' radius, ~4 cm for the MICO2, plus what a camera believed 2 degrees and 15 mm off displaces them by)."""

MAX_OBJECT_HEIGHT_M = 0.3
"""Depth points higher than this above the table are not loose objects (they are the robot or the target it holds), m."""


@dataclass(frozen=True)
class CalibrationSettings:
    """How the calibration run moves and what it accepts.

    Attributes:
        n_views: views planned.
        seed: seeds the views drawn and the planner.
        speed_scale: fraction of the joints' velocity and acceleration limits for the motions.
        settle_s: time to wait, still, before each capture, s.
        step_s: the clock step the run advances by while a motion runs, s.
        plan_timeout_s: planning time per motion, s.
        margin_m: the planning scene's clearance from the table and the objects on it, m.
        detection: when a view's detection is kept.
        views: what makes a good view.
        method: the closed form's method (:data:`.handeye.METHODS`).
        refine: refine on the reprojection error.
    """

    n_views: int = 12
    seed: int = 0
    speed_scale: float = 0.5
    settle_s: float = 0.5
    step_s: float = 0.05
    plan_timeout_s: float = 2.0
    margin_m: float = 0.02
    detection: DetectionParams = field(default_factory=DetectionParams)
    views: ViewParams = field(default_factory=ViewParams)
    method: str = "park"
    refine: bool = True


@dataclass(frozen=True)
class ViewRecord:
    """What happened at one planned view.

    Attributes:
        index: the view's number, from 0, in visiting order.
        q: (J,) the joint positions measured at capture (or planned, when it was not reached), rad.
        reason: why the view was not used ("" when it was).
        corners: corners detected (0 when none).
        detection_rms_px: the board pose's own reprojection RMS (NaN when not detected), pixels.
        view_angle_deg: the board's angle to the line of sight (NaN when not detected), degrees.
        stamp: the frame's stamp, s (NaN when no frame was taken).
    """

    index: int
    q: FloatArray
    reason: str
    corners: int = 0
    detection_rms_px: float = math.nan
    view_angle_deg: float = math.nan
    stamp: float = math.nan


@dataclass(frozen=True)
class CalibrationRun:
    """A finished calibration run.

    Attributes:
        camera: the camera calibrated.
        arm: the arm that carried the target.
        solution: the eye-to-hand solution (views numbered as :attr:`views` used ones, in order).
        believed_T_world_camera: 4x4 the pose the camera's frames carried before (nominal or a previous calibration).
        records: every planned view, used or not.
        view_records: the records of the views given to the solver, in its order (``solution.used`` indexes these).
        settings: what the run was asked to do.
        clock_s: the backend's clock at the end, s.
    """

    camera: str
    arm: str
    solution: EyeToHandSolution
    believed_T_world_camera: FloatArray  # noqa: N815 - frame names are capitalised
    records: tuple[ViewRecord, ...]
    view_records: tuple[ViewRecord, ...]
    settings: CalibrationSettings
    clock_s: float

    def summary(self) -> dict[str, Any]:
        """JSON-able residuals: overall RMS and one entry per view (used, rejected as outlier, or refused), for the calibration file."""
        solution = self.solution
        residual_of = dict(zip(solution.used, solution.residuals, strict=True))
        outlier_of = dict(solution.rejected)
        views: list[dict[str, Any]] = []
        for k, record in enumerate(self.view_records):
            entry: dict[str, Any] = {"view": record.index, "corners": record.corners, "detection_rms_px": round(record.detection_rms_px, 4)}
            if k in residual_of:
                r = residual_of[k]
                entry.update(
                    reprojection_rms_px=round(r.reprojection_rms_px, 4), position_mm=round(r.position_mm, 3), rotation_deg=round(r.rotation_deg, 4)
                )
            else:
                entry["rejected"] = outlier_of.get(k, "not used")
            views.append(entry)
        views += [{"view": r.index, "rejected": r.reason} for r in self.records if r.reason]
        views.sort(key=lambda e: int(e["view"]))
        return {
            "reprojection_rms_px": round(solution.reprojection_rms_px, 4),
            "position_rms_mm": round(solution.position_rms_mm, 3),
            "rotation_rms_deg": round(solution.rotation_rms_deg, 4),
            "views_used": len(solution.used),
            "views_planned": len(self.records),
            "rotation_spread_deg": [round(float(v), 2) for v in solution.spread_deg],
            "views": views,
        }


def obstacle_points(
    frame: RGBDFrame,
    model: RobotModel,
    joint_positions: Mapping[str, float],
    table_top_z: float,
    tool_frame: str,
    target: CharucoTarget,
    *,
    clearance_m: float = 0.015,
    self_filter_m: float = SELF_FILTER_M,
    max_height_m: float = MAX_OBJECT_HEIGHT_M,
) -> FloatArray:
    """The frame's points (N, 3) world, m, that are objects: ``clearance_m`` to ``max_height_m`` above the table and not the robot's own.

    The table is the plane fitted to the points within 5 cm of ``table_top_z`` (least squares, twice,
    keeping those within 1 cm of the first fit): a camera whose believed pose is a degree off sees
    the table tilted by as much, 1 cm over 60 cm. A point is the robot's own when it lies within
    ``self_filter_m`` of a segment joining a link's frame to its parent's (forward kinematics at
    ``joint_positions``), or of the target's plate on ``tool_frame``.
    """
    points, _ = frame.points_world()
    above = points[:, 2] - _table_height(points, table_top_z)
    points = points[(above > clearance_m) & (above < max_height_m)]
    if len(points) == 0:
        return points
    tree = parse_urdf(model.urdf_path)
    origin = {link: (model.base_pose @ forward_kinematics(model, joint_positions, link))[:3, 3] for link in tree.links}
    keep = np.ones(len(points), dtype=bool)
    for link, joint in tree.parent_joint.items():
        a, b = origin[joint.parent], origin[link]
        span = b - a
        length = float(span @ span)
        t = np.clip(((points - a) @ span) / length, 0.0, 1.0) if length > 0.0 else np.zeros(len(points))
        keep &= np.linalg.norm(points - (a + t[:, None] * span), axis=1) > self_filter_m
    plate = model.base_pose @ forward_kinematics(model, joint_positions, tool_frame) @ target.T_tool_plate
    local = (points - plate[:3, 3]) @ plate[:3, :3]
    half = np.asarray(target.plate_size_m) / 2.0 + self_filter_m
    keep &= ~np.all(np.abs(local) <= half, axis=1)
    return points[keep]


def _table_height(points: FloatArray, table_top_z: float) -> FloatArray:
    """The fitted table plane's height (N,) m under each of ``points`` (N, 3) (see :func:`obstacle_points`); ``table_top_z`` when too few points are near it."""
    near = points[np.abs(points[:, 2] - table_top_z) < 0.05]
    plane = np.array([0.0, 0.0, table_top_z])
    for tolerance in (0.05, 0.01):
        near = near[np.abs(near @ np.array([plane[0], plane[1], 0.0]) + plane[2] - near[:, 2]) < tolerance]
        if len(near) < 100:
            break
        design = np.column_stack([near[:, 0], near[:, 1], np.ones(len(near))])
        plane = np.linalg.lstsq(design, near[:, 2], rcond=None)[0]
    heights: FloatArray = points[:, 0] * plane[0] + points[:, 1] * plane[1] + plane[2]
    return heights


def calibrate_camera(
    backend: RobotBackend,
    camera: str,
    arm: str,
    target: CharucoTarget,
    settings: CalibrationSettings | None = None,
    progress: Callable[[str], None] | None = None,
) -> CalibrationRun:
    """Calibrate the fixed camera ``camera`` with the target carried by ``arm`` (see the module docstring).

    Args:
        backend: the robot.
        camera: a key of ``backend.cameras``, a fixed camera of ``backend.workspace``.
        arm: a key of ``backend.arms``: the arm whose tool holds ``target``.
        target: the target on the tool (its ``T_tool_target`` is the mounting's nominal pose).
        settings: how to move, what to accept.
        progress: called with one line per step (for a command's output).

    Raises:
        CalibrationError: an unknown or carried camera, an unknown arm, no view planned, too few
            usable views, a degenerate motion, or an arm that fails to move.
    """
    settings = settings or CalibrationSettings()
    say = progress or (lambda _line: None)
    if camera not in backend.cameras:
        raise CalibrationError(f"no camera {camera!r} (cameras: {', '.join(sorted(backend.cameras)) or 'none'})")
    if arm not in backend.arms:
        raise CalibrationError(f"no arm {arm!r} (arms: {', '.join(sorted(backend.arms)) or 'none'})")
    mounts = {m.name: m for m in backend.workspace.cameras}
    if camera in mounts and not mounts[camera].fixed:
        raise CalibrationError(f"camera {camera!r} is carried by link {mounts[camera].link!r}: eye-to-hand calibration is for a fixed camera")
    model, the_arm, the_camera = backend.description, backend.arms[arm], backend.cameras[camera]
    first = the_camera.capture()
    intrinsics = first.rgb_intrinsics or first.intrinsics
    believed = np.asarray(first.T_world_camera, dtype=np.float64)
    joints = {name: q for a in backend.arms.values() for name, q in a.state().as_dict().items()}
    start = the_arm.state().positions.copy()
    scene = PlanningScene.create(model, backend.workspace, margin_m=settings.margin_m, joint_positions=joints)
    try:
        sx, sy, sz = target.plate_size_m
        scene.attach(arm, np.array([sx / 2.0, sy / 2.0, sz / 2.0]), target.T_tool_plate)
        seen = [obstacle_points(first, model, joints, backend.workspace.table.top_z, the_arm.tool_frame, target)]
        boxes = scene.set_obstacles(seen[0])
        say(f"planning scene: {boxes} obstacle boxes from {len(seen[0])} depth points above the table")
        planned = plan_views(
            scene, arm, start, believed, intrinsics, target, settings.n_views, seed=settings.seed, params=settings.views, joint_positions=joints
        )
        if not planned:
            raise CalibrationError(
                f"no arm configuration shows the target to camera {camera!r} from {settings.views.min_distance_m:g}-{settings.views.max_distance_m:g} m "
                f"within {settings.views.max_view_angle_deg:g} deg: is the camera where the workspace says, and within the arm's reach?"
            )
        say(f"{len(planned)} views planned")
        records: list[ViewRecord] = []
        used_records: list[ViewRecord] = []
        views: list[HandEyeView] = []
        here = start
        for k, view in enumerate(planned):
            plan = scene.plan(arm, here, view.q, timeout_s=settings.plan_timeout_s, seed=settings.seed + k)
            if plan.path is None:
                records.append(ViewRecord(k, view.q, f"no collision-free path: {plan.reason}"))
                say(f"view {k + 1}/{len(planned)}: skipped (no collision-free path: {plan.reason})")
                continue
            trouble = _wait_path(backend, the_arm, plan.path, settings)
            if trouble:
                raise CalibrationError(f"view {k + 1}: {trouble}")
            here = the_arm.state().positions.copy()
            frame = the_camera.capture()
            tool = np.asarray(the_arm.tool_pose(), dtype=np.float64)
            joints.update(the_arm.state().as_dict())
            seen.append(obstacle_points(frame, model, joints, backend.workspace.table.top_z, the_arm.tool_frame, target))
            scene.set_obstacles(np.concatenate(seen))
            if not scene.is_valid(arm, here):
                say(
                    f"view {k + 1}: its depth points would put the arm in collision where it stands ({', '.join(scene.collisions(arm, here)[:2])}): left out"
                )
                seen.pop()
                scene.set_obstacles(np.concatenate(seen))
            found = detect_target(frame.rgb, intrinsics, target, settings.detection)
            if found.detection is None:
                records.append(ViewRecord(k, here, found.reason, stamp=frame.stamp))
                say(f"view {k + 1}/{len(planned)}: refused ({found.reason})")
                continue
            d = found.detection
            record = ViewRecord(k, here, "", len(d.ids), d.rms_px, d.view_angle_deg, frame.stamp)
            records.append(record)
            used_records.append(record)
            views.append(HandEyeView(tool, d.T_camera_target, d.image_points, d.target_points))
            say(f"view {k + 1}/{len(planned)}: {len(d.ids)} corners, {d.rms_px:.2f} px, {d.view_angle_deg:.0f} deg to the line of sight")
        back = scene.plan(arm, here, start, timeout_s=settings.plan_timeout_s, seed=settings.seed)
        if back.path is not None:
            trouble = _wait_path(backend, the_arm, back.path, settings)
            say("back at the start" if not trouble else f"could not go back to the start: {trouble}")
        else:
            say(f"could not plan back to the start: {back.reason}")
    finally:
        scene.close()
    solution = solve_eye_to_hand(views, intrinsics, method=settings.method, refine=settings.refine)
    return CalibrationRun(camera, arm, solution, believed, tuple(records), tuple(used_records), settings, backend.now())


def _wait_path(backend: RobotBackend, arm: Arm, path: FloatArray, settings: CalibrationSettings) -> str:
    """Time ``path`` (N, J), execute it and wait (plus ``settle_s``); "" or why it failed."""
    trajectory = timed_motion(backend.description, arm.name, path, label="calibration view", scale=settings.speed_scale).trajectory
    handle = arm.execute(trajectory)
    deadline = backend.now() + trajectory.duration + 10.0
    while not handle.status().done:
        if backend.now() > deadline:
            handle.cancel()
            return f"the motion did not end within {trajectory.duration + 10.0:.1f} s"
        backend.advance(settings.step_s)
    if handle.status() is not ActionStatus.SUCCEEDED:
        return f"the motion {handle.status().value}: {handle.reason}"
    backend.advance(settings.settle_s)
    return ""
