"""The `pronav` command line: one argparse subcommand per module of this package, as ros2cli does.

Each subcommand module has `register(subparsers)`, which adds its parser and sets `func`
(args -> exit status). A command line naming a subcommand imports that module only: the others
bring the navigator's compiled kernels, scipy and matplotlib, seconds of start-up that
`pronav demo` or `pronav bag-info` does not need. Help, or a command not known, imports them all.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

SUBCOMMAND_MODULES: dict[str, str] = {
    "predict": "predict",
    "plan": "plan",
    "run": "run",
    "bench": "bench",
    "replay": "replay",
    "plot": "plot",
    "bag-info": "bag_info",
    "demo": "demo",
}
"""Subcommand -> the module of pronav_ros.cli that registers it."""


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand, or of `command`'s only (a name in SUBCOMMAND_MODULES)."""
    parser = argparse.ArgumentParser(
        prog="pronav", description="Proportional navigation for wheeled robots: tools."
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    names = [command] if command is not None else list(SUBCOMMAND_MODULES)
    for name in names:
        importlib.import_module(f"pronav_ros.cli.{SUBCOMMAND_MODULES[name]}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    arguments = list(sys.argv[1:] if argv is None else argv)
    command = arguments[0] if arguments and arguments[0] in SUBCOMMAND_MODULES else None
    args = build_parser(command).parse_args(arguments)
    status: int = args.func(args)
    return status


if __name__ == "__main__":
    sys.exit(main())
