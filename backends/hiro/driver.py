"""The Kawada HIRO's stub driver: the backend contract in hrpsys' terms, stopping where the hardware begins.

:class:`HiroDriver` implements :class:`clutterbt.backends.protocols.RobotBackend` for the HIRO of
paper A (suction nozzle and pressure sensor on the right hand, sweep plate on the left, Kinect V2
on the head) on the shared model (``robots/hiro.urdf``, ``limits.yaml``: the URDF the sim and the
planner use). Every contract call becomes the robot's own calls, handed to a
:class:`~.transport.HiroTransport` and written to the command log first; every trajectory and tool
command is checked by the driver kit before anything is sent. The shipped transport is the fake
controller :class:`~.transport.FakeHrpsys`; the camera plays recorded frames.

What each contract call stands for (``HIRONX`` is hironx_ros_bridge's client, ``seq_svc`` its
``SequencePlayerService``, ``rh_svc`` its ``RobotHardwareService``; groups ``torso``, ``head``,
``rarm``, ``larm`` for the arms ``waist``, ``head``, ``right``, ``left``):

=====================================  ==================================================================================
contract call                          what the HIRO is told (``commands.jsonl``) or asked
=====================================  ==================================================================================
creating the backend (connect)         ``seq_svc.setInterpolationMode(LINEAR)``: the sequence player interpolates
                                       straight between the postures it is sent; then ``getActualState()``. (A real
                                       transport connects first, ``HIRONX.init()``, and checks ``isServoOn()``.)
``arms[a].execute(trajectory)``        the kit validates it at :data:`~.config.PATTERN_PERIOD` (10 ms) against the
                                       measured joints (its start within :data:`~.config.START_TOLERANCE`); then ``seq_svc.playPatternOfGroup(group, postures, tm)``: the
                                       validated samples after the first, rad, 10 ms apart. A trajectory replacing a
                                       running one is preceded by ``clearOfGroup(group, 0.0)`` (hrpsys would queue it)
handle ``cancel()``                    ``seq_svc.clearOfGroup(group, tm)``: come to rest in ``tm``, the kit's stopping
                                       time (all joints decelerating together within their acceleration limits)
a failed trajectory (blocked, a fault) ``clearOfGroup(group, 0.0)``: hold where it is
``arms[a].state()``                    ``rh_svc.getStatus()`` / ``HIRONX.getActualState().angle`` (rad, the 15 joints of
                                       ``HIRONX.Groups``), read once per advance; velocities are the change between
                                       two readings (hrpsys' RobotState has none)
``arms[a].tool_pose()``                forward kinematics of the shared URDF at the measured joints (hironx's
                                       ``getCurrentPose`` knows the wrist, not this nozzle or plate)
``suction.set(True)``                  ``writeDigitalOutputWithMask``: DIO 25 on, 26 off (draw in)
``suction.set(False)``                 DIO 25 off, 26 on (blow-off), then after 3 s DIO 25 and 26 off (keep)
``suction.pressure_kpa()``             the nozzle's pressure sensor. hrpsys' RobotHardware has digital I/O only
                                       (``readDigitalInput()``: a vacuum switch's bit); an analogue sensor is read
                                       where it is wired, and its reader goes into the transport
``cameras["head"].capture()``          the head's Kinect V2 (kinect2_bridge's registered 512 x 424 ``sd`` images and
                                       the head's pose by forward kinematics); here: the next recorded frame
``advance(dt)``                        the fake plays ``dt`` on its virtual clock; a real transport returns once ``dt``
                                       of real time has passed since the last advance, then the state is read
``faults()``                           the kit's refusals, tracking faults (``path_tolerance``: blocked), servo faults
not used by the contract               ``goInitial()`` (``config.INITIAL_POSE_DEG``), ``goOffPose()`` (the safe pose,
                                       ``config.OFF_POSE_DEG``), ``servoOn()``/``servoOff()``, ``setTargetPose``,
                                       ``setJointAnglesOfGroup``: the operator's, before and after a run
=====================================  ==================================================================================

Reads (states, pressure, frames) are not commands and are not in the command log.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..driver.action import Action
from ..driver.controlled import ControlledArm
from ..driver.recorded import RecordedCamera
from ..driver.sampling import SampledTrajectory
from ..driver.stub import StubDriver
from ..driver.validation import Tolerances
from ..protocols import ActionHandle, Arm, Camera, Gripper, Suction
from ..recorded_frames import FrameFolder
from ..robot_model import RobotModel, forward_kinematics
from ..types import ActionStatus
from ..workspace import Workspace
from .config import (
    BLOW_OFF_S,
    CAMERA,
    CAMERA_JOINTS,
    DIO_BITS,
    GROUPS,
    HIRONX_GROUPS,
    PATTERN_PERIOD,
    START_TOLERANCE,
    SUCTION_BLOW_OFF_PIN,
    SUCTION_DRAW_IN_PIN,
    TOOLS,
)
from .transport import HiroTransport

__all__ = ["HiroDriver"]

FloatArray = NDArray[np.float64]

_DECIMALS = 6
"""Angles and times sent are rounded to 1e-6 rad and 1 us: what is logged is exactly what is sent."""


class HiroDriver(StubDriver):
    """The HIRO stub driver (see the module docstring); made by :func:`~.factory.create`.

    Args:
        model: the shared HIRO model.
        workspace: its cell.
        transport: the robot, or :class:`~.transport.FakeHrpsys`.
        frames: the head camera's recorded frames (checked).
        options: the options it was made with (for ``info()``).
        on_refusal: ``stop`` or ``fail``.
        after_last: what a capture after the last frame gives.
    """

    def __init__(
        self,
        model: RobotModel,
        workspace: Workspace,
        transport: HiroTransport,
        frames: FrameFolder,
        options: Mapping[str, Any],
        on_refusal: Literal["stop", "fail"] = "stop",
        after_last: str = "repeat",
    ) -> None:
        super().__init__("hiro", model, workspace, transport, PATTERN_PERIOD, TOOLS, on_refusal)
        self._hrpsys = transport
        self._options = dict(options)
        self._frames = frames
        self._names = tuple(name for _, names in HIRONX_GROUPS for name in names)
        self._angles = np.array([model.home[n] for n in self._names], dtype=np.float64)
        self._velocities = np.zeros(len(self._names))
        self._servo_on = True
        self._read_at: float | None = None
        self._index = {name: i for i, name in enumerate(self._names)}
        self._arms: dict[str, ControlledArm] = {}
        for arm_name, group in model.arms.items():
            gname = GROUPS[arm_name]
            self._arms[arm_name] = ControlledArm(
                arm_name,
                group.joints,
                group.tool_frame,
                model.joint_limits,
                self._clock,
                self._log,
                _SequencePlayerGroup(self, arm_name, gname, group.joints),
                self._tool_pose_fn(group.tool_frame),
                self.policy,
                tolerances=Tolerances(start=START_TOLERANCE),
            )
        self._suction = _Suction(self)
        self._suction_on = False
        self._blow_off_since: float | None = None
        self._cameras: dict[str, Camera] = {
            CAMERA: RecordedCamera(CAMERA, frames, self._clock.now, self._log, after_last, carried_by=CAMERA_JOINTS, joints_now=self.joint_positions)
        }

    def connect(self) -> HiroDriver:
        """Set the sequence player's interpolation to LINEAR and read the robot's state; returns the driver."""
        self._send("hrpsys", "setInterpolationMode", {"mode": "LINEAR"}, "the sequence player interpolates straight between postures")
        self._hrpsys.set_interpolation_mode("LINEAR")
        self._read_state()
        return self

    # -- RobotBackend ------------------------------------------------------------------------------

    @property
    def arms(self) -> Mapping[str, Arm]:
        """``right`` (suction), ``left`` (sweep plate), ``waist``, ``head``."""
        return MappingProxyType(self._arms)

    @property
    def suction(self) -> Suction | None:
        """The right hand's suction nozzle and its pressure sensor."""
        return self._suction

    @property
    def gripper(self) -> Gripper | None:
        """None: the HIRO of this cell has no gripper."""
        return None

    @property
    def cameras(self) -> Mapping[str, Camera]:
        """``head``: the head's Kinect V2, playing recorded frames."""
        return MappingProxyType(self._cameras)

    def info(self) -> dict[str, Any]:
        """Name, robot, seed, options, the transport, the frames and the commands so far (JSON-able)."""
        info = self._base_info(self._options)
        info.update(
            {
                "transport": type(self.transport).__name__,
                "frames": str(self._frames.path),
                "frames_recorded": len(self._frames.frames),
                "frames_captured": sum(c.captures for c in self._cameras.values() if isinstance(c, RecordedCamera)),
            }
        )
        return info

    # -- the driver's side -------------------------------------------------------------------------

    @property
    def suction_on(self) -> bool:
        """Whether the vacuum is commanded on."""
        return self._suction_on

    def read_pressure(self) -> float:
        """The nozzle's pressure sensor now, kPa absolute (a read: not a command)."""
        return float(self._hrpsys.read_vacuum_kpa())

    def joint_positions(self) -> dict[str, float]:
        """Every joint as last read, rad, by name."""
        return {name: float(q) for name, q in zip(self._names, self._angles, strict=True)}

    def measured(self, joints: tuple[str, ...]) -> tuple[FloatArray, FloatArray]:
        """Positions (rad) and velocities (rad/s) of ``joints`` as last read."""
        index = [self._index[n] for n in joints]
        return self._angles[index].copy(), self._velocities[index].copy()

    def servo_fault(self, joints: tuple[str, ...]) -> tuple[str, str] | None:
        """``servo_off`` when the robot reports a servo of ``joints`` off."""
        if self._servo_on:
            return None
        return "servo_off", f"the robot reports its servos off ({', '.join(joints)}): emergency stop?"

    def send_pattern(self, device: str, gname: str, plan: SampledTrajectory, replace: bool) -> None:
        """``playPatternOfGroup`` of ``plan``'s samples after the first (``clearOfGroup(g, 0)`` first when ``replace``)."""
        if replace:
            self.send_clear(device, gname, 0.0, "a new pattern replaces the one playing")
        postures = np.round(plan.positions[1:] if plan.last > 0 else plan.positions[:1], _DECIMALS)
        tm = [round(self._clock.dt, _DECIMALS)] * len(postures)
        first, last = postures[0], postures[-1]
        says = (
            f"{gname}: {len(postures)} postures over {sum(tm):.2f} s, every {self._clock.dt * 1e3:.0f} ms, "
            f"to [{', '.join(f'{q:.3f}' for q in last)}] rad from [{', '.join(f'{q:.3f}' for q in first)}]"
        )
        self._send(device, "playPatternOfGroup", {"gname": gname, "pos": postures.tolist(), "tm": tm}, says)
        self._hrpsys.play_pattern_of_group(gname, postures.tolist(), tm)

    def send_clear(self, device: str, gname: str, tm: float, why: str) -> None:
        """``clearOfGroup(gname, tm)``."""
        tm = round(tm, _DECIMALS)
        self._send(device, "clearOfGroup", {"gname": gname, "tm": tm}, f"{gname}: stop, at rest in {tm:.2f} s ({why})")
        self._hrpsys.clear_of_group(gname, tm)

    # -- internals ---------------------------------------------------------------------------------

    def _send(self, device: str, call: str, args: Mapping[str, Any], says: str) -> None:
        self.commands.sent(device, call, args, says)

    def _tool_pose_fn(self, frame: str) -> Callable[[], FloatArray]:
        def pose() -> FloatArray:
            result: FloatArray = self._model.base_pose @ forward_kinematics(self._model, self.joint_positions(), frame)
            return result

        return pose

    def _read_state(self) -> None:
        state = self._hrpsys.get_actual_state()
        angles = np.asarray(state.angle, dtype=np.float64)
        now = self._clock.now()
        if self._read_at is not None and now > self._read_at:
            self._velocities = (angles - self._angles) / (now - self._read_at)
        elif self._read_at is None:
            self._velocities = np.zeros(len(angles))
        self._angles = angles
        self._servo_on = all(state.servo_on)
        self._read_at = now

    def _update(self) -> None:
        self._read_state()
        for arm in self._arms.values():
            arm.update()
        if self._blow_off_since is not None and self._clock.now() - self._blow_off_since >= BLOW_OFF_S - 1e-9:
            self._blow_off_since = None
            self._write_pins(
                {SUCTION_DRAW_IN_PIN: 0, SUCTION_BLOW_OFF_PIN: 0}, "suction", "right hand suction: blow-off over, both valves closed (keep)"
            )

    def _tool(self, tool: str, command: str) -> ActionHandle:
        """The suction's on/off (the only tool with commands: :data:`~.config.TOOLS`)."""
        self._log.command(tool, command)
        if command == "on":
            self._blow_off_since = None
            self._write_pins({SUCTION_DRAW_IN_PIN: 1, SUCTION_BLOW_OFF_PIN: 0}, tool, "right hand suction: vacuum on (draw in)")
            self._suction_on = True
        else:
            self._write_pins(
                {SUCTION_DRAW_IN_PIN: 0, SUCTION_BLOW_OFF_PIN: 1}, tool, f"right hand suction: vacuum off, blow-off for {BLOW_OFF_S:g} s"
            )
            self._suction_on = False
            self._blow_off_since = self._clock.now()
        self._log.result(tool, command, ActionStatus.SUCCEEDED.value)
        return Action(None, ActionStatus.SUCCEEDED)

    def _write_pins(self, pins: Mapping[int, int], device: str, says: str) -> None:
        dout, mask = [0] * DIO_BITS, [0] * DIO_BITS
        for pin, value in pins.items():
            dout[pin - 1], mask[pin - 1] = value, 1
        states = ", ".join(f"DIO {pin} {'on' if value else 'off'}" for pin, value in pins.items())
        self._send(device, "writeDigitalOutputWithMask", {"dout": dout, "mask": mask}, f"{says}: {states}")
        self._hrpsys.write_digital_output_with_mask(dout, mask)


