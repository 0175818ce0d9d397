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
"""Below this a miss or a gap is the integrator's and libm's round-off: its digits change with
the CPU (numpy's and numba's math differ in the last bits between an Intel Xeon with AVX-512
and an AMD EPYC without), so the page states the bound, not them."""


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


def glossary_section(page_dir: Path, equations: Sequence[Equation] = EQUATIONS) -> list[str]:
    """The table of every equation number, its meaning and where it is implemented."""
    lines = [
        "## The equations",
        "",
        'Every equation of the paper by its number, as the code cites it ("(42)", '
        '"(35)(ii)", "(45)-(49)"), with where it is computed. The entries are '
        "`pronav_bench/paper/glossary.py`'s `EQUATIONS`; `test/unit/test_paper_page.py` "
        "fails when a comment or docstring under `pronav_core`, `sim_node` or `pronav_ros` "
        "cites a number (or part) missing there, or when an entry names code that does not "
        "exist. To add one, add an `Equation(...)` line there and run `make paper`.",
        "",
        "| eq. | meaning | computed by |",
        "|---|---|---|",
    ]
    for equation in equations:
        where = ", ".join(_implementer_link(name, page_dir) for name in equation.implemented_by)
        lines.append(f"| {equation.label} | {equation.meaning} | {where or '-'} |")
    return [*lines, ""]


