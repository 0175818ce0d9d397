"""Write docs/benchmarks.md from the JSON that `make bench` leaves in docs/bench/.

    python -m pronav_bench.docs docs/bench docs/benchmarks.md

Every figure on the page comes from those files; the page says which command made them.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pronav_bench import perf, perf_bars
from pronav_bench.pages import render
from pronav_bench.report import TABLE_OPTIONS, Summary, group_table, markdown_table
from pronav_core.controllers import BENCH_CONTROLLERS, DEFAULT_CONTROLLER
from pronav_core.navigation.config import NavigatorConfig

SUITE_NAMES = (
    "paper",
    "paper-heading",
    "random",
    "barn",
    "barn-heading",
    "dynabarn",
    "barn-real",
    "fleet",
    "robots",
)
"""The suites of `make bench` whose runs `bench_duration` counts, in the page's order."""
CROWD_HALVES = ("crowd-tune", "crowd")
"""The crowd suite's tuning and held-out halves."""


def crowd_halves(folder: Path) -> str | None:
    """The two crowd halves side by side per controller, with their difference (a table)."""
    tune, held = (_load(folder / f"{name}.json") for name in CROWD_HALVES)
    if tune is None or held is None:
        return None
    tuned = {row["controller"]: row for row in tune["summary"]}
    lines = [
        "| controller | success, tune | success, held out | difference | at fault, tune "
        "| at fault, held out | difference |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in held["summary"]:
        other = tuned.get(row["controller"])
        if other is None:
            continue
        cells = [row["controller"]]
        for key in ("success_rate", "collision_at_fault_rate"):
            a, b = other[key], row[key]
            cells += [f"{100 * a:.1f} %", f"{100 * b:.1f} %", f"{100 * (b - a):+.1f} points"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _summaries(document: Mapping[str, Any]) -> list[Summary]:
    return [Summary(**row) for row in document["summary"]]


def suite_section(folder: Path, page_dir: Path, name: str) -> str | None:
    """A suite's figures: its size and command, its tables and plots; None when not run."""
    path = folder / f"{name}.json"
    if not path.is_file():
        return None
    document = json.loads(path.read_text())
    chosen = (
        ""
        if tuple(document["controllers"]) == BENCH_CONTROLLERS
        else (" --controller " + " ".join(document["controllers"]))
    )
    lines = [
        f"{document['worlds']} worlds, {document['workers']} workers. "
        f"Command: `pronav bench --suite {name}{chosen} --json {path} --out {folder}`.",
        "",
        markdown_table(_summaries(document), **TABLE_OPTIONS.get(name, {})).rstrip(),
        "",
    ]
    groups = document.get("groups")
    if groups:
        by_group = {group: [Summary(**row) for row in rows] for group, rows in groups.items()}
        lines += [
            "Per group:",
            "",
            group_table(by_group, **TABLE_OPTIONS.get(name, {})).rstrip(),
            "",
        ]
    lines += _plots(folder, page_dir, name)
    return "\n".join(lines).rstrip()


def _plots(folder: Path, page_dir: Path, name: str) -> list[str]:
    lines = []
    for suffix, caption in (
        ("rates", "rates per controller"),
        ("groups", "rates per group"),
        ("paths", "paths"),
    ):
        image = folder / f"{name}_{suffix}.png"
        if image.is_file():
            link = os.path.relpath(image, page_dir)
            lines += [f"![{name}: {caption}]({link})", ""]
    return lines


def heading_figures(folder: Path) -> dict[str, str] | None:
    """BARN with goal headings against plain BARN's `pronav-family`, as the page words them."""
    plain, heading = _load(folder / "barn.json"), _load(folder / "barn-heading.json")
    if plain is None or heading is None:
        return None
    family = {row["controller"]: row for row in plain["summary"]}.get("pronav-family")
    if family is None:
        return None
    plain_times = {
        run["world"]: run["time"]
        for run in plain["runs"]
        if run["controller"] == "pronav-family" and run["success"]
    }
    longer = [
        run["time"] - plain_times[run["world"]]
        for run in heading["runs"]
        if run["success"] and run["world"] in plain_times
    ]
    return {
        "plain_success": f"{100 * family['success_rate']:.1f} %",
        "plain_time": f"{family['mean_time']:.2f} s",
        "plain_score": f"{family['score']:.4f}",
        "both": str(len(longer)),
        "longer": f"{sum(longer) / max(len(longer), 1):.2f} s",
        "score": f"{heading['summary'][0]['score']:.4f}",
    }


def _load(path: Path) -> dict[str, Any] | None:
    return json.loads(path.read_text()) if path.is_file() else None


def _verdict(ok: bool) -> str:
    return "met" if ok else "**not met**"


def robots_bars(document: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """The presets' bars: success >= 95 % on the fields, no collision at fault among people."""
    rows = []
    for group, entries in document.get("groups", {}).items():
        row = entries[0]
        name, kind = group.rsplit(" ", 1)
        if kind == "fields":
            rows.append(
                (
                    f"{name}: success on the fields >= 95 %",
                    f"{100 * row['success_rate']:.1f} %",
                    _verdict(row["success_rate"] >= 0.95),
                )
            )
        else:
            at_fault = row.get("collision_at_fault_rate") or 0.0
            rows.append(
                (
                    f"{name}: no collision at fault among people",
                    f"{100 * at_fault:.1f} % at fault ({100 * row['success_rate']:.1f} % success)",
                    _verdict(at_fault == 0.0),
                )
            )
    return rows


Bar = tuple[str, str, str]
"""A bar of the benchmark issue: what it asks, the measured figure, and met or not."""


def barn_bars(document: Mapping[str, Any]) -> list[Bar]:
    """BARN's bars: the default mode's success and collisions, and beating DWA's."""
    by_name = {row["controller"]: row for row in document["summary"]}
    pronav = by_name.get(f"pronav-{NavigatorConfig().avoidance_mode}") or by_name.get("pronav")
    dwa = by_name.get("dwa")
    if pronav is None:
        return []
    rows = [
        (
            "BARN success >= 90 %",
            f"{100 * pronav['success_rate']:.1f} %",
            _verdict(pronav["success_rate"] >= 0.9),
        ),
        (
            "BARN collisions <= 2 %",
            f"{100 * pronav['collision_rate']:.1f} %",
            _verdict(pronav["collision_rate"] <= 0.02),
        ),
    ]
    if dwa is not None:
        rows += [
            (
                "BARN success above DWA's",
                f"{100 * pronav['success_rate']:.1f} % vs {100 * dwa['success_rate']:.1f} %",
                _verdict(pronav["success_rate"] > dwa["success_rate"]),
            ),
            (
                "BARN score above DWA's (2 OT)",
                f"{pronav['score']:.4f} vs {dwa['score']:.4f}",
                _verdict(pronav["score"] > dwa["score"]),
            ),
        ]
    return rows


def suite_time_bars(figures: Mapping[str, Any]) -> list[Bar]:
    """The wall-time bars of BARN and DynaBARN, and the engine step among moving circles."""
    rows = []
    if "barn_suite" in figures:
        wall = figures["barn_suite"]["wall_time_s"]
        rows.append(
            (
                "BARN suite (default controller, default workers) < 5 min",
                f"{wall / 60.0:.1f} min",
                _verdict(wall < 300.0),
            )
        )
    if "engine_moving_step" in figures:
        moving = figures["engine_moving_step"]
        rows.append(
            (
                "engine step, 25 moving circles + 1081-beam scan: median <= 0.3 ms",
                f"{moving['median_ms']:.3f} ms ({moving['ratio_to_static']:.2f} x the "
                "300 still circles in the same run)",
                _verdict(moving["median_ms"] <= 0.3),
            )
        )
    if "dynabarn_suite" in figures:
        suite = figures["dynabarn_suite"]
        rows.append(
            (
                "DynaBARN suite (default controller, 2 cores) < 3 min",
                f"{suite['wall_time_s'] / 60.0:.1f} min ({suite['workers']} workers)",
                _verdict(suite["wall_time_s"] < 180.0),
            )
        )
    return rows


def bars(folder: Path) -> list[str]:
    """The issue's bars, each with the measured figure and whether it is met."""
    rows: list[Bar] = []
    barn = _load(folder / "barn.json")
    if barn is not None:
        rows += barn_bars(barn)
    robots = _load(folder / "robots.json")
    if robots is not None:
        rows += robots_bars(robots)
    figures = _load(folder / "perf.json")
    if figures is not None:
        rows += perf_bars.performance_bars(figures)
        rows += suite_time_bars(figures)
    if not rows:
        return []
    lines = ["## The bars of the benchmark issue", "", "| bar | measured | |", "|---|---|---|"]
    lines += [f"| {bar} | {value} | {verdict} |" for bar, value, verdict in rows]
    return [*lines, ""]


def bench_duration(folder: Path) -> str:
    """How long the suites of the JSON files in `folder` ran: their runs' wall time over the
    workers that shared them (the performance figures come on top)."""
    minutes, workers = 0.0, set()
    for name in SUITE_NAMES:
        document = _load(folder / f"{name}.json")
        if document is None:
            continue
        share = max(int(document.get("workers", 1)), 1)
        workers.add(share)
        minutes += sum(float(run.get("wall_time", 0.0)) for run in document["runs"]) / share / 60
    shared = " or ".join(str(count) for count in sorted(workers)) or "?"
    return f"the committed suites' runs took {minutes:.0f} min on {shared} workers, then --perf"


def tunings(folder: Path) -> list[dict[str, Any]]:
    """The baselines' sweeps (docs/bench/tuning_*.json): controller, seed, file and table."""
    found = []
    for controller in ("dwa", "potential-field"):
        sweep = folder / f"tuning_{controller}.json"
        if sweep.is_file():
            document = json.loads(sweep.read_text())
            table = markdown_table(_summaries({"summary": document["ranked"]})).rstrip()
            found.append(
                {"controller": controller, "seed": document["seed"], "path": sweep, "table": table}
            )
    return found


def page(folder: Path, page_dir: Path) -> str:
    """The markdown of docs/benchmarks.md (in `page_dir`) from the JSON files in `folder`."""
    perf_path = folder / "perf.json"
    names = (*SUITE_NAMES, *CROWD_HALVES)
    return render(
        "benchmarks.md.j2",
        folder=folder,
        duration=bench_duration(folder),
        default_controller=DEFAULT_CONTROLLER,
        default_mode=NavigatorConfig().avoidance_mode,
        bars="\n".join(bars(folder)),
        sections={name: suite_section(folder, page_dir, name) for name in names},
        heading=heading_figures(folder),
        halves=crowd_halves(folder),
        perf=(
            perf.markdown(json.loads(perf_path.read_text()), with_bars=False)
            if perf_path.is_file()
            else None
        ),
        tunings=tunings(folder),
    )


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 2:
        print("usage: python -m pronav_bench.docs BENCH_DIR OUTPUT.md", file=sys.stderr)
        return 2
    folder, output = Path(args[0]), Path(args[1])
    output.write_text(page(folder, output.parent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
