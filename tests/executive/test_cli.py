"""The ``clutterbt`` command end to end, in a subprocess: output, files and exit codes.

Exit codes: 0 success, 1 a run's failure (or timeout, or node error), 2 bad input (never with
a traceback), 130 interrupted. Runs use ``--clock virtual`` except the signal tests, which
need a run that lasts on the wall clock.
"""

from __future__ import annotations

import json
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from importlib import metadata
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]
LOCATED = re.compile(r"^(?P<file>[^:\s]+):(?P<line>\d+):(?P<col>\d+): (?P<message>.+)$")
BUILTIN_NODES = ("Check", "Failure", "Increment", "Log", "Running", "Scripted", "Set", "Success", "Wait")


def clutterbt(*args: str | Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run ``clutterbt ARGS`` in ``cwd``."""
    return subprocess.run(
        [sys.executable, "-m", "clutterbt.executive.cli.main", *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=120, check=False
    )


def write(path: Path, text: str) -> Path:
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def summary(run_dir: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    return data


def assert_usage_error(done: subprocess.CompletedProcess[str]) -> None:
    assert done.returncode == 2, done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.strip(), "a usage error says what is wrong"


def shipped_stems() -> list[str]:
    return sorted(p.stem for p in (REPO / "trees").iterdir() if p.suffix in (".yaml", ".yml"))


# -- run --------------------------------------------------------------------------------------------


def test_run_demo_on_a_virtual_clock_succeeds_and_writes_the_run_folder(tmp_path: Path) -> None:
    done = clutterbt("run", "demo", "--clock", "virtual", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    (run_dir,) = (tmp_path / "runs").iterdir()
    assert run_dir.name.startswith("demo-"), "default folder: runs/<tree>-<timestamp>"
    assert "SUCCESS: /Demo/Done: demo finished" in done.stdout
    assert f"run folder: {Path('runs') / run_dir.name}" in done.stdout
    assert "/Demo/Greet: hello from clutterbt" in done.stdout, "log events are printed as they happen"
    expected = {"events.jsonl", "summary.json", "tree.txt", "tree.dot"} | ({"tree.svg", "tree.png"} if shutil.which("dot") else set())
    assert expected <= {p.name for p in run_dir.iterdir()}
    data = summary(run_dir)
    assert (data["tree"], data["outcome"], data["exit_code"]) == ("demo", "SUCCESS", 0)
    assert data["backend"] == {"name": None, "clock": "VirtualClock"}
    assert data["clock_time_s"] == pytest.approx(0.8)
    assert data["params"] == {"attempts": 3, "pause": 0.5, "greeting": "hello from clutterbt"}


def test_run_with_set_and_quiet_fails_with_exit_1(tmp_path: Path) -> None:
    done = clutterbt("run", "demo", "--clock", "virtual", "--set", "attempts=1", "--out", tmp_path / "run", "--quiet", cwd=tmp_path)
    assert done.returncode == 1
    assert done.stdout.splitlines()[0] == "FAILURE: /Demo/UntilItWorks/FlakyStep: scripted FAILURE (2/5)"
    assert "hello from clutterbt" not in done.stdout, "--quiet prints only the outcome"
    data = summary(tmp_path / "run")
    assert (data["outcome"], data["exit_code"], data["params"]["attempts"]) == ("FAILURE", 1, 1)


def test_run_of_a_failing_tree_file_exits_1(tmp_path: Path) -> None:
    write(
        tmp_path / "fails.yaml",
        """
        tree: fails
        root:
          sequence:
            name: Main
            memory: true
            children:
              - Success: {name: Fine}
              - Check: {name: Enough, value: 2, expected: 3, op: ">="}
        """,
    )
    done = clutterbt("run", "fails.yaml", "--clock", "virtual", "--out", "out", "--no-render", cwd=tmp_path)
    assert done.returncode == 1
    assert "FAILURE: /Main/Enough: 2 >= 3 is False" in done.stdout
    assert not (tmp_path / "out" / "tree.dot").exists(), "--no-render"
    assert "run folder: out  (events.jsonl, summary.json, tree.txt)" in done.stdout.splitlines(), "it names only the files written"
    assert summary(tmp_path / "out")["outcome"] == "FAILURE"


def test_run_past_max_duration_times_out_with_exit_1(tmp_path: Path) -> None:
    write(tmp_path / "spin.yaml", "tree: spin\nroot:\n  Running: {name: Spin}\n")
    done = clutterbt("run", "spin.yaml", "--clock", "virtual", "--max-duration", "2", "--tick-period", "0.5", "--out", "out", cwd=tmp_path)
    assert done.returncode == 1
    assert "TIMEOUT: maximum duration of 2 s reached" in done.stdout
    assert "halting: maximum duration of 2 s reached" in done.stderr
    assert summary(tmp_path / "out")["ticks"] == 5
    assert "run folder: out  (events.jsonl, summary.json, tree.svg/png/dot/txt)" in done.stdout.splitlines()
    assert (tmp_path / "out" / "tree.txt").read_text(encoding="utf-8").splitlines() == [
        "halted after tick 5 (maximum duration of 2 s reached); statuses as they were then:",
        "[*] Spin (Running)",
    ]


def test_run_of_an_invalid_tree_exits_2_with_located_messages_and_no_traceback(tmp_path: Path) -> None:
    write(
        tmp_path / "broken.yaml",
        """\
        tree: broken
        root:
          sequence:
            name: Main
            memory: true
            children:
              - Wiat: {duration: 1}
              - Log: {mesage: hi}
        """,
    )
    done = clutterbt("run", "broken.yaml", "--clock", "virtual", cwd=tmp_path)
    assert_usage_error(done)
    lines = done.stderr.splitlines()
    matches = [LOCATED.match(line) for line in lines]
    assert all(matches), f"every line is FILE:LINE:COL: message, got {lines}"
    found = [(m["file"], int(m["line"]), int(m["col"])) for m in matches if m]
    assert found == [("broken.yaml", 7, 9), ("broken.yaml", 8, 9), ("broken.yaml", 8, 15)], "an unknown port is located at its name"
    assert "unknown node type 'Wiat' (did you mean 'Wait'?)" in lines[0]
    assert "unknown port 'mesage' of Log (did you mean 'message'?)" in lines[2]
    assert not (tmp_path / "runs").exists(), "nothing runs, nothing is written"


def test_run_of_an_unknown_tree_stem_exits_2_listing_the_shipped_trees(tmp_path: Path) -> None:
    done = clutterbt("run", "dmeo", cwd=tmp_path)
    assert_usage_error(done)
    assert done.stderr.strip() == f"dmeo:1:1: no tree named 'dmeo' (did you mean 'demo'?); shipped trees: {', '.join(shipped_stems())}"


def test_run_of_a_missing_tree_file_exits_2(tmp_path: Path) -> None:
    done = clutterbt("run", "nowhere/tree.yaml", cwd=tmp_path)
    assert_usage_error(done)
    assert "tree file not found" in done.stderr


@pytest.mark.parametrize(
    ("assignment", "message"),
    [
        ("nope=1", "--set: tree 'demo' has no parameter 'nope'; its parameters are attempts, pause, greeting"),
        ("attemps=1", "has no parameter 'attemps' (did you mean 'attempts'?)"),
        ("attempts=many", "attempts"),
        ("attempts", "--set 'attempts': expected NAME=VALUE"),
    ],
)
def test_run_with_a_bad_set_exits_2(tmp_path: Path, assignment: str, message: str) -> None:
    done = clutterbt("run", "demo", "--clock", "virtual", "--set", assignment, cwd=tmp_path)
    assert_usage_error(done)
    assert message in done.stderr
    assert not (tmp_path / "runs").exists()


def test_run_with_physics_but_no_backend_exits_2(tmp_path: Path) -> None:
    # --physics is a backend option the executive passes through without reading it: it needs a backend
    done = clutterbt("run", "demo", "--clock", "virtual", "--physics", "fast", cwd=tmp_path)
    assert_usage_error(done)
    assert "--backend-opt/--gui/--physics need a backend" in done.stderr


def test_run_with_a_mock_replacing_a_node_makes_demo_fail_with_exit_1(tmp_path: Path) -> None:
    done = clutterbt("run", "demo", "--clock", "virtual", "--mock", "/Demo/Greet=FAILURE", "--out", "out", cwd=tmp_path)
    assert done.returncode == 1
    assert "FAILURE: /Demo/Greet: scripted FAILURE (1/1)" in done.stdout
    data = summary(tmp_path / "out")
    assert (data["outcome"], data["ticks"], data["mocked"]) == ("FAILURE", 1, ["/Demo/Greet"])


def test_run_with_mocks_can_make_demo_succeed_faster(tmp_path: Path) -> None:
    done = clutterbt(
        "run", "demo", "--clock", "virtual", "--mock", "/Demo/UntilItWorks=SUCCESS", "--mock", "/Demo/Bounded=SUCCESS@1", "--out", "out", cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    data = summary(tmp_path / "out")
    assert data["mocked"] == ["/Demo/UntilItWorks", "/Demo/Bounded"]
    assert data["clock_time_s"] == pytest.approx(1.1), "RUNNING for 1 s of clock time in place of Bounded, then two more ticks to count"


@pytest.mark.parametrize(
    ("rule", "message"),
    [
        ("/Demo/Greet", "--mock '/Demo/Greet': expected PATH_GLOB=STATUS"),
        ("/Demo/Greet=MAYBE", "unknown status 'MAYBE'"),
        ("/Demo/Greeting=FAILURE", "--mock pattern '/Demo/Greeting' matches no node; node paths: /Demo, /Demo/Greet,"),
    ],
)
def test_run_with_a_bad_mock_exits_2(tmp_path: Path, rule: str, message: str) -> None:
    done = clutterbt("run", "demo", "--clock", "virtual", "--mock", rule, cwd=tmp_path)
    assert_usage_error(done)
    assert message in done.stderr


ALONE = """\
    tree: alone
    ports:
      pause: {direction: in, type: float, description: how long to wait}
    root:
      Wait: {name: Pause, duration: "{pause}"}
    """


def test_validate_accepts_a_subtree_file_whose_input_ports_a_parent_gives(tmp_path: Path) -> None:
    write(tmp_path / "alone.yaml", ALONE)
    done = clutterbt("validate", "alone.yaml", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "alone.yaml: ok (1 nodes, 0 subtrees, 0 parameters)"


def test_run_of_a_subtree_file_without_its_required_input_ports_exits_2_naming_them(tmp_path: Path) -> None:
    write(tmp_path / "alone.yaml", ALONE)
    done = clutterbt("run", "alone.yaml", "--clock", "virtual", cwd=tmp_path)
    assert_usage_error(done)
    assert done.stderr.strip() == (
        "clutterbt: error: tree 'alone' takes input ports a parent tree normally gives; to run it alone give --set pause=<float>"
    )
    assert not (tmp_path / "runs").exists(), "nothing runs, nothing is written"


def test_run_of_a_subtree_file_takes_its_input_ports_from_set(tmp_path: Path) -> None:
    write(tmp_path / "alone.yaml", ALONE)
    done = clutterbt("run", "alone.yaml", "--clock", "virtual", "--set", "pause=1e-1", "--out", "out", "--no-render", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "SUCCESS: /Pause: waited 0.1 s" in done.stdout
    assert summary(tmp_path / "out")["ticks"] == 3


def test_a_set_input_port_value_of_the_wrong_type_is_reported_at_the_port(tmp_path: Path) -> None:
    write(tmp_path / "alone.yaml", ALONE)
    done = clutterbt("run", "alone.yaml", "--clock", "virtual", "--set", "pause=soon", cwd=tmp_path)
    assert_usage_error(done)
    assert done.stderr.strip() == "alone.yaml:3:3: --set pause must be float, got str 'soon' (declared here)"


LONG_ON_THE_WALL_CLOCK = """
    tree: long
    root:
      sequence:
        name: Main
        memory: true
        children:
          - Log: {name: Hello, message: started}
          - Wait: {name: Pause, duration: 60}
"""


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_interrupts_a_running_run_with_exit_130_and_the_run_folder_written(tmp_path: Path, signum: signal.Signals) -> None:
    write(tmp_path / "long.yaml", LONG_ON_THE_WALL_CLOCK)
    out = tmp_path / "out"
    log = out / "events.jsonl"
    process = subprocess.Popen(
        [sys.executable, "-m", "clutterbt.executive.cli.main", "run", "long.yaml", "--out", str(out), "--no-render"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 30
        while not (log.is_file() and '"event":"status"' in log.read_text(encoding="utf-8")):
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < deadline, "the run did not start ticking"
            time.sleep(0.05)
        process.send_signal(signum)
        stdout, stderr = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    reason = f"interrupted by {signum.name}"
    assert process.returncode == 130, stdout + stderr
    assert f"INTERRUPTED: {reason}" in stdout
    assert f"halting: {reason}" in stderr
    assert "Traceback" not in stderr
    data = summary(out)
    assert (data["outcome"], data["reason"], data["exit_code"]) == ("INTERRUPTED", reason, 130)
    assert data["clock_time_s"] < 30, "it stopped long before the wait would have ended"
    tree_text = (out / "tree.txt").read_text(encoding="utf-8").splitlines()
    assert tree_text[0].startswith("halted after tick"), "the diagram says the run was halted"
    assert tree_text[3].startswith("    [*] Pause (Wait)"), "and shows the wait as it was when halted: running"
    assert json.loads(log.read_text(encoding="utf-8").splitlines()[-1])["event"] == "end"


# -- validate ---------------------------------------------------------------------------------------------


def test_validate_a_good_tree_exits_0(tmp_path: Path) -> None:
    done = clutterbt("validate", "demo", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "demo: ok (12 nodes, 0 subtrees, 3 parameters)"


def test_validate_reports_every_error_of_every_tree_and_exits_2(tmp_path: Path) -> None:
    write(tmp_path / "bad.yaml", "tree: bad\nroot:\n  retry:\n    child: {Success: {}}\n")
    done = clutterbt("validate", "demo", "bad.yaml", "--set", "attempts=2", cwd=tmp_path)
    assert_usage_error(done)
    assert "demo: ok" in done.stdout, "good trees are still reported"
    lines = done.stderr.splitlines()
    assert lines
    assert all(LOCATED.match(line) for line in lines)
    assert lines[0].startswith("bad.yaml:4:5: retry needs 'attempts'")


# -- nodes, backends, render, bench ---------------------------------------------------------------------


def test_nodes_lists_every_node_type_with_its_ports(tmp_path: Path) -> None:
    done = clutterbt("nodes", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    listed = [line.split("  — ")[0] for line in done.stdout.splitlines() if line and not line.startswith(" ")]
    assert set(BUILTIN_NODES) <= set(listed)
    assert listed == sorted(listed)
    assert "    in  duration: float (required)  seconds to wait on the run's clock" in done.stdout


def test_nodes_markdown_prints_the_catalog_and_writes_it_with_o(tmp_path: Path) -> None:
    printed = clutterbt("nodes", "--markdown", cwd=tmp_path)
    assert printed.returncode == 0, printed.stderr
    assert printed.stdout.startswith("# Node catalog\n")
    for name in BUILTIN_NODES:
        assert f"\n### {name}\n" in printed.stdout
    assert "| `guard` | decorator |" in printed.stdout
    written = clutterbt("nodes", "--markdown", "-o", "docs/nodes.md", cwd=tmp_path)
    assert written.returncode == 0, written.stderr
    assert written.stdout.startswith("wrote docs/nodes.md (")
    assert (tmp_path / "docs" / "nodes.md").read_text(encoding="utf-8") == printed.stdout


@pytest.mark.parametrize("args", [("nodes",), ("replay", "spin")], ids=["nodes", "replay"])
def test_output_into_a_closed_pipe_ends_quietly(tmp_path: Path, args: tuple[str, ...]) -> None:
    write(tmp_path / "spin.yaml", "tree: spin\nroot:\n  Running: {name: Spin}\n")
    made = clutterbt("run", "spin.yaml", "--clock", "virtual", "--max-duration", "200", "--out", "spin", "--no-render", "--quiet", cwd=tmp_path)
    assert made.returncode == 1, made.stderr
    process = subprocess.Popen(
        [sys.executable, "-m", "clutterbt.executive.cli.main", *args], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert process.stdout is not None
    process.stdout.close()  # as `| head` does once it has what it wants (replay prints some 100 kB here)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 0
    assert stderr == "", "no BrokenPipeError traceback"


def test_backends_lists_the_installed_backends(tmp_path: Path) -> None:
    done = clutterbt("backends", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    installed = sorted(ep.name for ep in metadata.entry_points(group="clutterbt.backends"))
    if installed:
        assert [line.split("  (")[0] for line in done.stdout.splitlines()] == installed
    else:
        assert done.stdout.strip() == "no backends installed (entry points of clutterbt.backends)"


def test_render_ascii_prints_the_tree(tmp_path: Path) -> None:
    done = clutterbt("render", "demo", "--format", "ascii", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 12
    assert lines[0] == "[-] Demo (sequence)"
    assert lines[6] == "            [-] IsReady (Check)"


def test_render_dot_writes_a_graphviz_file(tmp_path: Path) -> None:
    done = clutterbt("render", "demo", "--format", "dot", "-o", "out/demo.dot", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "wrote out/demo.dot"
    dot = (tmp_path / "out" / "demo.dot").read_text(encoding="utf-8")
    assert dot.startswith('digraph "demo" {')
    assert dot.count(" -> ") == 11


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' is not installed")
def test_render_svg_defaults_to_tree_name_dot_svg(tmp_path: Path) -> None:
    done = clutterbt("render", "demo", "--format", "svg", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    svg = (tmp_path / "demo.svg").read_text(encoding="utf-8")
    assert "<svg" in svg
    assert "Greet" in svg


def test_render_of_an_unknown_format_exits_2(tmp_path: Path) -> None:
    done = clutterbt("render", "demo", "--format", "pdf", cwd=tmp_path)
    assert_usage_error(done)
    assert "invalid choice: 'pdf'" in done.stderr


def test_bench_lists_the_benchmarks(tmp_path: Path) -> None:
    done = clutterbt("bench", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[0].startswith("benchmarks (clutterbt bench NAME")
    assert re.search(r"^  tick-overhead +per-tick cost of YAML-loaded trees", done.stdout, re.MULTILINE)


def test_bench_of_an_unknown_benchmark_exits_2(tmp_path: Path) -> None:
    done = clutterbt("bench", "tick-overheads", cwd=tmp_path)
    assert_usage_error(done)
    assert "unknown benchmark 'tick-overheads' (did you mean 'tick-overhead'?)" in done.stderr


# -- the command itself ----------------------------------------------------------------------------------


def test_no_command_prints_help_and_exits_2(tmp_path: Path) -> None:
    done = clutterbt(cwd=tmp_path)
    assert done.returncode == 2
    for command in ("run", "validate", "nodes", "backends", "render", "replay", "bench"):
        assert command in done.stdout


def test_an_unknown_command_or_option_exits_2_without_a_traceback(tmp_path: Path) -> None:
    assert_usage_error(clutterbt("walk", cwd=tmp_path))
    assert_usage_error(clutterbt("run", "demo", "--tick-period", "0", cwd=tmp_path))


def test_the_console_script_is_the_same_command() -> None:
    script = Path(sys.executable).parent / "clutterbt"
    if not script.is_file():
        pytest.skip("no clutterbt script beside the interpreter")
    done = subprocess.run([str(script), "validate", "demo"], capture_output=True, text=True, timeout=60, check=False)
    assert (done.returncode, done.stdout.strip()) == (0, "demo: ok (12 nodes, 0 subtrees, 3 parameters)")
