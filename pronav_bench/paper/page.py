"""docs/paper.md written from the closed-form facts, the closed-loop records and the glossary.

`render_page` is a pure function of its inputs: the same facts and records give the same bytes,
which test/unit/test_paper_page.py relies on (it recomputes the facts, reads the records from
docs/paper/closed_loop.json and compares with the committed page).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pronav_bench.pages import render
from pronav_bench.paper import closed_loop, figures, tables
from pronav_bench.paper.figures import ClosedFormFacts
from pronav_bench.paper.glossary import EQUATIONS, Equation, UnknownImplementerError, resolve

PAPER = (
    'F. Belkhouche and B. Belkhouche, "Wheeled mobile robot navigation using proportional '
    'navigation", Advanced Robotics 21(3-4), 2007'
)
COMMAND = "python -m pronav_bench.paper docs/paper.md docs/paper/"
RECORDS_FILE = "closed_loop.json"


def _f(value: float | None, digits: int = 3) -> str:
    """A number with `digits` decimals; "-" for None."""
    if value is None:
        return "-"
    text = f"{value:.{digits}f}"
    if float(text) == 0.0:
        return text.removeprefix("-")
    return text.replace("-", "−")


def _count(count: int, one: str, many: str) -> str:
    """A count in words: "one stretch", "8 stretches"."""
    return f"one {one}" if count == 1 else f"{count} {many}"


def _e(value: float) -> str:
    """A small number as "2.7e-06"."""
    return f"{value:.1e}"


ROUND_OFF = 1e-6
"""Below this a miss or a gap is round-off (the integrator's, libm's): the page states the bound.

Its digits change with the CPU: numpy's and numba's math differ in the last bits between an
Intel Xeon with AVX-512 and an AMD EPYC without.
"""


def _round_off(value: float) -> str:
    """A miss or gap that should be 0: "< 1e-06" below ROUND_OFF, else as _e prints it."""
    return f"< {ROUND_OFF:.0e}" if value < ROUND_OFF else _e(value)


def _both(first: float, second: float, digits: int, unit: str = "") -> str:
    """Two numbers: "34.00 s each" when they print alike, else "33.90 s and 34.00 s"."""
    a, b = _f(first, digits), _f(second, digits)
    return f"{a}{unit} each" if a == b else f"{a}{unit} and {b}{unit}"


def _deg(value: float, digits: int = 2) -> str:
    return f"{_f(value, digits)}°"


def _implementer_link(name: str, page_dir: Path) -> str:
    """`paper.law.pn_heading` linked to its module's file."""
    module, _ = resolve(name)
    if module.__file__ is None:
        raise UnknownImplementerError(f"{name}: module {module.__name__} has no file")
    link = Path(os.path.relpath(module.__file__, page_dir)).as_posix()
    return f"[`{name.removeprefix('pronav_core.')}`]({link})"


def glossary_table(page_dir: Path, equations: Sequence[Equation] = EQUATIONS) -> str:
    """The table of every equation number, its meaning and where it is implemented."""
    lines = ["| eq. | meaning | computed by |", "|---|---|---|"]
    for equation in equations:
        where = ", ".join(_implementer_link(name, page_dir) for name in equation.implemented_by)
        lines.append(f"| {equation.label} | {equation.meaning} | {where or '-'} |")
    return "\n".join(lines)


def _printed_n(row: tables.RecomputedRow) -> str:
    """Table 1 or 2's N as printed, marked where (50) gives another."""
    printed = row.printed
    if printed.N is None:
        return "(lost in the text)"
    return printed.N if tables.agrees(row.N, printed.N) else f"{printed.N} **≠**"


