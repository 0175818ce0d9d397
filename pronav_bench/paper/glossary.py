"""Every equation number of the paper: its meaning and the code that implements it.

The code cites the paper by equation number, "(42)", "(35)(ii)", "(45)-(49)"; docs/paper.md turns
this table into the glossary those numbers point to. test/unit/test_paper_page.py fails when a
comment or docstring under pronav_core, sim_node or pronav_ros cites a number (or a part such
as "(35)(ii)") that has no entry here. It fails too when an entry names code that does not
exist.

To add an entry, or a place that implements one, edit EQUATIONS: one `Equation(number, meaning,
implemented_by)` per number (and per part, `part="ii"`), implementers as dotted names of a
module, a function, a class or a method ("pronav_core.paper.law.pn_heading").
"""

from __future__ import annotations

import importlib
import io
import re
import tokenize
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

ROMAN_PARTS = ("i", "ii", "iii", "iv")

_REFERENCE = re.compile(
    r"(?<![\w.\]])\((\d{1,3})\)"  # (42), not f(42) nor x[0](2)
    r"(?:\((i{1,3}|iv)\))?"  # (35)(ii)
    r"(?:\s*-\s*\((\d{1,3})\))?"  # (45)-(49)
)


@dataclass(frozen=True)
class Equation:
    """One numbered equation of the paper (or one part of it, such as (35)(ii))."""

    number: int
    meaning: str
    implemented_by: tuple[str, ...] = ()
    """Dotted names of the modules, functions, classes or methods that compute it."""
    part: str = ""
    """A roman numeral for the paper's sub-items, "ii" in (35)(ii); empty for the equation."""

    @property
    def label(self) -> str:
        """How the code cites it: "(42)", "(35)(ii)"."""
        return f"({self.number})" + (f"({self.part})" if self.part else "")


@dataclass(frozen=True)
class Reference:
    """A cited equation number and part ("" for none)."""

    number: int
    part: str = ""

    @property
    def label(self) -> str:
        """How it is cited: "(42)" or "(35)(ii)"."""
        return f"({self.number})" + (f"({self.part})" if self.part else "")


@dataclass(frozen=True)
class Citation:
    """A reference found in a comment or a string of a source file, with where it is."""

    path: Path
    line: int
    reference: Reference


_KINEMATICS = "pronav_core.paper.kinematics"
_LAW = "pronav_core.paper.law"
_CLOSED = "pronav_core.paper.closed_form"
_OBSTACLES = "pronav_core.paper.obstacles"
_HISTOGRAM = "pronav_core.paper.histogram"
_GUIDANCE = "pronav_core.navigation.guidance"
_DERIVATION = "step of the derivation of "

