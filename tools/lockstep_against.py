"""Time the lockstep loop of this checkout against another's, in turns on the same host.

    .venv/bin/python tools/lockstep_against.py CHECKOUT [--rounds 3] [--runs 5]
        [--executor events] [--drop-parameters goal_yaw_tolerance]

The loop is `pronav bench --perf --parts lockstep` (pronav_bench.loops.lockstep): this
checkout's probe and timing, with the `simulator` and `controller` processes importing either
this checkout or CHECKOUT (its root put first on their PYTHONPATH). Each round measures both,
this checkout first, so that a host whose speed drifts moves both alike. A checkout older than a
controller parameter this one passes refuses it: --drop-parameters leaves those out.
Prints each measurement's median factor, then, over the rounds, the median of both and of the
rounds' ratios (this checkout / CHECKOUT).
"""

from __future__ import annotations

import argparse
import os
import statistics
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pronav_bench import loops
from pronav_ros.cli import launcher


def _measure(executor: str, runs: int, checkout: Path | None, dropped: set[str]) -> float:
    """The lockstep part's median factor, the nodes importing `checkout` (None: this one)."""
    saved_path = os.environ.get("PYTHONPATH")
    saved_parameters = launcher.controller_parameters_for
    if checkout is not None:
        os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(checkout), saved_path]))
        launcher.controller_parameters_for = _without(saved_parameters, dropped)
    try:
        return float(loops.lockstep(executor, runs=runs)["real_time_factor"])
    finally:
        launcher.controller_parameters_for = saved_parameters
        if saved_path is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = saved_path


def _without(parameters_for: Callable[..., Any], dropped: set[str]) -> Callable[..., Any]:
    def parameters(*args: Any, **kwargs: Any) -> Any:
        return {k: v for k, v in parameters_for(*args, **kwargs).items() if k not in dropped}

    return parameters


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkout", type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--runs", type=int, default=loops.LOCKSTEP_RUNS)
    parser.add_argument("--executor", default="events", choices=("events", "single"))
    parser.add_argument("--drop-parameters", default="")
    args = parser.parse_args()
    checkout = args.checkout.resolve()
    dropped = set(filter(None, args.drop_parameters.split(",")))
    ours, theirs = [], []
    for round_number in range(1, args.rounds + 1):
        ours.append(_measure(args.executor, args.runs, None, dropped))
        theirs.append(_measure(args.executor, args.runs, checkout, dropped))
        print(f"round {round_number}: this {ours[-1]:.1f} x, {checkout.name} {theirs[-1]:.1f} x")
    ratios = [a / b for a, b in zip(ours, theirs, strict=True)]
    print(
        f"{args.executor}: this {statistics.median(ours):.1f} x, {checkout.name} "
        f"{statistics.median(theirs):.1f} x; ratio {statistics.median(ratios):.3f} "
        f"({', '.join(f'{r:.3f}' for r in ratios)})"
    )


if __name__ == "__main__":
    main()
