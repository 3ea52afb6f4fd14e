"""The find-in-bin diagnosis: why an episode failed, from the oracle's views, sweeps and lifts (``clutterbt.bench.diagnosis``).

The pure parts with hand-made records, then one tiny episode in the sim (4 blocks, 25 s of sim time,
about 5 s of wall time) whose target is a lying column the suction cannot seal on.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np
import pytest
from clutterbt.bench.diagnosis import (
    DETAILS,
    DIAGNOSES,
    MIN_VISIBLE_PX,
    LiftRecord,
    View,
    body_of_pixels,
    diagnose,
    lift_outcome,
    taxonomy,
    view_change,
    visible_blocks,
)
from clutterbt.bench.find_in_bin import BENCHMARK


def _view(
    index: int, target_px: int = 0, on_target: int = 0, p_on_target: float = 0.0, best_p: float = 0.0, best_is_target: bool | None = None
) -> View:
    return View(index, 10.0 * index, target_px, 0.5 if target_px else 0.0, 12, 10, on_target, p_on_target, best_p, best_is_target)


def _lift(outcome: str, candidate_is_target: bool) -> LiftRecord:
    return LiftRecord(1, 0.0, outcome, "", 0.95, {"model": 4, "colour": "yellow"}, candidate_is_target, None, 300)  # type: ignore[arg-type]


GAVE_UP = "FAILURE: /FindInBin/Outcome/GaveUp: gave up"


# -- image measures ------------------------------------------------------------------------------


def test_a_block_is_visible_from_perceptions_smallest_cluster_on() -> None:
    seg = np.full((10, 10), -1, dtype=np.int32)
    seg[0, : MIN_VISIBLE_PX // 2] = 3  # 10 px: too few
    seg[1:3, :] = 5  # 20 px: enough
    seg[3:, :] = 1  # the bin, not a block
    assert visible_blocks(seg, [3, 5, 7]) == 1
    assert visible_blocks(seg, []) == 0


def test_view_change_is_the_share_of_block_pixels_that_show_another_body() -> None:
    before = np.full((4, 4), -1, dtype=np.int32)
    before[0, :] = 3
    assert view_change(before, before.copy(), [3, 4]) == 0.0
    after = before.copy()
    after[0, :2] = 4  # half of block 3's pixels now show block 4
    assert view_change(before, after, [3, 4]) == pytest.approx(0.5)
    moved = np.full((4, 4), -1, dtype=np.int32)
    moved[3, :] = 3  # block 3 slid to another row: 8 pixels involved, all changed
    assert view_change(before, moved, [3, 4]) == 1.0
    empty = np.full((4, 4), -1, dtype=np.int32)
    assert view_change(empty, empty, [3]) == 0.0
    with pytest.raises(ValueError, match="shape"):
        view_change(before, np.zeros((2, 2), dtype=np.int32), [3])


def test_a_perceived_object_is_the_body_most_of_its_pixels_show() -> None:
    seg = np.full((5, 5), -1, dtype=np.int32)
    seg[0, :] = 7
    seg[1, :] = 8
    pixels = np.array([[0, 0], [0, 1], [0, 2], [1, 0]], dtype=np.int64)
    assert body_of_pixels(seg, pixels) == 7
    assert body_of_pixels(seg, np.array([[4, 4], [4, 3]], dtype=np.int64)) is None  # background
    assert body_of_pixels(seg, np.zeros((0, 2), dtype=np.int64)) is None


def test_a_lift_ends_at_the_first_step_that_failed() -> None:
    base: dict[str, Any] = {"planned": True, "motion_failed": False, "sealed": True, "held_at_verify": True, "accepted": True, "held_is_target": True}
    assert lift_outcome(**base) == "accepted_target"
    assert lift_outcome(**{**base, "planned": False}) == "no_plan"
    assert lift_outcome(**{**base, "motion_failed": True}) == "blocked"
    assert lift_outcome(**{**base, "sealed": False}) == "no_seal"
    assert lift_outcome(**{**base, "sealed": None}) == "unfinished"
    assert lift_outcome(**{**base, "held_at_verify": False}) == "dropped"
    assert lift_outcome(**{**base, "held_is_target": False}) == "accepted_wrong"
    assert lift_outcome(**{**base, "accepted": False}) == "rejected_target"
    assert lift_outcome(**{**base, "accepted": False, "held_is_target": False}) == "rejected_wrong"


# -- the diagnosis -------------------------------------------------------------------------------


def _diagnose(views: list[View], lifts: list[LiftRecord] = [], reason: str = GAVE_UP) -> tuple[str, str]:  # noqa: B006 - never mutated
    found = diagnose(success=False, reason=reason, views=views, lifts=lifts, threshold=0.9)
    assert found is not None
    assert found.kind in DIAGNOSES
    assert found.detail in DETAILS
    return found.kind, found.detail


def test_a_success_has_no_diagnosis() -> None:
    assert diagnose(success=True, reason="SUCCESS: held", views=[_view(0, 300)], lifts=[_lift("accepted_target", True)], threshold=0.9) is None


def test_a_target_never_visible_is_an_exposure_failure() -> None:
    views = [_view(0, 0), _view(1, MIN_VISIBLE_PX - 1), _view(2, 0)]
    assert _diagnose(views) == ("exposure", "never_visible")
    assert _diagnose(views, reason="TIMEOUT: maximum duration") == ("exposure", "never_visible"), "sweeps that never showed it"


def test_a_visible_target_that_never_reaches_the_threshold_is_an_identification_failure() -> None:
    assert _diagnose([_view(0, 200), _view(1, 250)]) == ("identification", "not_segmented")
    assert _diagnose([_view(0, 200, on_target=1, p_on_target=0.5, best_p=0.5, best_is_target=True), _view(1, 0)]) == (
        "identification",
        "below_threshold",
    )
    outranked = _view(0, 200, on_target=1, p_on_target=0.92, best_p=0.97, best_is_target=False)
    assert _diagnose([outranked, _view(1, 200)]) == ("identification", "outranked")


def test_a_failed_lift_of_the_target_is_a_manipulation_failure_whatever_came_before() -> None:
    views = [_view(0, 0), _view(1, 300, on_target=1, p_on_target=0.95, best_p=0.95, best_is_target=True)]
    assert _diagnose(views, [_lift("no_plan", True)]) == ("manipulation", "no_plan")
    assert _diagnose(views, [_lift("no_seal", True), _lift("dropped", True)]) == ("manipulation", "dropped"), "the last one counts"
    assert _diagnose(views, [_lift("rejected_wrong", True)]) == ("manipulation", "took_another")
    assert _diagnose(views, [_lift("no_plan", False)]) == ("budget", "no_lift_left"), "a wrong candidate's lift is not the target's"


def test_wrong_verifications_come_first() -> None:
    views = [_view(0, 300, on_target=1, p_on_target=0.95, best_p=0.95, best_is_target=True)]
    assert _diagnose(views, [_lift("no_plan", True), _lift("rejected_target", True)]) == ("verification", "target_rejected")
    assert _diagnose(views, [_lift("accepted_wrong", False)], reason="SUCCESS: /FindInBin/Outcome/Held") == ("verification", "wrong_accepted")


def test_running_out_while_progressing_is_a_budget_failure() -> None:
    assert _diagnose([_view(0, 0), _view(1, 300)], reason="TIMEOUT: maximum duration of 1800 s reached") == ("budget", "timeout")
    assert _diagnose([_view(0, 0), _view(1, 0), _view(2, 300, on_target=1, p_on_target=0.4)]) == ("budget", "first_seen_last")
    assert _diagnose([_view(0, 0), _view(1, 300, on_target=1, p_on_target=0.4), _view(2, 300)]) == ("identification", "below_threshold")


# -- the taxonomy of a policy --------------------------------------------------------------------


def _episode(seed: int, kind: str | None, detail: str = "", actions: list[dict[str, Any]] = [], target_px: int = 0) -> dict[str, Any]:  # noqa: B006
    diagnosis = None if kind is None else {"kind": kind, "detail": detail, "text": ""}
    return {"seed": seed, "diagnosis": diagnosis, "actions": actions, "views": [{"target_px": target_px}]}


def test_the_taxonomy_counts_failures_by_kind_and_detail_and_sums_the_actions() -> None:
    sweep = {"kind": "sweep", "target_px": [0, 40], "blocks_visible": [10, 12], "view_changed": 0.2}
    still = {"kind": "sweep", "target_px": [0, 0], "blocks_visible": [10, 10], "view_changed": 0.0}
    episodes = [
        _episode(1, "exposure", "never_visible", [still, still]),
        _episode(2, "exposure", "never_visible", [still]),
        _episode(3, "manipulation", "no_plan", [{"kind": "lift", "outcome": "no_plan"}, sweep], target_px=300),
        _episode(4, None, actions=[{"kind": "lift", "outcome": "accepted_target"}], target_px=300),
    ]
    found = taxonomy(episodes)
    assert found["failed"] == 3
    assert found["by_kind"] == {"exposure": 2, "manipulation": 1}
    assert found["rows"][0] == {"kind": "exposure", "detail": "never_visible", "n": 2, "seeds": [1, 2]}
    assert found["lifts"] == {"no_plan": 1, "accepted_target": 1}
    assert found["lifts_planned_share"] == 0.5
    assert found["sweeps"] == {"n": 4, "mean_view_changed": 0.05, "mean_blocks_visible_change": 0.5, "target_uncovered": 1}
    assert found["episodes_target_never_visible"] == 2
    assert taxonomy([])["lifts_planned_share"] is None


# -- one tiny episode in the sim -----------------------------------------------------------------


def test_a_tiny_episode_is_diagnosed_from_the_oracle() -> None:
    """Seed 1 with 4 blocks: the target (a green column lying down) is seen and identified at once, but shows no flat face to seal on."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=1)
    BENCHMARK.configure(parser)
    args = parser.parse_args(["--episodes", "1", "--workers", "1", "--physics", "fast", "--sim-opt", "n_blocks=4", "--max-sim-s", "25"])
    result = BENCHMARK.run(args)
    figures = json.loads(json.dumps(result.figures))  # JSON-able
    policy = figures["policies"]["proposed"]
    (episode,) = policy["episodes"]
    assert episode["outcome"] == "failure"
    first, second = episode["views"][:2]
    assert first["target_px"] >= MIN_VISIBLE_PX
    assert first["blocks_visible"] == 4
    assert first["on_target"] == 1
    assert first["best_is_target"] is True
    assert first["best_p"] >= 0.9
    lift, sweep = episode["actions"][:2]
    assert lift["kind"] == "lift"
    assert lift["outcome"] == "no_plan"
    assert lift["candidate_is_target"] is True
    assert lift["candidate"] == episode["target"]
    assert "no flat upward surface" in lift["reason"]
    assert sweep["kind"] == "sweep"
    assert sweep["outcome"] == "swept"
    assert sweep["target_px"] == [first["target_px"], second["target_px"]]
    assert sweep["blocks_visible"] == [first["blocks_visible"], second["blocks_visible"]]
    assert 0.0 < sweep["view_changed"] <= 1.0, "the plate went through the pile"
    assert episode["diagnosis"]["kind"] == "manipulation"
    assert episode["diagnosis"]["detail"] == "no_plan"
    assert policy["diagnosis"]["rows"] == [{"kind": "manipulation", "detail": "no_plan", "n": 1, "seeds": [1]}]
    (table,) = result.more_tables  # the taxonomy, printed by the CLI after the notes
    assert table.row_count == 1
