"""The `pronav` command line: one argparse subcommand per module of this package, as ros2cli does.

Each subcommand module has `register(subparsers)`, which adds its parser and sets `func`
(args -> exit status).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

SUBCOMMAND_MODULES: tuple[str, ...] = (
    "predict",
    "plan",
    "run",
    "bench",
    "replay",
    "plot",
    "bag_info",
    "demo",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pronav", description="Proportional navigation for wheeled robots: tools."
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(f"pronav_ros.cli.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    status: int = args.func(args)
    return status


if __name__ == "__main__":
    sys.exit(main())
