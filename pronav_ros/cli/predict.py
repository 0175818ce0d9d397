"""`pronav predict`: the path the law (19) gives from a start whose heading satisfies (35).

    pronav predict --start 20 0 --goal 20 20 --N 3 --a -1.0472 --json

Prints whether the goal is reached (Propositions 1-3), the final LOS angle (Section 5), the
length of the closed-form path (42) and the time to the goal at --speed, and x0 = M sigma0 + a.
sigma0 defaults to atan2 taken in [0, 2 pi), the paper's convention. Angles in radians.
--plot FILE.png draws the path. Exit status 0, or 2 on invalid input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from pronav_core.errors import PronavError
from pronav_core.paper.closed_form import (
    Reach,
    closed_form_path,
    final_los_angle,
    initial_offset,
    path_length,
    reachability,
    start_line_of_sight,
    time_to_goal,
)
from pronav_core.paper.law import pn_heading

USER_ERRORS = (PronavError,)
"""Values the law or its closed form does not accept."""

EXIT_BAD_INPUT = 2
PLOT_SAMPLES = 400


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "predict",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--start", type=float, nargs=2, required=True, metavar=("X", "Y"))
    parser.add_argument("--goal", type=float, nargs=2, required=True, metavar=("X", "Y"))
    parser.add_argument("--N", type=float, required=True, help="navigation constant, N >= 1")
    parser.add_argument("--a", type=float, required=True, help="deviation angle (rad)")
    parser.add_argument(
        "--sigma0",
        type=float,
        metavar="S",
        help="initial LOS angle (rad) on the branch the law tracks (default: atan2 in [0, 2 pi))",
    )
    parser.add_argument(
        "--speed",
        type=float,
        default=1.0,
        metavar="V",
        help="linear speed for the time to goal (default 1)",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--plot", metavar="FILE.png", help="draw the path into this PNG")
    parser.set_defaults(func=main)


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def prediction(
    start: tuple[float, float],
    goal: tuple[float, float],
    N: float,
    a: float,
    sigma0: float | None = None,
    speed: float = 1.0,
) -> dict[str, Any]:
    """The JSON of a prediction. final_los is null where there is no limit (deviated pursuit,
    or no reach); path_length and time_to_goal are null where the goal is not reached."""
    if not speed > 0.0:
        raise PronavError(f"speed {speed} must be > 0")
    r0, s0 = start_line_of_sight(start, goal, sigma0)
    verdict = reachability(s0, N, a)
    return {
        "reaches": verdict is Reach.REACHES,
        "verdict": verdict.value,
        "final_los": _finite(float(final_los_angle(s0, N, a))),
        "path_length": _finite(float(path_length(r0, s0, N, a))),
        "time_to_goal": _finite(float(time_to_goal(r0, s0, N, a, speed))),
        "x0": float(initial_offset(s0, N, a)),
        "sigma0": s0,
        "theta0": float(pn_heading(s0, N, a)),
    }


def _text(result: dict[str, Any], speed: float) -> str:
    def angle(value: float | None) -> str:
        return "none" if value is None else f"{value:.6f} rad ({math.degrees(value):.2f} deg)"

    def number(value: float | None, unit: str = "") -> str:
        return "none" if value is None else f"{value:.6f}{unit}"

    return "\n".join(
        [
            f"reaches:      {'yes' if result['reaches'] else 'no'} ({result['verdict']})",
            f"final_los:    {angle(result['final_los'])}",
            f"path_length:  {number(result['path_length'])}",
            f"time_to_goal: {number(result['time_to_goal'])} at speed {speed:g}",
            f"x0:           {angle(result['x0'])}",
            f"sigma0:       {angle(result['sigma0'])}",
            f"theta0:       {angle(result['theta0'])} (heading the law needs at the start, (35))",
        ]
    )


def main(args: argparse.Namespace) -> int:
    start, goal = (args.start[0], args.start[1]), (args.goal[0], args.goal[1])
    try:
        result = prediction(start, goal, args.N, args.a, args.sigma0, args.speed)
    except PronavError as error:
        print(f"pronav predict: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(json.dumps(result) if args.json else _text(result, args.speed))
    if args.plot:
        from pronav_ros.cli.path_figure import write_path_figure  # matplotlib only when asked

        path = closed_form_path(start, goal, args.N, args.a, result["sigma0"], PLOT_SAMPLES)
        drawn = [(f"N = {args.N:g}, a = {args.a:g}", path)] if result["reaches"] else []
        written = write_path_figure(
            args.plot,
            f"pronav predict: {result['verdict']}",
            drawn,
            [("start", start), ("goal", goal)],
        )
        print(f"wrote {written}", file=sys.stderr)
    return 0
