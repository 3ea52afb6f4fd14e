"""Fault files are read and checked like tree files: every mistake is one FILE:LINE:COL line, and the CLI exits 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from clutterbt.backends.faults import FaultPlan, FaultSpec, parse_fault_text, read_fault_file
from clutterbt.executive.cli.main import main
from clutterbt.executive.errors import TreeError


def _errors(text: str) -> list[str]:
    with pytest.raises(TreeError) as caught:
        parse_fault_text(text, "f.yaml")
    return [str(d) for d in caught.value.diagnostics]


def test_a_valid_file_gives_the_plan_with_the_class_defaults_filled_in() -> None:
    plan = parse_fault_text(
        "seed: 7\nfaults:\n  - fault: suction_never_seals\n  - fault: protective_stop\n    device: right\n    at_call: 2\n    at: 0.4\n", "f.yaml"
    )
    assert plan.seed == 7
    assert [spec.fault for spec in plan.faults] == ["suction_never_seals", "protective_stop"]
    stop = plan.faults[1]
    assert (stop.device, stop.at_call, stop.params["at"], stop.limit) == ("right", 2, 0.4, 1)
    assert plan.faults[0].probability == 1.0, "no trigger: every opportunity"
    assert plan.faults[0].limit == 0, "no trigger: no limit"


def test_the_seed_defaults_to_the_runs() -> None:
    assert parse_fault_text("faults: []\n", "f.yaml", default_seed=5) == FaultPlan((), 5)


def test_an_unknown_fault_class_is_located_with_a_did_you_mean() -> None:
    assert _errors("faults:\n  - fault: suction_never_seal\n") == [
        "f.yaml:2:12: unknown fault class 'suction_never_seal' (did you mean 'suction_never_seals'?); classes: "
        + ", ".join(__import__("clutterbt.backends.faults", fromlist=["FAULT_CLASSES"]).FAULT_CLASSES)
    ]


def test_a_probability_outside_0_to_1_is_located_at_its_value() -> None:
    assert _errors("faults:\n  - fault: frame_dropped\n    probability: 1.5\n") == [
        "f.yaml:3:18: frame_dropped: probability must be a number between 0 and 1, got float 1.5"
    ]


def test_every_problem_is_reported_at_once() -> None:
    errors = _errors("sed: 1\nfaults:\n  - fault: protective_stop\n    at: 2\n    at_cal: 1\n  - 3\n")
    assert errors == [
        "f.yaml:1:1: unknown key 'sed' (did you mean 'seed'?); a fault file has seed, faults, controller",
        "f.yaml:4:9: protective_stop: at must be a number between 0 and 1 (the fraction of the trajectory's duration at which it stops), got int 2",
        "f.yaml:5:5: protective_stop has no key 'at_cal' (did you mean 'at_call'?); its keys: fault, probability, at_call, at_time, device, times, at",
        "f.yaml:6:5: a fault is a mapping with 'fault: CLASS' and its trigger, got int 3",
    ]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("- fault: rgb_black\n", "f.yaml:1:1: a fault file is a mapping with 'faults:' (a list) and optionally 'seed:'"),
        ("seed: 1\n", "f.yaml:1:1: a fault file needs 'faults:', a list of faults (it may be empty: 'faults: []')"),
        ("faults: {fault: rgb_black}\n", "f.yaml:1:9: 'faults' must be a list, got mapping {'fault': 'rgb_black'}"),
        ("faults:\n  - {probability: 0.5}\n", "f.yaml:2:5: a fault needs 'fault: CLASS' (classes: "),
        ("faults:\n  - {fault: depth_nan, at_call: 0}\n", "f.yaml:2:33: depth_nan: at_call must be an integer >= 1 (the first call is 1), got int 0"),
        ("faults:\n  - {fault: depth_nan, device: ''}\n", "f.yaml:2:32: depth_nan: device must name an arm, a tool or a camera, got str ''"),
        ("faults:\n  - {fault: depth_nan, times: true}\n", "f.yaml:2:31: depth_nan: times must be an integer >= 0 (0: no limit), got bool True"),
        ("faults: [\n", "f.yaml:2:1: YAML syntax error"),
    ],
)
def test_each_kind_of_mistake_names_where_it_is(text: str, message: str) -> None:
    errors = _errors(text)
    assert len(errors) == 1, errors
    assert errors[0].startswith(message), errors


def test_a_missing_file_is_one_error_naming_it(tmp_path: Path) -> None:
    with pytest.raises(TreeError, match=r"nothere\.yaml:1:1: cannot read the fault file: FileNotFoundError"):
        read_fault_file(tmp_path / "nothere.yaml")


def test_the_spec_itself_refuses_what_the_file_would(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown fault class"):
        FaultSpec("gremlins")
    with pytest.raises(ValueError, match="probability must be between 0 and 1"):
        FaultSpec("rgb_black", probability=-0.1)


def test_run_with_a_bad_fault_file_prints_one_located_line_and_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("faults:\n  - fault: gremlins\n", encoding="utf-8")
    code = main(["run", "demo", "--backend", "sim", "--faults", str(bad), "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{bad}:2:12: unknown fault class 'gremlins'" in err
    assert "Traceback" not in err
    assert not (tmp_path / "run").exists(), "nothing ran"


def test_faults_without_a_backend_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = tmp_path / "f.yaml"
    good.write_text("faults: []\n", encoding="utf-8")
    assert main(["run", "demo", "--faults", str(good)]) == 2
    assert "--faults needs a backend" in capsys.readouterr().err


def test_controller_faults_are_the_fake_controllers_own_checked_by_its_parser() -> None:
    assert parse_fault_text('faults: []\ncontroller: "blocked:right@4, lost_seal@10"\n', "f.yaml").controller == "blocked:right@4, lost_seal@10"
    assert _errors('faults: []\ncontroller: "wobble@3"\n') == [
        "f.yaml:2:13: controller: the fake controller's faults are KIND[:DEVICE][@SECONDS],...: unknown fault kind 'wobble' (kinds: blocked, estop, lost_seal, slip)"
    ]
