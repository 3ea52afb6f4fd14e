"""The pybullet simulation backend: one world, one robot, its tools and cameras, stepped by the run's clock.

:class:`SimBackend` implements :class:`clutterbt.backends.protocols.RobotBackend` (and so the
executive's :class:`~clutterbt.executive.backend.Backend`). Create it with :meth:`SimBackend.launch`
(or through the ``sim`` entry point, :func:`clutterbt.backends.sim.factory.create`).

Worlds (:class:`SimOptions` ``world``): the option names the shipped workspace file the backend
loads (:func:`clutterbt.backends.workspace.shipped_workspace`, ``backends/workspaces/<world>.yaml``),
which is what :attr:`SimBackend.workspace` returns and the static geometry and camera mounts are
built from; it also picks the robot and the scene generator:

- ``bin`` (paper A): the table, the part-sphere bin and piled blocks
  (:func:`clutterbt.backends.sim.scenes.build_bin_world`), and the HIRO upper body at home. Arms
  ``right`` (suction nozzle: :attr:`suction`), ``left`` (sweep plate), ``waist`` and ``head``; camera
  ``head``: a Kinect V2 (512 x 424, colour registered to depth) in the optical frame
  ``head_camera_optical``, so it moves with the head.
- ``table`` (paper B): the table with the target and obstacles
  (:func:`clutterbt.backends.sim.scenes.build_table_world`), and the MICO2 at home. Arm ``arm``,
  :attr:`gripper`; camera ``overhead``: a fixed Kinect V2 (960 x 540 colour, 512 x 424 depth)
  at the workspace's ``T_world_camera``, looking straight down at the table.

Cameras are made from the workspace's mounts: a fixed mount's pose, or the pose of the robot link
that carries it; every one renders the Kinect V2's 512 x 424 depth, with the colour of
:data:`CAMERA_COLOUR` (registered to depth for the head camera).

Calibration (off unless asked for; docs/calibration.md): ``calibration_target`` mounts the ChArUco
plate of :data:`~clutterbt.backends.calibration_target.CALIBRATION_TARGET` on the table arm's tool,
visual only (:mod:`~clutterbt.backends.sim.calibration_plate`); ``camera_offset`` mounts the fixed
cameras off their nominal pose, ``T_world_true = T_world_nominal @ offset``, and their frames still
report the nominal pose (the robot does not know); ``calibration`` reads a calibration file
(:mod:`clutterbt.backends.calibration`) and that camera's frames, and its mount in :attr:`workspace`,
carry the file's ``T_world_camera`` instead.

Physics: a fixed step of ``1 / physics_hz`` seconds (:data:`PHYSICS_HZ` = 240 Hz, pybullet's
default and what its contact parameters are tuned for), :data:`SOLVER_ITERATIONS` solver
iterations (also while the scene is generated), gravity -9.81 m/s^2 along z, deterministic overlapping pairs: the same options and the
same commands give bit-identical runs. Resting scene objects may sleep (Bullet deactivates a body
at rest for 2 s; a moving body wakes what it touches; with the ``early_sleep`` option, the default,
the scene's objects are put to sleep once none has moved 1 mm or 1 degree in 0.5 s, see
:mod:`~clutterbt.backends.sim.settle`), and so does the robot while nothing
commands it: a still pile costs almost no physics time (>50x real time with 30 blocks, the robot
at home). Bullet joins bodies into one simulation island when their bounding boxes (grown by its
2 cm contact threshold) overlap, so a moving arm within a few centimetres of the pile wakes the
whole pile, and a stirred pile of 30 blocks steps at ~3x real time until it settles again.

Rendering: the ``renderer`` option (EGL plugin by default, falling back to TinyRenderer where it
does not load); with ``gui`` (a pybullet window, which needs a display) cameras render with
TinyRenderer, as the EGL plugin cannot share the window's client.

Clock: :meth:`now` is the number of physics steps taken times the step. :meth:`advance` takes
``round((t_asked - now) / step)`` steps, where ``t_asked`` is the sum of every ``dt`` asked so far,
so many small ``dt`` add up exactly. Each step: the arms give their motors this step's targets,
pybullet steps, then the arms, the suction and the gripper read the result and update their
actions. With the ``coast`` option (the default), an ``advance`` whose motion cannot touch
anything (the scene at rest, the robot and what it carries farther from everything than it can
move in the interval) takes no steps: the joints are set along their trajectories and the clock
moves on (:mod:`~clutterbt.backends.sim.coast`).

Events (:meth:`attach_event_sink`): every command (``execute``, suction ``on``/``off``, gripper
``open``/``close``) is a ``command`` event, its outcome a ``result`` event, every fault a ``fault``
event; all have the fields ``device`` and ``what`` (and ``status``/``reason`` for results and
faults).

Not in the protocol, for the oracle, benchmarks and tests: :attr:`client_id`, :attr:`scene`,
:attr:`robot`, :attr:`calibration_plate`, :meth:`suction_attached`, :meth:`gripper_held`, :meth:`camera`.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from ..calibration import CameraCalibration, read_calibration
from ..calibration_target import CALIBRATION_TARGET
from ..camera_model import KINECT_V2_COLOUR_QHD, KINECT_V2_DEPTH, CameraIntrinsics
from ..driver.clock import StepClock
from ..driver.devicelog import DeviceLog
from ..frames import axis_angle_matrix
from ..invariants import end_checks
from ..objectdb import ObjectDatabase, ObjectModel, load_blocks
from ..protocols import Arm, Camera, Gripper, Suction
from ..robot_model import RobotModel, hiro_model, mico2_model
from ..types import Fault
from ..workspace import CameraMount, Workspace, shipped_workspace
from ..workspace.geometry import Matrix4Rows
from . import scenes
from .arm import SimArm
from .calibration_plate import CalibrationPlate
from .camera import SimCamera
from .coast import Coaster, excursion_bound
from .depth_noise import DepthNoiseModel
from .freeze import Freezer
from .gripper import SimGripper
from .render import Renderer
from .robot import BASE_LINK, SimRobot
from .settle import Settler
from .suction import SimSuction

if TYPE_CHECKING:
    from clutterbt.executive.backend import EventSink

__all__ = [
    "CAMERA_COLOUR",
    "GRAVITY",
    "HEAD_CAMERA",
    "OVERHEAD_CAMERA",
    "PHYSICS_HZ",
    "SOLVER_ITERATIONS",
    "SimBackend",
    "SimOptions",
    "camera_offset_transform",
]

World = Literal["bin", "table"]
RendererChoice = Literal["egl", "tiny"]

PHYSICS_HZ = 240.0
"""Default physics rate, Hz: the step is 1/240 s."""

SOLVER_ITERATIONS = 50
"""pybullet ``numSolverIterations`` (its default): a pile stirred by a sweep comes to rest and sleeps
again within a few seconds; with 20 its blocks keep jittering above the sleep threshold and the
pile never sleeps (~3x real time from then on instead of >50x)."""

WARMUP_STEPS = 3
"""Physics steps taken after loading the robot, before the clock starts (see :meth:`SimBackend.launch`)."""

GRAVITY = 9.81
"""Gravity, m/s^2, along -z."""

HEAD_CAMERA = "head"
"""The bin world's camera: HIRO's head Kinect V2, registered, in ``head_camera_optical``."""

OVERHEAD_CAMERA = "overhead"
"""The table world's camera: a fixed Kinect V2 above the table (its pose: ``workspaces/table.yaml``)."""

