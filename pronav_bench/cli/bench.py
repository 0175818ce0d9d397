"""`pronav bench`: controllers side by side on a suite of worlds, or performance figures.

    pronav bench --suite barn --controller pronav dwa --json barn.json --out docs/bench
    pronav bench --suite barn --controller pronav --json barn.json --out docs/bench --merge
    pronav bench --suite random --workers 2
    pronav bench --suite barn --dask tcp://scheduler:8786   # runs on a Dask cluster
    pronav bench --suite path/to/worlds/        # every *.yaml of the folder
    pronav bench --perf --json perf.json
    pronav bench --perf --parts latency,lockstep,fleet --json perf.json --merge
    pronav bench --soak 2 --json soak.json --out docs/bench

Suites (pronav_bench.suites), or a folder of worlds:

- paper: the Section 7 worlds of worlds/; paper-heading: the same with seeded goal headings;
- barn: the 300 BARN worlds of worlds/barn; barn-heading: with seeded goal headings;
- barn-real: the BARN worlds on a robot with latency, motor lag, braking limits and noise;
- random: seeded forests and clutter of three densities;
- dynabarn: the 60 DynaBARN worlds of moving cylinders, worlds/dynabarn;
- fleet: seeded swaps of 2, 4 and 8 robots and two streams crossing a corridor;
- crowd-tune and crowd: seeded halls of people on a late and noisy base, a half to tune on
  and a held-out half;
- robots: each robot preset in BARN fields scaled to it and in a hall of people.

Every controller runs every world through the same engine, laser and limits (ROS-free), in
worker processes. A markdown table per controller is printed: success, collision and timeout
rates, then the mean time, path length over the reference, minimum clearance and mean |w| of
the successful runs. BARN suites add the score with the 2 OT and the pre-2026 4 OT clips.
DynaBARN and the crowds split the collisions into at fault and not, with a table per level or
kind. The fleet counts success and robot-robot collisions per robot, with a table per kind.

- --out DIR writes SUITE.md, SUITE_paths.png and SUITE_rates.png.
- --dask ADDRESS sends the runs to a Dask scheduler (`dask scheduler`, `dask worker ADDRESS` on
  each machine); --dask local to a LocalCluster of --workers processes. The records are the
  local pool's, but wall_time.
- --perf measures speed (pronav_bench.perf: the navigator, where its time goes and its floor,
  the engine, latency, lockstep and fleet over DDS with each executor, the BARN and DynaBARN
  suites' wall time); --parts picks some.
- --merge keeps what an existing --json file holds and this run does not measure: the perf
  parts not picked, or the suite runs of the other controllers (run again on the plotted
  worlds only, for their paths).
- --soak HOURS runs the simulator and the controller in lockstep for HOURS of sim time, with a
  new random goal whenever one ends (pronav_bench.soak); --out DIR writes soak_rss.png.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pronav_bench.suites import NAMED_SUITES, SEEDED_SUITES, SuiteError, load_suite
from pronav_core.controllers import BENCH_CONTROLLERS, CONTROLLERS, ControllerFactory

if TYPE_CHECKING:
    from pronav_bench.runner import RunRecord
    from pronav_bench.suites import Case

USER_ERRORS = (SuiteError,)
"""A suite or a results file that cannot be read."""


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser(
        "bench",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--suite", help=f"{', '.join(NAMED_SUITES)} or a folder of world files")
    mode.add_argument("--perf", action="store_true", help="performance figures (see --parts)")
    mode.add_argument(
        "--soak", type=float, metavar="HOURS", help="a long lockstep run of HOURS of sim time"
    )
    parser.add_argument(
        "--controller",
        nargs="+",
        action="extend",
        metavar="NAME",
        help=f"controllers to compare (default: {' '.join(BENCH_CONTROLLERS)}; "
        f"known: {', '.join(CONTROLLERS)}; the bench's own: oracle, pronav_bench.oracle; "
        "pronav-evasion, pronav_bench.trials)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes, here or in the LocalCluster of --dask local "
        "(default: one per core)",
    )
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on the Dask scheduler at ADDRESS (tcp://host:8786), or on a LocalCluster of "
        "--workers processes with 'local'",
    )
    parser.add_argument("--json", metavar="FILE", help="write summaries and runs as JSON")
    parser.add_argument("--out", metavar="DIR", help="write the table and PNG plots here")
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of the random, fleet and heading suites"
    )
    parser.add_argument(
        "--limit", type=int, default=None, help="run only the first LIMIT worlds of the suite"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--parts",
        default=None,
        help="with --perf: comma-separated parts to measure (default: every part, "
        "pronav_bench.perf.PARTS: navigator, profile, engine, latency, lockstep, fleet, "
        "barn, dynabarn, startup: a fresh colcon build, the controller's first two starts)",
    )
    parser.add_argument(
        "--merge",
        action="store_true",
        help="with --json FILE: keep FILE's figures of the --perf parts, or the --suite runs of "
        "the controllers, not measured now",
    )
    parser.set_defaults(func=main)


def _factories() -> dict[str, ControllerFactory]:
    """The registry's controllers and the bench's own (the oracle, the trials), by name."""
    from pronav_bench.oracle import BENCH_ONLY
    from pronav_bench.trials import TRIALS

    return {**CONTROLLERS, **BENCH_ONLY, **TRIALS}


def _suite_label(name: str) -> str:
    return name if name in NAMED_SUITES else Path(name).resolve().name


class ClusterFailedError(RuntimeError):
    """The --dask cluster could not be reached or used; the message says why."""


def _argument_error(args: argparse.Namespace, controllers: Sequence[str]) -> str | None:
    """What is wrong with the controllers, --workers and --dask together, or None."""
    factories = _factories()
    unknown = [name for name in controllers if name not in factories]
    if unknown:
        return f"unknown controller {', '.join(unknown)} (known: {', '.join(factories)})"
    if args.workers is not None and args.workers < 1:
        return f"--workers {args.workers} must be >= 1"
    if args.dask not in (None, "local") and args.workers is not None:
        return f"--workers with --dask {args.dask}: the cluster's workers run"
    return None


def _run_runs(
    args: argparse.Namespace, cases: Sequence[Case], controllers: Sequence[str]
) -> tuple[list[RunRecord], int]:
    """Every controller on every case, locally or on the --dask cluster; records and workers.

    Raises ClusterFailedError when the cluster cannot be used.
    """
    from pronav_bench.runner import default_workers, run_bench

    factories = _factories()
    if not args.dask:
        workers = args.workers or default_workers()
        records = run_bench(
            cases, controllers, workers=workers, progress=not args.no_progress, factories=factories
        )
        return records, workers
    from pronav_bench import cluster  # dask only with --dask

    try:
        with cluster.connect(args.dask, args.workers) as client:
            workers = cluster.thread_count(client)
            records = run_bench(
                cases,
                controllers,
                client=client,
                progress=not args.no_progress,
                factories=factories,
            )
    except cluster.ClusterError as error:
        raise ClusterFailedError(str(error)) from error
    return records, workers


def _write_outputs(
    args: argparse.Namespace,
    label: str,
    cases: Sequence[Case],
    records: Sequence[RunRecord],
    controllers: list[str],
    workers: int,
) -> None:
    """Print the tables; write the --json document and the --out tables and plots."""
    from pronav_bench import report

    summaries = report.summarize(records, controllers)
    options = report.TABLE_OPTIONS.get(label, {})
    table = report.markdown_table(summaries, **options)
    groups = report.summarize_groups(records, controllers)
    if groups:
        table += "\n" + report.group_table(groups, **options)
    print(f"suite {label}: {len(cases)} worlds, {len(controllers)} controllers, {workers} workers")
    print(table)
    if args.json:
        document = {
            "suite": label,
            "worlds": len(cases),
            "controllers": controllers,
            "workers": workers,
            "seed": args.seed if args.suite in SEEDED_SUITES else None,
            "summary": [s.as_json() for s in summaries],
            **(
                {"groups": {g: [s.as_json() for s in rows] for g, rows in groups.items()}}
                if groups
                else {}
            ),
            "runs": [r.as_json() for r in records],
        }
        json_path = Path(args.json)
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(report.json_ready(document), indent=1) + "\n")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / f"{label}.md").write_text(table)
        report.plot_paths(cases, records, controllers, out / f"{label}_paths.png")
        report.plot_rates(
            summaries, out / f"{label}_rates.png", f"{label}: {len(cases)} worlds", **options
        )
        if groups:
            report.plot_group_rates(groups, out / f"{label}_groups.png", label, **options)


def run_suite(args: argparse.Namespace) -> int:
    """`pronav bench --suite`: run, print and write; 2 for a bad argument, 1 for the cluster."""
    controllers = list(dict.fromkeys(args.controller or BENCH_CONTROLLERS))
    problem = _argument_error(args, controllers)
    if problem is not None:
        print(f"pronav bench: {problem}", file=sys.stderr)
        return 2
    try:
        cases = load_suite(args.suite, seed=args.seed)
    except (SuiteError, OSError) as error:
        print(f"pronav bench: {error}", file=sys.stderr)
        return 2
    if args.limit is not None:
        cases = cases[: max(args.limit, 0)]
    label = _suite_label(args.suite)
    try:
        records, workers = _run_runs(args, cases, controllers)
    except ClusterFailedError as error:
        print(f"pronav bench: {error}", file=sys.stderr)
        return 1
    if args.merge and args.json and Path(args.json).is_file():
        try:
            records, controllers = _merged(
                Path(args.json), label, cases, records, controllers, workers, args
            )
        except (KeyError, TypeError, ValueError) as error:
            print(f"pronav bench: --merge {args.json}: {error}", file=sys.stderr)
            return 2
    _write_outputs(args, label, cases, records, controllers, workers)
    return 0


def _merged(
    existing: Path,
    label: str,
    cases: Sequence[Case],
    records: list[RunRecord],
    controllers: list[str],
    workers: int,
    args: argparse.Namespace,
) -> tuple[list[RunRecord], list[str]]:
    """The runs of this bench with those of the other controllers in `existing` (the JSON of
    the same suite, worlds and seed): after a change of one controller, its rows are measured
    again and the others kept. The JSON holds no paths: for the paths plot (--out), the kept
    controllers run again on the plot's worlds."""
    from pronav_bench import report
    from pronav_bench.runner import RunRecord, run_bench

    document = json.loads(existing.read_text())
    seed = args.seed if args.suite in SEEDED_SUITES else None
    theirs = (document["suite"], document["worlds"], document["seed"])
    if theirs != (label, len(cases), seed):
        raise ValueError(
            f"holds suite {theirs[0]}, {theirs[1]} worlds, seed {theirs[2]}; this bench is "
            f"{label}, {len(cases)} worlds, seed {seed}"
        )
    kept = [name for name in document["controllers"] if name not in controllers]
    fields = RunRecord.__dataclass_fields__
    kept_records = []
    for run in document["runs"]:
        if run["controller"] in kept:
            values: dict[str, Any] = {key: run[key] for key in run if key in fields}
            values["robots"] = tuple(_unbounded(robot) for robot in values.get("robots", ()))
            kept_records.append(RunRecord(**_unbounded(values)))
    if args.out and kept:
        shown = {case.name for case in report.plotted_cases(cases)}
        again = run_bench(
            [case for case in cases if case.name in shown],
            kept,
            workers=workers,
            progress=not args.no_progress,
            factories=_factories(),
        )
        paths = {(record.world, record.controller): record for record in again}
        kept_records = [
            dataclasses.replace(
                record, path=rerun.path, robot_paths=rerun.robot_paths
            )  # the outcome stays the JSON's
            if (rerun := paths.get((record.world, record.controller)))
            else record
            for record in kept_records
        ]
    order = [*document["controllers"], *(name for name in controllers if name not in kept)]
    merged = list(dict.fromkeys(name for name in order if name in kept or name in controllers))
    rank = {name: position for position, name in enumerate(merged)}
    return sorted([*kept_records, *records], key=lambda r: rank[r.controller]), merged


