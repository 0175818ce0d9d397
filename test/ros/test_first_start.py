"""The controller's first start after a fresh `colcon build`: its kernels come compiled.

A workspace of its own is built with colcon (pronav_bench.startup, as `pronav bench --perf
startup` builds one); the installed controller, started as `ros2 run` starts it, answers a goal.
The bar (5 s to the first command, 2.5 s on the second start) is the benchmark's, on an idle
machine (docs/benchmarks.md); here the bound is generous, the times are printed, and what makes
the start fast is checked on its own: the first start compiles no kernel (the install's numba
cache is not written to); and nothing is published before the goal.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from pronav_bench.startup import (
    colcon_build,
    ros2_run_path,
    sourced_environment,
    time_to_first_command,
)
from pronav_core.compiled import KERNEL_MODULES

REPO = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.dds, pytest.mark.slow, pytest.mark.wall_clock]

GENEROUS_BOUND_S = 20.0
"""Exec -> first command on a loaded CI machine: below what a start that compiles the kernels
takes (docs/controller.md, First start)."""


@dataclass(frozen=True)
class Built:
    install: Path
    build_s: float


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Built]:
    root = tmp_path_factory.mktemp("first_start")
    install, build_s = colcon_build(root)
    yield Built(install, build_s)


def kernel_cache(install: Path) -> dict[Path, int]:
    """numba's index and code files in the installed package, with their mtimes (ns)."""
    [site] = install.glob("pronav_ros/lib/python3*/site-packages")
    return {
        path: path.stat().st_mtime_ns
        for pattern in ("*.nbi", "*.nbc")
        for path in (site / "pronav_core").rglob(pattern)
    }


def test_colcon_build_leaves_every_kernel_compiled_in_the_install(built: Built) -> None:
    sources = [(REPO / f"{name.replace('.', '/')}.py").read_text() for name in KERNEL_MODULES]
    # a kernel's steps are compiled (and cached) on their own as well as inlined into it
    declared = sum(text.count("\n@kernel(") + text.count("\n@kernel_step(") for text in sources)
    indexes = [path for path in kernel_cache(built.install) if path.suffix == ".nbi"]
    assert len(indexes) == declared


def test_the_install_holds_the_robots_packages_and_none_of_the_development_one(
    built: Built,
) -> None:
    [site] = built.install.glob("pronav_ros/lib/python3*/site-packages")
    installed = {path.name for path in site.iterdir() if (path / "__init__.py").is_file()}
    assert installed == {"pronav_core", "pronav_ros", "sim_node"}
    share = built.install / "pronav_ros" / "share" / "pronav_ros"
    assert (share / "worlds" / "demo.yaml").is_file()
    assert not (share / "worlds" / "barn").exists() and not (share / "worlds" / "dynabarn").exists()
    sources = [path.name for path in site.rglob("*.py")]
    assert "runner.py" not in sources and "page.py" not in sources


def test_first_and_second_start_answer_a_goal_without_compiling(
    built: Built, dds_domain: int, dds_env: dict[str, str]
) -> None:
    env = sourced_environment(built.install, dds_env)
    controller = [str(ros2_run_path(env, "controller"))]
    before = kernel_cache(built.install)
    first = time_to_first_command(controller, env, dds_domain)
    second = time_to_first_command(controller, env, dds_domain)
    print(
        f"colcon build {built.build_s:.1f} s; first command after exec: first start "
        f"{first['first_command_s']:.2f} s, second {second['first_command_s']:.2f} s "
        f"(subscribed after {first['subscribed_s']:.2f} s and {second['subscribed_s']:.2f} s)"
    )
    assert kernel_cache(built.install) == before  # nothing compiled, nothing re-cached
    for start in (first, second):
        assert start["before_goal"] == 0  # nothing published before it could compute
        v, w = start["first_command"]
        assert v > 0.0 and w > 0.0  # towards the goal at (3, 1), on its left
        assert start["first_command_s"] < GENEROUS_BOUND_S
