"""Helpers shared by the simulator tests: a bare physics client, smooth timed moves and a small IK offset.

``smooth_move`` lives in :mod:`tests.backends.moves` (no pybullet) and is re-exported here.
Imported by the test modules as ``from tests.backends import simtools`` (pytest's importlib mode
resolves ``tests.backends`` from the root directory as a namespace package).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pybullet as p
from clutterbt.backends import objectdb
from clutterbt.backends.driver.clock import StepClock
from clutterbt.backends.driver.devicelog import DeviceLog
from clutterbt.backends.frames import pose_matrix
from clutterbt.backends.protocols import ActionHandle, Arm
from clutterbt.backends.robot_model import RobotModel, forward_kinematics
from clutterbt.backends.sim.backend import SOLVER_ITERATIONS, SimBackend
from clutterbt.backends.sim.robot import SimRobot
from clutterbt.backends.types import ActionStatus, JointTrajectory

from tests.backends.moves import smooth_move

Array = npt.NDArray[np.float64]
DT = 1.0 / 240.0
"""The physics step of the bare clients (s), the backend's own."""


def bare_client() -> int:
    """A new DIRECT pybullet client with gravity and the backend's step, solver and determinism settings."""
    client = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setPhysicsEngineParameter(fixedTimeStep=DT, numSolverIterations=SOLVER_ITERATIONS, deterministicOverlappingPairs=1, physicsClientId=client)
    return int(client)


@dataclass
class BareRig:
    """One robot in a bare client: what every device needs (test rigs add their devices as fields)."""

    client: int
    clock: StepClock
    log: DeviceLog
    robot: SimRobot


def load_robot(model: RobotModel) -> tuple[int, StepClock, DeviceLog, SimRobot]:
    """``model`` loaded at home into a new :func:`bare_client`, with a clock of ``DT`` steps and a device log on it."""
    client = bare_client()
    clock = StepClock(DT)
    log = DeviceLog(clock.now)
    robot = SimRobot.load(client, model, clock.now)
    return client, clock, log, robot


def run_until_done(handle: ActionHandle, step: Callable[[], None], timeout: float) -> None:
    """Call ``step`` (one physics step of ``DT``) until ``handle`` is done; fail after ``timeout`` s of simulated time."""
    for _ in range(round(timeout / DT)):
        if handle.status().done:
            return
        step()
    raise AssertionError(f"still running after {timeout} s: {handle}")


def offset_ik(model: RobotModel, q: Mapping[str, float], names: Sequence[str], frame: str, dx: Sequence[float]) -> Array:
    """Joint positions (of ``names``) that move ``frame`` by ``dx`` (m, base frame) keeping its orientation.

    Damped least squares on the URDF forward kinematics, starting from ``q`` (all joints).
    """
    q = dict(q)
    goal = forward_kinematics(model, q, frame)
    goal[:3, 3] += np.asarray(dx)
    for _ in range(50):
        pose = forward_kinematics(model, q, frame)
        rot = 0.5 * sum(np.cross(pose[:3, i], goal[:3, i]) for i in range(3))
        err = np.concatenate([goal[:3, 3] - pose[:3, 3], rot])
        if np.linalg.norm(err) < 1e-9:
            break
        jac = np.zeros((6, len(names)))
        for i, n in enumerate(names):
            dq = dict(q)
            dq[n] += 1e-6
            moved = forward_kinematics(model, dq, frame)
            jac[:3, i] = (moved[:3, 3] - pose[:3, 3]) / 1e-6
            r = moved[:3, :3] @ pose[:3, :3].T
            jac[3:, i] = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2e-6
        step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-10 * np.eye(6), err)
        for i, n in enumerate(names):
            q[n] += float(step[i])
    return np.array([q[n] for n in names])


def tool_offset_move(arm: Arm, model: RobotModel, dx: Sequence[float]) -> JointTrajectory:
    """A smooth move of ``arm`` from where it is that shifts its tool frame by ``dx`` (m, base frame), orientation kept.

    Joints outside the arm stay at ``model.home`` for the IK.
    """
    here = dict(model.home)
    here.update(zip(arm.joint_names, arm.state().positions, strict=True))
    goal = offset_ik(model, here, arm.joint_names, arm.tool_frame, dx)
    return smooth_move(arm.joint_names, arm.state().positions, goal, arm.limits)


def top_face(backend: SimBackend) -> tuple[int, Array] | None:
    """The highest block face of at least 30 x 30 mm that points up (within 8 deg): (body, centre)."""
    db = objectdb.load_blocks()
    best: tuple[int, Array] | None = None
    for obj in backend.scene.objects:
        pose = pose_matrix(*p.getBasePositionAndOrientation(obj.body_id, physicsClientId=backend.client_id))
        model = db.objects[int(obj.model)]
        for face in objectdb.face_frames(model):
            if face.shape != "rectangle" or min(db.surfaces[face.surface_id].size_mm) < 30.0:
                continue
            if (pose[:3, :3] @ face.normal)[2] > math.cos(math.radians(8.0)):
                centre = pose[:3, :3] @ face.centre + pose[:3, 3]
                if best is None or centre[2] > best[1][2]:
                    best = (obj.body_id, centre)
    return best


def move_tool(backend: SimBackend, arm: Arm, dx: Sequence[float]) -> tuple[ActionStatus, float]:
    """Move ``arm``'s tool by ``dx`` (m, base frame) and wait; (how it ended, how long it took in sim time, s)."""
    handle = arm.execute(tool_offset_move(arm, backend.description, dx))
    start = backend.now()
    while not handle.status().done:
        backend.advance(0.05)
    return handle.status(), backend.now() - start


def press_and_seal(backend: SimBackend) -> int | None:
    """Press the right nozzle 2.5 mm onto the pile's top face (:func:`top_face`) and turn the vacuum on for 0.5 s.

    Returns the body under the nozzle, or None when the pile has no such face.
    """
    found = top_face(backend)
    if found is None:
        return None
    body, centre = found
    arm, suction = backend.arms["right"], backend.suction
    assert suction is not None
    for dx in (centre + np.array([0.0, 0.0, 0.03]) - arm.tool_pose()[:3, 3], (0.0, 0.0, -0.0325)):  # above the face, then onto it
        status, _ = move_tool(backend, arm, dx)
        assert status is ActionStatus.SUCCEEDED
    suction.set(True)
    backend.advance(0.5)
    return body
