"""docs/paper.md: its glossary covers the code's citations, and its numbers are the code's.

The page is recomputed here (closed form, tables, integration: a few seconds) and compared with
the committed one byte for byte; the closed-loop figures come from docs/paper/closed_loop.json,
of which the obstacle-free runs of Figs. 8 and 9 are re-run. The claims the page words as
verdicts are checked on the same numbers. After an intended change: `make paper`.
"""

from __future__ import annotations

import difflib
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pn_integration import integrate_law as reference_integration

from pronav_bench.paper import closed_loop, figures, tables
from pronav_bench.paper.figures import ClosedFormFacts, closed_form_facts
from pronav_bench.paper.glossary import (
    EQUATIONS,
    Reference,
    code_citations,
    equation_references,
    resolve,
    uncovered,
)
from pronav_bench.paper.integration import distance_to_polyline, integrate_law
from pronav_bench.paper.page import RECORDS_FILE, ROUND_OFF, render_page
from pronav_bench.report import json_ready
from pronav_core.paper.closed_form import path_length

REPO = Path(__file__).resolve().parents[2]
PAGE = REPO / "docs" / "paper.md"
FIGURES = REPO / "docs" / "paper"
SOURCES = ("pronav_core", "sim_node", "pronav_ros")


@pytest.fixture(scope="module")
def facts() -> ClosedFormFacts:
    return closed_form_facts()


@pytest.fixture(scope="module")
def records() -> dict[str, Any]:
    loaded: dict[str, Any] = json.loads((FIGURES / RECORDS_FILE).read_text(encoding="utf-8"))
    return loaded


def test_the_parser_reads_numbers_parts_and_ranges_but_not_calls() -> None:
    text = "law (19)(23), regulation (35)(ii), cones (45)-(47); f(2), x[0](3), obj.f(4), (4 + 1)"
    assert equation_references(text) == [
        Reference(19),
        Reference(23),
        Reference(35, "ii"),
        Reference(45),
        Reference(46),
        Reference(47),
    ]


def test_every_equation_the_code_cites_has_a_glossary_entry() -> None:
    files = sorted(path for folder in SOURCES for path in (REPO / folder).rglob("*.py"))
    citations = code_citations(files)
    assert len(citations) > 100  # the scan reads the code's prose
    missing = [
        f"{c.path.relative_to(REPO)}:{c.line} cites {c.reference.label}"
        for c in uncovered(citations)
    ]
    assert not missing, "no entry in pronav_bench/paper/glossary.py EQUATIONS for: " + "; ".join(
        missing
    )


def test_the_glossary_lists_each_equation_once_in_the_paper_s_order() -> None:
    labels = [equation.label for equation in EQUATIONS]
    assert len(labels) == len(set(labels))
    numbers = [equation.number for equation in EQUATIONS]
    assert numbers == sorted(numbers)
    assert set(numbers) == set(range(1, 55))  # the paper numbers (1) to (54)


@pytest.mark.parametrize(
    "name", sorted({name for equation in EQUATIONS for name in equation.implemented_by})
)
def test_every_implementer_the_glossary_names_exists(name: str) -> None:
    module, target = resolve(name)
    assert module.__file__ is not None
    assert target is not None


def test_the_committed_page_states_what_the_code_computes(
    facts: ClosedFormFacts, records: dict[str, Any]
) -> None:
    page = render_page(facts, records, PAGE.parent, FIGURES)
    committed = PAGE.read_text(encoding="utf-8")
    if page != committed:
        diff = difflib.unified_diff(
            committed.splitlines(),
            page.splitlines(),
            "docs/paper.md",
            "recomputed",
            n=0,
            lineterm="",
        )
        pytest.fail(
            "docs/paper.md is out of date, run `make paper`:\n" + "\n".join(list(diff)[:40])
        )


def test_every_figure_the_page_shows_is_there() -> None:
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", PAGE.read_text(encoding="utf-8"))
    assert len(images) == 7
    for image in images:
        assert (PAGE.parent / image).is_file(), image


def test_the_page_s_integration_agrees_with_the_tests_reference() -> None:
    """The page integrates the law itself (layer 4 cannot import test helpers): same paths."""
    start, goal, N, a = figures.FIG8_START, figures.FIG8_GOAL, figures.FIG8_N, -math.pi / 3
    ours = integrate_law(start, goal, N * math.pi / 2 + a, N, math.pi / 2)
    reference = reference_integration(20.0, math.pi / 2, N, a)
    assert reference.settled
    # the reference stops once x = theta - sigma is within 1e-7 of 0: sigma within 1e-7 / M
    assert ours.sigma[-1] == pytest.approx((reference.theta[-1] - a) / N, abs=1e-7)
    # ours runs on to 1e-6 r0, at the closed form's time; the reference stops earlier
    assert ours.t[-1] == pytest.approx(float(path_length(20.0, math.pi / 2, N, a)), abs=1e-4)
    assert ours.t[-1] > reference.t[-1]
    middle = reference_integration(20.0, math.pi / 2, N, a, duration=10.0, dense_samples=11)
    ours_middle = np.column_stack(
        [np.interp(middle.t, ours.t, ours.xy[:, k]) for k in (0, 1)]
    ) - np.asarray(goal)
    assert np.max(np.hypot(*(ours_middle - middle.xy).T)) < 1e-6


