"""Behaviour-tree node types for paper A's handling (Sec. IV): suction, sweep and put-aside planning, the held-object check.

Thin wrappers over :mod:`~clutterbt.skills.find_in_bin.handling` (suction, sweep, put-aside and
presentation planning, the baseline's liftability order) and the held-object perception. Planning
nodes compute in one tick (a plan takes tens to hundreds of ms of CPU, no waiting) in the run's
planning scene (:class:`~clutterbt.skills.core.nodes.base.PlannerNode`) and write plain trajectories
to the blackboard, which ``ExecuteTrajectory`` runs. ``VerifyHeld`` moves the arm itself (an
:class:`~clutterbt.skills.core.nodes.base.ActionNode`) and cancels its motion when pre-empted.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from clutterbt.backends.protocols import ActionHandle
from clutterbt.backends.types import ActionStatus, JointTrajectory, RGBDFrame
from clutterbt.executive.runlog import verbatim
from clutterbt.skills.core.nodes.base import ActionNode, PlannerNode
from clutterbt.skills.core.nodes.suction import SEALED_BELOW_KPA
from clutterbt.skills.core.perception.frames import checked_capture
from clutterbt.skills.core.planning.commands import PlanFailure
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from py_trees.common import Status
from py_trees.ports import PortInformation

if TYPE_CHECKING:
    from clutterbt.skills.find_in_bin.perception.held import HeldView

__all__ = ["PlanPlaceAside", "PlanSuction", "PlanSweep", "SelectLiftable", "VerifyHeld"]


class PlanSuction(PlannerNode):
    """Plans the suction lift of `candidate` (paper A, Sec. IV-A): `approach`, `descend` and `lift` trajectories.

    The nozzle is aligned to a flat surface's normal and a fixed set of angles about it is tried
    until a collision-free approach, descent and lift are found (:func:`.suction.plan_suction`).
    FAILURE with the reason (every candidate tried) when none is.
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene (obstacles)"),
        "candidate": PortInformation(ObjectEstimate, description="the object to lift"),
        "arm": PortInformation(str, description="the suction arm"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds IK restarts and OMPL"),
    }
    OUTPUT_PORTS = {
        "approach": PortInformation(JointTrajectory, description="current joints -> 6 cm above the surface"),
        "descend": PortInformation(JointTrajectory, description="straight along the normal onto the surface"),
        "lift": PortInformation(JointTrajectory, description="straight up 4 cm"),
        "clear": PortInformation(JointTrajectory, description="then straight up 8 cm more, out of the pile"),
    }

    def update(self) -> Status:
        from clutterbt.skills.find_in_bin.handling.suction import SuctionParams, plan_suction  # noqa: PLC0415 - planning modules load ompl/ruckig when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        scene: SceneEstimate = self.get_input("scene")
        candidate: ObjectEstimate = self.get_input("candidate")
        plan = plan_suction(self.planning_scene(), scene, candidate, self.arm_q(arm), arm=arm, params=SuctionParams(seed=int(self.get_input("seed"))))
        if isinstance(plan, PlanFailure):
            self.emit("plan_failed", reason=plan.reason, attempts=list(plan.attempts))
            return self.fail(plan.reason)
        self.set_output("approach", plan.approach.trajectory)
        self.set_output("descend", plan.descend.trajectory)
        self.set_output("lift", plan.lift.trajectory)
        self.set_output("clear", plan.clear.trajectory)
        self.emit(
            "suction_plan",
            object=candidate.id,
            surface=plan.surface.surface.id,
            yaw_deg=plan.yaw_deg,
            axis=plan.axis,
            contact=plan.contact_pose[:3, 3].tolist(),
        )
        self.feedback_message = f"object {candidate.id}: surface {plan.surface.surface.id}, yaw {plan.yaw_deg:g} deg, {plan.axis}"
        return Status.SUCCESS


