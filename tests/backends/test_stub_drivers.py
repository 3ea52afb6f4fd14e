"""The HIRO and MICO2 stub drivers: every kind of refusal (one test each, the message checked, nothing sent), cancel, faults, tools, names, options.

Both drivers run on their fake controllers and play frames recorded from the sim
(``tests/backends/conftest.py``); the contract suite (``test_contract.py``) covers the rest.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from clutterbt.backends.driver.refusal import CommandRefused
from clutterbt.backends.driver.stub import StubDriver
from clutterbt.backends.driver.tracking import PATH_TOLERANCE
from clutterbt.backends.hiro import config as hiro_config
from clutterbt.backends.hiro.factory import create as create_hiro
from clutterbt.backends.hiro.transport import FakeHrpsys
from clutterbt.backends.mico2 import config as mico2_config
from clutterbt.backends.mico2.factory import create as create_mico2
from clutterbt.backends.mico2.transport import FakeKinova
from clutterbt.backends.protocols import ActionHandle, Arm
from clutterbt.backends.robot_model import hiro_model, mico2_model, parse_urdf
from clutterbt.backends.types import ActionStatus, JointTrajectory
from clutterbt.executive.backend import create_backend
from clutterbt.executive.errors import UsageError

from tests.backends.moves import smooth_move

Array = npt.NDArray[np.float64]

ARM = {"hiro": "right", "mico2": "arm"}
"""The arm each test moves."""


def _make(name: str, frames: Path, **options: Any) -> StubDriver:
    factory = create_hiro if name == "hiro" else create_mico2
    driver = factory({"frames": str(frames), **options})
    assert isinstance(driver, StubDriver)
    return driver


@pytest.fixture(params=["hiro", "mico2"])
def robot(request: pytest.FixtureRequest, bin_frames: Path, table_frames: Path) -> tuple[str, Path]:
    """The driver's name and its frames."""
    return request.param, bin_frames if request.param == "hiro" else table_frames


@pytest.fixture
def driver(robot: tuple[str, Path]) -> Iterator[StubDriver]:
    """A driver in its default mode (``on_refusal=stop``: a dry run)."""
    made = _make(*robot)
    yield made
    made.close()


def _run(driver: StubDriver, handle: ActionHandle, timeout: float = 30.0) -> None:
    for _ in range(round(timeout / 0.05)):
        if handle.status().done:
            return
        driver.advance(0.05)
    raise AssertionError(f"still running after {timeout} s: {handle}")


def _wait(driver: StubDriver, seconds: float) -> None:
    """Let ``seconds`` pass in the runner's ticks of 0.05 s (the driver acts at each)."""
    for _ in range(round(seconds / 0.05)):
        driver.advance(0.05)


def _arm(driver: StubDriver) -> Arm:
    return driver.arms[ARM[driver.robot]]  # type: ignore[attr-defined]


def _goal(arm: Arm, joint: int, offset: float) -> Array:
    q = arm.state().positions.copy()
    q[joint] += offset
    return q


def _refused(driver: StubDriver, trajectory: JointTrajectory) -> str:
    """Execute ``trajectory`` in stop mode: it must raise CommandRefused, send nothing and record the refusal; returns the message."""
    arm = _arm(driver)
    before = driver.commands.calls()
    q = arm.state().positions
    with pytest.raises(CommandRefused) as raised:
        arm.execute(trajectory)
    message = str(raised.value)
    assert message.startswith(f"{driver.robot}: refused before sending: {arm.name}: execute: ")
    assert driver.commands.calls() == before, "nothing was sent"
    assert driver.commands.records[-1].refused in message
    driver.advance(0.2)
    np.testing.assert_array_equal(arm.state().positions, q)  # nothing moved
    assert any(f.device == arm.name for f in driver.faults())
    return message


# -- one test per kind of refusal -----------------------------------------------------------------


