"""The backend contract suite: every backend registered under ``clutterbt.backends`` must pass it.

Parametrized over the installed entry points (``importlib.metadata``), each with a few small option
sets from :data:`OPTIONS` (a backend not listed there is tested once with no options; an option's
value may be :class:`Recorded`, a session fixture's value, such as the frame folders the stub drivers
play, recorded from the sim by ``tests/backends/conftest.py``). What it
checks is what skills and the executive rely on, whatever drives the robot:

- it is a :class:`~clutterbt.backends.protocols.RobotBackend` and an executive
  :class:`~clutterbt.executive.backend.Backend` (runtime-checkable protocols);
- ``now()`` advances by ``dt``;
- arms report limits and joint states of the right shape;
- an out-of-limit trajectory fails at once, with a reason, and is recorded as a fault;
- a small valid motion succeeds and ends near its goal; cancel stops a motion (CANCELLED, then the
  joints stop moving);
- cameras capture :class:`~clutterbt.backends.types.RGBDFrame` of their intrinsics' sizes, with some
  valid depth;
- the tools answer (suction on/off and pressure; gripper open/width);
- an attached event sink receives ``command`` and ``result`` events with a ``device``;
- ``close()`` is idempotent.

One backend per option set is shared by the tests of this module (they leave it where they found it,
give or take a small joint motion); the ``close()`` test makes its own.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from importlib import metadata
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.protocols import ActionHandle, Arm, Camera, Gripper, RobotBackend, Suction
from clutterbt.backends.robot_model import RobotModel
from clutterbt.backends.types import ActionStatus, Fault, JointState, JointTrajectory, RGBDFrame
from clutterbt.backends.workspace import Workspace
from clutterbt.executive.backend import Backend

Array = npt.NDArray[np.float64]
GROUP = "clutterbt.backends"


@dataclass(frozen=True)
class Recorded:
    """An option value that is a session fixture's (``fixture``'s name), resolved when the backend is made."""

    fixture: str

    def __str__(self) -> str:
        return f"<{self.fixture}>"


OPTIONS: dict[str, list[dict[str, Any]]] = {
    "sim": [{"world": "bin", "n_blocks": 4, "seed": 1}, {"world": "table", "obstacles": 1, "seed": 1}],
    # The stub drivers play frames recorded from the sim; on_refusal=fail is the contract's plain
    # behaviour (a refused trajectory's handle fails; the default, stop, ends a dry run instead).
    "hiro": [{"frames": Recorded("bin_frames"), "on_refusal": "fail"}],
    "mico2": [{"frames": Recorded("table_frames"), "on_refusal": "fail", "world": "table"}],
    # The fault-injection wrapper with no faults planned: transparent, so it keeps the wrapped driver's contract.
    "faults": [{"backend": "hiro", "frames": Recorded("bin_frames"), "on_refusal": "fail"}],
}
"""Small option sets per backend name (the first is also the cheapest, used for the close() test)."""

GOAL_TOLERANCE = 0.02
"""How close (rad) a backend must end a small motion to its goal (generous: stubs may be coarse)."""

CAMERA_SIZES: dict[str, dict[str, tuple[tuple[int, int], tuple[int, int]]]] = {
    "sim": {"head": ((424, 512), (424, 512)), "overhead": ((424, 512), (540, 960))},
    "hiro": {"head": ((424, 512), (424, 512))},
    "mico2": {"overhead": ((424, 512), (540, 960))},
}
"""Documented (depth (H, W), colour (H, W)) sizes of a backend's cameras, where known."""


def _cases() -> list[Any]:
    cases = []
    for entry in sorted(metadata.entry_points(group=GROUP), key=lambda e: e.name):
        for options in OPTIONS.get(entry.name, [{}]):
            label = entry.name + "".join(f"-{k}={v}" for k, v in options.items() if k != "seed")
            cases.append(pytest.param((entry.name, options), id=label))
    return cases


def _factory(name: str) -> Callable[[Mapping[str, Any]], Any]:
    (entry,) = [e for e in metadata.entry_points(group=GROUP) if e.name == name]
    factory = entry.load()
    assert callable(factory)
    return factory  # type: ignore[no-any-return]


def _resolved(request: pytest.FixtureRequest, options: Mapping[str, Any]) -> dict[str, Any]:
    """``options`` with every :class:`Recorded` value replaced by its fixture's."""
    return {k: (str(request.getfixturevalue(v.fixture)) if isinstance(v, Recorded) else v) for k, v in options.items()}


@pytest.fixture(scope="module", params=_cases())
def case(request: pytest.FixtureRequest) -> Iterator[tuple[str, Any]]:
    name, options = request.param
    backend = _factory(name)(_resolved(request, options))
    yield name, backend
    backend.close()


