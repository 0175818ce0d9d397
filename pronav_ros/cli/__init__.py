"""The `pronav` command line: one argparse subcommand per module of this package, as ros2cli does.

Each subcommand module has `register(subparsers)`, which adds its parser and sets `func`
(args -> exit status). A command line naming a subcommand imports that module only: the others
bring the navigator's compiled kernels, scipy and matplotlib, seconds of start-up that
`pronav demo` or `pronav bag-info` does not need. `pronav --help`, or a command not known, lists
the subcommands from SUBCOMMANDS and imports none of them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Subcommand:
    """Where a subcommand lives (a module of pronav_ros.cli) and its line in `pronav --help`."""

    module: str
    summary: str


SUBCOMMANDS: dict[str, Subcommand] = {
    "predict": Subcommand(
        "predict", "closed-form path of the law from a start: reach, final LOS, length"
    ),
    "plan": Subcommand("plan", "N whose path from start to goal passes through a point (50)"),
    "run": Subcommand("run", "one ROS-free closed-loop run of a controller in a world"),
    "bench": Subcommand(
        "bench", "controllers side by side on a suite of worlds, or --perf figures"
    ),
    "replay": Subcommand(
        "replay", "replay a bag through the core navigator and compare the commands"
    ),
    "plot": Subcommand("plot", "plot a recorded run: path, LOS angle and range, polar histograms"),
    "bag-info": Subcommand("bag_info", "topics, types, counts, duration and outcome of a bag"),
    "demo": Subcommand(
        "demo", "simulator + controller + recorder over DDS: one goal, a summary and a PNG"
    ),
}
"""Subcommand name -> where it lives and what it does."""


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of `command` (a name in SUBCOMMANDS), its module imported; with None, the
    parser that lists every subcommand (for help and for a name not known), importing none."""
    parser = argparse.ArgumentParser(
        prog="pronav", description="Proportional navigation for wheeled robots: tools."
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    if command is None:
        for name, subcommand in SUBCOMMANDS.items():
            subparsers.add_parser(name, help=subcommand.summary)
    else:
        module = importlib.import_module(f"pronav_ros.cli.{SUBCOMMANDS[command].module}")
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    arguments = list(sys.argv[1:] if argv is None else argv)
    command = arguments[0] if arguments and arguments[0] in SUBCOMMANDS else None
    args = build_parser(command).parse_args(arguments)
    status: int = args.func(args)
    return status


if __name__ == "__main__":
    sys.exit(main())