class PlanSweep(PlannerNode):
    """Chooses a sideways sweep by `criterion` (1: occluded volume, 2: cloud volume; Sec. IV-B) and plans its motions.

    Writes `approach`, `enter`, `sweep` and `retreat` trajectories of the sweep arm; FAILURE when
    the backend's workspace has no container, nothing is worth sweeping or no candidate can be planned.
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene"),
        "criterion": PortInformation(int, required=False, default_value=2, description="1 or 2 (paper A, Sec. IV-B)"),
        "arm": PortInformation(str, description="the sweep arm"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds IK restarts and OMPL"),
    }
    OUTPUT_PORTS = {
        "approach": PortInformation(JointTrajectory, description="current joints -> above the sweep's start"),
        "enter": PortInformation(JointTrajectory, description="down onto the arc's start"),
        "sweep": PortInformation(JointTrajectory, description="along the arc"),
        "retreat": PortInformation(JointTrajectory, description="straight up"),
    }

    def update(self) -> Status:
        from clutterbt.skills.find_in_bin.handling.sweep import choose_sweep  # noqa: PLC0415 - loaded when used
        from clutterbt.skills.find_in_bin.handling.sweep_motion import SweepMotionParams, plan_sweep_motion  # noqa: PLC0415

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        criterion = int(self.get_input("criterion"))
        if criterion not in (1, 2):
            return self.fail(f"criterion must be 1 or 2, got {criterion}")
        container = self.backend.workspace.container
        if container is None:
            return self.fail("sweep: the backend's workspace has no container to sweep in")
        scene: SceneEstimate = self.get_input("scene")
        choice = choose_sweep(scene, 1 if criterion == 1 else 2, container=container)
        motion = plan_sweep_motion(
            self.planning_scene(), scene.cloud, choice, self.arm_q(arm), arm=arm, params=SweepMotionParams(seed=int(self.get_input("seed")))
        )
        if isinstance(motion, PlanFailure):
            self.emit("plan_failed", reason=motion.reason, attempts=list(motion.attempts))
            return self.fail(motion.reason)
        for port, m in zip(("approach", "enter", "sweep", "retreat"), motion.motions, strict=True):
            self.set_output(port, m.trajectory)
        score = float(choice.scores[motion.index])
        self.emit(
            "sweep_plan",
            candidate=motion.candidate.label,
            criterion=criterion,
            score_cm3=score * 1e6,
            path=verbatim(np.asarray(motion.candidate.edge_path)),  # every waypoint: the report draws the path
        )
        self.feedback_message = f"sweep {motion.candidate.label}: {score * 1e6:.0f} cm^3 by criterion {criterion}"
        return Status.SUCCESS


class PlanPlaceAside(PlannerNode):
    """Plans putting the held `candidate` down at a free spot on the table beside the bin: `transfer` and `retreat`.

    Spots in `used_spots` (the run's earlier put-asides, on the blackboard) are not reused; the
    chosen spot is added to them in `used_spots_out`. The release between the two motions is the
    tree's (``SetSuction`` off).
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene (obstacles)"),
        "candidate": PortInformation(ObjectEstimate, description="the held object (its extent and points)"),
        "arm": PortInformation(str, description="the suction arm"),
        "used_spots": PortInformation(list, required=False, default_value=[], description="spots [x, y, z] (world, m) used by earlier put-asides"),
    }
    OUTPUT_PORTS = {
        "transfer": PortInformation(JointTrajectory, description="to the release pose over the spot"),
        "retreat": PortInformation(JointTrajectory, description="straight up after the release"),
        "used_spots_out": PortInformation(list, description="used_spots and the spot chosen now"),
    }

    def update(self) -> Status:
        from clutterbt.skills.find_in_bin.handling.place import plan_place_aside  # noqa: PLC0415 - loaded when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        scene: SceneEstimate = self.get_input("scene")
        held: ObjectEstimate = self.get_input("candidate")
        used = [list(map(float, spot)) for spot in self.get_input("used_spots")]
        points = np.concatenate([s.surface.points for s in held.surfaces]) if held.surfaces else None
        plan = plan_place_aside(self.planning_scene(), scene.cloud, held.extent, self.arm_q(arm), used, held_points=points, arm=arm)
        if isinstance(plan, PlanFailure):
            self.emit("plan_failed", reason=plan.reason, attempts=list(plan.attempts))
            return self.fail(plan.reason)
        self.set_output("transfer", plan.transfer.trajectory)
        self.set_output("retreat", plan.retreat.trajectory)
        self.set_output("used_spots_out", [*used, plan.spot.tolist()])
        self.feedback_message = f"spot ({plan.spot[0]:.2f}, {plan.spot[1]:.2f})"
        return Status.SUCCESS


