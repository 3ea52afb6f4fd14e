"""The tick-overhead benchmark runs end to end, in a tiny configuration, and writes its documented figures."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SIZES = ("10", "50", "200")


def test_bench_tick_overhead_writes_the_documented_json_keys(tmp_path: Path) -> None:
    out = tmp_path / "figures" / "tick.json"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "clutterbt.executive.cli.main",
            "bench",
            "tick-overhead",
            "--rounds",
            "1",
            "--ticks",
            "5",
            "--loads",
            "2",
            "--json",
            str(out),
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert f"wrote {out}" in done.stderr
    assert "tick overhead" in done.stdout, "the table is printed"
    figures = json.loads(out.read_text(encoding="utf-8"))
    assert figures["benchmark"] == "tick-overhead"
    assert figures["seed"] == 0
    assert {"python", "platform", "cpus"} <= set(figures["machine"])
    assert sorted(figures["sizes"]) == sorted(SIZES)
    for size in SIZES:
        entry = figures["sizes"][size]
        assert set(entry) == {"yaml_us", "hand_us", "ratio"}
        assert entry["yaml_us"] > 0
        assert entry["hand_us"] > 0
        assert entry["ratio"] > 0
    assert figures["load_validate_200_ms"] > 0


def test_bench_options_errors_exit_2(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "clutterbt.executive.cli.main", "bench", "tick-overhead", "--rounds", "many"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 2
    assert "--rounds: invalid int value: 'many'" in done.stderr
    assert "Traceback" not in done.stderr