def _run(backend: RobotBackend, handle: ActionHandle, timeout: float) -> None:
    steps = 0
    while not handle.status().done and steps * 0.05 < timeout:
        backend.advance(0.05)
        steps += 1


def _small_motion(arm: Arm, amplitude: float = 0.05) -> tuple[JointTrajectory, Array]:
    """A raised-cosine move of ``amplitude`` rad on the arm's first joint, at half its limits, away from the nearer limit."""
    q0 = arm.state().positions
    name = arm.joint_names[0]
    lim = arm.limits[name]
    sign = 1.0 if (lim.upper - q0[0]) >= (q0[0] - lim.lower) else -1.0
    goal = q0.copy()
    goal[0] += sign * amplitude
    duration = max(0.2, amplitude * math.pi / lim.velocity, math.sqrt(amplitude * math.pi**2 / lim.acceleration))
    t = np.linspace(0.0, duration, math.ceil(duration * 100) + 1)
    s = (1 - np.cos(math.pi * t / duration)) / 2
    sd = math.pi / (2 * duration) * np.sin(math.pi * t / duration)
    sdd = math.pi**2 / (2 * duration**2) * np.cos(math.pi * t / duration)
    d = goal - q0
    return JointTrajectory(arm.joint_names, t, q0 + s[:, None] * d, sd[:, None] * d, sdd[:, None] * d), goal


def _first_arm(backend: RobotBackend) -> Arm:
    return backend.arms[sorted(backend.arms)[0]]


def test_it_implements_both_protocols(case: tuple[str, Any]) -> None:
    _, backend = case
    assert isinstance(backend, RobotBackend)
    assert isinstance(backend, Backend)
    assert isinstance(backend.description, RobotModel)
    assert isinstance(backend.workspace, Workspace)
    assert not hasattr(backend, "world"), "skills get the workspace, never a world's name"
    assert {mount.name for mount in backend.workspace.cameras} == set(backend.cameras), "every camera has its mount"
    assert backend.arms, "a backend has at least one arm"
    for arm in backend.arms.values():
        assert isinstance(arm, Arm)
    for camera in backend.cameras.values():
        assert isinstance(camera, Camera)
    assert backend.suction is None or isinstance(backend.suction, Suction)
    assert backend.gripper is None or isinstance(backend.gripper, Gripper)
    info = backend.info()
    assert isinstance(info, dict)
    assert isinstance(info.get("name"), str)
    assert "seed" in info


def test_now_advances_by_dt(case: tuple[str, Any]) -> None:
    _, backend = case
    start = backend.now()
    backend.advance(0.2)
    assert backend.now() - start == pytest.approx(0.2, abs=0.01)
    backend.advance(0.05)
    assert backend.now() - start == pytest.approx(0.25, abs=0.01)


def test_arms_report_limits_and_states_of_the_right_shape(case: tuple[str, Any]) -> None:
    _, backend = case
    for name, arm in backend.arms.items():
        assert arm.name == name
        joints = arm.joint_names
        assert joints
        assert len(set(joints)) == len(joints)
        assert set(arm.limits) == set(joints)
        for j in joints:
            lim = arm.limits[j]
            assert lim.lower < lim.upper
            assert lim.velocity > 0
            assert lim.acceleration > 0
            assert lim.jerk > 0
        state = arm.state()
        assert isinstance(state, JointState)
        assert state.names == joints
        assert state.positions.shape == (len(joints),)
        assert state.velocities.shape == (len(joints),)
        assert np.all(np.isfinite(state.positions))
        for j, q in zip(joints, state.positions, strict=True):
            assert arm.limits[j].lower - 1e-6 <= q <= arm.limits[j].upper + 1e-6
        pose = arm.tool_pose()
        assert pose.shape == (4, 4)
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-6)


def test_an_out_of_limit_trajectory_fails_at_once_with_a_reason_and_a_fault(case: tuple[str, Any]) -> None:
    _, backend = case
    backend.faults()
    arm = _first_arm(backend)
    q0 = arm.state().positions
    name = arm.joint_names[0]
    beyond = q0.copy()
    beyond[0] = arm.limits[name].upper + 0.3
    traj = JointTrajectory(arm.joint_names, np.array([0.0, 5.0, 10.0]), np.stack([q0, beyond, q0]))
    handle = arm.execute(traj)
    assert handle.status() is ActionStatus.FAILED
    assert handle.reason
    assert name in handle.reason
    faults = backend.faults()
    assert faults
    assert all(isinstance(f, Fault) for f in faults)
    assert any(f.device == arm.name for f in faults)
    assert backend.faults() == []
    backend.advance(0.1)
    np.testing.assert_allclose(arm.state().positions, q0, atol=1e-3)  # nothing moved