# --------------------------------------------------------------------------------- tables
def _table_section(rows: Sequence[tables.RecomputedRow], image: str) -> list[str]:
    by_point = {row.printed.point: row for row in rows}
    lines = [
        "## Tables 1 and 2: the N of (50) through a point",
        "",
        "**The paper** (Section 7.4): start (50, 0), goal (50, 50), a = 0, the law satisfied at "
        'the start; "Tables 1 and 2 show the values of the navigation constant N obtained '
        'using (50) and the corresponding coordinates for points B_i"; Table 1 is a left '
        "detour (B0, B2, B4), Table 2 a right one (B1, B3, B5).",
        "",
        "**Recomputed** with `pronav_core.paper.predetermined.constants_through_point` (the "
        "smallest N in [1.05, 10] whose path (42) really passes through B, on the branch the "
        "LOS sweeps; `pronav plan --start 50 0 --goal 50 50 --through X Y` prints the same), "
        "each N checked by integrating the law from (50, 0) with heading N · 90°: the last "
        "column is the distance from B to the integrated path.",
        "",
        "| table | B | coordinates | r_GB printed / ours | σ_GB printed / ours "
        "| N printed | N from (50) | side | B to the integrated path |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        printed = row.printed
        r_mark = "" if tables.agrees(row.r_gb, printed.r_gb) else " **≠**"
        s_mark = "" if tables.agrees(row.sigma_gb_deg, printed.sigma_gb_deg) else " **≠**"
        if printed.N is None:
            n_printed = "(lost in the text)"
        elif tables.agrees(row.N, printed.N):
            n_printed = printed.N
        else:
            n_printed = f"{printed.N} **≠**"
        lines.append(
            f"| {printed.table} | {printed.point} | ({printed.xy[0]:.0f}, {printed.xy[1]:.0f}) "
            f"| {printed.r_gb} / {_f(row.r_gb, 2)}{r_mark} "
            f"| {printed.sigma_gb_deg}° / {_f(row.sigma_gb_deg, 2)}°{s_mark} "
            f"| {n_printed} | {_f(row.N, 5)} | {row.side} | {_round_off(row.miss)} |"
        )
    b0, b1, b5 = by_point["B0"], by_point["B1"], by_point["B5"]
    extra = ", ".join(
        f"{row.printed.point}: {', '.join(_f(n, 4) for n in row.wider_roots)}"
        for row in rows
        if row.wider_roots
    )
    lines += [
        "",
        "**Where the printed values disagree, and why:**",
        "",
        f"- B0's N is missing: Table 1's text prints two values for three points; they are "
        f"the N that (50) gives for B2 and B4, so B0's is the lost one. (50) gives "
        f"{_f(b0.N, 4)}; its integrated path passes {_round_off(b0.miss)} from B0.",
        f"- σ_GB of B0 and B1: printed {b0.printed.sigma_gb_deg}° and "
        f"{b1.printed.sigma_gb_deg}°, but the coordinates give {_f(b0.sigma_gb_deg, 2)}° and "
        f"{_f(b1.sigma_gb_deg, 2)}° (r_GB agrees). The printed N were computed from the "
        f"coordinates: for B1 they give {_f(b1.N, 5)} (printed {b1.printed.N}), the printed "
        f"polar values {_f(b1.printed_polar_root, 5)}. A misprint of the angle only.",
        f"- B5's N: printed {b5.printed.N}, but the path of N = {b5.printed.N} passes "
        f"{_f(b5.printed_miss, 2)} from B5 (its nearest point is "
        f"({_f(b5.printed_closest[0] if b5.printed_closest else None, 2)}, "
        f"{_f(b5.printed_closest[1] if b5.printed_closest else None, 2)})) and crosses "
        f"y = 25 at x = {_f(b5.printed_y_crossing, 2)}: it is no path through B5 (closed form "
        f"and integration agree; Fig. 13 below draws it dashed). The one N through B5 is "
        f"{_f(b5.N, 5)}; its integrated path passes {_round_off(b5.miss)} from B5. The printed "
        f"value shares its decimals with B4's {by_point['B4'].printed.N}: perhaps a slip, the text "
        "does not say.",
        f"- (50) has further roots whose paths also pass through B, with wider turns ({extra}); "
        "the tables list the smallest N, as we do.",
        "",
        f"![Fig. 13: the paths through B0..B5]({image})",
        "",
    ]
    return lines


# ---------------------------------------------------------------------------------- Fig. 7
def _fig7_section(
    goals: Sequence[figures.Fig7Goal], records: Mapping[str, Any], image: str
) -> list[str]:
    first = goals[0]
    runs = [records[f"fig07_goal_{goal.goal[0]:.0f}"] for goal in goals]
    goal_names = ", ".join(f"({g.goal[0]:.0f}, {g.goal[1]:.0f})" for g in goals)
    return [
        "## Fig. 7: one start, one law, three goals",
        "",
        '**The paper** (Section 7.1): "Control law (19) allows the robot to reach goals at '
        "different positions starting from the same initial state and using the same control "
        f'parameters": goals {goal_names}, start at the origin with θ0 = '
        f"{figures.FIG7_THETA0_DEG}°, N = 3, a = 0.",
        "",
        "**Here:**",
        "",
        f"- All three goals lie at σ0 = {_deg(first.sigma0_deg, 0)} from the origin, where "
        f"(35) asks for θ0 = N σ0 + a = {_deg(first.law_theta0_deg, 0)}, not "
        f"{figures.FIG7_THETA0_DEG}° (that is 3 × {_deg(figures.FIG7_THETA0_DEG / 3.0)}): the "
        "paper's start does not satisfy the law's initial condition for a = 0.",
        f"- Closed form with a = 0 (θ0 = {_deg(first.law_theta0_deg, 0)}): x0 = 90°, so the "
        "three paths are one curve scaled by r0 (length "
        f"{_f(first.length / first.r0, 4)} r0: "
        f"{', '.join(_f(g.length, 2) for g in goals)}), each reaching its goal with the LOS "
        f"angle {_deg(first.final_los_deg, 0)} (arriving along +x).",
        f"- Integrated from θ0 = {figures.FIG7_THETA0_DEG}° with w = N σ' (23), that is the "
        f"law with a = θ0 − N σ0 = {_deg(first.integrated_a_deg)} ((35)(i)): reaches every "
        f"goal, final LOS {_deg(first.integrated_final_los_deg, 3)}, at most "
        f"{', '.join(_f(g.integrated_gap, 2) for g in goals)} from the a = 0 paths "
        f"({_f(first.integrated_gap / first.r0, 4)} r0).",
        f"- Closed loop (`worlds/fig07_goals.yaml`, θ0 = {figures.FIG7_THETA0_DEG}°, goal "
        "overridden; navigator N = 3, a = 0): the heading error of "
        f"{_deg(-first.integrated_a_deg)} is below the heading tolerance, so no regulation "
        f"(ALIGNING {_f(runs[0]['aligning_time'], 2)} s); the heading feedback pulls the robot "
        f"onto the a = 0 law. Reaches the goals in {', '.join(_f(r['time'], 2) for r in runs)} "
        f"s, at most {', '.join(_f(r['gap'], 3) for r in runs)} from the closed form.",
        "",
        "**Verdict:** reproduced. One start and one (N, a) reach all three goals; the paths are "
        "scaled copies of each other, since (42) is homogeneous in r0 and the goals share σ0.",
        "",
        f"![Fig. 7]({image})",
        "",
    ]


# ------------------------------------------------------------------------------ Figs. 8, 9
def _fig8_section(
    facts: figures.Fig8, records: Mapping[str, Any], fig8_image: str, fig9_image: str
) -> list[str]:
    left, right = facts.left, facts.right
    run_left, run_right = records["fig08_left"], records["fig09_right"]
    symmetry = records["fig09_symmetry"]
    return [
        "## Figs. 8 and 9: symmetric detours",
        "",
        "**The paper** (Section 7.2): goal (20, 20), start about (20, 0), N = 3: a = −π/3 "
        'gives a left detour that "reaches the goal with a final line of sight angle '
        'σ(tf) = −a/M = 30°", a = +π/3 a right detour with σ(tf) = (2π − a)M = 150° (a '
        'misprint of (2π − a)/M); "the line of sight angles also present a symmetry".',
        "",
        "**Here** (start exactly (20, 0), σ0 = 90°):",
        "",
        f"- Closed form: a = −π/3 has x0 = {_deg(left.x0_deg, 0)} ∈ [0, π), a {left.side} "
        f"detour, final LOS −a/M = {_deg(left.final_los_deg, 3)}; a = +π/3 has x0 = "
        f"{_deg(right.x0_deg, 0)} ∈ (π, 2π], a {right.side} detour, final LOS (2π − a)/M = "
        f"{_deg(right.final_los_deg, 3)}. Both paths are {_f(left.length, 3)} long.",
        f"- Integrated: final LOS {_deg(left.integrated_final_los_deg, 6)} and "
        f"{_deg(right.integrated_final_los_deg, 6)}; the paths stay within "
        f"{_e(max(left.integrated_gap, right.integrated_gap))} of the closed form (its "
        "sampling); σ_left(t) + σ_right(t) − 180° is "
        f"{_round_off(facts.symmetry_gap_deg)}° at all times.",
        "- Closed loop (`worlds/fig08_left.yaml`, `worlds/fig09_right.yaml`, start heading "
        f"N σ0 + a as (35) asks; navigator N = 3, a = ∓π/3): they reach the goal in "
        f"{_both(run_left['time'], run_right['time'], 2, ' s')}, within "
        f"{_f(max(run_left['gap'], run_right['gap']), 4)} of the closed form; the LOS angle at "
        f"the goal tolerance is {_deg(run_left['final_los_deg'], 3)} and "
        f"{_deg(run_right['final_los_deg'], 3)}; σ_left + σ_right − 180° is "
        + (
            f"exactly 0 at every one of the {symmetry['samples']} control steps (the simulator "
            "is mirror symmetric to the last bit)."
            if symmetry["symmetry_gap_deg"] == 0.0
            else f"{_round_off(symmetry['symmetry_gap_deg'])}° at worst over the "
            f"{symmetry['samples']} control steps."
        ),
        "",
        "**Verdict:** reproduced: the detours' sides, the final LOS angles 30° and 150° and "
        "the symmetry.",
        "",
        f"![Fig. 8]({fig8_image})",
        "",
        f"![Fig. 9]({fig9_image})",
        "",
    ]


# --------------------------------------------------------------------------------- Fig. 11
def _fig11_section(
    cases: Sequence[figures.Fig11Case], records: Mapping[str, Any], image: str
) -> list[str]:
    left, paper_branch, mirrored = cases
    run_left = records["fig11_left"]
    run_paper = records["fig11_right_paper_branch"]
    run_mirror = records["fig11_right_mirrored"]
    field = records["fig11_potential_field"]
    return [
        "## Fig. 11: a large obstacle on the line of sight",
        "",
        "**The paper** (Section 7.3): the rectangle [4, 7] × [−2, 2], goal (0, 0), start "
        '(10, 0); with N = 3.25, a = 35° "the obstacle is avoided by using a left detour", and '
        '"the path symmetry property results in a right detour for N = 3.25, a = −35°". A '
        "potential field stalls there (Fig. 10); adaptive navigation [21] touches a corner.",
        "",
        "**Here** (σ0 = π, the paper's [0, 2π) convention, unless said):",
        "",
        f"- a = +35°: x0 = {_deg(left.x0_deg, 0)} (≡ {_deg(left.x0_deg - 360.0, 0)}), a "
        f"{left.side} detour (south of the rectangle, the robot moving west), "
        f"{_f(left.length, 2)} long, clearing the rectangle by {_f(left.clearance, 3)} (closed "
        f"form; integrated {_f(left.integrated_clearance, 3)}).",
        f"- a = −35° on the same branch: x0 = {_deg(paper_branch.x0_deg, 0)} "
        f"(≡ {_deg(paper_branch.x0_deg - 360.0, 0)}): an almost straight path, bending "
        f"slightly {paper_branch.side}, with {_f(paper_branch.inside_length, 2)} of its "
        f"length inside the rectangle (integrated: "
        f"{_f(paper_branch.integrated_inside_length, 2)}). **Not the mirror image.**",
        f"- The mirror image of the left detour is a = −35° from the branch σ0 = −π: x0 = "
        f"{_deg(mirrored.x0_deg, 0)} (≡ {_deg(mirrored.x0_deg + 360.0, 0)}), a "
        f"{mirrored.side} detour, {_f(mirrored.length, 2)} long, clearing by "
        f"{_f(mirrored.clearance, 3)} (integrated {_f(mirrored.integrated_clearance, 3)}). "
        "Mirroring the plane maps σ to −σ as well as a to −a; with σ taken in [0, 2π) the "
        "start's σ0 = π stays π, and x0 = M σ0 + a moves by M · 2π, which is no multiple of "
        "2π for M = 2.25 (the law is not 2π-periodic in σ unless N is an integer, (24)).",
        "- Closed loop (`worlds/fig11_rectangle.yaml`, the robot facing the goal):",
        f"  - a = +35°: the law needs the heading {_deg((left.x0_deg + 180.0) % 360.0, 0)}, "
        "the robot faces 180°, so it turns in "
        f"place first ((35)(ii), ALIGNING {_f(run_left['aligning_time'], 2)} s), then "
        f"follows the left detour: reaches the goal in {_f(run_left['time'], 2)} s, within "
        f"{_f(run_left['gap'], 3)} of the closed form, the disc {_f(run_left['min_clearance'], 3)}"
        f" from the rectangle at its closest (Section 6.3's avoidance acted "
        f"{_f(run_left['avoiding_time'], 2)} s).",
        f"  - a = −35°: the law heads into the rectangle, Section 6.3's avoidance takes over "
        f"(AVOIDING {_f(run_paper['avoiding_time'], 2)} s) and goes round it south: reaches "
        f"the goal in {_f(run_paper['time'], 2)} s, the disc "
        f"{_f(run_paper['min_clearance'], 3)} from the rectangle.",
        f"  - x0 = −80° (`los_reference: start`, deviation −80°: the mirror): reaches in "
        f"{_f(run_mirror['time'], 2)} s, the mirror image of the a = +35° run (lengths "
        f"{_both(run_mirror['path_length'], run_left['path_length'], 3)}).",
        f"  - The potential field (`potential-field`) stalls in front of the rectangle at "
        f"({_f(field['final_x'], 2)}, {_f(field['final_y'], 2)}) and times out after "
        f"{_f(field['time'], 0)} s: the local minimum of Fig. 10.",
        "- Adaptive navigation [21] is not implemented here: not reproduced.",
        "",
        "**Verdict:** the left detour and the potential field's stall reproduced; the right "
        "detour exists, but from σ0 = −π: a = −35° on the paper's own branch crosses the "
        "obstacle.",
        "",
        f"![Fig. 11]({image})",
        "",
    ]


# --------------------------------------------------------------------------------- Fig. 13
def _fig13_section(paths: Sequence[figures.Fig13Path], records: Mapping[str, Any]) -> list[str]:
    lines = [
        "## Fig. 13: predetermined deviation through B_i",
        "",
        '**The paper** (Section 7.4): "Figure 13 shows the robot path obtained using '
        "simulation. It is assumed for each case that (19) is satisfied initially. To avoid "
        "larger obstacles, a deviation towards the extreme right (B5) or the extreme left (B4) "
        'is used." The obstacle itself is not given.',
        "",
        "**Here** (the figure is above, with the tables): the closed-form path of each N, the "
        "largest circle about the segment's midpoint (50, 25) it keeps out of (25 is the most "
        "any path can: start and goal are 25 from it), and the navigator's run of the same N "
        "from (50, 0) with heading N · 90°, in a world without obstacles:",
        "",
        "| B | N | path length | clears a circle about (50, 25) of radius | run: reached in "
        "| run: B to the path | run: off the closed form by |",
        "|---|---|---|---|---|---|---|",
    ]
    for path in paths:
        key = f"fig13_{path.point}" + ("_paper" if path.paper else "")
        record = records[key]
        reached = f"{_f(record['time'], 2)} s" if record["success"] else "no"
        name = f"{path.point} (printed N)" if path.paper else path.point
        lines.append(
            f"| {name} | {_f(path.N, 5)} | {_f(path.length, 2)} | {_f(path.centre_clearance, 2)} "
            f"| {reached} | {_f(record['miss'], 4)} | {_f(record['gap'], 4)} |"
        )
    ours = {path.point: path for path in paths if not path.paper}
    clears = sorted(ours.values(), key=lambda path: -path.centre_clearance)
    away = [path for path in paths if path.away_time > closed_loop.DEFAULT_PROGRESS_TIMEOUT]
    lines += [
        "",
        f"- The widest detours are {clears[0].point} and {clears[1].point}, as the paper says: "
        f"they keep out of circles of radius {_f(clears[0].centre_clearance, 1)} and "
        f"{_f(clears[1].centre_clearance, 1)} about the midpoint, the others "
        f"{', '.join(f'{p.point} {_f(p.centre_clearance, 1)}' for p in clears[2:])}.",
        "- Some of these paths first move away from the goal: "
        + ", ".join(
            f"{p.point}{' (printed N)' if p.paper else ''}'s is back at its start range after "
            f"{_f(p.away_time, 1)} s"
            for p in away
        )
        + ", longer than the navigator's default `progress_timeout` of "
        f"{_f(closed_loop.DEFAULT_PROGRESS_TIMEOUT, 0)} s, after which it stops with FAILED; "
        f"the runs use {_f(closed_loop.FIG13_PROGRESS_TIMEOUT, 0)} s.",
        "",
        "**Verdict:** reproduced with the recomputed N (B5's printed N misses B5, see the tables).",
        "",
    ]
    return lines


# ------------------------------------------------------------------------------ Figs. 14, 15
def _episode_line(episode: Mapping[str, Any]) -> str:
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


def _fig14_section(records: Mapping[str, Any], image: str) -> list[str]:
    paper, family = records["fig14_paper"], records["fig14_family"]
    n_values = sorted({n for episode in family["episodes"] for n in episode["N_values"]})
    return [
        "## Fig. 14: online deviation among several obstacles",
        "",
        "**The paper** (Section 7.5): start at the origin, goal (100, 100), online deviation "
        "towards intermediary goals G1..G4 with the phases (N, a) = (3, 0), (1.5, −1.6), "
        "(2, −1.17), (5, 0), (5, 0). Neither the obstacles nor the G_i are given.",
        "",
        "**Here** (`worlds/fig14_multi_obstacle.yaml`: the obstacle layout is ours, see "
        "[docs/simulator.md](simulator.md)):",
        "",
        f"- Section 6.3 as written (`avoidance_mode: paper`, N = 3, `los_reference: start`, "
        f"so a straight start at the goal): reaches it in {_f(paper['time'], 2)} s, path "
        f"{_f(paper['path_length'], 2)}, the disc at least {_f(paper['min_clearance'], 3)} "
        f"from every obstacle, with {_count(len(paper['episodes']), 'stretch', 'stretches')} "
        "of avoidance (a new G1 at every scan while the heading lies in a cone (47)):",
        *[_episode_line(episode) for episode in paper["episodes"]],
        f"- From the return to the goal at t = {_f(paper['final_phase_start'], 2)} s on, the "
        "robot follows the closed form (42) of the law in force to within "
        f"{_f(paper['final_phase_gap'], 4)} (dashed in the figure): the wide swing is the "
        "path (42) of the (N, a) that (54) gave at the switch.",
        f"- The default navigator (`family`): reaches the goal in {_f(family['time'], 2)} s, "
        f"path {_f(family['path_length'], 2)}, clearance {_f(family['min_clearance'], 3)}, "
        f"{_count(len(family['episodes']), 'stretch', 'stretches')} of avoidance, N between "
        f"{_f(n_values[0], 0)} and {_f(n_values[-1], 0)}.",
        "- The paper's phases cannot be compared: its layout and G_i are unknown "
        f"(every stretch and its (N, a) are in `docs/paper/{RECORDS_FILE}`).",
        "",
        "**Verdict:** the method reproduced on our layout (online deviation through "
        "intermediary goals in free directions, (54) at each switch, the goal reached); the "
        "figure's own phases are not reproducible.",
        "",
        f"![Fig. 14]({image})",
        "",
    ]


def _fig15_section(records: Mapping[str, Any], image: str) -> list[str]:
    paper = records["fig14_paper"]
    lines = [
        "## Fig. 15: the polar histogram at the intermediary goals",
        "",
        '**The paper** (Section 7.5): "The angular histogram at different intermediary goals '
        "is shown in Fig. 15. Clearly the subgoals G1, G2, G3 and G4 belong to the free "
        'workspace."',
        "",
        f"**Here:** at each of the {paper['choices']} choices of G1 in Fig. 14's Section 6.3 "
        "run, the histogram (51) is rebuilt from the same scan: the scanned circles of the "
        f"active region, inflated by {_f(paper['inflation'], 2)} (robot radius and safety "
        "margin), over 72 sectors of 5°.",
        "",
        f"- In the histogram: G1's direction lies in a free sector (P = 0) at "
        f"{paper['choices_free_in_histogram']} of {paper['choices']} choices (the algorithm "
        "picks it so).",
        f"- In the workspace: {paper['choices_outside_obstacles']} of {paper['choices']} G1 "
        f"lie outside every obstacle, {paper['choices_clear_of_disc']} farther than the "
        "robot's radius from it; "
        f"{paper['choices'] - paper['choices_outside_obstacles']} lie inside the obstacle "
        "itself: G1 is put at the far edge of the blocking scanned circles, and a scan only "
        "sees an obstacle's near face.",
        "- P counts scanned clusters (one face gives several), not whole obstacles.",
        "",
        "| shown | t (s) | robot | direction of G1 | LOS to the goal | P at G1 "
        "| active circles | free sectors |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for index, choice in enumerate(paper["shown_choices"]):
        lines.append(
            f"| {index + 1} | {_f(choice['time'], 2)} | ({_f(choice['robot'][0], 2)}, "
            f"{_f(choice['robot'][1], 2)}) | {_deg(choice['direction_deg'], 1)} "
            f"| {_deg(choice['goal_los_deg'], 1)} | {choice['chosen_count']} "
            f"| {choice['active_circles']} | {choice['free_sectors']} |"
        )
    outside = paper["choices_outside_obstacles"] == paper["choices"]
    lines += [
        "",
        "**Verdict:** "
        + (
            "reproduced: every G1 is free in the histogram and in the workspace."
            if outside
            else "free in the histogram, always; free in the workspace, not always."
        ),
        "",
        f"![Fig. 15]({image})",
        "",
    ]
    return lines


# ---------------------------------------------------------------------------- the whole
def _summary(facts: ClosedFormFacts, records: Mapping[str, Any]) -> list[str]:
    rows = {row.printed.point: row for row in facts.tables}
    printed_N = [row for row in facts.tables if row.printed.N is not None]
    agreeing = sum(tables.agrees(row.N, row.printed.N or "") for row in printed_N)
    left, right = facts.fig8.left, facts.fig8.right
    paper_branch = facts.fig11[1]
    fig14 = records["fig14_paper"]
    angle_off = [
        abs(row.sigma_gb_deg - float(row.printed.sigma_gb_deg))
        for row in facts.tables
        if not tables.agrees(row.sigma_gb_deg, row.printed.sigma_gb_deg)
    ]
    ours = sorted((p for p in facts.fig13 if not p.paper), key=lambda p: -p.centre_clearance)
    return [
        "## At a glance",
        "",
        "| | the paper | here |",
        "|---|---|---|",
        f"| Tables 1, 2 | N of (50) through B0..B5 | {agreeing} of {len(printed_N)} printed N "
        f"reproduced; B0's lost in the text ({_f(rows['B0'].N, 4)}); B5's "
        f"{rows['B5'].printed.N} misses B5 by {_f(rows['B5'].printed_miss, 1)}, the N "
        f"through it is {_f(rows['B5'].N, 4)}; {len(angle_off)} printed LOS angles off by at most "
        f"{_deg(max(angle_off, default=0.0))} |",
        "| Fig. 7 | three goals, one start, N = 3, a = 0 | reproduced; θ0 = 132.57° does not "
        f"satisfy (35) (it needs {_deg(facts.fig7[0].law_theta0_deg, 0)}) |",
        f"| Figs. 8, 9 | final LOS 30° and 150°, symmetric | reproduced "
        f"({_deg(left.final_los_deg, 3)}, {_deg(right.final_los_deg, 3)}; closed loop "
        f"{_deg(records['fig08_left']['final_los_deg'], 3)}, "
        f"{_deg(records['fig09_right']['final_los_deg'], 3)}) |",
        "| Fig. 11 | a = ±35° detour around the rectangle | +35° reproduced; −35° on the "
        f"paper's branch crosses the rectangle ({_f(paper_branch.inside_length, 1)} inside), "
        "its mirror needs σ0 = −π; the potential field stalls, as said |",
        f"| Fig. 13 | B4, B5 for larger obstacles | reproduced ({ours[0].point}, "
        f"{ours[1].point} detour widest) with the recomputed N |",
        "| Fig. 14 | online deviation to (100, 100) | the method reproduced on our layout "
        f"(reached in {_f(fig14['time'], 1)} s); the paper's phases not comparable |",
        f"| Fig. 15 | the subgoals are free | free in the histogram "
        f"({fig14['choices_free_in_histogram']} of {fig14['choices']}); in the workspace "
        f"{fig14['choices_outside_obstacles']} of {fig14['choices']} |",
        "",
    ]


def render_page(
    facts: ClosedFormFacts,
    records: Mapping[str, Any],
    page_dir: Path,
    figures_dir: Path,
) -> str:
    """The Markdown of docs/paper.md; images linked relative to `page_dir`."""

    def image(name: str) -> str:
        return Path(os.path.relpath(figures_dir / name, page_dir)).as_posix()

    lines = [
        "# The paper, reproduced",
        "",
        f"{PAPER}, side by side with this package: what each equation number cited in the "
        "code means and where it is computed, Tables 1 and 2 recomputed, and the figures of "
        "Section 7 regenerated from the closed form, from a numerical integration of the law "
        "and from closed-loop runs in the simulator, each next to what the paper says about it.",
        "",
        f"Generated by `make paper` (`{COMMAND}`), which also writes the figures and "
        f"`docs/paper/{RECORDS_FILE}` (the closed-loop runs' figures); do not edit it by hand. "
        "`test/unit/test_paper_page.py` recomputes every number here, reads the closed-loop "
        "ones from that file (and re-runs two of those runs), and fails when this page is out "
        "of date.",
        "",
        "Three kinds of evidence, in the paper's units (read as metres and seconds, speed 1):",
        "",
        "- **closed form**: `pronav_core.paper` (`closed_form`, `predetermined`), with the "
        "start's LOS angle σ0 = atan2 taken in [0, 2π) as the paper does, unless said;",
        "- **integrated**: the unicycle (1) driven by w = N σ' (23), σ' from the positions, "
        "from the start heading, with scipy's DOP853 (rtol 1e-11), restarted at every tenfold "
        "fall of the range (`pronav_bench/paper/integration.py`, checked against the "
        "tests' reference `test/helpers/pn_integration.py`). Nothing of (42) is used: where "
        "it agrees with the closed form it confirms it, and where the paper differs from "
        "both, it is the judge;",
        "- **closed loop**: `sim_node.episode.run_episode` at 20 Hz with the world's laser and "
        "limits (v ≤ 1, |w| ≤ 2, a disc of radius 0.25), the navigator with the paper's "
        "(N, a) in the paper's angle convention (`los_reference: odom`) and Section 6.3's "
        "avoidance (`avoidance_mode: paper`), every other parameter at its default (the "
        "heading feedback and the limits act, as on a robot). Paths drawn dotted.",
        "",
        *_summary(facts, records),
        *glossary_section(page_dir),
        *_table_section(facts.tables, image("fig13.png")),
        *_fig7_section(facts.fig7, records, image("fig07.png")),
        *_fig8_section(facts.fig8, records, image("fig08.png"), image("fig09.png")),
        *_fig11_section(facts.fig11, records, image("fig11.png")),
        *_fig13_section(facts.fig13, records),
        *_fig14_section(records, image("fig14.png")),
        *_fig15_section(records, image("fig15.png")),
    ]
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"
