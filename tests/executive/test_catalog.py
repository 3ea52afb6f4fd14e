"""The node catalog: docs/nodes.md is generated from the registry and must not go stale."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from clutterbt.executive import NodeRegistry
from clutterbt.executive.catalog import markdown, port_rows, text
from clutterbt.executive.loading.vocabulary import KEYWORDS

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs" / "nodes.md"


@pytest.fixture(scope="module")
def registry() -> NodeRegistry:
    return NodeRegistry.from_entry_points()


def test_docs_nodes_md_is_the_output_of_clutterbt_nodes_markdown() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "clutterbt.executive.cli.main", "nodes", "--markdown"], capture_output=True, text=True, timeout=60, check=False
    )
    assert done.returncode == 0, done.stderr
    assert DOCS.is_file(), "docs/nodes.md is missing: run `make docs`"
    assert DOCS.read_text(encoding="utf-8") == done.stdout, "docs/nodes.md is stale: run `make docs` and commit the result"


def test_the_catalog_has_every_keyword_and_every_node_type(registry: NodeRegistry) -> None:
    catalog = markdown(registry)
    for word in KEYWORDS:
        assert f"| `{word}` |" in catalog
    for node_type in registry:
        assert f"\n### {node_type.name}\n\n{node_type.description}\n" in catalog
        assert f"From: `{node_type.source}`" in catalog


def test_port_rows_say_direction_type_requirement_and_default(registry: NodeRegistry) -> None:
    rows = {row["name"]: row for row in port_rows(registry.get("Increment"))}
    assert rows["value"] == {
        "name": "value",
        "direction": "in",
        "type": "int",
        "required": "yes",
        "default": "",
        "description": "the current count",
    }
    assert (rows["by"]["required"], rows["by"]["default"]) == ("no", "1")
    assert rows["result"]["direction"] == "out"
    assert rows["result"]["required"] == "no", "an output port is never required: a node writes it, nobody gives it"
    assert port_rows(registry.get("Success")) == []


def test_node_types_without_ports_say_so(registry: NodeRegistry) -> None:
    catalog = markdown(registry)
    section = catalog.split("\n### Success\n", 1)[1].split("\n### ", 1)[0]
    assert "No ports." in section


def test_pipes_in_descriptions_do_not_break_the_tables(registry: NodeRegistry) -> None:
    table_rows = [line for line in markdown(registry).splitlines() if line.startswith("| `")]
    for row in table_rows:
        cells = row.replace("\\|", "").strip("|").split("|")
        assert len(cells) in (4, 6), row


def test_the_text_catalog_lists_each_type_with_its_ports(registry: NodeRegistry) -> None:
    listing = text(registry)
    assert "Wait  — Stays RUNNING for `duration` seconds of the run's clock (sim time in simulation), then succeeds." in listing
    assert "    in  level: str = 'info'  info | warning | error" in listing
    assert "    out result: int  value + by\n" in listing, "output ports are not marked (required)"
    assert "    out output: any  where the value goes\n" in listing
    assert not [line for line in listing.splitlines() if line.startswith("    out ") and "(required)" in line]


def test_retry_says_attempts_counts_tries_not_failures(registry: NodeRegistry) -> None:
    assert KEYWORDS["retry"].options["attempts"].description == "tries the child gets (>= 1): it may fail attempts-1 times and still succeed"
    row = "| `retry` | decorator | `attempts` (int, required); `child` | Re-runs a failing child; fails when the child has failed `attempts` times. |"
    assert row in markdown(registry)
