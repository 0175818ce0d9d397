"""What does not step the navigator starts without its compiled kernels: numba's import and the
set-up of its compiler cost a node 1.4 to 1.8 s (pronav_core.compiled), which the simulator, the
recorder, the viewer and the `pronav` launchers do not need."""

from __future__ import annotations

import subprocess
import sys

import pytest

LIGHT_MODULES = (
    "pronav_ros.simulator_node",
    "pronav_ros.recorder_node",
    "pronav_ros.viewer_node",
    "pronav_ros.cli.launcher",
    "pronav_ros.cli.demo",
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


def test_the_controller_imports_the_kernels_before_it_is_ready() -> None:
    assert "numba" in imported_after("import pronav_ros.controller_node")
