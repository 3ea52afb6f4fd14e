"""``clutterbt validate | nodes | backends | render | replay``: looking at trees without running them."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from clutterbt.executive.catalog import markdown, text
from clutterbt.executive.cli.args import add_set_argument, assignments
from clutterbt.executive.errors import TreeError, UsageError
from clutterbt.executive.loading.load import load_tree
from clutterbt.executive.registry import BACKENDS_GROUP, NodeRegistry, plugins
from clutterbt.executive.render import FORMATS, render_to
from clutterbt.executive.running.build import build_tree
from clutterbt.executive.running.replay import Replay
from clutterbt.executive.running.runner import shape_of
from clutterbt.executive.treeview import text_tree


def configure_validate(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``clutterbt validate``."""
    parser.add_argument("trees", nargs="+", help="tree files or stems")
    add_set_argument(parser)


def validate(args: argparse.Namespace) -> int:
    """Check each tree completely; print ``FILE:LINE:COL: message`` per error; exit 2 on any."""
    failed = False
    registry = NodeRegistry.from_entry_points()
    for ref in args.trees:
        try:
            loaded = load_tree(ref, registry=registry, set_text=assignments(args.set, "--set"))
        except TreeError as error:
            failed = True
            for diagnostic in error.diagnostics:
                print(diagnostic, file=sys.stderr)
            continue
        nodes = loaded.resolved.root.walk()
        subtrees = sum(1 for n in nodes if n.kind.value == "subtree")
        print(f"{ref}: ok ({len(nodes)} nodes, {subtrees} subtrees, {len(loaded.spec.params)} parameters)")
    return 2 if failed else 0


def configure_nodes(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``clutterbt nodes``."""
    parser.add_argument("--markdown", action="store_true", help="print the catalog as Markdown (docs/nodes.md)")
    parser.add_argument("-o", "--output", type=Path, help="write to this file instead of printing")


def nodes(args: argparse.Namespace) -> int:
    """List every node type with its ports."""
    registry = NodeRegistry.from_entry_points()
    output = markdown(registry) if args.markdown else text(registry)
    if args.output:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(output, encoding="utf-8")
        print(f"wrote {args.output} ({len(registry)} node types)")
    else:
        print(output, end="" if output.endswith("\n") else "\n")
    return 0


def backends(args: argparse.Namespace) -> int:
    """List the installed backends."""
    available = plugins(BACKENDS_GROUP)
    if not available:
        print("no backends installed (entry points of clutterbt.backends)")
    for name, entry_point in sorted(available.items()):
        print(f"{name}  ({entry_point.value})")
    return 0


def configure_render(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``clutterbt render``."""
    parser.add_argument("tree", help="a tree file or stem")
    parser.add_argument("--format", choices=FORMATS, default="svg")
    parser.add_argument("-o", "--output", type=Path, help="output file (default: <tree>.<format>; ascii prints)")
    add_set_argument(parser)


def render(args: argparse.Namespace) -> int:
    """Draw a tree without running it."""
    loaded = load_tree(args.tree, set_text=assignments(args.set, "--set"))
    shape = shape_of(build_tree(loaded))
    if args.format == "ascii" and args.output is None:
        print(text_tree(shape, {}), end="")
        return 0
    output = args.output or Path(f"{loaded.name}.{args.format}")
    render_to(shape, args.format, output, None, loaded.name)
    print(f"wrote {output}")
    return 0


def configure_replay(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``clutterbt replay``."""
    parser.add_argument("run_dir", type=Path, help="a run folder (or its events.jsonl)")
    parser.add_argument("--tick", type=int, help="show only this tick")


def replay(args: argparse.Namespace) -> int:
    """Show the tree's statuses at each tick (or one tick) from the run log."""
    replayed = Replay.load(args.run_dir)
    if args.tick is not None:
        if not 0 <= args.tick <= replayed.last_tick:
            raise UsageError(f"--tick {args.tick}: the run has ticks 0 to {replayed.last_tick}")
        print(f"tick {args.tick}")
        print(replayed.render(args.tick), end="")
        return 0
    for tick, statuses, feedback in replayed.ticks():
        print(f"tick {tick}")
        print(text_tree(replayed.shape, statuses, feedback))
    return 0