def test_a_position_beyond_a_joint_limit_is_refused_naming_joint_value_and_limit(driver: StubDriver) -> None:
    arm = _arm(driver)
    name = arm.joint_names[1]
    upper = arm.limits[name].upper
    q0 = arm.state().positions
    beyond = _goal(arm, 1, upper + 0.2 - q0[1])
    traj = JointTrajectory(arm.joint_names, np.array([0.0, 20.0, 40.0]), np.stack([q0, beyond, q0]))
    message = _refused(driver, traj)
    assert f"joint {name}: waypoint 1 (t=20.000 s): position {upper + 0.2:.4f} rad is beyond the upper limit {upper:.4f} rad" in message


def test_a_velocity_beyond_its_limit_is_refused(driver: StubDriver) -> None:
    arm = _arm(driver)
    name = arm.joint_names[0]
    limit = arm.limits[name].velocity
    q0 = arm.state().positions
    t = np.linspace(0.0, 1.0, 101)
    unit = np.eye(len(q0))[0]
    fast = JointTrajectory(arm.joint_names, t, q0 + np.outer(1.5 * limit * t, unit), np.outer(np.full(101, 1.5 * limit), unit))
    message = _refused(driver, fast)
    assert f"joint {name}: waypoint 0 (t=0.000 s): velocity {1.5 * limit:.4f} rad/s exceeds the limit {limit:.4f} rad/s (+5% margin)" in message


def test_a_velocity_between_waypoints_is_checked_along_the_whole_path(driver: StubDriver) -> None:
    """Waypoints at rest 1 s apart, 0.3 rad: each is within the limits, the path between them is not (0.45 rad/s peak of a cubic... times 1.5)."""
    arm = _arm(driver)
    name = arm.joint_names[0]
    q0 = arm.state().positions
    q1 = _goal(arm, 0, 0.5)
    traj = JointTrajectory(arm.joint_names, np.array([0.0, 1.0]), np.stack([q0, q1]))  # zero velocities at both ends
    message = _refused(driver, traj)
    assert f"joint {name}: t=" in message
    assert "between waypoints 0 and 1" in message
    assert "(finite differences of the sampled path) exceeds the limit" in message


def test_an_acceleration_beyond_its_limit_is_refused(driver: StubDriver) -> None:
    arm = _arm(driver)
    name = arm.joint_names[0]
    limit = arm.limits[name].acceleration
    q0 = arm.state().positions
    t = np.linspace(0.0, 0.4, 41)
    v = np.full(41, 0.3)
    v[0] = 0.0  # 0 to 0.3 rad/s in 10 ms: 30 rad/s^2 at waypoint 0
    positions = q0 + np.outer(np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))]), np.eye(len(q0))[0])
    accelerations = np.zeros_like(positions)
    accelerations[0, 0] = 30.0
    traj = JointTrajectory(arm.joint_names, t, positions, np.outer(v, np.eye(len(q0))[0]), accelerations)
    message = _refused(driver, traj)
    assert f"joint {name}: waypoint 0 (t=0.000 s): acceleration 30.0000 rad/s^2 exceeds the limit {limit:.4f} rad/s^2 (+10% margin)" in message


def test_bad_timing_is_refused(driver: StubDriver) -> None:
    arm = _arm(driver)
    traj = smooth_move(arm.joint_names, arm.state().positions, _goal(arm, 0, 0.1), arm.limits)
    traj.times[3] = traj.times[2]  # its arrays stay writable: a caller's buffer changed after the check at construction
    message = _refused(driver, traj)
    assert (
        f"waypoint 3 (t={traj.times[3]:.3f} s) is not after waypoint 2 (t={traj.times[2]:.3f} s): a trajectory's times increase strictly" in message
    )


def test_an_unknown_joint_is_refused(driver: StubDriver) -> None:
    arm = _arm(driver)
    names = (*arm.joint_names[:-1], "ELBOW_OF_ANOTHER_ROBOT")
    traj = smooth_move(names, arm.state().positions, _goal(arm, 0, 0.1), {**arm.limits, "ELBOW_OF_ANOTHER_ROBOT": arm.limits[arm.joint_names[-1]]})
    message = _refused(driver, traj)
    assert f"missing ['{arm.joint_names[-1]}'], unknown ['ELBOW_OF_ANOTHER_ROBOT']" in message


