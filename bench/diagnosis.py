"""Why a find-in-bin episode failed: the oracle's account of its perceptions, sweeps and lifts, and the diagnosis.

Pure: dataclasses and functions over what :mod:`clutterbt.bench.episode_observer` recorded from the
sim oracle while the episode ran (it is the bench's, never the robot's: the tree never sees any of
it). Observation only: recording changes nothing the robot does.

The records, per episode:

- :class:`View`, one per perception (a ``Perceive`` that succeeded): what the head camera truly
  showed at the capture (a segmentation render of the same pose at the same instant: the target's
  visible pixels, the blocks visible) beside what perception made of it (the objects it found, the
  probability it gave the target, which block its best candidate truly was);
- :class:`SweepRecord`, one per sweep attempt: the views before and after it (the perception it
  was planned from and the next one), how much of the bin's picture changed;
- :class:`LiftRecord`, one per lift attempt: which block the candidate truly was, and how the lift
  ended (:data:`LIFT_OUTCOMES`).

The diagnosis (:func:`diagnose`) names the furthest stage the target reached on the way
exposure -> identification -> lift -> verification, and why it went no further
(:data:`DIAGNOSES`, :data:`DETAILS`).

Units: pixels of the head camera's image (512 x 424 in the sim), sim seconds.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Literal, TypeAlias

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DETAILS",
    "DIAGNOSES",
    "LIFT_OUTCOMES",
    "MIN_VISIBLE_PX",
    "SWEEP_OUTCOMES",
    "Diagnosis",
    "LiftOutcome",
    "LiftRecord",
    "SweepOutcome",
    "SweepRecord",
    "View",
    "body_of_pixels",
    "diagnose",
    "lift_outcome",
    "taxonomy",
    "view_change",
    "visible_blocks",
]

MIN_VISIBLE_PX = 20
"""Pixels a block needs to count as visible: perception's smallest colour cluster (``PerceptionParams.min_cluster_pixels``)."""

LiftOutcome: TypeAlias = Literal[
    "no_plan", "blocked", "no_seal", "dropped", "accepted_target", "accepted_wrong", "rejected_target", "rejected_wrong", "unfinished"
]
SweepOutcome: TypeAlias = Literal["swept", "no_plan", "failed", "unfinished"]

LIFT_OUTCOMES: dict[str, str] = {
    "no_plan": "PlanSuction found no collision-free suction approach",
    "blocked": "a planned motion of the lift failed (before the seal check)",
    "no_seal": "CheckSeal: no vacuum after lifting a little",
    "dropped": "sealed, but nothing was held when verification ended",
    "accepted_target": "verification accepted the block held, and it is the target",
    "accepted_wrong": "verification accepted the block held, and it is not the target",
    "rejected_target": "verification rejected the block held, and it was the target",
    "rejected_wrong": "verification rejected the block held, rightly",
    "unfinished": "the run ended during the lift",
}
"""How one lift attempt ended, by key (oracle: which block the suction held)."""

SWEEP_OUTCOMES: dict[str, str] = {
    "swept": "the sweep was planned and executed",
    "no_plan": "PlanSweep found no sweep to make",
    "failed": "a motion of the sweep failed",
    "unfinished": "the run ended during the sweep",
}
"""How one sweep attempt ended, by key."""

DIAGNOSES: dict[str, str] = {
    "exposure": f"the target was never visible (under {MIN_VISIBLE_PX} px in every perception)",
    "identification": "the target was visible, but never the candidate at the threshold",
    "budget": "the search ran out of sweeps, lifts or time while it was progressing",
    "manipulation": "the target was the candidate of a lift, and the lift failed",
    "verification": "verification was wrong: a wrong block accepted, or the target rejected",
    "other": "the run ended otherwise (an error, an interrupt)",
}
"""The diagnosis of a failed episode, by key (JSON ``diagnosis.kind``; :func:`diagnose`)."""

DETAILS: dict[str, str] = {
    "never_visible": "never visible in any perception",
    "not_segmented": "visible, but perception found no object on it",
    "below_threshold": "perceived, but its P(target) stayed below the threshold",
    "outranked": "its P(target) reached the threshold, but another object was more probable",
    "first_seen_last": "first visible at the last perception, with no action left after it",
    "no_lift_left": "the candidate at the threshold, but no lift left",
    "timeout": "the run's sim-time budget ran out",
    "no_plan": LIFT_OUTCOMES["no_plan"],
    "blocked": LIFT_OUTCOMES["blocked"],
    "no_seal": LIFT_OUTCOMES["no_seal"],
    "dropped": LIFT_OUTCOMES["dropped"],
    "took_another": "the lift of the target's candidate sealed another block",
    "wrong_accepted": LIFT_OUTCOMES["accepted_wrong"],
    "target_rejected": LIFT_OUTCOMES["rejected_target"],
    "error": "the run ended in an error or was interrupted",
    "observer_error": "the bench's observer failed, so the episode has no diagnosis",
}
"""The detail of a diagnosis, by key (JSON ``diagnosis.detail``)."""


