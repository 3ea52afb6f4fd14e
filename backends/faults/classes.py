"""The fault classes the wrapper can inject, where each one strikes, and its parameters.

A fault class is struck at one kind of call of the contract (its *opportunity*): a fault of that
class is considered each time such a call is made, and its trigger (:mod:`.plan`) decides whether
this call is the one. The call sites:

- ``suction_on``: :meth:`Suction.set` with ``True`` (a lift's vacuum is switched on).
- ``pressure``: :meth:`Suction.pressure_kpa` (the seal check reads it).
- ``gripper_close``: :meth:`Gripper.close`.
- ``capture``: :meth:`Camera.capture`; the device is the camera's name.
- ``execute``: :meth:`Arm.execute`; the device is the arm's name.
- ``plan``: a planner node about to plan (:class:`~clutterbt.backends.protocols.PlanningFaults`); the
  device is the node's type (``PlanSuction``, ``PlanSweep``, ``PlanGrasp``, ``PlanHome``...).
- ``call``: any of the calls above, and every other command or read of an arm or tool (the
  device is the arm's name, ``suction``, ``gripper`` or the camera's name).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

__all__ = ["FAULT_CLASSES", "SITES", "FaultClass", "Param"]

SITES: tuple[str, ...] = ("suction_on", "pressure", "gripper_close", "capture", "execute", "plan", "call")


@dataclass(frozen=True)
class Param:
    """One parameter of a fault class: its default (a float) and what it means, with its unit."""

    default: float
    description: str
    minimum: float = 0.0
    maximum: float = float("inf")


@dataclass(frozen=True)
class FaultClass:
    """A kind of fault: the call ``site`` it strikes, what it does (``summary``), its ``params``."""

    name: str
    site: str
    summary: str
    params: Mapping[str, Param] = field(default_factory=lambda: MappingProxyType({}))


def _classes(*items: FaultClass) -> Mapping[str, FaultClass]:
    return MappingProxyType({item.name: item for item in items})


FAULT_CLASSES: Mapping[str, FaultClass] = _classes(
    FaultClass("suction_never_seals", "suction_on", "the vacuum is commanded on but nothing seals: the nozzle stays open to the air (~100 kPa)"),
    FaultClass(
        "seal_lost",
        "suction_on",
        "the seal holds, then is lost: the object drops and the pressure rises",
        MappingProxyType({"after": Param(1.0, "seconds after the vacuum went on")}),
    ),
    FaultClass(
        "pressure_stuck",
        "pressure",
        "the pressure sensor is stuck: every later reading is the same",
        MappingProxyType({"kpa": Param(101.3, "the stuck reading, kPa absolute", 0.0, 200.0)}),
    ),
    FaultClass(
        "gripper_slip",
        "gripper_close",
        "the grasp holds, then the object slips out: the fingers close on",
        MappingProxyType({"after": Param(1.0, "seconds after the fingers closed")}),
    ),
    FaultClass("gripper_closes_on_nothing", "gripper_close", "the fingers close and meet: nothing is grasped"),
    FaultClass("frame_dropped", "capture", "the camera delivers no frame (the capture raises a camera error)"),
    FaultClass("depth_nan", "capture", "the frame's depth is NaN everywhere (no measurement)"),
    FaultClass("rgb_black", "capture", "the frame's colour image is black"),
    FaultClass(
        "frame_stale",
        "capture",
        "an old frame from the driver's buffer: the last one delivered again (the first time, this one), stamped `age` s ago",
        MappingProxyType({"age": Param(10.0, "how old the stamp is, s")}),
    ),
    FaultClass(
        "frame_wrong_size",
        "capture",
        "the frame is not the size the camera's model says (a driver configured for another resolution)",
        MappingProxyType({"scale": Param(0.5, "the frame's size as a fraction of the model's", 0.1, 1.0)}),
    ),
    FaultClass(
        "protective_stop",
        "execute",
        "the trajectory is aborted midway (a protective stop): the arm stops where it is and the action fails",
        MappingProxyType({"at": Param(0.5, "the fraction of the trajectory's duration at which it stops", 0.0, 1.0)}),
    ),
    FaultClass("action_never_finishes", "execute", "the trajectory is accepted and never reported done: the action stays RUNNING until cancelled"),
    FaultClass("planner_timeout", "plan", "the motion planner finds no path within its time budget: the plan fails"),
    FaultClass("ik_failure", "plan", "inverse kinematics finds no joint solution for the goal: the plan fails"),
    FaultClass("backend_exception", "call", "a call to the robot raises a backend failure (a driver error)"),
    FaultClass("disconnect", "call", "the robot disconnects: this call and every later one raise"),
)
"""Every fault class by name (see the module docstring for the sites)."""