def test_a_trajectory_that_does_not_start_where_the_arm_is_is_refused(driver: StubDriver) -> None:
    arm = _arm(driver)
    name = arm.joint_names[2]
    q = arm.state().positions
    elsewhere = _goal(arm, 2, 0.05)
    traj = smooth_move(arm.joint_names, elsewhere, _goal(arm, 2, 0.1), arm.limits)
    message = _refused(driver, traj)
    tolerance = (hiro_config if driver.robot == "hiro" else mico2_config).START_TOLERANCE  # the controller's: stricter than the kit's 0.02 rad
    assert (
        f"joint {name}: waypoint 0 is {elsewhere[2]:.4f} rad but the joint is at {q[2]:.4f} rad (off by 0.0500 rad, the start tolerance is {tolerance} rad)"
        in message
    )


def test_a_tool_command_the_robot_does_not_have_is_refused(driver: StubDriver) -> None:
    missing, has = ("gripper", "suction") if driver.robot == "hiro" else ("suction", "gripper")
    before = driver.commands.calls()
    with pytest.raises(CommandRefused) as raised:
        driver.tool_command(missing, "close" if missing == "gripper" else "on")
    assert f"the {driver.robot} has no tool '{missing}': its tools are {has}" in str(raised.value)
    assert driver.commands.calls() == before
    assert [f.code for f in driver.faults()] == ["unknown_tool"]


def test_a_command_a_passive_tool_does_not_take_is_refused(bin_frames: Path) -> None:
    hiro = _make("hiro", bin_frames, on_refusal="fail")
    handle = hiro.tool_command("sweep_plate", "on")
    assert handle.status() is ActionStatus.FAILED
    assert handle.reason == "tool sweep_plate (left hand) takes no commands: it is passive, not 'on'"
    assert hiro.commands.records[-1].refused == handle.reason


def test_in_fail_mode_a_refusal_fails_the_handle_and_the_driver_goes_on(robot: tuple[str, Path]) -> None:
    driver = _make(*robot, on_refusal="fail")
    arm = _arm(driver)
    q0 = arm.state().positions
    too_fast = smooth_move(arm.joint_names, q0, _goal(arm, 0, 0.2), arm.limits, scale=1.6)
    handle = arm.execute(too_fast)
    assert handle.status() is ActionStatus.FAILED
    assert "exceeds the limit" in handle.reason
    ok = smooth_move(arm.joint_names, q0, _goal(arm, 0, 0.2), arm.limits)
    good = arm.execute(ok)
    _run(driver, good)
    assert good.status() is ActionStatus.SUCCEEDED


# -- motion on the fake controller ----------------------------------------------------------------


def _fake_positions(driver: StubDriver) -> Array:
    """Where the fake controller has the moved arm's joints (its own state, not the driver's reading)."""
    if isinstance(driver.transport, FakeHrpsys):
        angles = np.asarray(driver.transport.get_actual_state().angle)
        return angles[3:9]  # rarm
    assert isinstance(driver.transport, FakeKinova)
    return np.asarray(driver.transport.joint_state().position)


def test_a_cancelled_trajectory_stops_the_fake_controllers_motion_where_it_was(driver: StubDriver) -> None:
    arm = _arm(driver)
    q0 = arm.state().positions
    goal = _goal(arm, 0, 0.6)
    traj = smooth_move(arm.joint_names, q0, goal, arm.limits)
    handle = arm.execute(traj)
    for _ in range(round(traj.duration / 3 / 0.05)):
        driver.advance(0.05)
    here = _fake_positions(driver)
    moving = float(np.max(np.abs(arm.state().velocities)))
    assert 0.05 < here[0] - q0[0] < 0.55
    assert moving > 0.05
    handle.cancel()
    stop_call = driver.commands.records[-1]
    assert stop_call.call in ("clearOfGroup", "FollowJointTrajectory")
    assert "stop" in stop_call.says
    driver.advance(1.0)  # a stop takes at most velocity / acceleration (0.5 s)
    assert handle.status() is ActionStatus.CANCELLED
    stopped = _fake_positions(driver)
    driver.advance(0.5)
    np.testing.assert_allclose(_fake_positions(driver), stopped, atol=1e-12)
    np.testing.assert_allclose(arm.state().positions, stopped, atol=1e-12)
    assert float(np.max(np.abs(stopped - here))) <= moving**2 / (2 * min(arm.limits[n].acceleration for n in arm.joint_names)) + 0.01
    assert float(np.max(np.abs(stopped - goal))) > 0.05


