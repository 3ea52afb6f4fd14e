"""The sim backend as a whole: options, worlds, clock, events and faults, cameras, determinism, speed, close.

Backends are shared per module where a test does not disturb them (launching one takes ~0.5 s).
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pybullet as p
import pytest
from clutterbt.backends.protocols import RobotBackend
from clutterbt.backends.sim import backend as sim_backend
from clutterbt.backends.sim.backend import HEAD_CAMERA, OVERHEAD_CAMERA, SimBackend, SimOptions
from clutterbt.backends.sim.factory import create, parse_options
from clutterbt.backends.sim.profiles import PROFILES
from clutterbt.backends.types import ActionStatus, JointTrajectory, RGBDFrame
from clutterbt.backends.workspace import CameraMount, Workspace, shipped_workspace
from clutterbt.executive.backend import Backend, create_backend
from clutterbt.executive.errors import UsageError

from tests.backends.simtools import move_tool, press_and_seal, smooth_move

Array = npt.NDArray[np.float64]


class Recorder:
    def __init__(self) -> None:
        self.events: list[tuple[str, dict[str, Any]]] = []

    def emit(self, event: str, **fields: Any) -> None:
        self.events.append((event, fields))

    def kinds(self, device: str | None = None) -> list[tuple[str, str]]:
        return [(e, f["what"]) for e, f in self.events if device is None or f.get("device") == device]


@pytest.fixture(scope="module")
def bin_backend() -> Iterator[SimBackend]:
    backend = create({"world": "bin", "seed": 3, "n_blocks": 6})
    yield backend
    backend.close()


@pytest.fixture(scope="module")
def table_backend() -> Iterator[SimBackend]:
    backend = create({"world": "table", "seed": 3, "obstacles": 1})
    yield backend
    backend.close()


# ----------------------------------------------------------------------------------------------
# Options


def test_options_default_to_the_bin_world() -> None:
    assert parse_options({}) == SimOptions()
    assert SimOptions().world == "bin"
    assert SimOptions().seed == 0
    assert SimOptions().physics_hz == 240.0


def test_options_accept_strings_as_typed_on_a_command_line() -> None:
    options = parse_options(
        {"world": "table", "seed": "7", "gui": "false", "renderer": "tiny", "obstacles": "2", "interfering": 1, "physics_hz": "480"}
    )
    assert options == SimOptions(world="table", seed=7, gui=False, renderer="tiny", obstacles=2, interfering=1, physics_hz=480.0)
    assert parse_options({"n_blocks": 5, "seed": 2.0, "gui": 0}).n_blocks == 5


@pytest.mark.parametrize(
    ("options", "words"),
    [
        ({"wrold": "bin"}, ["unknown option wrold", "accepted: world, seed"]),
        ({"world": "kitchen"}, ["option world", "bin, table", "'kitchen'"]),
        ({"seed": "abc"}, ["option seed", "integer"]),
        ({"seed": True}, ["option seed"]),
        ({"gui": "maybe"}, ["option gui", "boolean"]),
        ({"renderer": "vulkan"}, ["option renderer", "egl, tiny"]),
        ({"n_blocks": 0}, ["option n_blocks", "1..60"]),
        ({"n_blocks": 3, "world": "table"}, ["option n_blocks applies to world bin only"]),
        ({"obstacles": 2}, ["option obstacles applies to world table only"]),
        ({"world": "table", "obstacles": 1, "interfering": 2}, ["interfering must be at most obstacles"]),
        ({"world": "table", "target": "pear"}, ["option target", "apple, banana, cup, bottle"]),
        ({"physics_hz": 10}, ["option physics_hz", "60..2000"]),
    ],
)
def test_bad_options_are_value_errors_naming_the_option(options: dict[str, Any], words: list[str]) -> None:
    with pytest.raises(ValueError, match="option") as info:
        parse_options(options)
    for word in words:
        assert word in str(info.value)


def test_the_physics_option_names_a_profile_of_the_physics_options() -> None:
    assert parse_options({"physics": "reference"}) == SimOptions()
    fast = parse_options({"physics": "fast"})
    assert fast == SimOptions(physics_hz=120.0, solver_iterations=20, freeze_far=True, coast=True, early_sleep=True, physics="fast")
    assert {k: getattr(fast, k) for k in PROFILES["fast"]} == dict(PROFILES["fast"]), "the profile's table is what runs"
    # options given beside the profile override it; the label stays
    assert parse_options({"physics": " FAST ", "freeze_far": "false"}) == dataclasses.replace(fast, freeze_far=False)
    with pytest.raises(ValueError, match="option physics must be one of reference, fast, got 'quick'"):
        parse_options({"physics": "quick"})


def test_a_fast_backend_generates_its_scene_and_steps_under_the_fast_contact_model() -> None:
    with create({"world": "bin", "seed": 3, "n_blocks": 6, "physics": "fast"}) as backend:
        engine = p.getPhysicsEngineParameters(physicsClientId=backend.client_id)
        assert engine["fixedTimeStep"] == pytest.approx(1.0 / 120.0)
        assert engine["numSolverIterations"] == 20
        assert backend.info()["physics"] == "fast"
        assert backend.info()["options"]["freeze_far"] is True
        assert backend.scene.settled, "the pile settles at 120 Hz too"
        backend.advance(0.5)
        assert backend.now() == pytest.approx(0.5)


def test_clutterbt_run_passes_physics_to_the_backend(tmp_path: Path) -> None:
    argv = ["run", "demo", "--backend", "sim", "--backend-opt", "n_blocks=7", "--physics", "fast", "--max-duration", "0.2"]
    done = subprocess.run(
        [sys.executable, "-m", "clutterbt.executive.cli.main", *argv, "--no-render", "--quiet", "--out", str(tmp_path / "run")],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode in (0, 1), done.stderr
    backend = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))["backend"]
    assert backend["physics"] == "fast"
    assert backend["physics_hz"] == 120.0
    bad = subprocess.run(
        [sys.executable, "-m", "clutterbt.executive.cli.main", "run", "demo", "--backend", "sim", "--physics", "quick"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        cwd=tmp_path,
    )
    assert bad.returncode == 2
    assert "backend 'sim': option physics must be one of reference, fast, got 'quick'" in bad.stderr


def test_gui_without_a_display_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(ValueError, match="option gui needs a display"):
        create({"gui": True})


def test_the_executive_reports_bad_options_as_a_usage_error() -> None:
    with pytest.raises(UsageError, match="backend 'sim': option world must be one of bin, table"):
        create_backend("sim", {"world": "moon"})


# ----------------------------------------------------------------------------------------------
# The bin world


def test_the_bin_world_has_hiro_with_suction_and_a_head_camera(bin_backend: SimBackend) -> None:
    b = bin_backend
    assert isinstance(b, RobotBackend)
    assert isinstance(b, Backend)
    assert b.workspace == shipped_workspace("bin")
    assert b.workspace.container is not None
    assert b.description.name == "hiro"
    assert set(b.arms) == {"right", "left", "waist", "head"}
    assert b.arms["right"].tool_frame == "suction_tip"
    assert b.arms["left"].tool_frame == "sweep_plate_center"
    assert b.suction is not None
    assert b.gripper is None
    assert b.suction.pressure_kpa() == pytest.approx(101.325)
    assert set(b.cameras) == {HEAD_CAMERA} == {m.name for m in b.workspace.cameras}
    assert len(b.scene.objects) == 6
    assert len(b.scene.static_bodies) >= 2
    assert b.suction_attached() is None
    assert b.gripper_held() is None
    assert p.isConnected(physicsClientId=b.client_id)
    info = b.info()
    assert info["name"] == "sim"
    assert info["world"] == "bin"
    assert info["seed"] == 3
    assert info["options"]["n_blocks"] == 6
    assert info["renderer"] in ("egl", "tiny")


def test_the_head_camera_is_a_registered_kinect_in_the_head_optical_frame(bin_backend: SimBackend) -> None:
    camera = bin_backend.camera(HEAD_CAMERA)
    frame = camera.capture()
    assert isinstance(frame, RGBDFrame)
    assert frame.rgb.shape == (424, 512, 3)
    assert frame.depth.shape == (424, 512)
    assert frame.registered
    assert frame.camera == HEAD_CAMERA
    assert frame.stamp == pytest.approx(bin_backend.now())
    link = bin_backend.workspace.camera(HEAD_CAMERA).link
    assert link == "head_camera_optical"
    np.testing.assert_allclose(frame.T_world_camera, bin_backend.robot.link_pose(link), atol=1e-9)
    assert frame.valid_fraction() > 0.5
    # it looks at the bin: the median depth is about the ~0.8 m from the head to the bin
    assert 0.5 < float(np.nanmedian(frame.depth)) < 1.3
    with pytest.raises(KeyError, match="no camera 'overhead' in the bin world"):
        bin_backend.camera(OVERHEAD_CAMERA)


def test_the_clock_counts_physics_steps_and_sums_small_advances(bin_backend: SimBackend) -> None:
    b = bin_backend
    start = b.now()
    b.advance(0.1)
    assert b.now() - start == pytest.approx(0.1, abs=1e-9)
    for _ in range(24):
        b.advance(0.001)  # less than a step each, 24 ms in all
    assert b.now() - start == pytest.approx(0.125, abs=1.0 / 240.0 / 2 + 1e-9)
    b.advance(0.0)
    with pytest.raises(ValueError, match="advance"):
        b.advance(-1.0)
    with pytest.raises(ValueError, match="advance"):
        b.advance(float("nan"))


def test_commands_results_and_faults_reach_the_event_sink(bin_backend: SimBackend) -> None:
    b = bin_backend
    sink = Recorder()
    b.attach_event_sink(sink)
    b.faults()
    head = b.arms["head"]
    q0 = head.state().positions
    ok = head.execute(smooth_move(head.joint_names, q0, q0 + np.array([0.05, -0.05]), head.limits))
    bad = head.execute(JointTrajectory(head.joint_names, np.array([0.0, 0.1]), np.array([q0, q0 + 0.3])))
    assert bad.status() is ActionStatus.FAILED
    assert ok.status() is ActionStatus.CANCELLED or ok.status() is ActionStatus.RUNNING
    retry = head.execute(smooth_move(head.joint_names, head.state().positions, q0, head.limits))
    while not retry.status().done:
        b.advance(0.05)
    assert retry.status() is ActionStatus.SUCCEEDED
    assert b.suction is not None
    b.suction.set(True)
    b.suction.set(False)
    kinds = sink.kinds()
    assert ("command", "execute") in kinds
    assert ("result", "execute") in kinds
    assert ("fault", "velocity_limit") in kinds
    assert ("command", "on") in kinds
    assert ("command", "off") in kinds
    assert ("result", "off") in kinds
    results = [f for e, f in sink.events if e == "result" and f["what"] == "execute"]
    assert [r["status"] for r in results] == ["failed", "cancelled", "succeeded"]  # bad, then ok superseded by retry
    assert "HEAD_JOINT" in results[0]["reason"]
    faults = b.faults()
    assert [f.code for f in faults] == ["velocity_limit"]
    assert faults[0].device == "head"
    assert b.faults() == []
    b.attach_event_sink(Recorder())


# ----------------------------------------------------------------------------------------------
# The table world


def test_the_table_world_has_the_mico2_with_a_gripper_and_an_overhead_camera(table_backend: SimBackend) -> None:
    b = table_backend
    assert b.workspace == shipped_workspace("table")
    assert b.workspace.container is None
    assert b.description.name == "mico2"
    assert set(b.arms) == {"arm"}
    assert b.suction is None
    assert b.gripper is not None
    assert b.gripper.width() == pytest.approx(0.085, abs=1e-3)
    assert b.scene.target == b.scene.objects[0].body_id
    assert len(b.scene.objects) == 2
    frame = b.camera(OVERHEAD_CAMERA).capture()
    assert frame.rgb.shape == (540, 960, 3)
    assert frame.depth.shape == (424, 512)
    assert not frame.registered
    assert np.array_equal(frame.T_world_camera, b.workspace.camera(OVERHEAD_CAMERA).pose())
    assert float(np.nanmedian(frame.depth)) == pytest.approx(1.10, abs=0.1)  # the table, 1.1 m below


def _with_cameras(name: str, *mounts: CameraMount) -> Workspace:
    return dataclasses.replace(shipped_workspace(name), cameras=mounts)


def test_the_overhead_camera_pose_comes_from_the_table_workspace(monkeypatch: pytest.MonkeyPatch) -> None:
    shipped = shipped_workspace("table").camera(OVERHEAD_CAMERA).pose()
    lower = shipped.copy()
    lower[2, 3] = 0.9  # 20 cm lower than the shipped file says
    moved = CameraMount(OVERHEAD_CAMERA, T_world_camera=tuple(tuple(float(v) for v in row) for row in lower))  # type: ignore[arg-type]
    monkeypatch.setattr(sim_backend, "shipped_workspace", lambda name: _with_cameras(name, moved))
    with create({"world": "table", "seed": 3, "obstacles": 0, "renderer": "tiny"}) as backend:
        frame = backend.cameras[OVERHEAD_CAMERA].capture()
        assert np.array_equal(frame.T_world_camera, lower)
        assert float(np.nanmedian(frame.depth)) == pytest.approx(0.90, abs=0.1)
        frame.T_world_camera[0, 3] = 5.0  # a frame's pose is its own copy
        assert backend.cameras[OVERHEAD_CAMERA].capture().T_world_camera[0, 3] == 0.45


def test_the_cameras_are_the_workspaces_mounts(monkeypatch: pytest.MonkeyPatch) -> None:
    overhead = shipped_workspace("table").camera(OVERHEAD_CAMERA)
    wrist = CameraMount("wrist", link="mico_end_effector")
    monkeypatch.setattr(sim_backend, "shipped_workspace", lambda name: _with_cameras(name, wrist, overhead))
    with create({"world": "table", "seed": 3, "obstacles": 0, "renderer": "tiny"}) as backend:
        assert list(backend.cameras) == ["wrist", OVERHEAD_CAMERA]
        frame = backend.cameras["wrist"].capture()
        np.testing.assert_allclose(frame.T_world_camera, backend.robot.link_pose("mico_end_effector"), atol=1e-9)
        assert frame.rgb.shape == (540, 960, 3), "a camera the sim does not name renders the Kinect V2's own colour"
    monkeypatch.setattr(sim_backend, "shipped_workspace", lambda name: _with_cameras(name, CameraMount("eye", link="no_such_link")))
    with pytest.raises(ValueError, match="camera 'eye' is carried by link 'no_such_link', which robot 'mico2' does not have"):
        create({"world": "table", "seed": 3, "obstacles": 0, "renderer": "tiny"})


def test_the_gripper_reports_to_the_event_sink(table_backend: SimBackend) -> None:
    b = table_backend
    sink = Recorder()
    b.attach_event_sink(sink)
    assert b.gripper is not None
    handle = b.gripper.close()
    while not handle.status().done:
        b.advance(0.1)
    assert handle.status() is ActionStatus.SUCCEEDED
    assert not b.gripper.grasp_detected()
    assert b.gripper_held() is None
    handle = b.gripper.open()
    while not handle.status().done:
        b.advance(0.1)
    assert sink.kinds("gripper") == [("command", "close"), ("result", "close"), ("command", "open"), ("result", "open")]


# ----------------------------------------------------------------------------------------------
# Determinism, speed, close


def _episode(backend: SimBackend) -> tuple[Array, Array]:
    right, left = backend.arms["right"], backend.arms["left"]
    q0 = right.state().positions
    handle = right.execute(smooth_move(right.joint_names, q0, q0 + np.array([0.2, -0.1, -0.2, 0.1, 0.1, 0.3]), right.limits))
    backend.advance(0.5)
    other = left.execute(smooth_move(left.joint_names, left.state().positions, left.state().positions + 0.1, left.limits))
    backend.advance(0.3)
    handle.cancel()
    backend.advance(1.0)
    assert other.status() is ActionStatus.SUCCEEDED
    joints = np.concatenate([a.state().positions for a in backend.arms.values()] + [a.state().velocities for a in backend.arms.values()])
    poses = np.array([np.concatenate(p.getBasePositionAndOrientation(o.body_id, physicsClientId=backend.client_id)) for o in backend.scene.objects])
    return joints, poses


def test_the_same_seed_and_commands_give_identical_states() -> None:
    runs = []
    for _ in range(2):
        with create({"world": "bin", "seed": 11, "n_blocks": 5, "renderer": "tiny"}) as backend:
            runs.append(_episode(backend))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_a_resting_pile_of_30_blocks_stays_asleep_and_still() -> None:
    """What makes a resting pile cheap to step (its speed is measured by ``clutterbt bench sim``, not here)."""
    with create({"world": "bin", "seed": 5, "n_blocks": 30, "renderer": "tiny"}) as backend:
        backend.advance(0.05)
        bodies = [o.body_id for o in backend.scene.objects]
        before = [p.getBasePositionAndOrientation(b, physicsClientId=backend.client_id)[0] for b in bodies]
        backend.advance(2.0)
        after = [p.getBasePositionAndOrientation(b, physicsClientId=backend.client_id)[0] for b in bodies]
        speeds = [np.linalg.norm(p.getBaseVelocity(b, physicsClientId=backend.client_id)[0]) for b in bodies]
    assert len(bodies) == 30
    np.testing.assert_allclose(after, before, atol=1e-4)
    assert max(speeds) < 1e-3, f"a block still moves at {max(speeds):.4f} m/s"


def test_close_is_idempotent_and_final() -> None:
    backend = create({"world": "bin", "seed": 0, "n_blocks": 1, "renderer": "tiny"})
    client = backend.client_id
    backend.close()
    backend.close()
    assert backend.closed
    assert not p.isConnected(physicsClientId=client)
    with pytest.raises(RuntimeError, match="closed"):
        backend.advance(0.1)


# ----------------------------------------------------------------------------------------------
# Suction on the generated pile


def test_a_block_of_the_pile_is_sealed_on_and_lifted() -> None:
    for seed in range(6):
        with create({"world": "bin", "seed": seed, "n_blocks": 12, "renderer": "tiny"}) as backend:
            body = press_and_seal(backend)
            if body is None:
                continue
            arm, suction = backend.arms["right"], backend.suction
            assert suction is not None
            assert backend.suction_attached() == body, getattr(suction, "refusal", "")
            assert suction.pressure_kpa() < 40.0
            z0 = p.getBasePositionAndOrientation(body, physicsClientId=backend.client_id)[0][2]
            assert move_tool(backend, arm, (0.0, 0.0, 0.12))[0] is ActionStatus.SUCCEEDED
            assert backend.suction_attached() == body
            assert p.getBasePositionAndOrientation(body, physicsClientId=backend.client_id)[0][2] - z0 > 0.10
            assert [f.code for f in backend.faults()] == []
            return
    pytest.skip("no generated pile had a large block face pointing up")