CAMERA_COLOUR: Mapping[str, CameraIntrinsics | None] = MappingProxyType({HEAD_CAMERA: None, OVERHEAD_CAMERA: KINECT_V2_COLOUR_QHD})
"""The colour image each camera renders, by camera name: None registers it to the depth image
(HIRO's head camera, pixel for pixel); a camera not named here gives the Kinect V2's own 960 x 540."""


@dataclass(frozen=True)
class SimOptions:
    """The simulation's options (see :func:`clutterbt.backends.sim.factory.create` for their parsing).

    Attributes:
        world: ``bin`` (HIRO, bin of blocks) or ``table`` (MICO2, objects on a table).
        seed: seeds the scene and the cameras' noise.
        gui: open a pybullet window (needs a display).
        renderer: ``egl`` (the EGL plugin, falling back to TinyRenderer) or ``tiny``.
        n_blocks: bin world: how many blocks (None: the scene's default).
        target: table world: the target's class (None: the scene's choice).
        obstacles: table world: how many obstacles (None: the scene's default).
        interfering: table world: how many of them interfere with the grasp (None: the scene's choice).
        physics_hz: physics steps per second.
        solver_iterations: constraint-solver iterations per physics step.
        early_sleep: put the scene's objects to sleep once nothing has moved for 0.5 s
            (:mod:`~clutterbt.backends.sim.settle`), instead of only after Bullet's 2 s at rest.
        freeze_far: make scene objects at rest farther than 6 cm from everything that moves static
            until something comes near (:mod:`~clutterbt.backends.sim.freeze`); off by default.
        coast: take the robot's motion through free space kinematically, without physics steps,
            while the scene is at rest (:mod:`~clutterbt.backends.sim.coast`).
        calibration_target: table world: carry the calibration plate on the arm's tool (visual only); None: no plate.
        camera_offset: mount the fixed cameras off their nominal pose by (x, y, z mm, then a rotation
            vector rx, ry, rz in degrees) in the nominal optical frame (:func:`camera_offset_transform`);
            their frames report the nominal pose. None: the cameras are where the workspace says.
        calibration: a calibration file (:mod:`clutterbt.backends.calibration`): its camera's frames
            carry its ``T_world_camera``. None: the frames carry the nominal pose.
        physics: the physics profile physics_hz, solver_iterations, early_sleep, freeze_far and coast came from (``reference`` or ``fast``,
            :mod:`~clutterbt.backends.sim.profiles`); a label: the options themselves are what runs.
    """

    world: World = "bin"
    seed: int = 0
    gui: bool = False
    renderer: RendererChoice = "egl"
    n_blocks: int | None = None
    target: str | None = None
    obstacles: int | None = None
    interfering: int | None = None
    physics_hz: float = PHYSICS_HZ
    solver_iterations: int = SOLVER_ITERATIONS
    early_sleep: bool = True
    freeze_far: bool = False
    coast: bool = True
    calibration_target: bool | None = None
    camera_offset: tuple[float, float, float, float, float, float] | None = None
    calibration: str | None = None
    physics: str = "reference"

    def as_dict(self) -> dict[str, Any]:
        """The options that are set, JSON-able."""
        return {k: v for k, v in asdict(self).items() if v is not None}