def test_a_blocked_arm_fails_its_motion_and_the_driver_says_so(robot: tuple[str, Path]) -> None:
    name, frames = robot
    driver = _make(name, frames, faults=f"blocked:{ARM[name]}@1.0")
    arm = _arm(driver)
    handle = arm.execute(smooth_move(arm.joint_names, arm.state().positions, _goal(arm, 0, 0.6), arm.limits))
    _run(driver, handle)
    assert handle.status() is ActionStatus.FAILED
    assert f"(path tolerance {PATH_TOLERANCE} rad): blocked?" in handle.reason
    assert "path_tolerance" in [f.code for f in driver.faults()]


def test_an_emergency_stop_fails_the_motion_at_once_and_refuses_the_next(robot: tuple[str, Path]) -> None:
    name, frames = robot
    driver = _make(name, frames, faults="estop@1.0")
    arm = _arm(driver)
    q0 = arm.state().positions
    handle = arm.execute(smooth_move(arm.joint_names, q0, _goal(arm, 0, 0.6), arm.limits))
    _run(driver, handle)
    assert handle.status() is ActionStatus.FAILED
    assert handle.reason.startswith("the robot reports its servos off" if name == "hiro" else "/m1n6s200/follow_joint_trajectory aborted goal")
    next_one = arm.execute(smooth_move(arm.joint_names, arm.state().positions, q0, arm.limits))
    assert next_one.status() is ActionStatus.FAILED
    assert next_one.reason.startswith("the robot refused the trajectory: ")


# -- the HIRO ---------------------------------------------------------------------------------------


def test_the_hiro_speaks_hironx_groups_and_its_suction_is_wired_to_dio_25_and_26(bin_frames: Path) -> None:
    hiro = _make("hiro", bin_frames)
    assert hiro.commands.calls() == ["setInterpolationMode"]
    assert dict(hiro_config.HIRONX_GROUPS)["rarm"] == hiro.arms["right"].joint_names
    hiro.suction.set(True)  # type: ignore[attr-defined]
    hiro.advance(0.5)
    assert hiro.suction.pressure_kpa() < 40.0  # type: ignore[attr-defined]
    hiro.suction.set(False)  # type: ignore[attr-defined]
    _wait(hiro, 4.0)
    assert hiro.suction.pressure_kpa() > 100.0  # type: ignore[attr-defined]
    writes = [r for r in hiro.commands.records if r.call == "writeDigitalOutputWithMask"]
    bits = [(r.args["dout"][24], r.args["dout"][25], r.args["mask"][24], r.args["mask"][25], sum(r.args["mask"])) for r in writes]
    assert bits == [(1, 0, 1, 1, 2), (0, 1, 1, 1, 2), (0, 0, 1, 1, 2)]  # draw in; blow off; keep (3 s later)
    assert writes[2].t - writes[1].t == pytest.approx(hiro_config.BLOW_OFF_S, abs=0.05)
    transport = hiro.transport
    assert isinstance(transport, FakeHrpsys)
    assert transport.digital_outputs[24:26] == (0, 0)


def test_the_hiro_suction_that_never_seals_and_a_lost_seal(bin_frames: Path) -> None:
    never = _make("hiro", bin_frames, seal="never")
    never.suction.set(True)  # type: ignore[attr-defined]
    never.advance(1.0)
    assert never.suction.pressure_kpa() == pytest.approx(100.3, abs=0.1)  # type: ignore[attr-defined]
    lost = _make("hiro", bin_frames, faults="lost_seal@2.0")
    lost.suction.set(True)  # type: ignore[attr-defined]
    lost.advance(1.5)
    assert lost.suction.pressure_kpa() < 40.0  # type: ignore[attr-defined]
    lost.advance(1.5)
    assert lost.suction.pressure_kpa() > 95.0  # type: ignore[attr-defined]


