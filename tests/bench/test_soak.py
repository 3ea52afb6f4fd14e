"""``clutterbt bench soak``: its fault plans are seeded, its counts are what the episodes say, and a small soak runs end to end."""

from __future__ import annotations

import json
from pathlib import Path

from clutterbt.bench.soak import SoakEpisode, fault_plan, summarise
from clutterbt.executive.cli.main import main


def test_an_episodes_fault_plan_is_its_seeds() -> None:
    assert fault_plan("hiro", "suction_never_seals", 0.2, 7) == fault_plan("hiro", "suction_never_seals", 0.2, 7)
    plan = fault_plan("mico2", "gripper_closes_on_nothing", 0.4, 3)
    assert plan.faults[0].fault == "gripper_closes_on_nothing"
    assert plan.faults[0].probability == 0.4
    assert "suction_never_seals" not in [s.fault for s in fault_plan("hiro", "suction_never_seals", 0.0, 3).faults], "rate 0: not planned"
    rare = [
        s.fault
        for seed in range(200)
        for s in fault_plan("hiro", "suction_never_seals", 0.1, seed).faults
        if s.fault in ("disconnect", "backend_exception")
    ]
    assert 8 <= len(rare) <= 35, "about 5 % of the episodes each"


def test_the_counts_are_the_episodes() -> None:
    episodes = [
        SoakEpisode(0, "clear_then_grasp", 0.0, 1, "SUCCESS", "holding the apple", True, False, False),
        SoakEpisode(1, "clear_then_grasp", 0.0, 2, "FAILURE", "x", False, False, False, ["no_arm_moving: 0.1 rad/s"]),
        SoakEpisode(2, "clear_then_grasp", 0.4, 1, "ERROR", "y raised", False, True, False),
        SoakEpisode(3, "find_in_bin", 0.4, 1, "TIMEOUT", "z", False, False, True),
    ]
    result = summarise(episodes)
    assert (result.episodes, result.crashes, result.hangs, result.invariant_violations) == (4, 1, 1, 1)
    assert result.success_by_fault_rate["clear_then_grasp"]["0"] == {"episodes": 2, "successes": 1, "success_rate": 0.5}
    assert result.wrong_held is None, "no ground truth on the drivers"


def test_a_small_soak_runs_end_to_end_and_writes_its_figures(tmp_path: Path) -> None:
    code = main(
        [
            "bench",
            "soak",
            "--episodes",
            "1",
            "--rates",
            "0,0.4",
            "--trees",
            "clear_then_grasp",
            "--out",
            str(tmp_path),
            "--json",
            str(tmp_path / "b.json"),
        ]
    )
    assert code == 0
    figures = json.loads((tmp_path / "b.json").read_text())
    assert {"episodes", "crashes", "hangs", "invariant_violations", "wrong_held", "success_by_fault_rate"} <= set(figures)
    assert (figures["episodes"], figures["crashes"], figures["hangs"], figures["invariant_violations"]) == (2, 0, 0, 0)
    assert figures["success_by_fault_rate"]["clear_then_grasp"]["0"]["successes"] == 1, "no fault: the apple is held"
    assert (tmp_path / "soak.png").stat().st_size > 1000
    assert "clear_then_grasp" in (tmp_path / "soak.txt").read_text()