class SelectLiftable(PlannerNode):
    """Writes the `candidate` the one-by-one removal baseline lifts next: the most liftable object a suction lift can be planned for.

    Objects are tried in :func:`~clutterbt.skills.find_in_bin.handling.liftability.liftability_order`,
    at most `max_tries`; FAILURE when the bin looks empty or none of them can be lifted (then the
    baseline has nothing left to do).
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene"),
        "arm": PortInformation(str, description="the suction arm"),
        "max_tries": PortInformation(int, required=False, default_value=6, description="most objects tried"),
    }
    OUTPUT_PORTS = {"candidate": PortInformation(ObjectEstimate, description="the most liftable object that can be lifted")}

    def update(self) -> Status:
        from clutterbt.skills.find_in_bin.handling.liftability import liftability_order  # noqa: PLC0415 - loaded when used
        from clutterbt.skills.find_in_bin.handling.suction import plan_suction  # noqa: PLC0415

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        scene: SceneEstimate = self.get_input("scene")
        order = liftability_order(scene)
        if not order:
            return self.fail("no object to lift: the scene is empty")
        planning = self.planning_scene()
        tries = int(self.get_input("max_tries"))
        for obj in order[:tries]:
            if not isinstance(plan_suction(planning, scene, obj, self.arm_q(arm), arm=arm), PlanFailure):
                self.set_output("candidate", obj)
                self.feedback_message = f"object {obj.id}"
                return Status.SUCCESS
        return self.fail(f"none of the {min(len(order), tries)} most liftable objects can be lifted")


class VerifyHeld(ActionNode, PlannerNode):
    """Shows the held object to `camera` from two wrist angles and checks two surfaces against the `target` (Fig. 12).

    Moves the suction arm to a presentation pose in front of the camera, captures, turns the wrist
    90 degrees, captures again; identifies the held object in both views
    (:func:`clutterbt.skills.find_in_bin.perception.held.identify_held`) and verifies it
    (:func:`~clutterbt.skills.find_in_bin.perception.held.verify_held`). SUCCESS when verified; FAILURE with
    the reason (not the target, or too little seen). Motions are cancelled when pre-empted.
    """

    INPUT_PORTS = {
        "target": PortInformation(dict, description="{model: object model id, colour: name (optional)}"),
        "candidate": PortInformation(ObjectEstimate, description="the held object as perceived in the bin (its extent)"),
        "arm": PortInformation(str, description="the suction arm"),
        "camera": PortInformation(str, description="the camera to show it to"),
        "distance_m": PortInformation(
            float, required=False, default_value=0.62, description="object to camera distance, m (a Kinect V2 sees nothing nearer than 0.5 m)"
        ),
        "look_at": PortInformation(list, description="world point (m) the object is held towards, clear of the robot's links and the pile"),
        "threshold": PortInformation(float, required=False, default_value=0.5, description="least combined P(target)"),
    }
    OUTPUT_PORTS = {"probability": PortInformation(float, description="combined P(target) over the views")}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._motions: list[JointTrajectory] = []
        self._views: list[HeldView] = []
        self._offset = 0.0

    def start(self) -> ActionHandle | Status:
        from clutterbt.skills.find_in_bin.handling.present import plan_presentation  # noqa: PLC0415 - loaded when used

        self._motions, self._views = [], []
        arm, camera = str(self.get_input("arm")), str(self.get_input("camera"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        if camera not in self.backend.cameras:
            return self.fail(f"cannot show the object to the camera: unknown camera '{camera}'")
        held: ObjectEstimate = self.get_input("candidate")
        self._offset = float(np.max(held.extent)) / 2.0
        camera_pose = np.asarray(self.backend.cameras[camera].capture().T_world_camera, dtype=np.float64)
        look_at = np.asarray(self.get_input("look_at"), dtype=np.float64)
        planned = plan_presentation(
            self.planning_scene(), arm, self.arm_q(arm), camera_pose, look_at, float(self.get_input("distance_m")), self._offset
        )
        if isinstance(planned, PlanFailure):
            return self.fail(f"cannot show the object to the camera: {planned.reason}")
        self._motions = planned
        return self.arm(arm).execute(self._motions.pop(0))

    def progress_feedback(self, handle: ActionHandle) -> str | None:
        return f"to view {len(self._views) + 1}: {100.0 * handle.progress():.0f} %"

    def finished(self, handle: ActionHandle) -> ActionHandle | Status:
        from clutterbt.skills.find_in_bin.perception.held import held_object_centre, identify_held, verify_held  # noqa: PLC0415

        arm = str(self.get_input("arm"))
        suction = self.backend.suction
        if suction is not None and suction.pressure_kpa() >= SEALED_BELOW_KPA:
            return self.fail(f"lost the object on the way to the camera (nozzle at {suction.pressure_kpa():.0f} kPa)")
        frame, problem = checked_capture(self.backend.cameras[str(self.get_input("camera"))], self.clock.now())
        if frame is None:
            return self.fail(f"cannot verify the held object: {problem}")
        tool_pose = self.arm(arm).tool_pose()
        view = identify_held(frame, held_object_centre(tool_pose, self._offset), tool_pose=tool_pose)
        self._views.append(view)
        if self.records_artifacts:
            self._record_view(frame, view)
        if self._motions:
            return self.arm(arm).execute(self._motions.pop(0))
        target: Mapping[str, Any] = self.get_input("target")
        colour = target.get("colour")
        result = verify_held(self._views, int(target["model"]), None if colour is None else str(colour), threshold=float(self.get_input("threshold")))
        self.set_output("probability", float(result.probability))
        if result.verified:
            self.feedback_message = f"verified: P = {result.probability:.2f} from {result.surfaces_seen} surfaces"
            return Status.SUCCESS
        return self.fail(f"not verified: {result.reason}")

    def failed(self, handle: ActionHandle, status: ActionStatus) -> Status:
        return self.fail(f"arm {self.get_input('arm')}: {status.name.lower()}: {handle.reason}")

    def _record_view(self, frame: RGBDFrame, view: HeldView) -> None:
        """The view's frame with its surfaces outlined, and a ``verification_view`` event, for the run report."""
        import cv2  # noqa: PLC0415 - only when the run keeps pictures

        image = np.ascontiguousarray(frame.rgb[..., ::-1])
        for identity in view.surfaces:
            pixels = np.asarray(identity.surface.pixels, dtype=np.int64)
            image[pixels[:, 0], pixels[:, 1]] = (0.5 * image[pixels[:, 0], pixels[:, 1]] + (0, 127, 0)).astype(np.uint8)
        ok, data = cv2.imencode(".png", image)
        path = self.write_artifact("view.png", bytes(data) if ok else b"")
        surfaces = [
            {"kind": i.surface.kind, "fit": None if i.fit is None else i.fit.shape, "top": sorted(i.probabilities.items(), key=lambda kv: -kv[1])[:3]}
            for i in view.surfaces
        ]
        self.emit("verification_view", image=path, colour=view.colour, surfaces=verbatim(surfaces), probabilities=verbatim(view.probabilities))
