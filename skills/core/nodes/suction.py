"""Node types of a suction tool: ``SetSuction`` switches the vacuum, ``CheckSeal`` reads the pressure.

Named ``SetSuction`` rather than ``Suction`` so that no node shares its name with the contract's
:class:`~clutterbt.backends.protocols.Suction` tool.
"""

from __future__ import annotations

from clutterbt.backends.protocols import Suction
from clutterbt.skills.core.nodes.base import RobotNode
from py_trees.common import Status
from py_trees.ports import PortInformation

__all__ = ["SEALED_BELOW_KPA", "CheckSeal", "SetSuction"]

SEALED_BELOW_KPA = 60.0
"""A nozzle reading at least this (absolute, kPa) holds nothing: open air is ~101, a seal ~30."""


class _SuctionNode(RobotNode):
    def tool(self) -> Suction | None:
        return self.backend.suction


class SetSuction(_SuctionNode):
    """Switches the backend's suction nozzle `vacuum` on (true) or off (the pressure follows with a lag: see ``CheckSeal``)."""

    INPUT_PORTS = {"vacuum": PortInformation(bool, description="true to start the vacuum, false to release")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        tool = self.tool()
        if tool is None:
            return self.fail("the backend's robot has no suction tool")
        tool.set(bool(self.get_input("vacuum")))
        return Status.SUCCESS


class CheckSeal(_SuctionNode):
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
        tool = self.tool()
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
