"""What a CLI subcommand contributed through the ``clutterbt.commands`` entry points looks like."""

from __future__ import annotations

import argparse
from typing import Protocol, runtime_checkable


@runtime_checkable
class Command(Protocol):
    """A ``clutterbt <name>`` subcommand: it adds its arguments, then runs and returns an exit code."""

    name: str
    help: str

    def configure(self, parser: argparse.ArgumentParser) -> None:
        """Add the subcommand's arguments to ``parser``."""
        ...

    def run(self, args: argparse.Namespace) -> int:
        """Do the work; 0 on success. Raise :class:`~clutterbt.executive.errors.UsageError` for bad input."""
        ...