def _unbounded(values: dict[str, Any]) -> dict[str, Any]:
    """A run read back from JSON, where an infinite clearance (nothing in sight) was written
    as null (`report.json_ready`), with its clearances infinite again."""
    return {
        key: math.inf if key == "min_clearance" and value is None else value
        for key, value in values.items()
    }


def run_perf(args: argparse.Namespace) -> int:
    import pronav_bench.perf as perf

    if args.dask:
        print("pronav bench: --dask runs suites (--suite), not --perf", file=sys.stderr)
        return 2
    parts = (
        list(perf.PARTS)
        if args.parts is None
        else [part.strip() for part in args.parts.split(",") if part.strip()]
    )
    unknown = [part for part in parts if part not in perf.PARTS]
    if unknown:
        print(
            f"pronav bench: unknown --parts {', '.join(unknown)} (known: {', '.join(perf.PARTS)})",
            file=sys.stderr,
        )
        return 2
    figures = perf.measure(parts, workers=args.workers, progress=not args.no_progress)
    if args.merge and args.json and Path(args.json).is_file():
        kept = json.loads(Path(args.json).read_text())
        figures = {**kept, **figures}
    print(perf.markdown(figures))
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


def run_soak(args: argparse.Namespace) -> int:
    from pronav_bench import soak
    from pronav_ros.node_runner import ExecutorChoiceError, executor_name

    if not args.soak > 0.0:
        print(f"pronav bench: --soak {args.soak} must be > 0 hours", file=sys.stderr)
        return 2
    try:
        executor = executor_name()
    except ExecutorChoiceError as error:
        print(f"pronav bench: {error}", file=sys.stderr)
        return 2
    result = soak.soak(args.soak, executor, progress=not args.no_progress)
    print(soak.markdown(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        soak.plot_rss(result, out / "soak_rss.png")
    return 0 if all(result["bars"].values()) else 1


def main(args: argparse.Namespace) -> int:
    if args.perf:
        return run_perf(args)
    if args.soak is not None:
        return run_soak(args)
    return run_suite(args)
