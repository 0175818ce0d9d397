"""The `pronav` command line: one argparse subcommand per module, as ros2cli does.

Each subcommand module has `register(subparsers)`, which adds its parser and sets `func`
(args -> exit status). `run`, `demo` and `bench` live in the development package pronav_bench
(docs/architecture.md), which the robot's install leaves out: there they are one line saying
what to install. A command line naming a subcommand imports that module only: the others
bring the navigator's compiled kernels, scipy and matplotlib, seconds of start-up that
`pronav demo` or `pronav bag-info` does not need. `pronav --help`, or a command not known, lists
the subcommands from SUBCOMMANDS and imports none of them.

A user's mistake is one line on stderr and exit status 2, never a traceback. It is a bad argument
(argparse's error, without the usage), a file that is missing or cannot be written (OSError), or
one of the errors the subcommand's module lists in USER_ERRORS (a bad world file, bag, ...).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import NoReturn


@dataclass(frozen=True)
class Subcommand:
    """Where a subcommand lives (a module of `package`) and its line in `pronav --help`."""

    module: str
    summary: str
    package: str = "pronav_ros.cli"
    """The package of `module`: DEVELOPMENT for the development package's subcommands."""


DEVELOPMENT = "pronav_bench.cli"
"""The development package's subcommands (pronav_bench, installed by `make venv`)."""
INSTALL_DEVELOPMENT = (
    "it is in the development package pronav_bench, which this install has not: "
    "run `make venv` in the source tree, or `pip install -e pronav_bench` there"
)


SUBCOMMANDS: dict[str, Subcommand] = {
    "predict": Subcommand(
        "predict", "closed-form path of the law from a start: reach, final LOS, length"
    ),
    "plan": Subcommand("plan", "N whose path from start to goal passes through a point (50)"),
    "run": Subcommand(
        "run", "one ROS-free closed-loop run of a controller in a world", DEVELOPMENT
    ),
    "bench": Subcommand(
        "bench", "controllers side by side on a suite of worlds, or --perf figures", DEVELOPMENT
    ),
    "replay": Subcommand(
        "replay", "replay a bag through the core navigator and compare the commands"
    ),
    "plot": Subcommand("plot", "plot a recorded run: path, LOS angle and range, polar histograms"),
    "bag-info": Subcommand("bag_info", "topics, types, counts, duration and outcome of a bag"),
    "demo": Subcommand(
        "demo",
        "simulator + controller + recorder over DDS: one goal, a summary and a PNG",
        DEVELOPMENT,
    ),
}
"""Subcommand name -> where it lives and what it does."""


USAGE_ERROR = 2
"""Exit status of a user's mistake: a bad argument, a missing file, a bad world file or bag."""
INTERRUPTED = 130
"""Exit status on Ctrl-C (128 + SIGINT), as a shell reports it."""


class DevelopmentPackageMissingError(ImportError):
    """A subcommand of the development package, asked for where it is not installed."""


def subcommand_module(command: str) -> ModuleType:
    """The module of `command` (a name in SUBCOMMANDS), imported.

    Raises DevelopmentPackageMissingError for a development subcommand where pronav_bench is absent.
    """
    subcommand = SUBCOMMANDS[command]
    try:
        return importlib.import_module(f"{subcommand.package}.{subcommand.module}")
    except ModuleNotFoundError as error:
        if subcommand.package == DEVELOPMENT and error.name in ("pronav_bench", DEVELOPMENT):
            raise DevelopmentPackageMissingError(INSTALL_DEVELOPMENT) from error
        raise


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose error is one line on stderr (the usage is a --help away)."""

    def error(self, message: str) -> NoReturn:
        self.exit(USAGE_ERROR, f"{self.prog}: {message} (see {self.prog} --help)\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of `command` (a name in SUBCOMMANDS), its module imported; with None, the
    parser that lists every subcommand (for help and for a name not known), importing none."""
    parser = OneLineParser(
        prog="pronav", description="Proportional navigation for wheeled robots: tools."
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    if command is None:
        for name, subcommand in SUBCOMMANDS.items():
            subparsers.add_parser(name, help=subcommand.summary)
    else:
        subcommand_module(command).register(subparsers)
    return parser


def user_errors(command: str) -> tuple[type[BaseException], ...]:
    """The exceptions that are a user's mistake in `command`: OSError and its module's
    USER_ERRORS."""
    return (OSError, *getattr(subcommand_module(command), "USER_ERRORS", ()))


def user_message(error: BaseException) -> str:
    """The line that tells a user's mistake: an OSError as `path: reason`, others as they say."""
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        return f"{error.filename}: {error.strerror}"
    return str(error)


def main(argv: Sequence[str] | None = None) -> int:
    arguments = list(sys.argv[1:] if argv is None else argv)
    command = arguments[0] if arguments and arguments[0] in SUBCOMMANDS else None
    try:
        parser = build_parser(command)
    except DevelopmentPackageMissingError as error:
        print(f"pronav {command}: {error}", file=sys.stderr)
        return USAGE_ERROR
    args = parser.parse_args(arguments)
    assert command is not None  # parse_args exits without a known subcommand
    try:
        status: int = args.func(args)
    except user_errors(command) as error:
        print(f"pronav {command}: {user_message(error)}", file=sys.stderr)
        return USAGE_ERROR
    except KeyboardInterrupt:
        print(f"pronav {command}: interrupted", file=sys.stderr)
        return INTERRUPTED
    return status


if __name__ == "__main__":
    sys.exit(main())