class SimBackend:
    """A running simulation (see the module docstring). Create it with :meth:`launch`.

    Attributes:
        options: what it was launched with (``options.world``: which shipped workspace, robot and scene).
        client_id: its pybullet client.
        scene: the world's scene (``BinScene`` or ``TableScene``: ``objects``, ``static_bodies``).
        robot: the simulated robot.
        calibration_plate: the calibration target's plate (option ``calibration_target``), or None.
    """

    def __init__(
        self,
        options: SimOptions,
        workspace: Workspace,
        client_id: int,
        clock: StepClock,
        log: DeviceLog,
        renderer: Renderer,
        scene: Any,
        robot: SimRobot,
        arms: Mapping[str, SimArm],
        suction: SimSuction | None,
        gripper: SimGripper | None,
        cameras: Mapping[str, Camera],
        settler: Settler | None = None,
        freezer: Freezer | None = None,
        coaster: Coaster | None = None,
        calibration_plate: CalibrationPlate | None = None,
    ) -> None:
        self.options = options
        self._workspace = workspace
        self.client_id = client_id
        self.scene = scene
        self.robot = robot
        self._clock = clock
        self._log = log
        self._renderer = renderer
        self._arms = MappingProxyType(dict(arms))
        self._arm_list = list(arms.values())
        self._suction = suction
        self._gripper = gripper
        self._cameras = MappingProxyType(dict(cameras))
        self._settler = settler
        self._freezer = freezer
        self._coaster = coaster
        self._asked = 0.0
        self._closed = False
        self._open_width: float | None = None
        self.calibration_plate = calibration_plate

    @classmethod
    def launch(cls, options: SimOptions) -> SimBackend:
        """Connect a pybullet client, build the world, load the robot at home, set up tools and cameras.

        Raises:
            ValueError: ``options.gui`` without a display (no ``DISPLAY`` on Linux), a workspace file
                that is not valid (:class:`~clutterbt.backends.workspace.WorkspaceError`), or a camera
                mount on a link the robot does not have.
            RuntimeError: pybullet cannot connect or load the robot.
        """
        workspace = shipped_workspace(options.world)
        calibration = _calibration(options, workspace)
        if options.gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise ValueError("option gui needs a display, and DISPLAY is not set (run without gui, or set DISPLAY)")
        client = int(p.connect(p.GUI if options.gui else p.DIRECT))
        if client < 0:
            raise RuntimeError("pybullet could not connect" + (" a GUI (is there a display?)" if options.gui else ""))
        try:
            dt = 1.0 / options.physics_hz
            p.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=client)
            p.setPhysicsEngineParameter(
                fixedTimeStep=dt,
                numSolverIterations=options.solver_iterations,
                numSubSteps=0,
                deterministicOverlappingPairs=1,
                physicsClientId=client,
            )
            renderer = Renderer.create(client, "tiny" if options.gui else options.renderer)
            scene: scenes.BinScene | scenes.TableScene
            if options.world == "bin":
                scene = scenes.build_bin_world(client, seed=options.seed, workspace=workspace, n_blocks=options.n_blocks, physics=None)
                model = hiro_model()
            else:
                scene = scenes.build_table_world(
                    client,
                    seed=options.seed,
                    workspace=workspace,
                    target=options.target,
                    obstacles=options.obstacles,
                    interfering=options.interfering,
                    physics=None,
                )
                model = mico2_model()
            clock = StepClock(dt)
            log = DeviceLog(clock.now)
            robot = SimRobot.load(client, model, clock.now)
            # Resetting the robot's joints to home wakes the settled scene for the first two steps
            # (Bullet's islands still see the links' stale bounding boxes): take them (off the clock,
            # the robot holding home) and put the scene back to sleep as its generator left it, and the robot with it.
            for _ in range(WARMUP_STEPS):
                p.stepSimulation(physicsClientId=client)
            for body in [*(obj.body_id for obj in scene.objects), robot.body_id]:
                p.changeDynamics(body, BASE_LINK, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=client)
            arms = {name: SimArm(robot, group, clock, log) for name, group in model.arms.items()}
            plate = CalibrationPlate.create(client, robot, model.arms["arm"].tool_frame, CALIBRATION_TARGET) if options.calibration_target else None
            offset = camera_offset_transform(options.camera_offset) if options.camera_offset is not None else None
            suction = SimSuction(robot, clock, log, _block_models(scene)) if options.world == "bin" else None
            gripper = SimGripper(robot, clock, log) if options.world == "table" else None
            noise = DepthNoiseModel()
            cameras: dict[str, Camera] = {}
            for mount in workspace.cameras:
                pose_fn, reported = _pose_fn(robot, mount, options.world), None
                if offset is not None and mount.fixed:
                    pose_fn, reported = _fixed(mount.pose() @ offset), mount.pose()
                if calibration is not None and calibration.camera == mount.name:
                    reported = calibration.T_world_camera
                cameras[mount.name] = SimCamera(
                    client_id=client,
                    renderer=renderer,
                    name=mount.name,
                    intrinsics=KINECT_V2_DEPTH,
                    pose_fn=pose_fn,
                    clock_fn=clock.now,
                    noise=noise,
                    seed=options.seed,
                    rgb_intrinsics=CAMERA_COLOUR.get(mount.name, KINECT_V2_COLOUR_QHD),
                    reported_pose=reported,
                    before_render=plate.follow if plate is not None else None,
                )
            if calibration is not None:
                workspace = _with_camera_pose(workspace, calibration.camera, calibration.T_world_camera)

            def held() -> tuple[int, ...]:
                body = suction.attached_body() if suction is not None else gripper.held_body() if gripper is not None else None
                return () if body is None else (body,)

            movable = [obj.body_id for obj in scene.objects]
            settler = Settler(client, movable, dt, exclude=held) if options.early_sleep else None
            freezer = Freezer(client, movable, robot.body_id, dt, exclude=held) if options.freeze_far else None
            coaster = Coaster(client, robot.body_id, movable, scene.static_bodies) if options.coast else None
        except BaseException:
            if p.isConnected(physicsClientId=client):
                p.disconnect(physicsClientId=client)
            raise
        return cls(options, workspace, client, clock, log, renderer, scene, robot, arms, suction, gripper, cameras, settler, freezer, coaster, plate)

    # -- RobotBackend ------------------------------------------------------------------------------

    @property
    def description(self) -> RobotModel:
        """The robot's URDF, base pose, arm groups and limits."""
        return self.robot.model

    @property
    def arms(self) -> Mapping[str, Arm]:
        """Arms by name (bin: ``right``, ``left``, ``waist``, ``head``; table: ``arm``)."""
        return self._arms

    @property
    def suction(self) -> Suction | None:
        """The suction nozzle (bin world), else None."""
        return self._suction

    @property
    def gripper(self) -> Gripper | None:
        """The gripper (table world), else None."""
        return self._gripper

    @property
    def cameras(self) -> Mapping[str, Camera]:
        """Cameras by name (bin: ``head``; table: ``overhead``)."""
        return self._cameras

    @property
    def workspace(self) -> Workspace:
        """The static geometry and camera mounts: the shipped workspace of ``options.world`` (``backends/workspaces/<world>.yaml``)."""
        return self._workspace

    def faults(self) -> list[Fault]:
        """Faults since the last call, oldest first (then cleared)."""
        return self._log.take_faults()

    def now(self) -> float:
        """Sim time, seconds: physics steps taken times the step."""
        return self._clock.now()

    def advance(self, dt: float) -> None:
        """Let ``dt`` seconds of sim time pass (rounded to whole physics steps, see the module docstring).

        Raises:
            ValueError: ``dt`` is negative or not finite.
            RuntimeError: the backend is closed.
        """
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f"advance(dt) needs a finite dt >= 0, got {dt}")
        self._check_open()
        self._asked += dt
        steps = round(self._asked / self._clock.dt) - self._clock.steps
        if steps > 0 and self._may_coast(steps):
            self._coast(steps)
            return
        client = self.client_id
        arms, suction, gripper, settler, freezer = self._arm_list, self._suction, self._gripper, self._settler, self._freezer
        for _ in range(steps):
            for arm in arms:
                arm.pre_step()
            p.stepSimulation(physicsClientId=client)
            self._clock.tick()
            for arm in arms:
                arm.post_step()
            if suction is not None and suction.busy:
                suction.post_step()
            if gripper is not None:
                gripper.post_step()
            if settler is not None:
                settler.post_step()
            if freezer is not None:
                freezer.post_step()
        self._refresh_busy()

    def attach_event_sink(self, sink: EventSink) -> None:
        """Report commands, results and faults to ``sink`` from now on; note the gripper's opening at the start."""
        self._log.attach(sink)
        if self.gripper is not None and self._open_width is None:
            self._open_width = self.gripper.width()

    def end_checks(self, success: bool) -> list[dict[str, Any]]:
        """The robot's end-of-run invariants (:func:`clutterbt.backends.invariants.end_checks`)."""
        return end_checks(self, success, self._open_width)

    def info(self) -> dict[str, Any]:
        """Name, world, seed, options and renderer, JSON-able."""
        return {
            "name": "sim",
            "world": self.options.world,
            "seed": self.options.seed,
            "options": self.options.as_dict(),
            "renderer": self._renderer.name,
            "robot": self.robot.model.name,
            "physics_hz": self.options.physics_hz,
            "physics": self.options.physics,
            "early_sleeps": self._settler.forced if self._settler is not None else 0,
            "coasted_s": self._coaster.coasted_steps * self._clock.dt if self._coaster is not None else 0.0,
        }

    def close(self) -> None:
        """Release the renderer and disconnect the pybullet client; idempotent."""
        if self._closed:
            return
        self._closed = True
        self._renderer.close()
        if p.isConnected(physicsClientId=self.client_id):
            p.disconnect(physicsClientId=self.client_id)

    # -- for the oracle, benchmarks and tests --------------------------------------------------------

    def suction_attached(self) -> int | None:
        """The body the suction nozzle holds, or None (also None in the table world)."""
        return self._suction.attached_body() if self._suction is not None else None

    def gripper_held(self) -> int | None:
        """The body between the gripper's fingers, or None (also None in the bin world)."""
        return self._gripper.held_body() if self._gripper is not None else None

    def camera(self, name: str) -> Camera:
        """The camera ``name``; KeyError naming the cameras there are."""
        try:
            return self._cameras[name]
        except KeyError:
            raise KeyError(f"no camera {name!r} in the {self.options.world} world (cameras: {sorted(self._cameras)})") from None

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    def __enter__(self) -> SimBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"SimBackend(world={self.options.world!r}, seed={self.options.seed}, t={self.now():.3f} s{', closed' if self._closed else ''})"

    # -- internals ---------------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("the sim backend is closed")

    def _may_coast(self, steps: int) -> bool:
        """Whether the next ``steps`` steps may be coasted (:mod:`.coast`): tools idle or carrying, robot clear of everything."""
        coaster, suction, gripper = self._coaster, self._suction, self._gripper
        if coaster is None or not any(arm.busy for arm in self._arm_list):
            return False
        if gripper is not None and (gripper.busy or gripper.held_body() is not None):
            return False
        if suction is not None and not suction.coastable:
            return False
        excursions: list[NDArray[np.float64]] = []
        indices: list[int] = []
        links = set[int]()
        for arm in self._arm_list:
            excursion = arm.excursion(steps)
            if excursion.any():
                arm_indices = self.robot.joint_indices(arm.joint_names)
                excursions.append(excursion)
                indices += arm_indices
                links.update(self.robot.subtree(arm_indices[0]))
        # one forward-kinematics read for every moving arm's lever arms
        bound = excursion_bound(np.concatenate(excursions), self.robot.lever_arms(indices), coaster.params.pad_m) if indices else 0.0
        return coaster.clear_for(bound, sorted(links), suction.attached_body() if suction is not None else None, self._clock.steps, steps)

    def _coast(self, steps: int) -> None:
        assert self._coaster is not None
        self._coaster.settle(self._suction.attached_body() if self._suction is not None else None)
        self._clock.skip(steps)
        for arm in self._arm_list:
            arm.coast()
        if self._suction is not None:
            self._suction.coast()
        self._coaster.coasted_steps += steps
        self._refresh_busy()

    def _refresh_busy(self) -> None:
        busy = any(arm.busy for arm in self._arm_list)
        busy = busy or (self._gripper is not None and self._gripper.busy)
        busy = busy or (self._suction is not None and self._suction.is_on and self._suction.attached_body() is None)
        self.robot.set_busy(busy)


