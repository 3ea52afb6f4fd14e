"""The layer rules hold in the code, the drawn graph is current, and each rule catches its forbidden edge."""

from __future__ import annotations

from pathlib import Path

import pytest
from clutterbt.bench.architecture import check, collect, data_reads, layers, to_dot

ROOT = Path(__file__).resolve().parents[2]
DOT = ROOT / "docs" / "architecture.dot"


def test_no_import_in_the_project_breaks_a_layer_rule() -> None:
    violations = check(collect(ROOT))
    assert violations == [], "\n".join(map(str, violations))


def test_docs_architecture_dot_is_the_graph_of_the_code() -> None:
    imports = collect(ROOT)
    assert DOT.read_text(encoding="utf-8") == to_dot(imports, check(imports), layers(ROOT), data_reads(ROOT)), (
        "docs/architecture.dot is stale: run `make docs` and commit the result"
    )


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for package in ("executive", "backends", "skills", "bench", "trees"):
        (tmp_path / package).mkdir()
        (tmp_path / package / "__init__.py").write_text("")
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        for parent in path.relative_to(tmp_path).parents:
            if parent != Path(".") and not (tmp_path / parent / "__init__.py").exists():
                (tmp_path / parent / "__init__.py").write_text("")
        path.write_text(text)
    return tmp_path


@pytest.mark.parametrize(
    ("file", "text", "rule"),
    [
        ("executive/running/runner.py", "from clutterbt.skills.core import nodes\n", "the executive knows nothing of robots"),
        (
            "skills/core/base.py",
            "from clutterbt.backends.sim.backend import SimBackend\n",
            "only the evaluation layer may import a backend implementation",
        ),
        ("skills/core/base.py", "from clutterbt.skills.find_in_bin import nodes\n", "the shared core knows neither paper's package"),
        ("skills/find_in_bin/x.py", "import clutterbt.skills.clear_then_grasp.y\n", "one paper's skills do not import the other's"),
        ("backends/types.py", "from clutterbt.backends.sim import oracle\n", "only the evaluation layer may import a backend implementation"),
        ("backends/sim/arm.py", "from clutterbt.skills.core import planning\n", "a backend uses the contract, the driver kit"),
        ("skills/core/x.py", "from clutterbt.bench import find_in_bin\n", "nothing imports the evaluation layer"),
    ],
)
def test_each_rule_names_the_file_line_and_import_that_breaks_it(tmp_path: Path, file: str, text: str, rule: str) -> None:
    root = _tree(
        tmp_path,
        {
            file: "import os\n\n" + text,
            "backends/sim/backend.py": "",
            "backends/driver/validation.py": "",
            "skills/find_in_bin/y.py": "",
            "skills/clear_then_grasp/y.py": "",
        },
    )
    (violation,) = check(collect(root))
    assert violation.item.file == file
    assert violation.item.line == 3
    assert rule in str(violation)
    assert str(violation).startswith(f"{file}:3: ")


def test_allowed_edges_pass_type_only_imports_count_and_bench_may_see_everything(tmp_path: Path) -> None:
    root = _tree(
        tmp_path,
        {
            "skills/core/base.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from clutterbt.backends.protocols import RobotBackend\n",
            "skills/find_in_bin/nodes.py": "from clutterbt.skills.core import base\nfrom clutterbt.executive.node import Node\n",
            "backends/sim/backend.py": "from ..protocols import Arm\nfrom clutterbt.backends.driver import validation\n",
            "backends/driver/validation.py": "from clutterbt.backends.types import JointTrajectory\n",
            "backends/protocols.py": "",
            "bench/episode.py": "from clutterbt.backends.sim import backend\nfrom clutterbt.skills.find_in_bin import nodes\n",
        },
    )
    imports = collect(root)
    assert check(imports) == []
    edges = {(i.source, i.target, i.type_only) for i in imports}
    assert ("skills.core", "backends", True) in edges
    assert ("backends.sim", "backends", False) in edges  # the relative import, resolved
    assert ("bench", "backends.sim", False) in edges
    assert "skills.clear_then_grasp" not in layers(root)
    assert {"backends.sim", "backends.driver", "skills.core", "skills.find_in_bin"} <= set(layers(root))