def test_the_hiro_configuration_matches_the_shared_model() -> None:
    model = hiro_model()
    tree = parse_urdf(model.urdf_path)
    actuated = {j.name for j in tree.actuated_joints}
    grouped = [n for _, names in hiro_config.HIRONX_GROUPS for n in names]
    assert set(grouped) == actuated  # hironx's names are the URDF's
    for arm, gname in hiro_config.GROUPS.items():
        assert model.arms[arm].joints == dict(hiro_config.HIRONX_GROUPS)[gname]
    for pose in (hiro_config.safe_pose(), hiro_config.pose_radians(hiro_config.INITIAL_POSE_DEG), hiro_config.home_pose(model)):
        for name, q in pose.items():
            assert model.joint_limits[name].lower <= q <= model.joint_limits[name].upper, name
    assert hiro_config.safe_pose()["RARM_JOINT2"] == pytest.approx(math.radians(-157.0))


# -- the MICO2 --------------------------------------------------------------------------------------


def test_the_mico2_sends_kinova_names_and_reads_them_back(table_frames: Path) -> None:
    mico2 = _make("mico2", table_frames)
    arm = mico2.arms["arm"]
    assert arm.joint_names == tuple(f"mico_joint_{i}" for i in range(1, 7))
    handle = arm.execute(smooth_move(arm.joint_names, arm.state().positions, _goal(arm, 5, 0.3), arm.limits))
    _run(mico2, handle)
    (goal,) = [r for r in mico2.commands.records if r.call == "FollowJointTrajectory"]
    assert goal.args["action"] == "/m1n6s200/follow_joint_trajectory"
    trajectory = goal.args["trajectory"]
    assert trajectory["joint_names"] == [f"m1n6s200_joint_{i}" for i in range(1, 7)]
    points = trajectory["points"]
    assert [p["time_from_start"] for p in points[:3]] == [0.01, 0.02, 0.03]
    velocities = np.array([p["velocities"] for p in points])
    positions = np.array([p["positions"] for p in points])
    start = positions[0] - velocities[0] * 0.01
    np.testing.assert_allclose(start + np.cumsum(velocities * 0.01, axis=0), positions, atol=1e-5)  # what kinova-ros integrates
    transport = mico2.transport
    assert isinstance(transport, FakeKinova)
    assert transport.joint_state().name == tuple(trajectory["joint_names"])
    np.testing.assert_allclose(arm.state().positions, transport.joint_state().position, atol=0)


def test_the_mico2_gripper_stalls_on_the_configured_width_and_a_slip_loses_the_grasp(table_frames: Path) -> None:
    mico2 = _make("mico2", table_frames, grasp_width=0.04, faults="slip@4.0")
    gripper = mico2.gripper
    assert gripper is not None
    assert gripper.width() == pytest.approx(0.085)
    close = gripper.close()
    _run(mico2, close)
    assert close.status() is ActionStatus.SUCCEEDED
    assert gripper.width() == pytest.approx(0.04, abs=1e-3)
    assert gripper.grasp_detected()
    mico2.advance(4.0 - mico2.now() + 0.2)
    assert not gripper.grasp_detected()
    opened = gripper.open()
    _run(mico2, opened)
    assert opened.status() is ActionStatus.SUCCEEDED
    assert gripper.width() == pytest.approx(0.085)
    calls = [(r.call, r.args["fingers"]["finger1"]) for r in mico2.commands.records if r.call == "SetFingersPosition"]
    assert calls == [("SetFingersPosition", mico2_config.FINGER_MAX_TURN), ("SetFingersPosition", 0.0)]