def test_the_printed_n_of_b5_misses_b5_by_the_integrations_of_both(
    facts: ClosedFormFacts,
) -> None:
    b5 = next(row for row in facts.tables if row.printed.point == "B5")
    assert b5.printed.N is not None and b5.printed_miss is not None
    run = reference_integration(
        50.0, math.pi / 2, float(b5.printed.N), 0.0, duration=200.0, dense_samples=40001
    )
    judged = distance_to_polyline(np.asarray(b5.printed.xy) - np.asarray(tables.GOAL), run.xy)
    assert judged == pytest.approx(b5.printed_miss, abs=1e-3)
    assert judged > 10.0


def test_the_tables_verdicts_hold(facts: ClosedFormFacts) -> None:
    for row in facts.tables:
        assert row.miss < 1e-6  # every recomputed N passes through its point
        assert row.side == ("left" if row.printed.table == 1 else "right")
        assert tables.agrees(row.r_gb, row.printed.r_gb)
        if row.printed.point in ("B0", "B1"):  # the two misprinted angles
            assert not tables.agrees(row.sigma_gb_deg, row.printed.sigma_gb_deg)
            assert abs(row.sigma_gb_deg - float(row.printed.sigma_gb_deg)) < 0.1
        else:
            assert tables.agrees(row.sigma_gb_deg, row.printed.sigma_gb_deg)
        if row.printed.N is not None:
            assert tables.agrees(row.N, row.printed.N) == (row.printed.point != "B5")


def test_the_figures_verdicts_hold(facts: ClosedFormFacts, records: dict[str, Any]) -> None:
    assert all(goal.integrated.reached for goal in facts.fig7)
    assert all(records[f"fig07_goal_{g.goal[0]:.0f}"]["success"] for g in facts.fig7)
    left, right = facts.fig8.left, facts.fig8.right
    assert (left.side, right.side) == ("left", "right")
    assert (left.final_los_deg, right.final_los_deg) == (pytest.approx(30.0), pytest.approx(150.0))
    assert records["fig08_left"]["final_los_deg"] == pytest.approx(30.0, abs=0.05)
    assert records["fig09_right"]["final_los_deg"] == pytest.approx(150.0, abs=0.05)
    plus, paper_branch, mirrored = facts.fig11
    assert plus.clearance > 0.3 and mirrored.clearance > 0.3 and paper_branch.clearance == 0.0
    assert paper_branch.integrated_inside_length > 1.0 and mirrored.side == "right"
    assert records["fig11_left"]["success"] and records["fig11_right_mirrored"]["success"]
    assert records["fig11_potential_field"]["timeout"]
    widest = sorted((p for p in facts.fig13 if not p.paper), key=lambda p: -p.centre_clearance)
    assert {widest[0].point, widest[1].point} == {"B4", "B5"}
    for path in facts.fig13:
        record = records[f"fig13_{path.point}" + ("_paper" if path.paper else "")]
        assert record["success"] and (record["miss"] < 0.01) != path.paper
    assert records["fig14_paper"]["success"] and records["fig14_family"]["success"]
    assert records["fig14_paper"]["final_phase_gap"] < 0.01


def test_the_records_of_the_obstacle_free_runs_are_current(
    facts: ClosedFormFacts, records: dict[str, Any]
) -> None:
    """Figs. 8 and 9 re-run in closed loop (two short runs) give the committed records: the
    same on one machine, within round-off on another (numpy's and numba's math differ in the last
    bits between CPUs with AVX-512 and without, and a symmetry gap is round-off itself)."""
    _, rerun = closed_loop.fig8_runs(facts.fig8)
    fresh = json.loads(json.dumps(json_ready(rerun)))
    for key, record in fresh.items():
        committed = records[key]
        assert record.keys() == committed.keys(), key
        for name, value in record.items():
            expected = committed[name]
            if isinstance(value, float) and isinstance(expected, float):
                assert value == pytest.approx(expected, rel=1e-9, abs=ROUND_OFF), (key, name)
            else:
                assert value == expected, (key, name)
