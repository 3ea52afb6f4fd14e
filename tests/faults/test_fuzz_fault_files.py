"""Fuzzing fault files: whatever a fault file holds, reading it ends in a TreeError (FILE:LINE:COL) or a valid plan.

Random mutations of a valid file (a line deleted, duplicated or re-indented, a value replaced by a
random scalar) and random documents built from the format's own words. Derandomized (the same
examples on every run); ``CLUTTERBT_FUZZ_EXAMPLES`` fuzzes longer locally.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
import yaml
from clutterbt.backends.faults import FAULT_CLASSES, FaultPlan, parse_fault_text
from clutterbt.executive.cli.main import main
from clutterbt.executive.errors import TreeError
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

EXAMPLES = int(os.environ.get("CLUTTERBT_FUZZ_EXAMPLES", "200"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])

VALID = """seed: 7
faults:
  - fault: suction_never_seals
  - fault: protective_stop
    device: right
    at_call: 2
    at: 0.4
  - fault: frame_dropped
    probability: 0.1
    times: 3
  - {fault: disconnect, at_time: 20.5}
"""

WORDS = [*FAULT_CLASSES, "fault", "faults", "seed", "probability", "at_call", "at_time", "device", "times", "at", "after", "kpa", "scale", "age"]
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-5, 300), st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(WORDS), st.text(max_size=8)
)


def _read(text: str) -> None:
    try:
        plan = parse_fault_text(text, "fuzz.yaml")
    except TreeError as error:
        problems = [str(d) for d in error.diagnostics]
    else:
        assert isinstance(plan, FaultPlan)
        for spec in plan.faults:
            assert spec.fault in FAULT_CLASSES
            assert 0.0 <= spec.probability <= 1.0
        return
    assert problems, "a TreeError says what is wrong"
    assert all(re.match(r"^fuzz\.yaml:\d+:\d+: ", p) for p in problems), problems


@st.composite
def mutated(draw: st.DrawFn) -> str:
    lines = VALID.splitlines()
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "indent", "dedent", "value"]))
        if kind == "delete" and len(lines) > 1:
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "indent":
            lines[i] = "  " + lines[i]
        elif kind == "dedent":
            lines[i] = lines[i][2:] if lines[i].startswith("  ") else lines[i]
        elif ":" in lines[i]:
            key = lines[i].split(":", 1)[0]
            lines[i] = f"{key}: {yaml.safe_dump(draw(SCALARS), default_flow_style=True).strip().removesuffix('...').strip()}"
    return "\n".join(lines) + "\n"


@FUZZ
@given(mutated())
def test_a_mutated_fault_file_is_a_plan_or_located_errors(text: str) -> None:
    _read(text)


@FUZZ
@given(
    st.dictionaries(
        st.sampled_from(WORDS),
        st.one_of(SCALARS, st.lists(st.dictionaries(st.sampled_from(WORDS), SCALARS, max_size=5), max_size=4)),
        max_size=4,
    )
)
def test_a_random_document_of_the_formats_words_is_a_plan_or_located_errors(document: dict[str, object]) -> None:
    _read(yaml.safe_dump(document))


@FUZZ
@given(st.text(max_size=200))
def test_random_text_is_a_plan_or_located_errors(text: str) -> None:
    _read(text)


def test_a_bad_tree_and_a_bad_fault_file_together_report_the_tree_first_and_run_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "t.yaml"
    tree.write_text("tree: t\nroot:\n  Wiat: {duration: 1}\n", encoding="utf-8")
    faults = tmp_path / "f.yaml"
    faults.write_text("faults:\n  - fault: gremlins\n", encoding="utf-8")
    assert main(["run", str(tree), "--backend", "sim", "--faults", str(faults), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert f"{tree}:3:3: unknown node type 'Wiat' (did you mean 'Wait'?)" in err
    assert "Traceback" not in err
    assert not (tmp_path / "run").exists()
