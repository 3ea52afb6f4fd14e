"""Node types of a two-finger gripper, whatever the task: ``OpenGripper``, ``CloseGripper`` and ``CheckGrasp``.

``OpenGripper`` and ``CloseGripper`` run the backend's gripper action without blocking
(:class:`~.base.ActionNode`: RUNNING while the fingers move, the action cancelled when the node is
pre-empted — the fingers then hold where they are). ``CheckGrasp`` watches the grip for a moment
and says whether the object is still held.

Widths are the opening between the finger pads, m (:meth:`~clutterbt.backends.protocols.Gripper.width`).
Named ``OpenGripper``/``CloseGripper`` rather than ``Open``/``Close`` so that no node reads like a
file operation, and no node shares its name with the contract's
:class:`~clutterbt.backends.protocols.Gripper`.
"""

from __future__ import annotations

from clutterbt.backends.protocols import ActionHandle, Gripper
from clutterbt.backends.types import ActionStatus
from clutterbt.skills.core.nodes.base import ActionNode, RobotNode
from py_trees.common import Status
from py_trees.ports import PortInformation

__all__ = ["EMPTY_BELOW_M", "SLIP_M", "WIDTH_TOLERANCE_M", "CheckGrasp", "CloseGripper", "OpenGripper"]

EMPTY_BELOW_M = 0.005
"""A close that ends with the pads less than this apart (m) closed on nothing: they met, or nearly.

The thinnest object of the table world is wider than 2 cm; 5 mm leaves room for the pads' own
compliance and for the MICO2's finger encoders, and is the simulated gripper's own threshold.
"""

WIDTH_TOLERANCE_M = 0.015
"""``CheckGrasp``: a held width this far (m) from the expected one is not the expected grasp.

The expected width is perception's (the object's extent across the fingers, from the cloud), good to
a few millimetres; the pads squeeze a soft or round object a little more. 15 mm tells a held object
from one that slipped to another part or from nothing, without failing good grasps on noise.
"""

SLIP_M = 0.003
"""``CheckGrasp``: the opening shrinking by more than this (m) while it watches is a slip."""


def _gripper(node: RobotNode) -> Gripper | None:
    return node.backend.gripper