def camera_offset_transform(offset: tuple[float, float, float, float, float, float]) -> NDArray[np.float64]:
    """``T_nominal_true`` (4x4) of a ``camera_offset``: translation (x, y, z) mm, then rotation vector (rx, ry, rz) degrees.

    Both are in the nominal optical frame (x image right, y image down, z forward): ``(0, 0, 10, 0, 0, 0)``
    mounts the camera 10 mm further along its axis, ``(0, 0, 0, 0, 0, 1)`` turns it 1 degree about its axis.
    """
    vector = np.radians(np.asarray(offset[3:], dtype=np.float64))
    angle = float(np.linalg.norm(vector))
    transform = np.eye(4)
    if angle > 0.0:
        transform[:3, :3] = axis_angle_matrix(vector / angle, angle)
    transform[:3, 3] = np.asarray(offset[:3], dtype=np.float64) / 1000.0
    return transform


def _calibration(options: SimOptions, workspace: Workspace) -> CameraCalibration | None:
    """The calibration file of ``options.calibration``, read and checked against the workspace's fixed cameras; None without one.

    Raises:
        ValueError: the file cannot be used (:class:`~clutterbt.backends.calibration.CalibrationFileError`,
            naming it), or names a camera the world has no fixed mount for.
    """
    if options.calibration is None:
        return None
    calibration = read_calibration(options.calibration)
    fixed = [mount.name for mount in workspace.cameras if mount.fixed]
    if calibration.camera not in fixed:
        raise ValueError(
            f"calibration file {options.calibration}: camera {calibration.camera!r} is not a fixed camera of the {options.world} world"
            f" (fixed cameras: {', '.join(fixed) or 'none'})"
        )
    return calibration


