"""`pronav replay BAG`: the bag's inputs through the controller's rules and the core navigator.

Exit status: 0 within tolerance, 1 above it, 2 when the bag cannot be replayed (missing,
truncated or corrupt, or without the navigator's parameters).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from pronav_ros.bags.errors import BagError
from pronav_ros.bags.reader import read_bag
from pronav_ros.bags.replay import DEFAULT_TOLERANCE, replay

USER_ERRORS = (BagError,)
"""A bag that is missing, truncated or cannot be replayed."""

EXIT_ABOVE_TOLERANCE = 1
EXIT_BAD_BAG = 2


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "replay",
        description="Feed the bag's odom, scan and goal_pose to the controller's supervisor "
        "and core navigator with the parameters stored in the bag, each recorded "
        "command the inputs it answered (named in the controller's diagnostics; "
        "time order without them), and compare its commands with the recorded "
        "cmd_vel. Exit 0 within tolerance, 1 above, 2 on a bag that cannot be "
        "replayed (missing, truncated, corrupt, no parameters).",
    )
    parser.add_argument("bag", help="bag directory (with metadata.yaml)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")
    parser.add_argument(
        "--tolerance",
        type=float,
        default=DEFAULT_TOLERANCE,
        metavar="T",
        help=f"largest |dv| (m/s) or |dw| (rad/s) accepted (default {DEFAULT_TOLERANCE:g})",
    )
    parser.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    try:
        outcome = replay(read_bag(args.bag), tolerance=args.tolerance)
    except BagError as error:
        print(f"pronav replay: error: {error}", file=sys.stderr)
        return EXIT_BAD_BAG
    comparison = outcome.comparison
    status = 0 if comparison.passed else EXIT_ABOVE_TOLERANCE
    if args.json:
        print(
            json.dumps(
                {
                    "bag": args.bag,
                    **comparison.as_dict(),
                    "navigator_steps": outcome.navigator_steps,
                    "node_commands": outcome.node_commands,
                    "paired_commands": outcome.paired_commands,
                    "first_command": outcome.first_command,
                    "refused_inputs": list(outcome.refused_inputs),
                    "defaulted_parameters": list(outcome.defaulted_parameters),
                },
                indent=2,
            )
        )
        return status
    worst = comparison.worst
    print(
        f"{args.bag}: {len(comparison.steps)} recorded commands: {outcome.navigator_steps} "
        f"navigator steps replayed, {outcome.node_commands} zeros of the node itself, "
        f"{len(outcome.refused_inputs)} inputs refused"
    )
    print(
        f"pairing: {outcome.paired_commands} commands fed the inputs they answered (the "
        "controller's diagnostics)"
        if outcome.paired_commands
        else "pairing: bag order (no command records in the controller's diagnostics)"
    )
    if outcome.first_command is not None and outcome.first_command > 1:
        print(
            f"warning: the recording starts at the controller's command "
            f"{outcome.first_command}: the run began before the recorder subscribed, so the "
            "first commands answer a history the bag does not hold"
        )
    if comparison.values_compared:
        print(
            f"navigator values: {comparison.values_compared} compared (N, a, costs, clearances, "
            f"...), {len(comparison.value_mismatches)} differ"
        )
    where = f" at t = {worst.time:.3f} s" if worst is not None else ""
    print(
        f"largest difference: {comparison.max_difference:.3g} "
        f"(|dv| {comparison.max_dv:.3g} m/s, |dw| {comparison.max_dw:.3g} rad/s){where}; "
        f"tolerance {comparison.tolerance:g}: {'PASS' if status == 0 else 'FAIL'}"
    )
    if outcome.defaulted_parameters:
        print(
            "parameters not in the bag (defaults used): " + ", ".join(outcome.defaulted_parameters)
        )
    if status:
        print(comparison.diff_table())
    return status
