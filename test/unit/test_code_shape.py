"""The product's code reads in one breath: short functions, short sentences, no timings.

Every top-level package of the repository (a folder beside setup.py with an `__init__.py`) is
read: the robot's packages and the developer's alike. A failure lists every offender as
`file:line`, so one run shows all that remains.

What is counted:
- A function's length runs from its `def` line to its last line, docstring, comments and blank
  lines included; decorators are left out. At most `MAX_FUNCTION_LINES`.
- A docstring is a module's, a class's or a function's, and the string right after a
  module-level or class-level assignment (an attribute's docstring). Its sentences end at `.`,
  `!` or `?` before a space, at a blank line and at the start of a list item (`- `, `1. `). A
  few abbreviations (`e.g.`, `i.e.`, `vs.`) and an initial (`F.`) end none. Code and tables
  are not prose and are left out: indented lines that do not continue a list item (a block
  after `::`, a usage example, a column-aligned table), `>>>` lines, fenced blocks, lines
  starting with `|` and lines with a gap of three spaces between words (table rows). A word is
  a whitespace-separated token with a letter or digit in it.
- A timing figure is a measured duration, which goes stale with the next machine (it belongs in
  docs/benchmarks.md). `TIMING` matches: a number with a sub-second unit (`0.9 ms`, `40 µs`;
  parameters here are in seconds, so these only come from a measurement); a number of seconds
  or minutes after a verb of measuring (`took 5 s`, `takes about 2 minutes`); a speed-up
  (`12x faster`, `30 % slower`); a machine a figure was taken on (`on a 2-core machine`).
  Units and limits are not timings: `(s)`, `in seconds`, `dt 0.05 s`, `OT = 10 s`.
"""

from __future__ import annotations

import ast
import inspect
import itertools
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MAX_FUNCTION_LINES = 60
MAX_SENTENCE_WORDS = 40
KNOWN_PACKAGES = {"pronav_core", "pronav_ros", "sim_node"}
"""Packages that must be found: the discovery cannot pass by reading nothing."""

TIMING = re.compile(
    r"""
    \d+(?:\.\d+)?\s*(?:ns|µs|us|ms|milliseconds?|microseconds?)\b
    | \b(?:took|takes?|taking|lasts?|lasted|spends?|spent)\s+(?:about\s+|only\s+|~\s*)?
      \d+(?:\.\d+)?(?:\s*(?:to|-)\s*\d+(?:\.\d+)?)?\s*(?:s|sec|seconds?|min|minutes?)\b
    | \b\d+(?:\.\d+)?\s*(?:x|×|times|%)\s+(?:faster|slower|quicker|the\ speed)\b
    | \b\d+-core\s+(?:\w+\s+)?machine\b
    """,
    re.VERBOSE | re.IGNORECASE,
)
"""A measured duration in prose (the module docstring says what it matches and what not)."""

_SENTENCE_END = re.compile(r"(?<=[.!?])[\"')\]]*\s+")
_ABBREVIATIONS = ("e.g.", "i.e.", "vs.", "cf.", "etc.", "approx.", "eq.", "fig.", "no.")
_INITIAL = re.compile(r"(?:^|\s)[A-Z]\.$")  # "Belkhouche F." ends no sentence
_LIST_ITEM = re.compile(r"^\s*(?:[-*+]|\d+[.)])\s+")
_HEADING_RULE = re.compile(r"^\s*(?:-{3,}|={3,})\s*$")
_TABLE_GAP = re.compile(r"\S {3,}\S")


def product_packages() -> list[str]:
    """The repository's top-level Python packages (pronav_bench too, where it exists)."""
    return sorted(
        path.parent.name
        for path in REPO.glob("*/__init__.py")
        if not path.parent.name.startswith((".", "test"))
    )


def modules(package: str) -> list[Path]:
    return sorted((REPO / package).rglob("*.py"))


def where(path: Path, line: int) -> str:
    return f"{path.relative_to(REPO)}:{line}"


def long_functions(path: Path) -> Iterator[str]:
    """Each function or method of `path` longer than MAX_FUNCTION_LINES, with its length."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            length = (node.end_lineno or node.lineno) - node.lineno + 1
            if length > MAX_FUNCTION_LINES:
                yield f"{where(path, node.lineno)} {node.name}: {length} lines"


def docstrings(path: Path) -> Iterator[tuple[int, str]]:
    """(line, cleaned text) of every docstring in `path`, attributes' included."""
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if not isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        text = ast.get_docstring(node)
        if text is not None:
            yield node.body[0].lineno, text
        if isinstance(node, ast.Module | ast.ClassDef):
            yield from _attribute_docstrings(node.body)


def _attribute_docstrings(body: list[ast.stmt]) -> Iterator[tuple[int, str]]:
    for before, statement in itertools.pairwise(body):
        if (
            isinstance(before, ast.Assign | ast.AnnAssign)
            and isinstance(statement, ast.Expr)
            and isinstance(statement.value, ast.Constant)
            and isinstance(statement.value.value, str)
        ):
            yield statement.lineno, inspect.cleandoc(statement.value.value)


