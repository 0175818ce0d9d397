"""A user's mistake on the `pronav` command line: one line on stderr, the documented exit status.

Each subcommand is given a bad argument, a missing file and, where it writes, an output that
clashes with what is there; none may end in a traceback (pronav_ros/cli/__init__.py).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pronav_ros.cli import main

ROOT = Path(__file__).resolve().parents[2]
PRONAV = str(Path(sys.executable).parent / "pronav")
REFERENCE_BAG = "bags/reference/demo"

CASES = {
    "predict, a bad argument": (["predict", "--start", "1", "--goal", "2", "2"], "--start"),
    "predict, start on the goal": (
        ["predict", "--start", "0", "0", "--goal", "0", "0", "--N", "3", "--a", "0"],
        "is the goal",
    ),
    "plan, a bad argument": (["plan", "--start", "0", "0", "--goal", "x", "1"], "--goal"),
    "run, a missing world": (["run", "worlds/nope.yaml"], "worlds/nope.yaml"),
    "run, a bad controller": (["run", "worlds/demo.yaml", "--controller", "x"], "--controller"),
    "run, a bag that exists": (
        ["run", "worlds/demo.yaml", "--bag", REFERENCE_BAG],
        "exists already (--force replaces it)",
    ),
    "bench, a missing suite": (["bench", "--suite", "no/such/suite"], "no/such/suite"),
    "bench, a bad argument": (["bench", "--suite", "paper", "--workers", "x"], "--workers"),
    "replay, a missing bag": (["replay", "bags/nope"], "bags/nope"),
    "plot, a missing bag": (["plot", "bags/nope", "--out", "x.png"], "bags/nope"),
    "plot, a figure under a file": (
        ["plot", REFERENCE_BAG, "--out", "README.md/x.png"],
        "README.md",
    ),
    "bag-info, a missing bag": (["bag-info", "bags/nope"], "bags/nope"),
    "demo, a missing world": (["demo", "worlds/nope.yaml"], "worlds/nope.yaml"),
    "demo, an output under a file": (
        ["demo", "worlds/demo.yaml", "--output", "README.md"],
        "Not a directory",
    ),
    "an unknown subcommand": (["fly"], "invalid choice"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_users_mistake_is_one_line_on_stderr_and_exit_status_2(
    case: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """In process, through the entry point's main (an unexpected exception fails the test)."""
    arguments, named = CASES[case]
    monkeypatch.chdir(ROOT)
    try:
        status = main(arguments)
    except SystemExit as exit_:  # argparse's error
        status = exit_.code
    stderr = capsys.readouterr().err
    assert status == 2, stderr
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    command = arguments[0] if arguments[0] != "fly" else ""
    assert lines[0].startswith(f"pronav {command}".strip()) and named in lines[0], lines[0]


def test_the_console_script_tells_a_mistake_in_one_line_without_a_traceback() -> None:
    finished = subprocess.run(
        [PRONAV, "run", "worlds/nope.yaml"], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert finished.returncode == 2 and finished.stdout == ""
    assert finished.stderr == (
        "pronav run: worlds/nope.yaml: cannot read the world file: No such file or directory\n"
    )


def test_run_with_force_replaces_its_own_bag_and_the_bag_replays(tmp_path: Path) -> None:
    world = tmp_path / "short.yaml"
    world.write_text("goal: {x: 2.0, y: 0.0}\ntimeout: 10.0\n")
    bag = tmp_path / "run"
    for _ in range(2):
        assert main(["run", str(world), "--bag", str(bag), "--force"]) == 0
    assert (bag / "metadata.yaml").is_file() and not (bag / "run").exists()
    assert main(["replay", str(bag)]) == 0


def test_run_with_force_replaces_no_folder_that_is_not_a_bag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "keep.txt").write_text("mine")
    assert main(["run", str(ROOT / "worlds" / "demo.yaml"), "--bag", str(folder), "--force"]) == 2
    assert (
        capsys.readouterr().err
        == f"pronav run: {folder}: not a bag (no metadata.yaml): not replacing it\n"
    )
    assert (folder / "keep.txt").read_text() == "mine"


WITHOUT_DEVELOPMENT = """
import sys
sys.modules["pronav_bench"] = None  # as on a robot: colcon installs pronav_ros alone
from pronav_ros.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("command", ["bench", "run", "demo"])
def test_a_development_subcommand_without_the_development_package_says_what_to_install(
    command: str,
) -> None:
    finished = subprocess.run(
        [sys.executable, "-c", WITHOUT_DEVELOPMENT, command, "--help"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert finished.returncode == 2 and finished.stdout == ""
    assert finished.stderr.splitlines() == [
        f"pronav {command}: it is in the development package pronav_bench, which this install "
        "has not: run `make venv` in the source tree, or `pip install -e pronav_bench` there"
    ]


def test_the_robots_subcommands_run_without_the_development_package() -> None:
    finished = subprocess.run(
        [sys.executable, "-c", WITHOUT_DEVELOPMENT, "bag-info", REFERENCE_BAG],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert finished.returncode == 0, finished.stderr
    assert "outcome:   success" in finished.stdout
