"""Behaviour-tree node types for paper A's handling (Sec. IV): plan, execute, suction, seal check, verify.

Thin wrappers over :mod:`.suction`, :mod:`.sweep`, :mod:`.sweep_motion`, :mod:`.place` and the
backend. Planning nodes compute in one tick (a plan takes tens to hundreds of ms of CPU, no waiting)
and write plain trajectories to the blackboard; ``ExecuteTrajectory`` runs one without blocking and
cancels it when pre-empted. Each planning node owns its planning scene (a pybullet DIRECT client
created on first use from the backend's robot description, closed at ``shutdown``), so the world
the planner sees is built from perception's output only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from clutterbt.backends.types import ActionStatus, JointTrajectory
from clutterbt.executive.node import Node
from clutterbt.executive.registry import NodeRegistry
from clutterbt.skills.perception.types import ObjectEstimate, SceneEstimate
from py_trees.common import Status
from py_trees.ports import PortInformation

from .commands import PlanFailure

if TYPE_CHECKING:
    from .scene import PlanningScene

__all__ = [
    "CheckSeal",
    "ExecuteTrajectory",
    "PlanHome",
    "PlanPlaceAside",
    "PlanSuction",
    "PlanSweep",
    "SelectLiftable",
    "Suction",
    "VerifyHeld",
    "liftability_order",
    "most_liftable",
    "register",
]


HOLDING_SCALE = 0.5
"""Velocity and acceleration scale of motions that carry a held object (presentation, put-aside)."""

SEALED_BELOW_KPA = 60.0
"""A nozzle reading at least this (absolute, kPa) holds nothing: open air is ~101, a seal ~30."""


class _Planner(Node):
    """A node that plans in a planning scene of its own (created on first use)."""

    _scene: PlanningScene | None = None

    def planning_scene(self) -> PlanningScene:
        if self._scene is None:
            from .scene import PlanningScene  # noqa: PLC0415 - pybullet is loaded when a node first plans, not by the catalog

            self._scene = PlanningScene.create(self.backend.description, self.backend.world)
        positions: dict[str, float] = {}
        for arm in self.backend.arms.values():
            positions.update(arm.state().as_dict())
        self._scene.set_joint_positions(positions)
        return self._scene

    def arm_q(self, arm: str) -> np.ndarray:
        arms: Mapping[str, Any] = self.backend.arms
        return np.asarray(arms[arm].state().positions, dtype=np.float64)

    def check_arm(self, arm: str) -> str:
        arms: Mapping[str, Any] = self.backend.arms
        return "" if arm in arms else f"unknown arm '{arm}': the backend has {', '.join(sorted(arms))}"

    def shutdown(self) -> None:
        if self._scene is not None:
            self._scene.close()
            self._scene = None


class PlanSuction(_Planner):
    """Plans the suction lift of `candidate` (paper A, Sec. IV-A): `approach`, `descend` and `lift` trajectories.

    The nozzle is aligned to a flat surface's normal and a fixed set of angles about it is tried
    until a collision-free approach, descent and lift are found (:func:`.suction.plan_suction`).
    FAILURE with the reason (every candidate tried) when none is.
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene (obstacles)"),
        "candidate": PortInformation(ObjectEstimate, description="the object to lift"),
        "arm": PortInformation(str, required=False, default_value="right", description="the suction arm"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds IK restarts and OMPL"),
    }
    OUTPUT_PORTS = {
        "approach": PortInformation(JointTrajectory, description="current joints -> 6 cm above the surface"),
        "descend": PortInformation(JointTrajectory, description="straight along the normal onto the surface"),
        "lift": PortInformation(JointTrajectory, description="straight up 4 cm"),
        "clear": PortInformation(JointTrajectory, description="then straight up 8 cm more, out of the pile"),
    }

    def update(self) -> Status:
        from .suction import SuctionParams, plan_suction  # noqa: PLC0415 - planning modules load ompl/ruckig when used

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


