"""Run the shipped demo tree from Python: override a parameter, use a virtual clock, write a run folder.

    .venv/bin/python examples/run_tree.py [RUN_FOLDER]     # default RUN_FOLDER: runs/example-run-tree

The virtual clock jumps by one tick period per tick, so the demo's waits take no real time.
"""

from __future__ import annotations

import sys
from pathlib import Path

from clutterbt.executive import TreeError, load_tree, run_tree


def main(argv: list[str]) -> int:
    out_dir = Path(argv[1]) if len(argv) > 1 else Path("runs/example-run-tree")
    try:
        # Loading checks the whole tree (and the parameter value) before anything runs.
        loaded = load_tree("demo", params={"pause": 0.2})
    except TreeError as error:
        print(error, file=sys.stderr)  # one FILE:LINE:COL: message line per problem
        return 2
    print(f"loaded '{loaded.name}' from {loaded.path}")
    print(f"parameters: {loaded.params}")
    result = run_tree(loaded, clock="virtual", out_dir=out_dir)
    print(f"{result.outcome}: {result.reason}")
    print(f"{result.ticks} ticks, {result.clock_time:.2f} s on the run's clock")
    print(f"actions started, by node type: {result.actions}")
    print(f"run folder: {result.out_dir}")
    return result.exit_code


if __name__ == "__main__":
    sys.exit(main(sys.argv))