def tables_table(rows: Sequence[tables.RecomputedRow]) -> str:
    """Tables 1 and 2, printed against recomputed, with the integrated path's miss."""
    lines = [
        "| table | B | coordinates | r_GB printed / ours | σ_GB printed / ours "
        "| N printed | N from (50) | side | B to the integrated path |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        printed = row.printed
        r_mark = "" if tables.agrees(row.r_gb, printed.r_gb) else " **≠**"
        s_mark = "" if tables.agrees(row.sigma_gb_deg, printed.sigma_gb_deg) else " **≠**"
        lines.append(
            f"| {printed.table} | {printed.point} | ({printed.xy[0]:.0f}, {printed.xy[1]:.0f}) "
            f"| {printed.r_gb} / {_f(row.r_gb, 2)}{r_mark} "
            f"| {printed.sigma_gb_deg}° / {_f(row.sigma_gb_deg, 2)}°{s_mark} "
            f"| {_printed_n(row)} | {_f(row.N, 5)} | {row.side} | {_round_off(row.miss)} |"
        )
    return "\n".join(lines)


def fig13_table(paths: Sequence[figures.Fig13Path], records: Mapping[str, Any]) -> str:
    """Each N through B_i: its path, the circle it clears and the navigator's run."""
    lines = [
        "| B | N | path length | clears a circle about (50, 25) of radius | run: reached in "
        "| run: B to the path | run: off the closed form by |",
        "|---|---|---|---|---|---|---|",
    ]
    for path in paths:
        record = records[f"fig13_{path.point}" + ("_paper" if path.paper else "")]
        reached = f"{_f(record['time'], 2)} s" if record["success"] else "no"
        name = f"{path.point} (printed N)" if path.paper else path.point
        lines.append(
            f"| {name} | {_f(path.N, 5)} | {_f(path.length, 2)} | {_f(path.centre_clearance, 2)} "
            f"| {reached} | {_f(record['miss'], 4)} | {_f(record['gap'], 4)} |"
        )
    return "\n".join(lines)


def episode_line(episode: Mapping[str, Any]) -> str:
    """One stretch of avoidance of Fig. 14's run, as a nested list item."""
    N_values = ", ".join(_f(n, 2) for n in episode["N_values"])
    back = (
        f"; back to the goal with (N, a) = ({_f(episode['back_N'], 2)}, {_f(episode['back_a'], 3)})"
        if episode["back_N"] is not None
        else ""
    )
    return (
        f"  - t = {_f(episode['start_time'], 2)}-{_f(episode['end_time'], 2)} s from "
        f"({_f(episode['start_x'], 2)}, {_f(episode['start_y'], 2)}): {episode['subgoals']} "
        f"intermediary goals, N = {N_values}, first a = {_f(episode['first_a'], 3)}{back}"
    )


def fig15_table(choices: Sequence[Mapping[str, Any]]) -> str:
    """The choices of G1 the figure shows: where, toward what, and the histogram there."""
    lines = [
        "| shown | t (s) | robot | direction of G1 | LOS to the goal | P at G1 "
        "| active circles | free sectors |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for index, choice in enumerate(choices):
        lines.append(
            f"| {index + 1} | {_f(choice['time'], 2)} | ({_f(choice['robot'][0], 2)}, "
            f"{_f(choice['robot'][1], 2)}) | {_deg(choice['direction_deg'], 1)} "
            f"| {_deg(choice['goal_los_deg'], 1)} | {choice['chosen_count']} "
            f"| {choice['active_circles']} | {choice['free_sectors']} |"
        )
    return "\n".join(lines)


def _glance(facts: ClosedFormFacts) -> dict[str, Any]:
    """The tables' counts the summary states: N reproduced, LOS angles misprinted."""
    printed_N = [row for row in facts.tables if row.printed.N is not None]
    angles_off = [
        abs(row.sigma_gb_deg - float(row.printed.sigma_gb_deg))
        for row in facts.tables
        if not tables.agrees(row.sigma_gb_deg, row.printed.sigma_gb_deg)
    ]
    return {
        "agreeing": sum(tables.agrees(row.N, row.printed.N or "") for row in printed_N),
        "printed": len(printed_N),
        "angles_off": len(angles_off),
        "angle_max": max(angles_off, default=0.0),
    }


FILTERS = {
    "fixed": _f,
    "clearance_of": lambda path: f"{path.point} {_f(path.centre_clearance, 1)}",
    "away_of": lambda path: (
        f"{path.point}{' (printed N)' if path.paper else ''}'s is back at its start range "
        f"after {_f(path.away_time, 1)} s"
    ),
}
"""The template's filters: `fixed` is _f; the others word a Fig. 13 path."""
FUNCTIONS = {
    "f": _f,
    "e": _e,
    "deg": _deg,
    "round_off": _round_off,
    "both": _both,
    "count": _count,
    "episode_line": episode_line,
}
"""The template's number formats, by short names."""


def _tables_context(facts: ClosedFormFacts) -> dict[str, Any]:
    rows = {row.printed.point: row for row in facts.tables}
    closest = rows["B5"].printed_closest
    return {
        "rows": rows,
        "glance": _glance(facts),
        "tables_table": tables_table(facts.tables),
        "b5_closest": closest if closest else (None, None),
        "wider_roots": ", ".join(
            f"{row.printed.point}: {', '.join(_f(n, 4) for n in row.wider_roots)}"
            for row in facts.tables
            if row.wider_roots
        ),
    }


def _figures_context(facts: ClosedFormFacts, records: Mapping[str, Any]) -> dict[str, Any]:
    ours = [path for path in facts.fig13 if not path.paper]
    return {
        "fig7": facts.fig7,
        "fig7_goals": ", ".join(f"({g.goal[0]:.0f}, {g.goal[1]:.0f})" for g in facts.fig7),
        "fig7_theta0": figures.FIG7_THETA0_DEG,
        "fig7_runs": [records[f"fig07_goal_{goal.goal[0]:.0f}"] for goal in facts.fig7],
        "fig8": facts.fig8,
        "fig11": facts.fig11,
        "fig13_table": fig13_table(facts.fig13, records),
        "widest": sorted(ours, key=lambda path: -path.centre_clearance),
        "away": [p for p in facts.fig13 if p.away_time > closed_loop.DEFAULT_PROGRESS_TIMEOUT],
        "default_progress_timeout": closed_loop.DEFAULT_PROGRESS_TIMEOUT,
        "fig13_progress_timeout": closed_loop.FIG13_PROGRESS_TIMEOUT,
        "fig14": records["fig14_paper"],
        "family_n": sorted(
            {n for episode in records["fig14_family"]["episodes"] for n in episode["N_values"]}
        ),
        "fig15_table": fig15_table(records["fig14_paper"]["shown_choices"]),
    }


def render_page(
    facts: ClosedFormFacts,
    records: Mapping[str, Any],
    page_dir: Path,
    figures_dir: Path,
) -> str:
    """The Markdown of docs/paper.md; images linked relative to `page_dir`."""
    names = ("fig07", "fig08", "fig09", "fig11", "fig13", "fig14", "fig15")
    images = {
        name: Path(os.path.relpath(figures_dir / f"{name}.png", page_dir)).as_posix()
        for name in names
    }
    return render(
        "paper.md.j2",
        filters=FILTERS,
        paper=PAPER,
        command=COMMAND,
        records_file=RECORDS_FILE,
        records=records,
        images=images,
        glossary=glossary_table(page_dir),
        **FUNCTIONS,
        **_tables_context(facts),
        **_figures_context(facts, records),
    )
