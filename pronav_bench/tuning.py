"""Fair tuning of the baselines: a sweep of their weights on the random suite (never on BARN).

    python -m pronav_bench.tuning --controller dwa --seed 100 --json dwa_sweep.json
    python -m pronav_bench.tuning --controller dwa --dask tcp://scheduler:8786

Every candidate configuration runs the whole random suite of `seed` (100 by default, so that
the suite the bench reports, seed 0, is not the one tuned on). Candidates are ranked by success
rate, then fewer collisions, then shorter mean time; the table goes to stdout. The registry's
defaults (pronav_core/controllers.py via the configs' defaults) are the winners of this sweep.
--dask ADDRESS (or local) runs the sweep on a Dask cluster, as `pronav bench --dask` does.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from pronav_bench.report import Summary, json_ready, markdown_table, summarize
from pronav_bench.runner import run_bench
from pronav_bench.suites import random_suite
from pronav_core.baselines import (
    DwaConfig,
    DynamicWindow,
    PotentialField,
    PotentialFieldConfig,
    RobotLimits,
)
from pronav_core.controllers import ControllerFactory
from pronav_core.types import Controller

# A first sweep (heading 1, 2 x clearance 0.2, 0.5, 1 x velocity 0.1, 0.3) put its best at the
# edge (heading 1, clearance 1, velocity 0.3, 90 % success); this grid surrounds that point.
DWA_GRID: Mapping[str, Sequence[float]] = {
    "heading_weight": (0.5, 1.0, 2.0),
    "clearance_weight": (0.5, 1.0, 2.0),
    "velocity_weight": (0.3, 0.6),
}
POTENTIAL_FIELD_GRID: Mapping[str, Sequence[float]] = {
    "repulsive_gain": (0.01, 0.03, 0.1, 0.3),
    "influence": (0.5, 1.0, 1.5),
}
GRIDS: Mapping[str, tuple[Mapping[str, Sequence[float]], Callable[..., Controller]]] = {
    "dwa": (DWA_GRID, lambda limits, **values: DynamicWindow(DwaConfig(limits=limits, **values))),
    "potential-field": (
        POTENTIAL_FIELD_GRID,
        lambda limits, **values: PotentialField(PotentialFieldConfig(limits=limits, **values)),
    ),
}


def candidates(
    controller: str, fixed: Mapping[str, float] | None = None
) -> dict[str, ControllerFactory]:
    """One factory per point of the controller's grid (with `fixed` values), named by its values.

    A fixed value that is also a grid axis replaces that axis.
    """
    grid, build = GRIDS[controller]
    fixed = dict(fixed or {})
    axes = {key: values for key, values in grid.items() if key not in fixed}
    factories: dict[str, ControllerFactory] = {}
    for values in itertools.product(*axes.values()):
        setting = {**dict(zip(axes, values, strict=True)), **fixed}
        name = " ".join(f"{key}={value:g}" for key, value in setting.items())

        def factory(limits: RobotLimits, setting: dict[str, float] = setting) -> Controller:
            return build(limits, **setting)

        factories[name] = factory
    return factories


def rank(summaries: Sequence[Summary]) -> list[Summary]:
    """Best first: success rate, then fewer collisions, then a shorter mean time."""
    return sorted(summaries, key=lambda s: (-s.success_rate, s.collision_rate, s.mean_time))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--controller", choices=sorted(GRIDS), required=True)
    parser.add_argument("--seed", type=int, default=100)
    parser.add_argument(
        "--per-density",
        type=int,
        default=5,
        help="worlds per (kind, density) of the random suite (default 5)",
    )
    parser.add_argument(
        "--set",
        nargs="+",
        default=[],
        metavar="NAME=VALUE",
        help="fix further configuration values for every candidate",
    )
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on the Dask scheduler at ADDRESS, or on a LocalCluster with 'local'",
    )
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args(argv)
    cases = random_suite(args.seed, per_density=args.per_density)
    fixed = {key: float(value) for key, value in (item.split("=", 1) for item in args.set)}
    factories = candidates(args.controller, fixed)
    names = list(factories)
    if args.dask:
        from pronav_bench import cluster

        try:
            with cluster.connect(args.dask, args.workers) as client:
                records = run_bench(cases, names, client=client, factories=factories)
        except cluster.ClusterError as error:
            print(f"tuning: {error}", file=sys.stderr)
            return 1
    else:
        records = run_bench(cases, names, workers=args.workers, factories=factories)
    ranked = rank(summarize(records, names))
    print(f"{args.controller} sweep on the random suite (seed {args.seed}, {len(cases)} worlds)")
    print(markdown_table(ranked))
    if args.json:
        document = {
            "controller": args.controller,
            "seed": args.seed,
            "grid": {k: list(v) for k, v in GRIDS[args.controller][0].items()},
            "ranked": [s.as_json() for s in ranked],
        }
        Path(args.json).write_text(json.dumps(json_ready(document), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
