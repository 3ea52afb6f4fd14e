"""What every stub driver has: its clock, its logs, its refusal policy, and the executive's side of the backend.

:class:`StubDriver` is the base of the HIRO and MICO2 drivers (``backends/hiro``, ``backends/mico2``).
A subclass adds the robot: its arms (:class:`~.controlled.ControlledArm` over its transport), tools,
cameras (:class:`~.recorded.RecordedCamera`) and :meth:`StubDriver._update`, which reads the robot's
state after time has passed and judges what runs. The base gives:

- the clock: a :class:`~.clock.StepClock` at the controller's period. :meth:`StubDriver.advance`
  takes whole steps (``round((t_asked - now) / period)``, the sum of every ``dt`` asked so far, so
  many small ``dt`` add up exactly), lets the transport pass that time (the fake plays it on its
  virtual clock; a real transport waits it out in real time) and then calls ``_update()``;
- the logs: the :class:`~.devicelog.DeviceLog` (``command``/``result``/``fault`` events to the run
  log, faults for :meth:`StubDriver.faults`) and the :class:`~.commandlog.CommandLog` of what the
  robot is told. When the run's sink has a run folder (``sink.run_folder``, the executive's
  :class:`~clutterbt.executive.backend.RunFolderSink`), the command log is written there as
  ``commands.jsonl`` from then on, the commands sent before included;
- the :class:`~.refusal.RefusalPolicy` (``on_refusal``: ``stop`` or ``fail``) and
  :meth:`StubDriver.tool_command`, the one way a tool is commanded, checked against the robot's
  :class:`~.tools.ToolWiring` first.

``__init__`` does no I/O (a factory reads the frames and the workspace and builds the transport).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from ..invariants import end_checks
from ..protocols import ActionHandle, RobotBackend
from ..robot_model import RobotModel
from ..types import Fault
from ..workspace import Workspace
from .action import Action
from .clock import StepClock
from .commandlog import COMMANDS_FILE, CommandLog
from .devicelog import DeviceLog
from .refusal import RefusalPolicy
from .tools import ToolWiring, check_tool_command
from .transport import Transport

if TYPE_CHECKING:
    from clutterbt.executive.backend import EventSink

__all__ = ["StubDriver"]


class StubDriver:
    """The base of a stub driver (see the module docstring).

    Args:
        name: the robot's name (``hiro``, ``mico2``): the backend's name in ``info()`` and the command log.
        model: the shared robot model (the URDF the sim and the planner use).
        workspace: the cell the robot works in.
        transport: the robot, or its fake.
        period: the controller's period, s: the clock's step, and the period at which trajectories are validated and sent.
        tools: the robot's tools and their wiring.
        on_refusal: ``stop`` or ``fail`` (:mod:`.refusal`).
    """

    def __init__(
        self,
        name: str,
        model: RobotModel,
        workspace: Workspace,
        transport: Transport,
        period: float,
        tools: tuple[ToolWiring, ...],
        on_refusal: Literal["stop", "fail"],
    ) -> None:
        self.robot = name
        self._model = model
        self._workspace = workspace
        self.transport = transport
        self.tools = tools
        self._clock = StepClock(period)
        self._asked = 0.0
        self._log = DeviceLog(self._clock.now)
        self.commands = CommandLog(name, self._clock.now)
        """Every command sent to the robot, and every refusal, in order."""
        self.policy = RefusalPolicy(name, on_refusal, self.commands)
        self._closed = False
        self._open_width: float | None = None

    # -- RobotBackend (the parts every driver shares) ------------------------------------------

    @property
    def description(self) -> RobotModel:
        """The shared robot model: URDF, base pose, arm groups, limits, home."""
        return self._model

    @property
    def workspace(self) -> Workspace:
        """The robot's cell (the table, the container, fixed obstacles, camera mounts)."""
        return self._workspace

    def faults(self) -> list[Fault]:
        """Faults since the last call, oldest first (then cleared)."""
        return self._log.take_faults()

    def now(self) -> float:
        """The driver's clock, s: the controller's steps taken times its period."""
        return self._clock.now()

    def advance(self, dt: float) -> None:
        """Let ``dt`` s pass on the robot (whole controller periods; see the module docstring), then read and judge its state.

        Raises:
            ValueError: ``dt`` is negative or not finite.
            RuntimeError: the driver is closed.
        """
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f"advance(dt) needs a finite dt >= 0, got {dt}")
        if self._closed:
            raise RuntimeError(f"the {self.robot} driver is closed")
        self._asked += dt
        steps = round(self._asked / self._clock.dt) - self._clock.steps
        if steps > 0:
            self.transport.advance(steps * self._clock.dt)
            self._clock.skip(steps)
        self._update()

    def attach_event_sink(self, sink: EventSink) -> None:
        """Report commands, results and faults to ``sink``; write ``commands.jsonl`` into its run folder, if it has one."""
        self._log.attach(sink)
        if isinstance(self, RobotBackend) and self.gripper is not None and self._open_width is None:
            self._open_width = self.gripper.width()  # the run starts with the fingers as open as they will be checked
        folder = getattr(sink, "run_folder", None)
        if isinstance(folder, Path):
            self.commands.open(folder / COMMANDS_FILE)

    def end_checks(self, success: bool) -> list[dict[str, Any]]:
        """The robot's end-of-run invariants (:func:`clutterbt.backends.invariants.end_checks`); none before a subclass adds the robot."""
        if not isinstance(self, RobotBackend):
            return []
        return end_checks(self, success, self._open_width)

    def close(self) -> None:
        """Close the command log's file and the transport; idempotent."""
        if self._closed:
            return
        self._closed = True
        self.commands.close()
        self.transport.close()

    @property
    def period(self) -> float:
        """The controller's period, s (the clock's step)."""
        return self._clock.dt

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    # -- tools -----------------------------------------------------------------------------------

    def tool_command(self, tool: str, command: str) -> ActionHandle:
        """Command ``tool`` (``suction``: ``on``/``off``; ``gripper``: ``open``/``close``), checked against the robot's tools first.

        Returns:
            The command's handle: RUNNING while the tool acts, SUCCEEDED at once for a switch, or
            already FAILED when the robot does not have the tool or the tool does not take the
            command (a fault names both; nothing is sent).

        Raises:
            CommandRefused: refused, and the policy is ``stop``.
        """
        self.policy.guard(tool, command)
        rejection = check_tool_command(self.robot, self.tools, tool, command)
        if rejection is not None:
            self._log.fault(tool, rejection.code, rejection.message)
            self.policy.refuse(tool, command, rejection.message)
            return Action.rejected(rejection.message)
        return self._tool(tool, command)

    def _tool(self, tool: str, command: str) -> ActionHandle:
        """Send a checked tool command (the subclass's robot calls)."""
        raise NotImplementedError(f"the {self.robot} driver does not drive tool {tool}")

    # -- the subclass's ---------------------------------------------------------------------------

    def _update(self) -> None:
        """Time has passed: read the robot's state and judge what runs (arms, tools)."""

    def _base_info(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """What every driver's ``info()`` says: its name, the robot, the seed, the options, how many commands were sent."""
        return {
            "name": self.robot,
            "robot": self._model.name,
            "seed": options.get("seed"),
            "options": dict(options),
            "commands_sent": sum(1 for r in self.commands.records if r.sent),
            "commands_refused": sum(1 for r in self.commands.records if not r.sent),
        }
