"""``clutterbt apf``: one table scene perceived, its interfering obstacles relocated, the maps drawn (files, contents, errors)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")
cv2 = pytest.importorskip("cv2")

from clutterbt.executive.cli.main import main  # noqa: E402


def _png(path: Path) -> np.ndarray:
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert image is not None, path
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50, f"{path.name} is not blank"
    return np.asarray(image)


def test_apf_writes_the_clusters_the_maps_of_each_moved_obstacle_and_the_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "apf"
    assert main(["apf", "--seed", "1", "-o", str(out), "--renderer", "tiny"]) == 0
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith(str(out))]
    summary = json.loads((out / "apf.json").read_text(encoding="utf-8"))
    moved = summary["relocations"]
    expected = ["clusters.png", *[f"fields_{k}.png" for k in range(1, len(moved) + 1)], "apf.json"]
    assert printed == [str(out / name) for name in expected]
    for name in expected[:-1]:
        _png(out / name)
    assert summary["target_class"] == "banana"
    target = summary["objects"][summary["target"]]
    assert target["label"] == "banana"
    assert summary["interfering"] == [r["obstacle"] for r in moved]
    assert len(moved) == 2, "seed 1 places two obstacles in the banana's way; the paper's rule finds both"
    for verdict in summary["verdicts"]:
        assert verdict["interferes"] == (verdict["gap_m"] <= 0.05 and verdict["height_excess_m"] > 0.01)
    for relocation in moved:
        assert {"apf", "random", "nearest"} <= set(relocation)
        assert relocation["apf"]["F"] <= min(relocation["random"]["F"], relocation["nearest"]["F"])
        assert relocation["nearest"]["distance_m"] <= relocation["apf"]["distance_m"]


def test_apf_refuses_a_bad_policy_and_a_bad_target_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["apf", "--seed", "1", "-o", str(tmp_path), "--policy", "closest"]) == 2
    assert main(["apf", "--seed", "1", "-o", str(tmp_path), "--target", "pear"]) == 2
    errors = capsys.readouterr().err.strip().splitlines()
    assert errors == [
        "clutterbt: error: unknown placement policy 'closest'; expected one of: apf, random, nearest",
        "clutterbt: error: unknown target class 'pear'; expected one of: apple, banana, cup, bottle",
    ]