@dataclass(frozen=True)
class View:
    """One perception, by the oracle at its capture (head camera, same pose and instant).

    Attributes:
        index: perceptions before this one in the episode (0: the first).
        t_s: sim time of the capture, s from the episode's start.
        target_px: pixels showing a block of the target's model and colour (any copy), px.
        target_fraction: the largest visible fraction of a target copy, in [0, 1]
            (:meth:`SimOracle.visible_fraction`: its visible pixels / its pixels alone).
        blocks_visible: blocks with at least :data:`MIN_VISIBLE_PX` pixels.
        objects: objects perception estimated.
        on_target: how many of them are truly a target copy (most of their pixels are one).
        p_on_target: the largest P(target model) perception gave such an object of the target's
            colour (0 when there is none): what the target itself scored.
        best_p: P(target) of the best candidate (``best_candidate``: what ``TargetFound`` compares
            with the threshold), 0 without one.
        best_is_target: whether that candidate truly is a target copy (None: no candidate).
    """

    index: int
    t_s: float
    target_px: int
    target_fraction: float
    blocks_visible: int
    objects: int
    on_target: int
    p_on_target: float
    best_p: float
    best_is_target: bool | None

    @property
    def target_visible(self) -> bool:
        """Whether the target shows at least :data:`MIN_VISIBLE_PX` pixels."""
        return self.target_px >= MIN_VISIBLE_PX

    def to_json(self) -> dict[str, Any]:
        """The view as the JSON lists it (``episodes[].views[]``)."""
        out = asdict(self)
        out["t_s"] = round(self.t_s, 3)
        out["target_fraction"] = round(self.target_fraction, 4)
        out["p_on_target"] = round(self.p_on_target, 4)
        out["best_p"] = round(self.best_p, 4)
        return out


@dataclass(frozen=True)
class SweepRecord:
    """One sweep attempt and what it changed in the head camera's picture.

    Attributes:
        index: the sweep's number in the episode (1: the first; the tree's ``/sweeps`` counter).
        t_s: sim time it was planned, s from the episode's start.
        outcome: :data:`SWEEP_OUTCOMES` key.
        reason: the failing node's feedback, empty when it swept.
        target_px: the target's visible pixels (before, after): the view it was planned from, the next view (None: no view after it).
        blocks_visible: blocks visible (before, after), the same views.
        view_changed: of the pixels showing a block in either view, the share that shows another
            body (or none) in the other, in [0, 1] (:func:`view_change`); None without a view after.
    """

    index: int
    t_s: float
    outcome: SweepOutcome
    reason: str
    target_px: tuple[int, int | None]
    blocks_visible: tuple[int, int | None]
    view_changed: float | None

    def to_json(self) -> dict[str, Any]:
        """The sweep as the JSON lists it (``episodes[].actions[]``, ``kind: sweep``)."""
        out: dict[str, Any] = {"kind": "sweep", **asdict(self)}
        out["t_s"] = round(self.t_s, 3)
        out["target_px"], out["blocks_visible"] = list(self.target_px), list(self.blocks_visible)
        out["view_changed"] = round(self.view_changed, 4) if self.view_changed is not None else None
        return out


@dataclass(frozen=True)
class LiftRecord:
    """One lift attempt: which block was aimed at and which was held, by the oracle.

    Attributes:
        index: the lift's number in the episode (1: the first).
        t_s: sim time it was planned, s from the episode's start.
        outcome: :data:`LIFT_OUTCOMES` key.
        reason: the failing node's feedback, empty when it got to verification.
        p_target: P(target model) perception gave the candidate (0 when its colour is not the target's).
        candidate: the block most of the candidate's pixels show, ``{"model", "colour"}``, None when
            they show no block.
        candidate_is_target: whether that block is a target copy.
        held: the block the seal held, ``{"model", "colour"}``, None when there was no seal.
        target_px: the target's visible pixels in the view the candidate came from.
    """

    index: int
    t_s: float
    outcome: LiftOutcome
    reason: str
    p_target: float
    candidate: dict[str, Any] | None
    candidate_is_target: bool
    held: dict[str, Any] | None
    target_px: int

    def to_json(self) -> dict[str, Any]:
        """The lift as the JSON lists it (``episodes[].actions[]``, ``kind: lift``)."""
        out: dict[str, Any] = {"kind": "lift", **asdict(self)}
        out["t_s"], out["p_target"] = round(self.t_s, 3), round(self.p_target, 4)
        return out


