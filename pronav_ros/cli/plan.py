"""`pronav plan`: the navigation constant N whose path passes through a point (50).

    pronav plan --start 50 0 --goal 50 50 --through 60 25 --json

Solves (50) for N in [--n-min, --n-max] with the given deviation angle a. It keeps only the roots
whose path really passes through the point. It prints the smallest such N with its side (left/right
detour), final LOS angle and path length; "alternatives" lists the other roots. sigma0 defaults to
atan2 taken in [0, 2 pi), the paper's convention. Angles in radians. Exit status 0, 1 when no N
passes through the point, 2 on invalid input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from pronav_core.errors import PronavError
from pronav_core.paper.closed_form import closed_form_path
from pronav_core.paper.predetermined import (
    DEFAULT_N_MAX,
    DEFAULT_N_MIN,
    PathThroughPoint,
    constants_through_point,
)

USER_ERRORS = (PronavError,)
"""Values the law or its closed form does not accept."""

EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2
PLOT_SAMPLES = 400


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "plan",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--start", type=float, nargs=2, required=True, metavar=("X", "Y"))
    parser.add_argument("--goal", type=float, nargs=2, required=True, metavar=("X", "Y"))
    parser.add_argument(
        "--through",
        type=float,
        nargs=2,
        required=True,
        metavar=("X", "Y"),
        help="the point B the path must pass through",
    )
    parser.add_argument("--a", type=float, default=0.0, help="deviation angle (rad, default 0)")
    parser.add_argument(
        "--sigma0",
        type=float,
        metavar="S",
        help="initial LOS angle (rad) on the branch the law tracks (default: atan2 in [0, 2 pi))",
    )
    parser.add_argument(
        "--n-min",
        type=float,
        default=DEFAULT_N_MIN,
        help=f"smallest N searched (default {DEFAULT_N_MIN})",
    )
    parser.add_argument(
        "--n-max",
        type=float,
        default=DEFAULT_N_MAX,
        help=f"largest N searched (default {DEFAULT_N_MAX})",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--plot", metavar="FILE.png", help="draw the paths into this PNG")
    parser.set_defaults(func=main)


def _root(root: PathThroughPoint) -> dict[str, Any]:
    return {
        "N": root.N,
        "side": root.side.value,
        "final_los": root.final_los,
        "path_length": root.path_length,
        "a": root.a,
        "sigma_through": root.sigma_through,
    }


def main(args: argparse.Namespace) -> int:
    start, goal = (args.start[0], args.start[1]), (args.goal[0], args.goal[1])
    through = (args.through[0], args.through[1])
    try:
        roots = constants_through_point(
            start, goal, through, args.a, args.sigma0, args.n_min, args.n_max
        )
    except PronavError as error:
        print(f"pronav plan: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if not roots:
        print(
            f"pronav plan: no N in [{args.n_min:g}, {args.n_max:g}] makes the path from "
            f"{start} to {goal} pass through {through} with a = {args.a:g} rad",
            file=sys.stderr,
        )
        return EXIT_NO_PATH
    result = _root(roots[0]) | {"alternatives": [_root(root) for root in roots[1:]]}
    if args.json:
        print(json.dumps(result))
    else:
        for index, root in enumerate(roots):
            print(
                f"{'N' if index == 0 else 'or N'} = {root.N:.6f}: {root.side.value} detour, "
                f"final LOS {root.final_los:.6f} rad ({math.degrees(root.final_los):.2f} deg), "
                f"path length {root.path_length:.6f}"
            )
    if args.plot:
        from pronav_ros.cli.path_figure import write_path_figure  # matplotlib only when asked

        drawn = [
            (
                f"N = {root.N:.4f} ({root.side.value})",
                closed_form_path(start, goal, root.N, root.a, args.sigma0, PLOT_SAMPLES),
            )
            for root in roots
        ]
        written = write_path_figure(
            args.plot,
            "pronav plan (50)",
            drawn,
            [("start", start), ("goal", goal), ("through", through)],
        )
        print(f"wrote {written}", file=sys.stderr)
    return 0
