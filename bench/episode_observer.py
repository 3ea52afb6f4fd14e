"""Watching a find-in-bin episode through the sim oracle, for its diagnosis (:mod:`clutterbt.bench.diagnosis`).

**Uses the sim oracle.** Bench only: the observer reads the simulator's ground truth to record what
the robot's camera truly showed and which block the suction truly held. It never writes anything
the tree reads, and it changes nothing in the simulation: segmentation renders and visible
fractions are fresh renders that step no physics and draw nothing from the camera's noise
generator, so an observed episode does exactly what an unobserved one does.

How: :class:`EpisodeObserver` is a py_trees visitor added to the run's tree (it sees every node
right after the node's tick, before a failing sequence resets it) and the runner's ``on_tick``
hook (after each tick, before the clock advances: the world is still as the tick left it). The
visitor only notes the watched nodes that ended (SUCCESS or FAILURE) by type; the work happens in
``on_tick``:

- ``Perceive`` SUCCESS: a :class:`~clutterbt.bench.diagnosis.View` of the capture (the scene
  has not moved since: a capture is immediate and motions run in the clock's advance);
- ``PlanSweep``: a sweep opens (``no_plan`` when it failed); the next view closes it;
- ``PlanSuction``: a lift opens with its candidate's true block (``no_plan`` when it failed);
  ``CheckSeal`` and ``VerifyHeld`` move it on; ``ExecuteTrajectory`` FAILURE while an action is
  open marks its motion failed.

Frames and units: the head camera's image (pixels), sim seconds from the episode's start.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import py_trees
from clutterbt.backends.sim.oracle import SimOracle
from clutterbt.skills.find_in_bin.nodes.perception import best_candidate
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from numpy.typing import NDArray
from py_trees.common import Status

from .diagnosis import LiftRecord, SweepOutcome, SweepRecord, View, body_of_pixels, lift_outcome, view_change, visible_blocks

__all__ = ["WATCHED_TYPES", "EpisodeObserver"]

WATCHED_TYPES = frozenset({"Perceive", "PlanSweep", "PlanSuction", "CheckSeal", "VerifyHeld", "ExecuteTrajectory"})
"""Node types whose endings the observer records."""


@dataclass
class _OpenSweep:
    index: int
    t_s: float
    before: View
    seg: NDArray[np.int32]
    planned: bool
    reason: str
    motion_failed: bool = False


@dataclass
class _OpenLift:
    index: int
    t_s: float
    planned: bool
    reason: str
    p_target: float
    candidate: dict[str, Any] | None
    candidate_is_target: bool
    target_px: int
    motion_failed: bool = False
    sealed: bool | None = None
    held: dict[str, Any] | None = None
    held_is_target: bool = False
    closed: LiftRecord | None = None


@dataclass
class _Ended:
    node_type: str
    behaviour: py_trees.behaviour.Behaviour
    status: Status
    feedback: str


@dataclass
class EpisodeObserver(py_trees.visitors.VisitorBase):
    """Records views, sweeps and lifts of one episode from the oracle (see the module docstring).

    Args:
        oracle: the episode's oracle.
        target: ``{"model": id, "colour": name}``: every block of that model and colour is a target copy.
        types: node type by ``id(behaviour)``, for every node of the run's tree.
        now: the sim clock, s.
        camera: the camera perception captures from.
    """

    oracle: SimOracle
    target: Mapping[str, Any]
    types: Mapping[int, str]
    now: Callable[[], float]
    camera: str = "head"
    views: list[View] = field(default_factory=list)
    sweeps: list[SweepRecord] = field(default_factory=list)
    lifts: list[LiftRecord] = field(default_factory=list)
    actions: list[SweepRecord | LiftRecord] = field(default_factory=list)
    error: str | None = None

    def __post_init__(self) -> None:
        super().__init__(full=False)
        blocks = [o for o in self.oracle.objects if o.kind == "block"]
        self._blocks = [o.body_id for o in blocks]
        self._identity = {o.body_id: {"model": int(o.model), "colour": o.colour} for o in blocks}
        self._targets = [b for b, who in self._identity.items() if who == {"model": int(self.target["model"]), "colour": self.target["colour"]}]
        self._start = self.now()
        self._ended: list[_Ended] = []
        self._seg: NDArray[np.int32] | None = None
        self._sweep: _OpenSweep | None = None
        self._lift: _OpenLift | None = None

    # -- py_trees visitor: note only, cheaply ----------------------------------------------------

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        """Note a watched node that has just ended."""
        if self.error is not None:
            return
        node_type = self.types.get(id(behaviour))
        if node_type in WATCHED_TYPES and behaviour.status in (Status.SUCCESS, Status.FAILURE):
            self._ended.append(_Ended(node_type, behaviour, behaviour.status, str(behaviour.feedback_message)))

    # -- the runner's on_tick: record --------------------------------------------------------------

    def on_tick(self, tick: int, statuses: Mapping[str, str]) -> None:
        """Turn the nodes that ended in this tick into records (the runner's ``on_tick`` hook).

        Observation must never change the run: an error here is kept in :attr:`error` (and the
        observer stops recording) instead of reaching the runner, which would end the run.
        """
        ended, self._ended = self._ended, []
        if self.error is not None:
            return
        try:
            for event in ended:
                handler = getattr(self, f"_on_{event.node_type}")
                handler(event)
        except Exception as error:  # noqa: BLE001 - see the docstring: the run must go on as unobserved
            self.error = f"tick {tick}: {type(error).__name__}: {error}"

    def finish(self) -> None:
        """Close what the run's end left open (``unfinished``, or ``dropped`` for a seal never verified)."""
        self._close_sweep(None)
        self._close_lift_unverified()

    # -- handlers ----------------------------------------------------------------------------------

    def _t(self) -> float:
        return float(self.now() - self._start)

    def _on_Perceive(self, event: _Ended) -> None:  # noqa: N802 - named after the node type
        if event.status is not Status.SUCCESS:
            return
        scene = _output(event.behaviour, "scene")
        if not isinstance(scene, SceneEstimate):
            return
        seg = self.oracle.segmentation(self.camera)
        view = self._view(scene, seg)
        self._close_lift_unverified()
        self._close_sweep((view, seg))
        self.views.append(view)
        self._seg = seg

    def _on_PlanSweep(self, event: _Ended) -> None:  # noqa: N802
        self._close_lift_unverified()
        self._close_sweep(None)
        if not self.views or self._seg is None:
            return
        planned = event.status is Status.SUCCESS
        self._sweep = _OpenSweep(len(self.sweeps) + 1, self._t(), self.views[-1], self._seg, planned, "" if planned else event.feedback)

    def _on_PlanSuction(self, event: _Ended) -> None:  # noqa: N802
        self._close_lift_unverified()
        self._close_sweep(None)
        candidate = _input(event.behaviour, "candidate")
        body = body_of_pixels(self._seg, candidate.pixels) if isinstance(candidate, ObjectEstimate) and self._seg is not None else None
        who = self._identity.get(body) if body is not None else None
        p_target = 0.0
        if isinstance(candidate, ObjectEstimate) and candidate.colour == self.target.get("colour"):
            p_target = float(candidate.probabilities.get(int(self.target["model"]), 0.0))
        planned = event.status is Status.SUCCESS
        self._lift = _OpenLift(
            len(self.lifts) + 1,
            self._t(),
            planned,
            "" if planned else event.feedback,
            p_target,
            who,
            body in self._targets,
            self.views[-1].target_px if self.views else 0,
        )
        if not planned:
            self._close_lift(accepted=False, held_at_verify=False)

    def _on_ExecuteTrajectory(self, event: _Ended) -> None:  # noqa: N802
        if event.status is not Status.FAILURE:
            return
        if self._lift is not None and self._lift.sealed is None:
            self._lift.motion_failed = True
            self._lift.reason = event.feedback
            self._close_lift(accepted=False, held_at_verify=False)
        elif self._sweep is not None and not self._sweep.motion_failed:
            self._sweep.motion_failed = True
            self._sweep.reason = event.feedback

    def _on_CheckSeal(self, event: _Ended) -> None:  # noqa: N802
        lift = self._lift
        if lift is None:
            return
        lift.sealed = event.status is Status.SUCCESS
        if not lift.sealed:
            lift.reason = event.feedback
            self._close_lift(accepted=False, held_at_verify=False)
            return
        body = self.oracle.attached()
        lift.held = self._identity.get(body) if body is not None else None
        lift.held_is_target = body in self._targets

    def _on_VerifyHeld(self, event: _Ended) -> None:  # noqa: N802
        if self._lift is None:
            return
        if event.status is not Status.SUCCESS:
            self._lift.reason = event.feedback
        self._close_lift(accepted=event.status is Status.SUCCESS, held_at_verify=self.oracle.attached() is not None)

    # -- records -----------------------------------------------------------------------------------

    def _view(self, scene: SceneEstimate, seg: NDArray[np.int32]) -> View:
        ids, counts = np.unique(seg, return_counts=True)
        shown = dict(zip(ids.tolist(), counts.tolist(), strict=True))
        target_px = sum(int(shown.get(b, 0)) for b in self._targets)
        fraction = max((self.oracle.visible_fraction(self.camera, b) for b in self._targets if shown.get(b, 0) > 0), default=0.0)
        model, colour = int(self.target["model"]), self.target.get("colour")
        on_target = [o for o in scene.objects if body_of_pixels(seg, o.pixels) in self._targets]
        p_on = max((o.probabilities.get(model, 0.0) for o in on_target if colour is None or o.colour == colour), default=0.0)
        best, best_p = best_candidate(scene, model, None if colour is None else str(colour))
        best_is = None if best is None else body_of_pixels(seg, best.pixels) in self._targets
        return View(
            index=len(self.views),
            t_s=self._t(),
            target_px=target_px,
            target_fraction=float(fraction),
            blocks_visible=visible_blocks(seg, self._blocks),
            objects=len(scene.objects),
            on_target=len(on_target),
            p_on_target=float(p_on),
            best_p=float(best_p),
            best_is_target=best_is,
        )

    def _close_sweep(self, after: tuple[View, NDArray[np.int32]] | None) -> None:
        sweep, self._sweep = self._sweep, None
        if sweep is None:
            return
        outcome: SweepOutcome
        if not sweep.planned:
            outcome = "no_plan"
        elif sweep.motion_failed:
            outcome = "failed"
        else:
            outcome = "swept" if after is not None else "unfinished"
        view, seg = after if after is not None else (None, None)
        self._append(
            SweepRecord(
                index=sweep.index,
                t_s=sweep.t_s,
                outcome=outcome,
                reason=sweep.reason,
                target_px=(sweep.before.target_px, view.target_px if view is not None else None),
                blocks_visible=(sweep.before.blocks_visible, view.blocks_visible if view is not None else None),
                view_changed=view_change(sweep.seg, seg, self._blocks) if seg is not None else None,
            )
        )

    def _close_lift(self, *, accepted: bool, held_at_verify: bool) -> None:
        lift, self._lift = self._lift, None
        if lift is None:
            return
        outcome = lift_outcome(
            planned=lift.planned,
            motion_failed=lift.motion_failed,
            sealed=lift.sealed,
            held_at_verify=held_at_verify,
            accepted=accepted,
            held_is_target=lift.held_is_target,
        )
        self._append(
            LiftRecord(
                index=lift.index,
                t_s=lift.t_s,
                outcome=outcome,
                reason=lift.reason,
                p_target=lift.p_target,
                candidate=lift.candidate,
                candidate_is_target=lift.candidate_is_target,
                held=lift.held,
                target_px=lift.target_px,
            )
        )

    def _append(self, record: SweepRecord | LiftRecord) -> None:
        """Keep a closed action, in the order the actions were made (only one is open at a time)."""
        self.actions.append(record)
        if isinstance(record, SweepRecord):
            self.sweeps.append(record)
        else:
            self.lifts.append(record)

    def _close_lift_unverified(self) -> None:
        """An open lift that another action or perception follows: sealed but never verified is ``dropped``; else unfinished."""
        if self._lift is not None:
            self._close_lift(accepted=False, held_at_verify=False)


def _output(behaviour: py_trees.behaviour.Behaviour, port: str) -> Any:
    """The value ``behaviour`` wrote to its output ``port`` (read from the blackboard's storage; None when absent)."""
    key = getattr(behaviour, "_get_blackboard_key", None)
    if key is None:
        return None
    return py_trees.blackboard.Blackboard.storage.get(str(key(port)))


def _input(behaviour: py_trees.behaviour.Behaviour, port: str) -> Any:
    """The value bound to ``behaviour``'s input ``port`` now (None when absent)."""
    return _output(behaviour, port)