@dataclass(frozen=True)
class Diagnosis:
    """Why an episode failed: a :data:`DIAGNOSES` key, a :data:`DETAILS` key, and a sentence."""

    kind: str
    detail: str
    text: str

    def to_json(self) -> dict[str, str]:
        """``{"kind", "detail", "text"}``."""
        return {"kind": self.kind, "detail": self.detail, "text": self.text}


# -- image measures (pure) -----------------------------------------------------------------------


def visible_blocks(seg: NDArray[np.int32], blocks: Sequence[int], min_px: int = MIN_VISIBLE_PX) -> int:
    """How many of the bodies ``blocks`` show at least ``min_px`` pixels in the segmentation ``seg`` (H, W body ids)."""
    if not len(blocks):
        return 0
    ids, counts = np.unique(seg, return_counts=True)
    shown = dict(zip(ids.tolist(), counts.tolist(), strict=True))
    return sum(1 for b in blocks if shown.get(int(b), 0) >= min_px)


def view_change(before: NDArray[np.int32], after: NDArray[np.int32], blocks: Sequence[int]) -> float:
    """Of the pixels showing one of ``blocks`` in ``before`` or ``after`` (H, W body ids), the share that differ, in [0, 1].

    0: the camera sees the same picture of the pile; 1: every block pixel changed. 0 when no pixel shows a block.
    """
    if before.shape != after.shape:
        raise ValueError(f"segmentations differ in shape: {before.shape} and {after.shape}")
    ids = np.asarray(list(blocks), dtype=np.int64)
    either = np.isin(before, ids) | np.isin(after, ids)
    n = int(either.sum())
    if n == 0:
        return 0.0
    return float((before[either] != after[either]).sum()) / n


def body_of_pixels(seg: NDArray[np.int32], pixels: NDArray[np.int64]) -> int | None:
    """The body id most of ``pixels`` ((N, 2) row, col) show in ``seg``; None for no pixels or when most show background (-1)."""
    if len(pixels) == 0:
        return None
    rows = np.clip(pixels[:, 0], 0, seg.shape[0] - 1)
    cols = np.clip(pixels[:, 1], 0, seg.shape[1] - 1)
    ids, counts = np.unique(seg[rows, cols], return_counts=True)
    body = int(ids[int(np.argmax(counts))])
    return None if body < 0 else body


def lift_outcome(
    *, planned: bool, motion_failed: bool, sealed: bool | None, held_at_verify: bool, accepted: bool, held_is_target: bool
) -> LiftOutcome:
    """How a lift ended, from what happened in order: plan, motions, seal check, verification (:data:`LIFT_OUTCOMES`).

    ``sealed`` None: the run ended before the seal check. ``held_at_verify``: the suction still
    held a block when verification ended.
    """
    if not planned:
        return "no_plan"
    if motion_failed:
        return "blocked"
    if sealed is None:
        return "unfinished"
    if not sealed:
        return "no_seal"
    if not held_at_verify:
        return "dropped"
    if accepted:
        return "accepted_target" if held_is_target else "accepted_wrong"
    return "rejected_target" if held_is_target else "rejected_wrong"


# -- the diagnosis (pure) ------------------------------------------------------------------------