def test_the_mico2_configuration_matches_the_shared_model() -> None:
    model = mico2_model()
    actuated = {j.name for j in parse_urdf(model.urdf_path).actuated_joints}
    assert set(mico2_config.JOINT_NAMES) == actuated
    assert set(mico2_config.JOINT_NAMES.values()) == {f"m1n6s200_joint_{i}" for i in range(1, 7)} | {
        "m1n6s200_joint_finger_1",
        "m1n6s200_joint_finger_2",
    }
    for name, q in mico2_config.KINOVA_HOME.items():
        assert model.joint_limits[name].lower <= q <= model.joint_limits[name].upper, name
    assert mico2_config.opening_of_turns(mico2_config.turns_of_opening(0.03)) == pytest.approx(0.03)


# -- options ----------------------------------------------------------------------------------------


def test_options_the_drivers_refuse_are_one_line_naming_them(bin_frames: Path, table_frames: Path) -> None:
    cases = [
        (
            "mico2",
            {"frames": str(table_frames), "world": "bin"},
            "backend 'mico2': option world: the mico2 works in the table world's cell, not 'bin'",
        ),
        ("hiro", {"frames": str(bin_frames), "world": "table"}, "backend 'hiro': option world: the hiro works in the bin world's cell, not 'table'"),
        ("hiro", {"frames": str(bin_frames), "n_blocks": 4}, "backend 'hiro': unknown option n_blocks (accepted: frames, after_last"),
        ("hiro", {"frames": str(bin_frames), "gui": True}, "backend 'hiro': option gui: the hiro driver has no window"),
        ("hiro", {"frames": str(bin_frames), "on_refusal": "ignore"}, "backend 'hiro': option on_refusal must be one of stop, fail, got 'ignore'"),
        ("mico2", {"frames": str(table_frames), "grasp_width": 0.2}, "backend 'mico2': option grasp_width must be a number in 0..0.085, got 0.2"),
        ("mico2", {"frames": str(table_frames), "faults": "lost_seal@2"}, "backend 'mico2': fault lost_seal: the mico2 has no suction"),
        ("hiro", {"frames": str(table_frames)}, "camera.json: the frames were taken with camera 'overhead', this backend's camera is 'head'"),
        ("hiro", {}, "backend 'hiro': option frames is required: no Kinect is attached"),
    ]
    for name, options, expected in cases:
        with pytest.raises(UsageError) as raised:
            create_backend(name, options)
        assert expected in str(raised.value), str(raised.value)
        assert "\n" not in str(raised.value)
    create_backend("mico2", {"frames": str(table_frames), "world": "table"}).close()  # the tree's run section says so: accepted


def test_a_transport_of_ones_own_gets_exactly_what_the_command_log_says(bin_frames: Path) -> None:
    """The seam: a transport given to the factory (here the fake, recording its calls) is all a real HIRO needs."""

    class Recording(FakeHrpsys):
        def __init__(self) -> None:
            model = hiro_model()
            super().__init__(model, hiro_config.PATTERN_PERIOD, hiro_config.home_pose(model))
            self.calls: list[tuple[str, Any]] = []

        def play_pattern_of_group(self, gname: str, pos: Any, tm: Any) -> None:
            self.calls.append(("playPatternOfGroup", {"gname": gname, "pos": pos, "tm": tm}))
            super().play_pattern_of_group(gname, pos, tm)

        def write_digital_output_with_mask(self, dout: Any, mask: Any) -> None:
            self.calls.append(("writeDigitalOutputWithMask", {"dout": list(dout), "mask": list(mask)}))
            super().write_digital_output_with_mask(dout, mask)

    transport = Recording()
    hiro = create_hiro({"frames": str(bin_frames)}, transport=transport)
    arm = hiro.arms["right"]
    handle = arm.execute(smooth_move(arm.joint_names, arm.state().positions, _goal(arm, 0, 0.2), arm.limits))
    hiro.suction.set(True)  # type: ignore[union-attr]
    _run(hiro, handle)
    logged = [(r.call, dict(r.args)) for r in hiro.commands.records if r.call in ("playPatternOfGroup", "writeDigitalOutputWithMask")]
    assert transport.calls == logged
    with pytest.raises(ValueError, match="option seal configures the fake controller, not a transport of one's own"):
        create_hiro({"frames": str(bin_frames), "seal": "never"}, transport=Recording())
