"""The docs' commands (test/helpers/docs_commands.py): found, marked, and run where ROS-free.

The pages whose commands start nodes over DDS run in test/ros/test_docs_commands.py.
"""

from __future__ import annotations

import argparse
import dataclasses
import re
from pathlib import Path

import pytest
from docs_commands import (
    PAGES,
    ROOT,
    check_shown_output,
    page_commands,
    run_command,
    scratch_folder,
)

from pronav_ros.cli import SUBCOMMANDS, build_parser

ROS_FREE_PAGES = [page for page in PAGES if not any(doc.live for doc in page_commands(page))]


def test_every_command_not_run_says_why_and_the_list_stays_short() -> None:
    skipped = [doc for page in PAGES for doc in page_commands(page) if doc.skip is not None]
    assert all(len(doc.skip or "") >= 10 for doc in skipped), [str(doc) for doc in skipped]
    run = sum(doc.skip is None for page in PAGES for doc in page_commands(page))
    assert run > len(skipped) / 2, [str(doc) for doc in skipped]


def test_the_docs_commands_are_found_with_their_markers() -> None:
    cli = page_commands("docs/cli.md")
    failing = next(doc for doc in cli if doc.exit_status == 1)
    assert failing.command.startswith("pronav plan --start 50 0 --goal 50 50 --through 50 -10")
    assert not any(doc.command.startswith("pronav demo:") for doc in cli)
    readme = page_commands("README.md")
    assert readme[0].command == "make demo" and readme[0].live
    assert any(doc.synopsis for doc in cli)


@pytest.mark.parametrize("page", ROS_FREE_PAGES)
def test_each_command_of_a_page_runs_without_a_traceback_and_with_its_documented_status(
    page: str, tmp_path: Path
) -> None:
    folder = scratch_folder(tmp_path)
    for doc in page_commands(page):
        if doc.skip is None:
            run_command(doc, folder)


MEASURED = re.compile(
    r"(\d+(?:\.\d+)?)\s?(?:%|ms\b|x\b|MB\b|times\b)|score (\d\.\d+)|\((\d\.\d{3})\)"
)
"""A measured figure in prose: a rate, a time, a factor, a size or a score."""


def _rounds_to(shown: str, numbers: set[str]) -> bool:
    decimals = len(shown.partition(".")[2])
    return any(f"{float(number):.{decimals}f}" == shown for number in numbers)


def test_the_readme_figures_are_those_of_the_generated_benchmarks_page() -> None:
    """README's Figures quote docs/benchmarks.md (written from docs/bench/*.json by
    pronav_bench.docs) and the soak's table in docs/reliability.md: a new run that changes
    a figure fails here until the README says it too."""
    readme = (ROOT / "README.md").read_text()
    figures = readme[readme.index("## Figures") : readme.index("## Documentation")]
    pages = (ROOT / "docs" / "benchmarks.md").read_text() + (
        ROOT / "docs" / "reliability.md"
    ).read_text()
    numbers = set(re.findall(r"\d+(?:\.\d+)?", pages))
    shown = [
        next(group for group in match.groups() if group) for match in MEASURED.finditer(figures)
    ]
    assert len(shown) > 20
    assert [value for value in shown if not _rounds_to(value, numbers)] == []
    assert not re.search(r"20\d\d-\d\d-\d\d", figures), "a dated measurement"


def test_every_option_of_every_subcommand_is_on_the_cli_or_bags_page() -> None:
    page = (ROOT / "docs" / "cli.md").read_text() + (ROOT / "docs" / "bags.md").read_text()
    for command in SUBCOMMANDS:
        parser = build_parser(command)
        subparsers = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        options = {
            option
            for action in subparsers.choices[command]._actions
            for option in action.option_strings
            if option.startswith("--") and option != "--help"
        }
        missing = sorted(option for option in options if f"{option}" not in page)
        assert missing == [], f"pronav {command}: {missing}"


def test_every_world_file_is_named_on_the_simulator_page_and_every_reference_bag_on_bags() -> None:
    simulator = (ROOT / "docs" / "simulator.md").read_text()
    missing = [w.stem for w in (ROOT / "worlds").glob("*.yaml") if f"`{w.stem}`" not in simulator]
    assert missing == []
    makefile = (ROOT / "Makefile").read_text()
    runs = re.search(r"^REFERENCE_RUNS \?= (.*)$", makefile, re.MULTILINE)
    assert runs is not None
    bags = (ROOT / "docs" / "bags.md").read_text()
    names = [
        run
        if ":" not in run
        else f"{run.split(':')[0]}-{run.split(':')[1].removeprefix('pronav-')}"
        for run in runs.group(1).split()
    ]
    assert [name for name in names if f"`{name}`" not in bags] == []
    assert {path.name for path in (ROOT / "bags" / "reference").iterdir()} == set(names)


def test_an_output_shown_under_a_command_must_be_what_it_prints() -> None:
    predict = next(doc for doc in page_commands("docs/cli.md") if doc.shown)
    printed = '{"path_length": 33.93736754107378, "x0": 2.094392653589793}'
    wrong = dataclasses.replace(predict, shown=('"path_length": 33.937, "x0": 2.0945',))
    check_shown_output(dataclasses.replace(predict, shown=('"path_length": 33.937',)), printed)
    with pytest.raises(AssertionError, match=r"the page shows 2\.0945"):
        check_shown_output(wrong, printed)