def diagnose(*, success: bool, reason: str, views: Sequence[View], lifts: Sequence[LiftRecord], threshold: float) -> Diagnosis | None:
    """The diagnosis of a failed episode (None for a success): the furthest stage the target reached and why it stopped.

    In this order, the first that applies:

    1. verification: a lift ended ``accepted_wrong`` (the episode ends holding a wrong block), or
       one ended ``rejected_target``;
    2. manipulation: a lift's candidate truly was the target and the lift failed (its detail is
       the last such lift's outcome; ``took_another`` when the seal held another block);
    3. other: the run ended in an error or was interrupted;
    4. exposure: the target never showed :data:`MIN_VISIBLE_PX` pixels in any view;
    5. budget: the run timed out; or the best candidate truly was the target at the threshold but
       no lift followed (``no_lift_left``); or the target showed only in the last view (``first_seen_last``);
    6. identification: perception found no object on the visible target (``not_segmented``), or
       gave it less than ``threshold`` (``below_threshold``), or gave another object more
       (``outranked``).
    """
    if success:
        return None

    def made(kind: str, detail: str) -> Diagnosis:
        return Diagnosis(kind, detail, f"{DIAGNOSES[kind]}: {DETAILS[detail]}")

    outcomes = [lift.outcome for lift in lifts]
    if "accepted_wrong" in outcomes or reason.startswith("SUCCESS"):
        return made("verification", "wrong_accepted")
    if "rejected_target" in outcomes:
        return made("verification", "target_rejected")
    failed_on_target = [lift for lift in lifts if lift.candidate_is_target and lift.outcome not in ("accepted_target", "unfinished")]
    if failed_on_target:
        last = failed_on_target[-1].outcome
        return made("manipulation", "took_another" if last in ("accepted_wrong", "rejected_wrong") else last)
    if reason.startswith(("ERROR", "INTERRUPTED")):
        return made("other", "error")
    seen = [view for view in views if view.target_visible]
    if not seen:
        return made("exposure", "never_visible")
    if reason.startswith("TIMEOUT"):
        return made("budget", "timeout")
    if any(view.best_is_target and view.best_p >= threshold for view in views):
        return made("budget", "no_lift_left")
    if seen[0].index == views[-1].index and views[-1].p_on_target < threshold:
        return made("budget", "first_seen_last")
    if not any(view.on_target for view in seen):
        return made("identification", "not_segmented")
    if max(view.p_on_target for view in views) < threshold:
        return made("identification", "below_threshold")
    return made("identification", "outranked")


# -- a policy's taxonomy (pure) ------------------------------------------------------------------


@dataclass(frozen=True)
class _Row:
    kind: str
    detail: str
    seeds: list[int] = field(default_factory=list)


def taxonomy(episodes: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """A policy's failure taxonomy and action figures from its episodes' JSON (``episodes[]`` with ``diagnosis``, ``actions``).

    Keys: ``failed`` (episodes with a diagnosis), ``by_kind`` ({kind: n}), ``rows`` (one per
    kind and detail, most frequent first: ``kind``, ``detail``, ``n``, ``seeds``), ``lifts``
    ({outcome: n} over every lift), ``lifts_planned_share`` (lifts that got a plan / lifts),
    ``sweeps`` (``n``, ``mean_view_changed``, ``mean_blocks_visible_change``: after - before,
    ``target_uncovered``: sweeps after which the target showed where it had not),
    ``episodes_target_never_visible`` (episodes, failed or not, whose target never showed).
    Episodes recorded without a diagnosis (an older file) count nowhere.
    """
    rows: dict[tuple[str, str], _Row] = {}
    by_kind: Counter[str] = Counter()
    lift_outcomes: Counter[str] = Counter()
    changed: list[float] = []
    delta_blocks: list[int] = []
    uncovered = 0
    sweeps = 0
    never = 0
    for episode in episodes:
        diagnosis = episode.get("diagnosis")
        if isinstance(diagnosis, Mapping):
            key = (str(diagnosis["kind"]), str(diagnosis["detail"]))
            rows.setdefault(key, _Row(*key)).seeds.append(int(episode["seed"]))
            by_kind[key[0]] += 1
        views = episode.get("views") or []
        if views and not any(int(v["target_px"]) >= MIN_VISIBLE_PX for v in views):
            never += 1
        for action in episode.get("actions") or []:
            if action["kind"] == "lift":
                lift_outcomes[str(action["outcome"])] += 1
                continue
            sweeps += 1
            before_px, after_px = action["target_px"]
            before_n, after_n = action["blocks_visible"]
            if action["view_changed"] is not None:
                changed.append(float(action["view_changed"]))
            if after_n is not None:
                delta_blocks.append(int(after_n) - int(before_n))
            if after_px is not None and before_px < MIN_VISIBLE_PX <= after_px:
                uncovered += 1
    lifts = sum(lift_outcomes.values())
    ordered = sorted(rows.values(), key=lambda r: (-len(r.seeds), r.kind, r.detail))
    return {
        "failed": sum(by_kind.values()),
        "by_kind": dict(by_kind.most_common()),
        "rows": [{"kind": r.kind, "detail": r.detail, "n": len(r.seeds), "seeds": r.seeds} for r in ordered],
        "lifts": dict(lift_outcomes.most_common()),
        "lifts_planned_share": round(1.0 - lift_outcomes["no_plan"] / lifts, 4) if lifts else None,
        "sweeps": {
            "n": sweeps,
            "mean_view_changed": round(sum(changed) / len(changed), 4) if changed else None,
            "mean_blocks_visible_change": round(sum(delta_blocks) / len(delta_blocks), 3) if delta_blocks else None,
            "target_uncovered": uncovered,
        },
        "episodes_target_never_visible": never,
    }