def _with_camera_pose(workspace: Workspace, name: str, T_world_camera: NDArray[np.float64]) -> Workspace:  # noqa: N803 - frame names are capitalised
    """``workspace`` with the fixed camera ``name`` mounted at ``T_world_camera`` (4x4)."""
    m = np.asarray(T_world_camera, dtype=np.float64).tolist()
    rows: Matrix4Rows = (tuple(m[0]), tuple(m[1]), tuple(m[2]), tuple(m[3]))
    mounts = tuple(replace(m, T_world_camera=rows) if m.name == name else m for m in workspace.cameras)
    return replace(workspace, cameras=mounts)


def _fixed(pose: NDArray[np.float64]) -> Callable[[], NDArray[np.float64]]:
    """A pose function returning a copy of ``pose`` (4x4) each call."""
    fixed = np.array(pose, dtype=np.float64)
    fixed.setflags(write=False)
    return fixed.copy


def _pose_fn(robot: SimRobot, mount: CameraMount, world: str) -> Callable[[], NDArray[np.float64]]:
    """The camera's ``T_world_camera`` now (4x4, a new array each call): its fixed pose, else the pose of the robot link carrying it.

    Raises:
        ValueError: the link is not one of the robot's.
    """
    if mount.fixed:
        fixed = mount.pose()
        fixed.setflags(write=False)
        return fixed.copy
    link = mount.link
    assert link is not None
    if link not in robot.link_names:
        raise ValueError(f"workspace {world}: camera {mount.name!r} is carried by link {link!r}, which robot {robot.model.name!r} does not have")
    return lambda: robot.link_pose(link)


def _block_models(scene: Any) -> dict[int, ObjectModel]:
    """Object-database models of the scene's blocks by body id (for the suction's face checks)."""
    db: ObjectDatabase | None = None
    models: dict[int, ObjectModel] = {}
    for obj in scene.objects:
        model = getattr(obj, "model", None)
        if not isinstance(model, ObjectModel):
            if getattr(obj, "kind", None) != "block" or not isinstance(model, int | str):
                continue
            db = db or load_blocks()
            found = db.objects.get(model) if isinstance(model, int) else next((m for m in db.objects.values() if m.name == model), None)
            if found is None:
                continue
            model = found
        if model.virtual and model.stands_for is not None:
            db = db or load_blocks()
            model = db.objects[model.stands_for]
        models[int(obj.body_id)] = model
    return models
