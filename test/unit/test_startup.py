"""What does not step the navigator starts without its compiled kernels: numba's import and the
set-up of its compiler cost a node 1.4 to 1.8 s (pronav_core.compiled), which the simulator, the
recorder, the viewer, the `pronav` launchers and `pronav --help` do not need."""

from __future__ import annotations

import subprocess
import sys

import pytest

from pronav_ros.cli import SUBCOMMANDS, build_parser

LIGHT_MODULES = (
    "pronav_ros.simulator_node",
    "pronav_ros.recorder_node",
    "pronav_ros.viewer_node",
    "pronav_ros.cli.launcher",
    "pronav_bench.cli.demo",
    "pronav_ros.controller_params",
)
HEAVY = ("numba", "scipy", "matplotlib")


def imported_after(code: str) -> set[str]:
    """The HEAVY packages in sys.modules after running `code` in a fresh interpreter."""
    probe = f"{code}\nimport sys\nprint(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    finished = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=60, check=True
    )
    return set(finished.stdout.split())


@pytest.mark.parametrize("module", LIGHT_MODULES)
def test_a_module_that_does_not_step_the_navigator_imports_no_kernels(module: str) -> None:
    assert imported_after(f"import {module}") == set()


def test_a_pronav_subcommand_imports_only_its_own_module() -> None:
    code = (
        "from pronav_ros.cli import build_parser\n"
        "build_parser('bag-info').parse_args(['bag-info', 'some_bag'])"
    )
    assert imported_after(code) == set()


def test_pronav_help_lists_every_subcommand_importing_none() -> None:
    code = (
        "import contextlib, io\n"
        "from pronav_ros.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        "    main(['--help'])"
    )
    assert imported_after(code) == set()


@pytest.mark.parametrize("name", list(SUBCOMMANDS))
def test_each_subcommand_listed_is_registered_by_its_module_under_its_name(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_status:
        build_parser(name).parse_args([name, "--help"])
    assert exit_status.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: pronav {name} ")


def test_the_controller_imports_the_kernels_before_it_is_ready() -> None:
    assert "numba" in imported_after("import pronav_ros.controller_node")