EQUATIONS: tuple[Equation, ...] = (
    Equation(
        1,
        "unicycle kinematics: x' = v cos θ, y' = v sin θ, θ' = w",
        (f"{_KINEMATICS}.unicycle_rates", f"{_KINEMATICS}.integrate_unicycle", "sim_node.sweep"),
    ),
    Equation(
        2,
        "line of sight (LOS) robot → goal: range r = ‖G − R‖, angle σ with "
        "tan σ = (y_G − y) / (x_G − x)",
        (
            f"{_KINEMATICS}.line_of_sight",
            f"{_CLOSED}.start_line_of_sight",
            "pronav_core.angles.LosTracker",
            f"{_GUIDANCE}.LawParameters.track_sigma",
        ),
    ),
    Equation(3, "polar coordinates x = r cos σ, y = r sin σ (" + _DERIVATION + "(17), (18))"),
    Equation(4, "r' = (x x' + y y') / r (" + _DERIVATION + "(17))"),
    Equation(5, "σ' = (x y' − y x') / r² (" + _DERIVATION + "(18))"),
    Equation(6, "range rate of the robot about the origin, expanded (" + _DERIVATION + "(8))"),
    Equation(7, "the same, regrouped (" + _DERIVATION + "(8))"),
    Equation(8, "r_R' = v cos(σ_R − θ): range rate about the origin"),
    Equation(9, "LOS rate of the robot about the origin, expanded (" + _DERIVATION + "(12))"),
    Equation(10, "the same, simplified (" + _DERIVATION + "(12))"),
    Equation(11, "the same, times r_R (" + _DERIVATION + "(12))"),
    Equation(12, "r_R σ_R' = v sin(σ_R − θ): LOS rate about the origin"),
    Equation(13, "robot velocity along and across the LOS robot → goal"),
    Equation(14, "relative position r_GR = r_G − r_R"),
    Equation(15, "relative velocity r_GR' = r_G' − r_R'"),
    Equation(16, "components of r_GR' along and across the LOS"),
    Equation(
        17, "range rate to a static goal: r' = −v cos(θ − σ)", (f"{_KINEMATICS}.relative_rates",)
    ),
    Equation(
        18,
        "LOS rate to a static goal: r σ' = −v sin(θ − σ)",
        (f"{_KINEMATICS}.relative_rates", f"{_GUIDANCE}.los_rate"),
    ),
    Equation(
        19,
        "the law θ = N σ + a: N ≥ 1 the navigation constant, a the deviation angle",
        (f"{_LAW}.pn_heading", f"{_GUIDANCE}.LawParameters.heading"),
    ),
    Equation(20, "the unicycle (1) under the law: x' = v cos(N σ + a), y' = v sin(N σ + a)"),
    Equation(21, "the same in polar coordinates about the origin"),
    Equation(
        22,
        "relative kinematics under the law, M = N − 1: r' = −v cos(M σ + a), "
        "r σ' = −v sin(M σ + a)",
        (f"{_KINEMATICS}.pn_relative_rates",),
    ),
    Equation(
        23,
        "turn rate w = N σ', the time derivative of (19); the navigator adds a heading feedback",
        (f"{_LAW}.pn_turn_rate", "pronav_core.navigation.navigator"),
    ),
    Equation(
        24,
        "periodic aspect θ = N_1 σ + 2πm = N σ: σ is tracked unwrapped, the law is not "
        "2π-periodic in σ unless N is an integer",
        ("pronav_core.angles.LosTracker", f"{_GUIDANCE}.LawParameters.track_sigma"),
    ),
    Equation(
        25, "pure pursuit (N = 1, a = 0): r' = −v, Proposition 1", (f"{_CLOSED}.reaches_goal",)
    ),
    Equation(
        26,
        "deviated pursuit (N = 1) reaches the goal for a ∈ (−π/2, π/2), Proposition 2",
        (f"{_CLOSED}.reaches_goal",),
    ),
    Equation(27, "deviated pursuit: r' = −v cos a", (f"{_CLOSED}.reaches_goal",)),
    Equation(
        28,
        "time to the goal of pure pursuit: t_f = r0 / v",
        (f"{_CLOSED}.pursuit_time", f"{_CLOSED}.time_to_goal"),
    ),
    Equation(
        29,
        "time to the goal of deviated pursuit: t_f = r0 / (v cos a)",
        (f"{_CLOSED}.deviated_pursuit_time", f"{_CLOSED}.time_to_goal"),
    ),
    Equation(
        30,
        "LOS rate under the law r σ' = −v sin(M σ + a), Proposition 3",
        (f"{_KINEMATICS}.pn_relative_rates",),
    ),
    Equation(
        31,
        "unstable equilibria σ = (π + 2πn − a) / M: the robot heads straight away "
        "(Proposition 3's exception)",
        (f"{_CLOSED}.singular_start", f"{_CLOSED}.reachability"),
    ),
    Equation(
        32,
        "stable equilibria σ = (2πn − a) / M: the LOS angle at the goal",
        (f"{_CLOSED}.final_los_angle",),
    ),
    Equation(33, "linearization at (31): unstable (" + _DERIVATION + "Proposition 3)"),
    Equation(34, "linearization at (32): asymptotically stable (" + _DERIVATION + "Prop. 3)"),
    Equation(
        35,
        "the law's initial condition θ(t0) = N σ(t0) + a",
        (f"{_LAW}.deviation_for_constant", f"{_LAW}.constant_for_deviation"),
    ),
    Equation(
        35,
        "approach (i): choose (N, a) so that (35) holds at the start",
        (
            f"{_LAW}.deviation_for_constant",
            f"{_LAW}.constant_for_deviation",
            f"{_LAW}.facing_deviation",
        ),
        part="i",
    ),
    Equation(
        35,
        "approach (ii): regulate the heading first, then apply the law",
        (f"{_LAW}.switching_heading", "pronav_core.navigation.navigator"),
        part="ii",
    ),
    Equation(
        36,
        "Example 1: N π/2 + a = 5π/4 (robot (20, 0), θ0 = 225°, goal (20, 20))",
        (f"{_LAW}.deviation_for_constant",),
    ),
    Equation(
        37,
        "Example 1, approach (i): N = 3 gives a = −π/4, N = 4 gives a = −3π/4",
        (f"{_LAW}.deviation_for_constant", f"{_LAW}.constant_for_deviation"),
    ),
    Equation(
        38,
        "Example 1, approach (ii), N = 2, a = 0: heading 2.21 rad to reach at (10, 0), "
        "1.92 rad at (6, 0)",
        (f"{_LAW}.switching_heading",),
    ),
    Equation(39, "(22) restated for the solution"),
    Equation(40, "dr/dσ = r cos(M σ + a) / sin(M σ + a) (" + _DERIVATION + "(42))"),
    Equation(41, "r = r0 exp ∫ dσ / tan(M σ + a) (" + _DERIVATION + "(42))"),
    Equation(
        42,
        "the path in closed form: r = r0 (sin(M σ + a) / sin(M σ0 + a))^(1/M), M > 0",
        (
            f"{_CLOSED}.closed_form_range",
            f"{_CLOSED}.closed_form_paths",
            f"{_CLOSED}.closed_form_path",
            f"{_CLOSED}.path_length",
            f"{_CLOSED}.peak_range_ratio",
            f"{_GUIDANCE}.candidate_paths",
            f"{_GUIDANCE}.predicted_path",
        ),
    ),
    Equation(
        43, "x = M σ + a = θ − σ, the heading's offset from the LOS", (f"{_CLOSED}.initial_offset",)
    ),
    Equation(
        44,
        "α x' = −sin x, α = r / (M v) > 0: x → 2πn, so σ(t_f) = (2πn − a) / M",
        (f"{_CLOSED}.equilibrium_index", f"{_CLOSED}.final_los_angle"),
    ),
    Equation(
        45,
        "robot → centre of obstacle circle F_i under the law: r_i' = −v cos(N σ + a − σ_i), "
        "r_i σ_i' = −v sin(N σ + a − σ_i)",
        (f"{_OBSTACLES}.centre_rates", f"{_KINEMATICS}.relative_rates"),
    ),
    Equation(
        46,
        "the same to the tangent points A0, A1 (k = 1, 2), which bound the cone of collision "
        "[σ_i1, σ_i2]",
        (f"{_OBSTACLES}.tangent_point_rates", f"{_OBSTACLES}.tangent_cones"),
    ),
    Equation(
        47,
        "collision course: θ ∈ [σ_i1, σ_i2]",
        (f"{_OBSTACLES}.on_collision_course", f"{_OBSTACLES}.threatening"),
    ),
    Equation(
        48,
        "collision course under the law: N σ + a ∈ [σ_i1, σ_i2]",
        (f"{_OBSTACLES}.law_on_collision_course",),
    ),
    Equation(
        49,
        "avoidance: choose (N, a) so that N σ + a ∉ [σ_i1, σ_i2] while the obstacle is within r0",
        (
            f"{_OBSTACLES}.law_on_collision_course",
            "pronav_core.navigation.avoidance.PaperAvoidance",
            "pronav_core.navigation.family.FamilyAvoidance",
        ),
    ),
    Equation(
        50,
        "predetermined path through a point B: "
        "M ln(r_GB / r_GR0) = ln(sin(M σ_GB + a) / sin(M σ_GR0 + a))",
        ("pronav_core.paper.predetermined.constants_through_point",),
    ),
    Equation(
        51,
        "polar histogram: p_i = 1 when θ ∈ [σ_i1, σ_i2], else 0; P = Σ p_i over the obstacles "
        "of the active region",
        (
            f"{_HISTOGRAM}.obstacle_histogram",
            f"{_HISTOGRAM}.sector_histogram",
            f"{_HISTOGRAM}.free_directions",
            "pronav_core.navigation.avoidance.polar_histogram",
        ),
    ),
    Equation(
        52,
        "LOS angle robot → goal at the switch point G0 (number lost in the text's extraction)",
        (f"{_GUIDANCE}.LawParameters.switched",),
    ),
    Equation(
        53,
        "LOS angle robot → intermediary goal G1 at G0 (number lost in the text's extraction)",
        (f"{_GUIDANCE}.LawParameters.switched",),
    ),
    Equation(
        54,
        "heading continuity at a switch to G1: N0 σ_G + a0 = N1 σ_G1 + a1",
        (f"{_LAW}.continuity_deviation", f"{_GUIDANCE}.LawParameters.switched"),
    ),
)
"""The glossary, in the paper's order; docs/paper.md renders it."""