def prose_units(text: str) -> Iterator[str]:
    """The docstring's prose in runs that no sentence crosses: paragraphs and list items."""
    unit: list[str] = []
    item_indent: int | None = None  # where a list item's text starts: its continuation lines
    fenced = False
    for line in text.splitlines():
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        item = _LIST_ITEM.match(line)
        if stripped.startswith("```"):
            fenced = not fenced
            continue
        continues_item = item_indent is not None and indent >= item_indent > 0
        if fenced or (_is_code_or_table(line, indent) and not continues_item and not item):
            yield " ".join(unit)
            unit, item_indent = [], None
            continue
        ends_item = item_indent is not None and stripped and not continues_item
        if not stripped or item or ends_item:  # a line back at the margin ends a list item
            yield " ".join(unit)
            unit, item_indent = [], None
        if item:
            item_indent = item.end()
            stripped = line[item.end() :].strip()
        if stripped:
            unit.append(stripped)
    yield " ".join(unit)


def _is_code_or_table(line: str, indent: int) -> bool:
    """An indented line (code, or a table's continued cell), a table row, or a heading rule."""
    stripped = line.strip()
    return bool(
        indent > 0
        or stripped.startswith((">>>", "|"))
        or _TABLE_GAP.search(stripped)
        or _HEADING_RULE.match(line)
    )


def sentences(text: str) -> Iterator[str]:
    """The docstring's sentences, code and tables left out."""
    for unit in prose_units(text):
        pieces = _SENTENCE_END.split(unit)
        sentence = ""
        for piece in pieces:
            sentence = f"{sentence} {piece}".strip()
            if not sentence.lower().endswith(_ABBREVIATIONS) and not _INITIAL.search(sentence):
                if sentence:
                    yield sentence
                sentence = ""
        if sentence:
            yield sentence


def word_count(sentence: str) -> int:
    return sum(1 for token in sentence.split() if any(c.isalnum() for c in token))


def long_sentences(path: Path) -> Iterator[str]:
    for line, text in docstrings(path):
        for sentence in sentences(text):
            words = word_count(sentence)
            if words > MAX_SENTENCE_WORDS:
                yield f"{where(path, line)} {words} words: {sentence[:70]}..."


def timings(path: Path) -> Iterator[str]:
    for line, text in docstrings(path):
        for match in TIMING.finditer(text):
            yield f"{where(path, line)} {' '.join(match.group().split())!r}"


def report(kind: str, offenders: list[str]) -> str:
    return f"{len(offenders)} {kind}:\n" + "\n".join(offenders)


def test_every_known_package_is_found_beside_setup_py() -> None:
    assert set(product_packages()) >= KNOWN_PACKAGES


@pytest.mark.parametrize("package", product_packages())
def test_no_function_is_longer_than_60_lines(package: str) -> None:
    offenders = [found for path in modules(package) for found in long_functions(path)]
    assert not offenders, report(f"functions over {MAX_FUNCTION_LINES} lines", offenders)


@pytest.mark.parametrize("package", product_packages())
def test_no_docstring_sentence_is_longer_than_40_words(package: str) -> None:
    offenders = [found for path in modules(package) for found in long_sentences(path)]
    assert not offenders, report(f"sentences over {MAX_SENTENCE_WORDS} words", offenders)


@pytest.mark.parametrize("package", product_packages())
def test_no_docstring_carries_a_timing_figure(package: str) -> None:
    offenders = [found for path in modules(package) for found in timings(path)]
    assert not offenders, report("timing figures in docstrings", offenders)


@pytest.mark.parametrize(
    ("text", "timed"),
    [
        ("Packed here they take 0.03 and 0.05 ms.", True),
        ("Publishing a Twist took 0.08 ms.", True),
        ("The first start takes about 5 s.", True),
        ("Loading took 1.4 to 1.8 s.", True),
        ("The kernel is 12x faster than numpy.", True),
        ("Measured on a 2-core development machine.", True),
        ("The step's period (s).", False),
        ("A timeout in seconds, default 2.0 s.", False),
        ("Success within 1.0 m in 100 s, OT = 10 s.", False),
        ("Seconds per engine step (dt 0.05 s).", False),
        ("Two msgs per second.", False),
    ],
)
def test_timing_pattern_flags_measurements_and_not_units(text: str, timed: bool) -> None:
    assert bool(TIMING.search(text)) is timed


def test_sentences_split_at_ends_lists_and_paragraphs_but_not_in_code() -> None:
    text = (
        "One line says what.\n\nThen the detail, e.g. this one. And another!\n"
        "- a list item\n  continued\n- another item\nback at the margin\n\n"
        "An example::\n\n    code is not prose. at all\n\n"
        "| a | table |\nAfter."
    )
    assert list(sentences(text)) == [
        "One line says what.",
        "Then the detail, e.g. this one.",
        "And another!",
        "a list item continued",
        "another item",
        "back at the margin",
        "An example::",
        "After.",
    ]