class PlanSweep(_Planner):
    """Chooses a sideways sweep by `criterion` (1: occluded volume, 2: cloud volume; Sec. IV-B) and plans its motions.

    Writes `approach`, `enter`, `sweep` and `retreat` trajectories of the sweep arm; FAILURE when
    nothing is worth sweeping or no candidate can be planned.
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene"),
        "criterion": PortInformation(int, required=False, default_value=2, description="1 or 2 (paper A, Sec. IV-B)"),
        "arm": PortInformation(str, required=False, default_value="left", description="the sweep arm"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds IK restarts and OMPL"),
    }
    OUTPUT_PORTS = {
        "approach": PortInformation(JointTrajectory, description="current joints -> above the sweep's start"),
        "enter": PortInformation(JointTrajectory, description="down onto the arc's start"),
        "sweep": PortInformation(JointTrajectory, description="along the arc"),
        "retreat": PortInformation(JointTrajectory, description="straight up"),
    }

    def update(self) -> Status:
        from .sweep import choose_sweep  # noqa: PLC0415 - loaded when used
        from .sweep_motion import SweepMotionParams, plan_sweep_motion  # noqa: PLC0415

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        criterion = int(self.get_input("criterion"))
        if criterion not in (1, 2):
            return self.fail(f"criterion must be 1 or 2, got {criterion}")
        scene: SceneEstimate = self.get_input("scene")
        choice = choose_sweep(scene, 1 if criterion == 1 else 2)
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
            path=np.asarray(motion.candidate.edge_path).tolist(),
        )
        self.feedback_message = f"sweep {motion.candidate.label}: {score * 1e6:.0f} cm^3 by criterion {criterion}"
        return Status.SUCCESS


class PlanPlaceAside(_Planner):
    """Plans putting the held `candidate` down at a free spot on the table beside the bin: `transfer` and `retreat`.

    Spots used by this node earlier in the run are not reused. The release between the two is the
    tree's (``Suction`` off).
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene (obstacles)"),
        "candidate": PortInformation(ObjectEstimate, description="the held object (its extent and points)"),
        "arm": PortInformation(str, required=False, default_value="right", description="the suction arm"),
    }
    OUTPUT_PORTS = {
        "transfer": PortInformation(JointTrajectory, description="to the release pose over the spot"),
        "retreat": PortInformation(JointTrajectory, description="straight up after the release"),
    }

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._used: list[list[float]] = []

    def update(self) -> Status:
        from .place import plan_place_aside  # noqa: PLC0415 - loaded when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        scene: SceneEstimate = self.get_input("scene")
        held: ObjectEstimate = self.get_input("candidate")
        points = np.concatenate([s.surface.points for s in held.surfaces]) if held.surfaces else None
        plan = plan_place_aside(self.planning_scene(), scene.cloud, held.extent, self.arm_q(arm), self._used, held_points=points, arm=arm)
        if isinstance(plan, PlanFailure):
            self.emit("plan_failed", reason=plan.reason, attempts=list(plan.attempts))
            return self.fail(plan.reason)
        self._used.append(plan.spot.tolist())
        self.set_output("transfer", plan.transfer.trajectory)
        self.set_output("retreat", plan.retreat.trajectory)
        self.feedback_message = f"spot ({plan.spot[0]:.2f}, {plan.spot[1]:.2f})"
        return Status.SUCCESS


class PlanHome(_Planner):
    """Plans a collision-free joint-space motion of `arm` back to its home pose (out of the camera's view).

    Checked against the table, the bin and the robot itself, not the perceived cloud: after a sweep
    or a put-aside the cloud is stale (the arm has just moved objects), and home is above them all.
    """

    INPUT_PORTS = {
        "arm": PortInformation(str, description="the arm to bring home"),
        "seed": PortInformation(int, required=False, default_value=0, description="seeds OMPL"),
    }
    OUTPUT_PORTS = {"trajectory": PortInformation(JointTrajectory, description="current joints -> home")}

    def update(self) -> Status:
        from .timing import time_path  # noqa: PLC0415 - loaded when used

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


