"""The run log: values are summarised so lines stay small, unless the emitter marks a field verbatim; then it is written whole."""

from __future__ import annotations

import enum
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from clutterbt.executive import NodeRegistry, Runner, RunSettings, VirtualClock, build_tree, load_tree
from clutterbt.executive.runlog import MAX_ITEMS, MAX_TEXT, EventLog, read_events, verbatim, whole

pytestmark = pytest.mark.usefixtures("clean_blackboard")


class Colour(enum.Enum):
    RED = "red"


@dataclass
class Plan:
    name: str
    waypoints: tuple[tuple[float, float], ...]


def test_verbatim_fields_are_written_whole_and_the_others_summarised(tmp_path: Path) -> None:
    log = EventLog(tmp_path / "events.jsonl")
    log.open()
    path = [[float(i), 0.0, 0.1] for i in range(100)]
    log.emit("sweep_plan", path=verbatim(path), note=verbatim("x" * 1000), cut=list(range(100)), long="y" * 1000)
    log.close()
    (event,) = read_events(tmp_path / "events.jsonl")
    assert event["path"] == path, "all 100 waypoints"
    assert event["note"] == "x" * 1000
    assert len(event["cut"]) == MAX_ITEMS + 1, "an unmarked list keeps its first items and says how many more"
    assert len(event["long"]) == MAX_TEXT


def test_whole_makes_any_value_json_data_without_cutting_it() -> None:
    array = np.arange(120, dtype=np.float64).reshape(40, 3)
    value = whole({"K": array, 3: (1, 2), "plan": Plan("a", ((0.0, 1.0),)), "colour": Colour.RED, "bad": math.nan, "n": np.int64(7)})
    assert value == {
        "K": array.tolist(),
        "3": [1, 2],
        "plan": {"name": "a", "waypoints": [[0.0, 1.0]]},
        "colour": "red",
        "bad": "nan",
        "n": 7,
    }
    json.dumps(value)


def test_a_large_tree_event_is_written_whole(tmp_path: Path) -> None:
    children = "\n".join(f"          - Success: {{name: S{i}}}" for i in range(60))
    (tmp_path / "big.yaml").write_text(
        f"tree: big\nroot:\n  sequence:\n    name: Root\n    memory: true\n    children:\n{children}\n", encoding="utf-8"
    )
    built = build_tree(load_tree(tmp_path / "big.yaml", registry=NodeRegistry.from_entry_points()))
    Runner(built, clock=VirtualClock(), settings=RunSettings(out_dir=tmp_path / "run", render=False)).run()
    tree = read_events(tmp_path / "run" / "events.jsonl")[0]
    assert tree["event"] == "tree"
    assert len(tree["nodes"]) == 61, "every node, though the list is longer than a summary keeps"
    assert tree["nodes"][-1]["path"] == "/Root/S59"