def test_a_small_valid_motion_succeeds_and_ends_at_its_goal(case: tuple[str, Any]) -> None:
    _, backend = case
    arm = _first_arm(backend)
    traj, goal = _small_motion(arm)
    handle = arm.execute(traj)
    assert handle.status() is ActionStatus.RUNNING
    _run(backend, handle, traj.duration + 3.0)
    assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
    assert handle.progress() == pytest.approx(1.0)
    assert np.max(np.abs(arm.state().positions - goal)) <= GOAL_TOLERANCE
    back, _ = _small_motion(arm)  # and back towards where it was (away from the nearer limit again)
    _run(backend, arm.execute(back), back.duration + 3.0)


def test_cancel_stops_a_motion(case: tuple[str, Any]) -> None:
    _, backend = case
    arm = _first_arm(backend)
    traj, goal = _small_motion(arm, amplitude=0.3)
    handle = arm.execute(traj)
    backend.advance(traj.duration / 3)
    handle.cancel()
    handle.cancel()
    backend.advance(1.0)
    assert handle.status() is ActionStatus.CANCELLED
    here = arm.state().positions
    backend.advance(0.3)
    assert np.max(np.abs(arm.state().positions - here)) < 1e-3, "the joints stopped moving"
    assert np.max(np.abs(here - goal)) > GOAL_TOLERANCE, "it stopped short of the goal"


def test_cameras_capture_frames_of_their_documented_sizes(case: tuple[str, Any]) -> None:
    name, backend = case
    assert backend.cameras, "each world has a camera"
    for cam_name, camera in backend.cameras.items():
        frame = camera.capture()
        assert isinstance(frame, RGBDFrame)
        assert frame.camera == cam_name == camera.name
        assert frame.depth.shape == (camera.intrinsics.height, camera.intrinsics.width)
        assert frame.depth.dtype == np.float32
        assert frame.rgb.dtype == np.uint8
        assert frame.valid_fraction() > 0.1
        mount = backend.workspace.camera(cam_name)
        if mount.fixed:
            assert np.array_equal(frame.T_world_camera, mount.pose()), "a fixed camera is where the workspace says"
        valid = frame.depth[np.isfinite(frame.depth)]
        assert np.all(valid > 0.0)
        assert frame.stamp == pytest.approx(backend.now(), abs=1e-6)
        sizes = CAMERA_SIZES.get(name, {}).get(cam_name)
        if sizes is not None:
            assert frame.depth.shape == sizes[0]
            assert frame.rgb.shape[:2] == sizes[1]


def test_the_tools_answer(case: tuple[str, Any]) -> None:
    _, backend = case
    if backend.suction is not None:
        suction = backend.suction
        assert not suction.is_on
        suction.set(True)
        assert suction.is_on
        backend.advance(0.3)
        assert 0.0 < suction.pressure_kpa() < 110.0
        suction.set(False)
        assert not suction.is_on
        backend.advance(1.0)
        assert suction.pressure_kpa() > 90.0  # open to the air
    if backend.gripper is not None:
        gripper = backend.gripper
        assert 0.0 <= gripper.width() <= 0.2
        handle = gripper.open()
        _run(backend, handle, 5.0)
        assert handle.status() is ActionStatus.SUCCEEDED, handle.reason
        assert not gripper.grasp_detected()


def test_the_event_sink_receives_commands_and_results(case: tuple[str, Any]) -> None:
    _, backend = case
    events: list[tuple[str, dict[str, Any]]] = []

    class Sink:
        def emit(self, event: str, **fields: Any) -> None:
            events.append((event, fields))

    backend.attach_event_sink(Sink())
    arm = _first_arm(backend)
    traj, _ = _small_motion(arm, amplitude=0.02)
    handle = arm.execute(traj)
    _run(backend, handle, traj.duration + 3.0)
    back, _ = _small_motion(arm, amplitude=0.02)
    _run(backend, arm.execute(back), back.duration + 3.0)
    commands = [f for e, f in events if e == "command"]
    results = [f for e, f in events if e == "result"]
    assert commands
    assert results
    assert any(f.get("device") == arm.name for f in commands)
    assert any(f.get("device") == arm.name for f in results)


def test_close_is_idempotent(case: tuple[str, Any], request: pytest.FixtureRequest) -> None:
    name, _ = case
    backend = _factory(name)(_resolved(request, OPTIONS.get(name, [{}])[0]))
    backend.close()
    backend.close()