class ExecuteTrajectory(Node):
    """Runs `trajectory` on `arm` without blocking: RUNNING while it moves, cancelled when pre-empted.

    SUCCESS when the arm reaches the end; FAILURE with the driver's reason (refused command, blocked
    motion, goal not reached). A one-sample trajectory is already there: SUCCESS at once.
    """

    INPUT_PORTS = {
        "arm": PortInformation(str, description="the arm's name"),
        "trajectory": PortInformation(JointTrajectory, description="the timed joint trajectory"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._handle: Any = None

    def initialise(self) -> None:
        self._handle = None
        arms: Mapping[str, Any] = self.backend.arms
        arm = str(self.get_input("arm"))
        trajectory: JointTrajectory = self.get_input("trajectory")
        if arm in arms and len(trajectory.times) > 1:
            self._handle = arms[arm].execute(trajectory)

    def update(self) -> Status:
        arms: Mapping[str, Any] = self.backend.arms
        arm = str(self.get_input("arm"))
        if arm not in arms:
            return self.fail(f"unknown arm '{arm}': the backend has {', '.join(sorted(arms))}")
        if self._handle is None:
            return Status.SUCCESS
        status = self._handle.status()
        if status == ActionStatus.RUNNING:
            self.feedback_message = f"{100.0 * self._handle.progress():.0f} %"
            return Status.RUNNING
        if status == ActionStatus.SUCCEEDED:
            return Status.SUCCESS
        return self.fail(f"arm {arm}: {status.name.lower()}: {self._handle.reason}")

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._handle is not None and self._handle.status() == ActionStatus.RUNNING:
            self._handle.cancel()
        self._handle = None if new_status == Status.INVALID else self._handle


class Suction(Node):
    """Switches the backend's suction nozzle `vacuum` on (true) or off (the pressure follows with a lag: see ``CheckSeal``)."""

    INPUT_PORTS = {"vacuum": PortInformation(bool, description="true to start the vacuum, false to release")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        tool = self.backend.suction
        if tool is None:
            return self.fail("the backend's robot has no suction tool")
        tool.set(bool(self.get_input("vacuum")))
        return Status.SUCCESS


class CheckSeal(Node):
    """Waits `settle_s` on the run's clock, then SUCCESS when the nozzle's pressure is below `threshold_kpa` (sealed).

    Paper A, Sec. IV-A: "after lifting a hand a little, the robot examines if the object is certainly
    sucked by checking the magnitude of the air pressure". Open to air the nozzle reads ~101 kPa; a
    seal on a block ~30 kPa; the default threshold is between them.
    """

    INPUT_PORTS = {
        "threshold_kpa": PortInformation(float, required=False, default_value=SEALED_BELOW_KPA, description="sealed below this absolute pressure"),
        "settle_s": PortInformation(float, required=False, default_value=0.3, description="wait before reading (sensor lag)"),
    }
    OUTPUT_PORTS = {"pressure_kpa": PortInformation(float, description="the reading")}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._start = 0.0

    def initialise(self) -> None:
        self._start = self.clock.now()

    def update(self) -> Status:
        tool = self.backend.suction
        if tool is None:
            return self.fail("the backend's robot has no suction tool")
        if self.clock.now() - self._start < float(self.get_input("settle_s")):
            return Status.RUNNING
        pressure = float(tool.pressure_kpa())
        self.set_output("pressure_kpa", pressure)
        threshold = float(self.get_input("threshold_kpa"))
        if pressure < threshold:
            self.feedback_message = f"sealed: {pressure:.1f} kPa"
            return Status.SUCCESS
        return self.fail(f"not sealed: {pressure:.1f} kPa >= {threshold:g} kPa")


def liftability_order(scene: SceneEstimate) -> list[ObjectEstimate]:
    """The objects in the order the one-by-one baseline tries them: un-occluded flat faces first, then the highest, then the largest.

    The paper's "simple" strategy removes objects one after another; the most liftable is the one a
    suction cup reaches best: a flat upward face nothing covers, on top of the pile.
    """

    def key(obj: ObjectEstimate) -> tuple[int, float, int]:
        flat = [s for s in obj.surfaces if s.surface.kind == "plane" and float(s.surface.normal[2]) > math.cos(math.radians(60.0))]
        clear = any(not s.occluded for s in flat)
        top = max((float(np.max(s.surface.points[:, 2])) for s in obj.surfaces), default=-math.inf)
        return (int(clear) + int(bool(flat)), top, len(obj.pixels))

    return sorted(scene.objects, key=key, reverse=True)


def most_liftable(scene: SceneEstimate) -> ObjectEstimate | None:
    """The first object of :func:`liftability_order`, or None for an empty scene."""
    order = liftability_order(scene)
    return order[0] if order else None


class SelectLiftable(_Planner):
    """Writes the `candidate` the one-by-one removal baseline lifts next: the most liftable object a suction lift can be planned for.

    Objects are tried in :func:`liftability_order`, at most `max_tries`; FAILURE when the bin looks
    empty or none of them can be lifted (then the baseline has nothing left to do).
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene"),
        "arm": PortInformation(str, required=False, default_value="right", description="the suction arm"),
        "max_tries": PortInformation(int, required=False, default_value=6, description="most objects tried"),
    }
    OUTPUT_PORTS = {"candidate": PortInformation(ObjectEstimate, description="the most liftable object that can be lifted")}

    def update(self) -> Status:
        from .suction import plan_suction  # noqa: PLC0415 - loaded when used

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        scene: SceneEstimate = self.get_input("scene")
        order = liftability_order(scene)
        if not order:
            return self.fail("no object to lift: the scene is empty")
        planning = self.planning_scene()
        for obj in order[: int(self.get_input("max_tries"))]:
            if not isinstance(plan_suction(planning, scene, obj, self.arm_q(arm), arm=arm), PlanFailure):
                self.set_output("candidate", obj)
                self.feedback_message = f"object {obj.id}"
                return Status.SUCCESS
        return self.fail(f"none of the {min(len(order), int(self.get_input('max_tries')))} most liftable objects can be lifted")


class VerifyHeld(_Planner):
    """Shows the held object to `camera` from two wrist angles and checks two surfaces against the `target` (Fig. 12).

    Moves the suction arm to a presentation pose in front of the camera, captures, turns the wrist
    90 degrees, captures again; identifies the held object in both views
    (:func:`clutterbt.skills.perception.held.identify_held`) and verifies it
    (:func:`~clutterbt.skills.perception.held.verify_held`). SUCCESS when verified; FAILURE with
    the reason (not the target, or too little seen). Motions are cancelled when pre-empted.
    """

    INPUT_PORTS = {
        "target": PortInformation(dict, description="{model: object model id, colour: name (optional)}"),
        "candidate": PortInformation(ObjectEstimate, description="the held object as perceived in the bin (its extent)"),
        "arm": PortInformation(str, required=False, default_value="right", description="the suction arm"),
        "camera": PortInformation(str, required=False, default_value="head", description="the camera to show it to"),
        "distance_m": PortInformation(
            float, required=False, default_value=0.62, description="object to camera distance, m (a Kinect V2 sees nothing nearer than 0.5 m)"
        ),
        "look_at": PortInformation(
            list,
            required=False,
            default_value=[0.70, -0.05, 0.05],
            description="world point (m) the object is held towards: in front of the bin (measured: the held cube 83-85 % visible there)",
        ),
        "threshold": PortInformation(float, required=False, default_value=0.5, description="least combined P(target)"),
    }
    OUTPUT_PORTS = {"probability": PortInformation(float, description="combined P(target) over the views")}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._motions: list[JointTrajectory] = []
        self._handle: Any = None
        self._views: list[Any] = []
        self._offset = 0.0

    def initialise(self) -> None:
        self._motions, self._handle, self._views = [], None, []

    def _plan_views(self, arm: str) -> str:
        from .kinematics import arm_chain, solve_ik  # noqa: PLC0415 - loaded when used
        from .present import presentation_poses  # noqa: PLC0415
        from .timing import time_path  # noqa: PLC0415

        cameras: Mapping[str, Any] = self.backend.cameras
        camera = str(self.get_input("camera"))
        if camera not in cameras:
            return f"unknown camera '{camera}'"
        held: ObjectEstimate = self.get_input("candidate")
        self._offset = float(np.max(held.extent)) / 2.0
        frame_pose = np.asarray(cameras[camera].capture().T_world_camera, dtype=np.float64)
        model = self.backend.description
        chain = arm_chain(model, arm)
        planning = self.planning_scene()
        planning.clear_obstacles()
        q0 = self.arm_q(arm)
        why = "no tilt reachable"
        look_at = np.asarray(self.get_input("look_at"), dtype=np.float64)
        for tilt, *poses in presentation_poses(frame_pose, look_at, float(self.get_input("distance_m")), self._offset):
            qs, motions = [q0], []
            for k, pose in enumerate(poses):
                ik = solve_ik(model, arm, pose, qs[-1], chain=chain, seed=k)
                if ik.q is None or not planning.is_valid(arm, ik.q):
                    why = f"tilt {tilt:g} deg: view {k + 1} {'out of reach' if ik.q is None else 'in collision'}"
                    break
                plan = planning.plan(arm, qs[-1], ik.q, seed=k)
                if plan.path is None:
                    why = f"tilt {tilt:g} deg: view {k + 1}: {plan.reason}"
                    break
                # Carrying: half speed, so the swing does not peel the seal (the load counts the peel moment).
                motions.append(
                    time_path(plan.path, model.arms[arm].joints, model.joint_limits, velocity_scale=HOLDING_SCALE, acceleration_scale=HOLDING_SCALE)
                )
                qs.append(ik.q)
            else:
                self._motions = motions
                return ""
        return why

    def update(self) -> Status:
        from clutterbt.skills.perception.held import held_object_centre, identify_held, verify_held  # noqa: PLC0415

        arm = str(self.get_input("arm"))
        if problem := self.check_arm(arm):
            return self.fail(problem)
        if not self._motions and not self._views and (problem := self._plan_views(arm)):
            return self.fail(f"cannot show the object to the camera: {problem}")
        arms: Mapping[str, Any] = self.backend.arms
        if self._handle is not None:
            status = self._handle.status()
            if status == ActionStatus.RUNNING:
                return Status.RUNNING
            if status != ActionStatus.SUCCEEDED:
                return self.fail(f"arm {arm}: {status.name.lower()}: {self._handle.reason}")
            self._handle = None
            suction = self.backend.suction
            if suction is not None and suction.pressure_kpa() >= SEALED_BELOW_KPA:
                return self.fail(f"lost the object on the way to the camera (nozzle at {suction.pressure_kpa():.0f} kPa)")
            frame = self.backend.cameras[str(self.get_input("camera"))].capture()
            tool_pose = arms[arm].tool_pose()
            view = identify_held(frame, held_object_centre(tool_pose, self._offset), tool_pose=tool_pose)
            self._views.append(view)
            if self.records_artifacts:
                self._record_view(frame, view)
        if self._motions:
            self._handle = arms[arm].execute(self._motions.pop(0))
            return Status.RUNNING
        target: Mapping[str, Any] = self.get_input("target")
        colour = target.get("colour")
        result = verify_held(self._views, int(target["model"]), None if colour is None else str(colour), threshold=float(self.get_input("threshold")))
        self.set_output("probability", float(result.probability))
        if result.verified:
            self.feedback_message = f"verified: P = {result.probability:.2f} from {result.surfaces_seen} surfaces"
            return Status.SUCCESS
        return self.fail(f"not verified: {result.reason}")

    def _record_view(self, frame: Any, view: Any) -> None:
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
        self.emit("verification_view", image=path, colour=view.colour, surfaces=surfaces, probabilities=view.probabilities)

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._handle is not None and self._handle.status() == ActionStatus.RUNNING:
            self._handle.cancel()
        if new_status == Status.INVALID:
            self._handle, self._motions = None, []


def register(registry: NodeRegistry) -> None:
    """Entry point of ``clutterbt.nodes``: the handling node types."""
    for node in (PlanSuction, PlanSweep, PlanPlaceAside, PlanHome, ExecuteTrajectory, Suction, CheckSeal, VerifyHeld, SelectLiftable):
        registry.register(node)
