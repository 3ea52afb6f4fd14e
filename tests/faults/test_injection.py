"""Each fault class injected at the contract of a real backend (the stub drivers' fake controllers): what a skill then sees.

The wrapper is built around a HIRO or MICO2 driver playing recorded frames; each test injects one
fault class and checks what the arm, tool or camera reports, and what the wrapped device really did
(a dry seal leaves the wrapped vacuum off; a protective stop leaves the arm short of its goal).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from clutterbt.backends.errors import BackendDisconnected, BackendFailure, CameraError
from clutterbt.backends.faults import FaultPlan, FaultSpec, FaultyBackend
from clutterbt.backends.protocols import ActionHandle, RobotBackend
from clutterbt.backends.types import ActionStatus
from clutterbt.executive.backend import create_backend
from clutterbt.skills.core.perception.frames import frame_problem

from tests.backends.moves import smooth_move


class Sink:
    """Collects events as the run log would."""

    def __init__(self) -> None:
        self.events: list[dict[str, object]] = []

    def emit(self, event: str, **fields: object) -> None:
        self.events.append({"event": event, **fields})


def _faulty(name: str, frames: Path, *specs: FaultSpec, seed: int = 0, **options: object) -> tuple[FaultyBackend, Sink]:
    inner = create_backend(name, {"frames": str(frames), **options})
    assert isinstance(inner, RobotBackend)
    backend = FaultyBackend(inner, FaultPlan(specs, seed), name)
    sink = Sink()
    backend.attach_event_sink(sink)
    return backend, sink


@pytest.fixture
def hiro(bin_frames: Path, request: pytest.FixtureRequest) -> Iterator[tuple[FaultyBackend, Sink]]:
    specs = request.param if isinstance(getattr(request, "param", None), tuple) else ()
    backend, sink = _faulty("hiro", bin_frames, *specs)
    yield backend, sink
    backend.close()


def _wait(backend: FaultyBackend, seconds: float) -> None:
    for _ in range(round(seconds / 0.05)):
        backend.advance(0.05)


def _run(backend: FaultyBackend, handle: ActionHandle, limit: float = 30.0) -> None:
    for _ in range(round(limit / 0.05)):
        if handle.status().done:
            return
        backend.advance(0.05)


def _move(backend: FaultyBackend, arm: str, delta: float = 0.3) -> ActionHandle:
    the_arm = backend.arms[arm]
    q0 = the_arm.state().positions
    q1 = q0.copy()
    q1[0] += delta
    return the_arm.execute(smooth_move(the_arm.joint_names, q0, q1, the_arm.limits))


def _injected(sink: Sink) -> list[str]:
    return [str(e["fault"]) for e in sink.events if e["event"] == "fault" and e.get("injected")]


@pytest.mark.parametrize("hiro", [(FaultSpec("suction_never_seals"),)], indirect=True)
def test_suction_never_seals_reads_open_air_and_leaves_the_wrapped_vacuum_off(hiro: tuple[FaultyBackend, Sink]) -> None:
    backend, sink = hiro
    suction = backend.suction
    assert suction is not None
    suction.set(True)
    _wait(backend, 1.0)
    assert suction.is_on, "commanded on, as the tree asked"
    assert suction.pressure_kpa() > 95.0, "open to the air: no seal"
    assert backend.inner.suction is not None
    assert not backend.inner.suction.is_on, "nothing was drawn in"
    assert _injected(sink) == ["suction_never_seals"]
    event = next(e for e in sink.events if e.get("injected"))
    assert (event["device"], event["call"]) == ("suction", 1)
    assert "nothing seals" in str(event["message"])


@pytest.mark.parametrize("hiro", [(FaultSpec("seal_lost", params={"after": 0.5}),)], indirect=True)
def test_a_lost_seal_holds_then_lets_go(hiro: tuple[FaultyBackend, Sink]) -> None:
    backend, _ = hiro
    suction = backend.suction
    assert suction is not None
    suction.set(True)
    _wait(backend, 0.45)
    assert suction.pressure_kpa() < 60.0, "sealed at first"
    _wait(backend, 1.5)
    assert suction.pressure_kpa() > 95.0, "the seal is gone"
    assert suction.is_on, "still commanded on: the tree must notice and switch it off"


@pytest.mark.parametrize("hiro", [(FaultSpec("pressure_stuck", at_call=2, params={"kpa": 42.0}),)], indirect=True)
def test_a_stuck_pressure_sensor_repeats_one_reading_from_the_call_it_sticks_at(hiro: tuple[FaultyBackend, Sink]) -> None:
    backend, _ = hiro
    suction = backend.suction
    assert suction is not None
    first = suction.pressure_kpa()
    assert first > 100.0
    assert [suction.pressure_kpa() for _ in range(3)] == [42.0, 42.0, 42.0]


@pytest.mark.parametrize("hiro", [(FaultSpec("protective_stop", device="right", params={"at": 0.5}),)], indirect=True)
def test_a_protective_stop_fails_the_motion_midway_with_the_arm_stopped_where_it_was(hiro: tuple[FaultyBackend, Sink]) -> None:
    backend, _ = hiro
    start = backend.arms["right"].state().positions.copy()
    handle = _move(backend, "right")
    _run(backend, handle)
    assert handle.status() is ActionStatus.FAILED
    assert "protective stop at 50 %" in handle.reason
    _wait(backend, 1.0)
    state = backend.arms["right"].state()
    assert np.max(np.abs(state.velocities)) < 1e-3, "at rest"
    assert 0.1 < state.positions[0] - start[0] < 0.29, "short of the goal (0.3 rad), past the start"


@pytest.mark.parametrize("hiro", [(FaultSpec("protective_stop", device="left"),)], indirect=True)
def test_a_fault_on_a_named_arm_spares_the_others(hiro: tuple[FaultyBackend, Sink]) -> None:
    backend, sink = hiro
    handle = _move(backend, "right")
    _run(backend, handle)
    assert handle.status() is ActionStatus.SUCCEEDED
    assert _injected(sink) == []


@pytest.mark.parametrize("hiro", [(FaultSpec("action_never_finishes", at_call=1),)], indirect=True)
def test_an_action_that_never_finishes_runs_until_cancelled(hiro: tuple[FaultyBackend, Sink]) -> None:
    backend, _ = hiro
    handle = _move(backend, "right")
    _wait(backend, 20.0)
    assert handle.status() is ActionStatus.RUNNING
    handle.cancel()
    assert handle.status() is ActionStatus.CANCELLED
    again = _move(backend, "right")
    _run(backend, again)
    assert again.status() is ActionStatus.SUCCEEDED, "at_call 1: only the first motion"


@pytest.mark.parametrize(
    ("fault", "problem"),
    [
        ("depth_nan", "no depth: 0 % of the pixels measured"),
        ("rgb_black", "the colour image is black"),
        ("frame_stale", "a stale frame: taken 10.0 s ago"),
        ("frame_wrong_size", "a frame of the wrong size: 256x212, the camera's model is 512x424"),
    ],
)
def test_each_bad_frame_is_one_a_perception_node_refuses(bin_frames: Path, fault: str, problem: str) -> None:
    backend, _ = _faulty("hiro", bin_frames, FaultSpec(fault))
    try:
        backend.advance(10.0)
        camera = backend.cameras["head"]
        good = backend.inner.cameras["head"].capture()
        assert frame_problem(good, camera, backend.now()) == ""
        assert frame_problem(camera.capture(), camera, backend.now()) == problem
    finally:
        backend.close()


def test_a_dropped_frame_is_a_camera_error(bin_frames: Path) -> None:
    backend, sink = _faulty("hiro", bin_frames, FaultSpec("frame_dropped", at_call=2))
    try:
        camera = backend.cameras["head"]
        camera.capture()
        with pytest.raises(CameraError, match="camera head delivered no frame"):
            camera.capture()
        camera.capture()
        assert _injected(sink) == ["frame_dropped"]
    finally:
        backend.close()


def test_a_backend_exception_is_a_backend_failure_naming_the_call(bin_frames: Path) -> None:
    backend, _ = _faulty("hiro", bin_frames, FaultSpec("backend_exception", device="suction"))
    try:
        with pytest.raises(BackendFailure, match=r"suction\.set raised a driver error"):
            backend.suction.set(True)  # type: ignore[union-attr]
        backend.arms["right"].state()  # other devices answer
    finally:
        backend.close()


def test_a_disconnect_fails_every_later_call_and_the_watchdog_stops_the_arm(bin_frames: Path) -> None:
    backend, _ = _faulty("hiro", bin_frames, FaultSpec("disconnect", at_time=1.0))
    try:
        handle = _move(backend, "right", 0.5)
        _wait(backend, 1.0)
        with pytest.raises(BackendDisconnected, match=r"the robot disconnected at t = 1\.00 s"):
            backend.arms["right"].state()
        with pytest.raises(BackendDisconnected):
            backend.cameras["head"].capture()
        _wait(backend, 2.0)
        assert handle.status() is ActionStatus.CANCELLED, "the controller's watchdog stopped the motion"
        checks = {c["name"]: c for c in backend.end_checks(False)}
        assert checks["no_arm_moving"]["holds"], checks
    finally:
        backend.close()


def test_probabilities_are_seeded_per_fault_and_independent_of_the_others(bin_frames: Path) -> None:
    def strikes(*specs: FaultSpec, seed: int) -> list[int]:
        backend, _ = _faulty("hiro", bin_frames, *specs, seed=seed)
        try:
            calls = []
            for call in range(1, 41):
                try:
                    backend.cameras["head"].capture()
                except CameraError:
                    calls.append(call)
            return calls
        finally:
            backend.close()

    dropped = FaultSpec("frame_dropped", probability=0.3)
    first = strikes(dropped, seed=4)
    assert first == strikes(dropped, seed=4), "the same seed, the same calls"
    assert first != strikes(dropped, seed=5)
    assert 4 <= len(first) <= 20, "about 30 % of 40"
    assert first == strikes(dropped, FaultSpec("pressure_stuck", probability=0.5), seed=4), "another fault draws from its own stream"


def test_gripper_faults_on_the_mico2(table_frames: Path) -> None:
    backend, sink = _faulty(
        "mico2", table_frames, FaultSpec("gripper_closes_on_nothing", at_call=1), FaultSpec("gripper_slip", at_call=2), grasp_width=0.05
    )
    try:
        gripper = backend.gripper
        assert gripper is not None
        _run(backend, gripper.close())
        assert (gripper.width(), gripper.grasp_detected()) == (0.0, False), "closed on nothing"
        assert backend.inner.gripper is not None
        assert backend.inner.gripper.width() > 0.08, "the real fingers never moved"
        _run(backend, gripper.open())
        _run(backend, gripper.close())
        assert gripper.grasp_detected(), "holding at first"
        _wait(backend, 2.0)
        assert not gripper.grasp_detected(), "then it slipped out"
        assert _injected(sink) == ["gripper_closes_on_nothing", "gripper_slip"]
    finally:
        backend.close()


def test_planning_faults_strike_the_named_planner_node_type(bin_frames: Path) -> None:
    backend, sink = _faulty(
        "hiro", bin_frames, FaultSpec("planner_timeout", device="PlanSuction", at_call=2), FaultSpec("ik_failure", device="PlanSweep")
    )
    try:
        assert backend.planning_fault("PlanSuction") == ""
        assert backend.planning_fault("PlanSuction") == "PlanSuction: the planner found no path within its time budget (injected planner_timeout)"
        assert backend.planning_fault("PlanHome") == ""
        assert backend.planning_fault("PlanSweep") == "PlanSweep: no inverse-kinematics solution for the goal (injected ik_failure)"
        assert _injected(sink) == ["planner_timeout", "ik_failure"]
    finally:
        backend.close()


def test_the_end_checks_fail_fingers_left_closed_on_nothing_and_accept_an_object_left_held(table_frames: Path) -> None:
    backend, _ = _faulty("mico2", table_frames, FaultSpec("gripper_closes_on_nothing", at_call=1), grasp_width=0.05)
    try:
        gripper = backend.gripper
        assert gripper is not None
        checks = {c["name"]: c for c in backend.end_checks(False)}
        assert checks["gripper_open_unless_holding"]["holds"], "open at the start"
        _run(backend, gripper.close())
        checks = {c["name"]: c for c in backend.end_checks(False)}
        assert not checks["gripper_open_unless_holding"]["holds"], "closed on nothing and left so"
        _run(backend, gripper.open())
        _run(backend, gripper.close())
        checks = {c["name"]: c for c in backend.end_checks(False)}
        assert checks["gripper_open_unless_holding"]["holds"]
        assert "left held, not dropped" in checks["gripper_open_unless_holding"]["detail"]
    finally:
        backend.close()


def test_the_end_checks_fail_a_vacuum_left_on_that_holds_nothing(bin_frames: Path) -> None:
    backend, _ = _faulty("hiro", bin_frames, FaultSpec("suction_never_seals"))
    try:
        assert backend.suction is not None
        backend.suction.set(True)
        _wait(backend, 1.0)
        checks = {c["name"]: c for c in backend.end_checks(False)}
        assert not checks["suction_off_unless_holding"]["holds"], checks["suction_off_unless_holding"]
        backend.suction.set(False)
        assert {c["name"]: c for c in backend.end_checks(False)}["suction_off_unless_holding"]["holds"]
    finally:
        backend.close()