class _SequencePlayerGroup:
    """One arm's :class:`~clutterbt.backends.driver.controlled.JointController`: its hrpsys group through the driver."""

    def __init__(self, driver: HiroDriver, device: str, gname: str, joints: tuple[str, ...]) -> None:
        self._driver = driver
        self._device = device
        self._gname = gname
        self._joints = joints

    def follow(self, plan: SampledTrajectory, replace: bool) -> None:
        self._driver.send_pattern(self._device, self._gname, plan, replace)

    def stop(self, plan: SampledTrajectory) -> None:
        self._driver.send_clear(self._device, self._gname, float(plan.last * self._driver.period), "stop")

    def measure(self) -> tuple[FloatArray, FloatArray]:
        return self._driver.measured(self._joints)

    def fault(self) -> tuple[str, str] | None:
        return self._driver.servo_fault(self._joints)


class _Suction:
    """The contract's :class:`~clutterbt.backends.protocols.Suction`: through the driver's tool command, and the pressure sensor."""

    def __init__(self, driver: HiroDriver) -> None:
        self._driver = driver

    def set(self, on: bool) -> None:
        self._driver.tool_command("suction", "on" if on else "off")

    @property
    def is_on(self) -> bool:
        return self._driver.suction_on

    def pressure_kpa(self) -> float:
        return self._driver.read_pressure()