class OpenGripper(ActionNode):
    """Opens the backend's gripper fully: RUNNING while the fingers move, SUCCESS once open; pre-empted, the fingers stop."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def start(self) -> ActionHandle | Status:
        gripper = _gripper(self)
        if gripper is None:
            return self.fail("the backend's robot has no gripper")
        return gripper.open()

    def failed(self, handle: ActionHandle, status: ActionStatus) -> Status:
        return self.fail(f"gripper open: {status.name.lower()}: {handle.reason}")


class CloseGripper(ActionNode):
    """Closes the gripper until the fingers stall; SUCCESS with the `width` they stalled at, FAILURE when they closed on nothing.

    Closed on nothing: the pads ended less than `min_width` apart (default :data:`EMPTY_BELOW_M`,
    5 mm) — there was nothing between them, or it squeezed out. Pre-empted, the close is cancelled
    and the fingers hold where they are.
    """

    INPUT_PORTS = {
        "min_width": PortInformation(
            float, required=False, default_value=EMPTY_BELOW_M, description="below this opening (m) the fingers closed on nothing"
        ),
    }
    OUTPUT_PORTS = {"width": PortInformation(float, description="the opening between the pads after the close, m")}

    def start(self) -> ActionHandle | Status:
        gripper = _gripper(self)
        if gripper is None:
            return self.fail("the backend's robot has no gripper")
        return gripper.close()

    def finished(self, handle: ActionHandle) -> ActionHandle | Status:
        gripper = _gripper(self)
        assert gripper is not None  # started, so there is one
        width = float(gripper.width())
        self.set_output("width", width)
        least = float(self.get_input("min_width"))
        if width < least:
            return self.fail(f"closed on nothing: the fingers closed to {width * 1e3:.1f} mm (< {least * 1e3:.0f} mm), nothing is between them")
        self.feedback_message = f"stalled at {width * 1e3:.1f} mm"
        return Status.SUCCESS

    def failed(self, handle: ActionHandle, status: ActionStatus) -> Status:
        return self.fail(f"gripper close: {status.name.lower()}: {handle.reason}")


class CheckGrasp(RobotNode):
    """Watches the grip for `watch_s` on the run's clock: SUCCESS while the gripper holds something `expected_width` wide.

    Holding: the gripper reports a grasp (:meth:`~clutterbt.backends.protocols.Gripper.grasp_detected`)
    and, when `expected_width` is given (> 0), the opening is within `tolerance` of it. FAILURE at
    once, and with what happened, when the grasp is lost (the object slipped out: the fingers closed
    further), when the opening shrinks by more than :data:`SLIP_M` while watching (slipping), or at
    the end when the opening is not the expected one (narrower: slipped to a thinner part; wider:
    holding something else). Run it after a lift: the object's weight is what makes it slip.

    A plain robot node rather than an action node: it starts no backend action, it only reads the
    gripper each tick (nothing to cancel when pre-empted).
    """

    INPUT_PORTS = {
        "expected_width": PortInformation(
            float, required=False, default_value=0.0, description="the width the object should hold the pads at, m (0: do not compare)"
        ),
        "tolerance": PortInformation(float, required=False, default_value=WIDTH_TOLERANCE_M, description="accepted |width - expected_width|, m"),
        "watch_s": PortInformation(float, required=False, default_value=0.2, description="how long to watch the grip, s"),
    }
    OUTPUT_PORTS = {"width": PortInformation(float, description="the opening at the end of the watch, m")}

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self._start = 0.0
        self._start_width = 0.0
        self._held_at_start = False

    def initialise(self) -> None:
        self._start = self.clock.now()
        gripper = _gripper(self)
        self._start_width = float(gripper.width()) if gripper is not None else 0.0
        self._held_at_start = gripper is not None and gripper.grasp_detected()

    def update(self) -> Status:
        gripper = _gripper(self)
        if gripper is None:
            return self.fail("the backend's robot has no gripper")
        width = float(gripper.width())
        self.set_output("width", width)
        elapsed = self.clock.now() - self._start
        if not gripper.grasp_detected():
            if self._held_at_start:
                return self.fail(
                    f"grasp lost: the fingers closed from {self._start_width * 1e3:.1f} to {max(width, 0.0) * 1e3:.1f} mm after {elapsed:.2f} s, the object slipped out"
                )
            if width < EMPTY_BELOW_M:
                return self.fail(f"no grasp: the fingers are closed on nothing ({max(width, 0.0) * 1e3:.1f} mm apart)")
            return self.fail(f"no grasp: the gripper holds nothing (opening {width * 1e3:.1f} mm; close it on the object first)")
        if self._start_width - width > SLIP_M:
            return self.fail(
                f"slipping: the opening shrank from {self._start_width * 1e3:.1f} to {width * 1e3:.1f} mm in {elapsed:.2f} s of watching"
            )
        if elapsed < float(self.get_input("watch_s")):
            return Status.RUNNING
        expected = float(self.get_input("expected_width"))
        tolerance = float(self.get_input("tolerance"))
        if expected > 0.0 and abs(width - expected) > tolerance:
            if width < expected:
                return self.fail(
                    f"slipped: held at {width * 1e3:.1f} mm, {(expected - width) * 1e3:.1f} mm narrower than the expected "
                    f"{expected * 1e3:.1f} mm (tolerance {tolerance * 1e3:.0f} mm): it slid to a thinner part or is nearly out"
                )
            return self.fail(
                f"not the expected grasp: held at {width * 1e3:.1f} mm, {(width - expected) * 1e3:.1f} mm wider than the expected "
                f"{expected * 1e3:.1f} mm (tolerance {tolerance * 1e3:.0f} mm): holding something else"
            )
        self.feedback_message = f"holding at {width * 1e3:.1f} mm"
        return Status.SUCCESS
