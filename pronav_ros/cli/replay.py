"""`pronav replay BAG`: the bag's inputs through the controller's rules and the core navigator.

Exit status: 0 within tolerance, 1 above it (the controller changed), 2 when the bag cannot be read
(missing, truncated or corrupt). 3 when it lacks what the replay needs: the controller's
parameters, a goal, odometry, scans, recorded commands, a recorder's command records. By default
the commands decide. A navigator value that differs where its command agrees is reported as a near
tie (pronav_ros.bags.replay: the promise across library versions). --exact asks every command and
value to be identical, the check for a bag recorded in the same environment.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from pronav_ros.bags.errors import BagError, IncompleteBagError
from pronav_ros.bags.reader import read_bag
from pronav_ros.bags.replay import DEFAULT_TOLERANCE, Replay, replay

USER_ERRORS = (BagError,)
"""A bag that is missing, truncated or cannot be replayed."""

EXIT_ABOVE_TOLERANCE = 1
EXIT_BAD_BAG = 2
EXIT_INCOMPLETE_BAG = 3


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "replay",
        description="Feed the bag's odom, scan and goal_pose to the controller's supervisor "
        "and core navigator with the parameters stored in the bag, each recorded "
        "command the inputs it answered (named in the controller's diagnostics; "
        "time order without them), and compare its commands with the recorded "
        "cmd_vel. Exit 0 within tolerance, 1 above, 2 on a bag that cannot be "
        "read (missing, truncated, corrupt), 3 on a bag that lacks what the replay "
        "needs (parameters, goal, odometry, scans, commands, command records).",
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
    parser.add_argument(
        "--exact",
        action="store_true",
        help="every command and every navigator value identical (tolerance 0): for a bag "
        "recorded with the same library versions; by default a value that differs where the "
        "command agrees is a near tie, reported",
    )
    parser.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    try:
        outcome = replay(
            read_bag(args.bag),
            tolerance=0.0 if args.exact else args.tolerance,
            strict=args.exact,
        )
    except BagError as error:
        missing = error.missing if isinstance(error, IncompleteBagError) else ()
        print(f"pronav replay: error: {error}", file=sys.stderr)
        if args.json:
            print(json.dumps({"bag": args.bag, "error": str(error), "missing": list(missing)}))
        return EXIT_INCOMPLETE_BAG if isinstance(error, IncompleteBagError) else EXIT_BAD_BAG
    status = 0 if outcome.comparison.passed else EXIT_ABOVE_TOLERANCE
    if args.json:
        print(json.dumps(_as_json(args.bag, outcome), indent=2))
        return status
    _print_inputs(args.bag, outcome)
    _print_comparison(outcome, status)
    return status


def _as_json(bag: str, outcome: Replay) -> dict[str, object]:
    return {
        "bag": bag,
        **outcome.comparison.as_dict(),
        "navigator_steps": outcome.navigator_steps,
        "node_commands": outcome.node_commands,
        "paired_commands": outcome.paired_commands,
        "first_command": outcome.first_command,
        "untaken_inputs": outcome.untaken_inputs,
        "refused_inputs": list(outcome.refused_inputs),
        "defaulted_parameters": list(outcome.defaulted_parameters),
    }


def _print_inputs(bag: str, outcome: Replay) -> None:
    """What was replayed: commands, pairing, and the inputs the navigator never had."""
    print(
        f"{bag}: {len(outcome.comparison.steps)} recorded commands: {outcome.navigator_steps} "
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
    if outcome.untaken_inputs:
        print(
            f"{outcome.untaken_inputs} inputs in the bag never reached the navigator (the node "
            "fell behind and its queues dropped them; its command records count what it took): "
            "not fed"
        )


def _print_comparison(outcome: Replay, status: int) -> None:
    """How the replayed commands and values compare with the recorded ones."""
    comparison = outcome.comparison
    if comparison.values_compared:
        print(
            f"navigator values: {comparison.values_compared} compared (N, a, costs, clearances, "
            f"...), {len(comparison.value_mismatches)} differ"
        )
    ties = comparison.near_ties
    if ties and not comparison.strict:
        steps = len({value.step for value in ties})
        print(
            f"near ties: {len(ties)} values at {steps} commands decided otherwise while the "
            f"command agrees (margin: commands within {comparison.near_tie_margin:.3g} there); "
            "not a changed controller (--exact to fail on them)"
        )
    worst = comparison.worst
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
    if status or ties:
        print(comparison.diff_table())