class UnknownImplementerError(LookupError):
    """A glossary entry names code that does not exist."""


def resolve(name: str) -> tuple[ModuleType, object]:
    """The module holding the dotted `name` and the object it names (a module, a function, a
    class or a method); raises UnknownImplementerError."""
    parts = name.split(".")
    for end in range(len(parts), 0, -1):
        try:
            module = importlib.import_module(".".join(parts[:end]))
        except ModuleNotFoundError:
            continue
        target: object = module
        for attribute in parts[end:]:
            if not hasattr(target, attribute):
                raise UnknownImplementerError(f"{name}: {attribute!r} not found in {target!r}")
            target = getattr(target, attribute)
        return module, target
    raise UnknownImplementerError(f"{name}: no module of this name")


def glossary_labels(equations: Iterable[Equation] = EQUATIONS) -> set[str]:
    """The labels of the glossary's entries, "(42)", "(35)(ii)"."""
    return {equation.label for equation in equations}


def equation_references(text: str) -> list[Reference]:
    """The equation numbers cited in `text`, in order; a range "(45)-(49)" gives 45 to 49.

    "(35)(ii)" is number 35, part "ii". A parenthesized number right after a name, a dot or a
    bracket is a call or an index, not a citation ("f(2)", "a[0](3)").
    """
    found = []
    for match in _REFERENCE.finditer(text):
        first, part, last = match.group(1), match.group(2), match.group(3)
        if last is None:
            found.append(Reference(int(first), part or ""))
            continue
        found += [Reference(number) for number in range(int(first), int(last) + 1)]
    return found


def _prose(source: str) -> Iterator[tuple[int, str]]:
    """(line, text) of every comment and string literal (docstrings included) of `source`."""
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type in (tokenize.COMMENT, tokenize.STRING):
            yield token.start[0], token.string


def code_citations(files: Iterable[Path]) -> list[Citation]:
    """Every equation reference in the comments and strings of the Python `files`."""
    citations = []
    for path in files:
        for line, text in _prose(path.read_text(encoding="utf-8")):
            for offset, chunk in enumerate(text.split("\n")):
                citations += [
                    Citation(path, line + offset, reference)
                    for reference in equation_references(chunk)
                ]
    return citations


def uncovered(
    citations: Sequence[Citation], equations: Iterable[Equation] = EQUATIONS
) -> list[Citation]:
    """The citations whose label (number, and part if any) has no entry in the glossary."""
    labels = glossary_labels(equations)
    return [citation for citation in citations if citation.reference.label not in labels]
