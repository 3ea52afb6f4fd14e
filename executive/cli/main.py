"""The ``clutterbt`` command: parse arguments, dispatch, and turn user errors into one clear line.

Exit codes: 0 success, 1 a run's FAILURE (or a node error), 2 bad input (a tree file,
an option, an unknown name), 130 interrupted. A user's mistake never shows a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence

from clutterbt.executive.cli import bench, inspect, run
from clutterbt.executive.cli.plugin import Command
from clutterbt.executive.errors import ClutterbtError, TreeError
from clutterbt.executive.registry import COMMANDS_GROUP, load_entry_point, plugins
from clutterbt.executive.running.runner import EXIT_INTERRUPTED, EXIT_SUCCESS, EXIT_USAGE

Handler = Callable[[argparse.Namespace], int]


class _Parser(argparse.ArgumentParser):
    """argparse, with its usage errors going through the same one-line path (exit 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser, with plugin commands from ``clutterbt.commands``."""
    parser = _Parser(prog="clutterbt", description="Behavior-tree task executive for finding and grasping objects in clutter.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    builtin: list[tuple[str, str, Callable[[argparse.ArgumentParser], None] | None, Handler]] = [
        ("run", "run a tree (on a backend, or on a wall/virtual clock)", run.configure, run.run),
        ("validate", "check tree files completely, printing FILE:LINE:COL: message per error", inspect.configure_validate, inspect.validate),
        ("nodes", "list every node type with its ports (--markdown: the docs/nodes.md catalog)", inspect.configure_nodes, inspect.nodes),
        ("backends", "list the installed backends", None, inspect.backends),
        ("render", "draw a tree as svg, png, dot or ascii without running it", inspect.configure_render, inspect.render),
        ("replay", "show a run's tree statuses at each tick, from its events.jsonl", inspect.configure_replay, inspect.replay),
        ("bench", "list or run the benchmarks", bench.configure, bench.run),
    ]
    for name, help_text, configure, handler in builtin:
        command_parser = sub.add_parser(name, help=help_text, description=help_text)
        if configure is not None:
            configure(command_parser)
        command_parser.set_defaults(handler=handler)
    for name, entry_point in sorted(plugins(COMMANDS_GROUP).items()):
        try:
            command = load_entry_point(entry_point)
        except ClutterbtError as error:
            # One broken plugin must not take every other command down with it.
            print(f"clutterbt: warning: {error}", file=sys.stderr)
            continue
        if not isinstance(command, Command):
            print(f"clutterbt: warning: entry point '{name}' of {COMMANDS_GROUP} is not a command (name, help, configure, run)", file=sys.stderr)
            continue
        command_parser = sub.add_parser(name, help=command.help, description=command.help)
        command.configure(command_parser)
        command_parser.set_defaults(handler=command.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``clutterbt`` console script."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        handler: Handler | None = getattr(args, "handler", None)
        if handler is None:
            parser.print_help()
            return EXIT_USAGE
        return handler(args)
    except TreeError as error:
        for diagnostic in error.diagnostics:
            print(diagnostic, file=sys.stderr)
        return EXIT_USAGE
    except ClutterbtError as error:
        print(f"clutterbt: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("clutterbt: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader (e.g. `| head`) went away: stop quietly, and keep Python from
        # complaining again when it flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_SUCCESS


if __name__ == "__main__":
    sys.exit(main())
