"""`colcon build` of the package into a temporary folder, then each executable resolved exactly as
`ros2 run pronav_ros <exe>` does: the environment of install/setup.bash, the package prefix from
the ament index (ament_index_python.packages.get_package_prefix), then <prefix>/lib/pronav_ros/.

`pronav` is run; the node executables (controller, managed_controller, simulator, recorder,
viewer), checked when setup.py declares them, must be installed there and be executable (their
own tests run them).
"""

from __future__ import annotations

import ast
import configparser
import json
import os
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
COLCON = Path(sys.executable).with_name("colcon")
PACKAGE = "pronav_ros"
NODES = ("controller", "managed_controller", "simulator", "recorder", "viewer")
BUILD_ARTEFACTS = ("build", "install", "log")

pytestmark = pytest.mark.slow  # a colcon build, a few seconds


def declared_console_scripts() -> list[str]:
    """Names of setup.py's console_scripts, read from its source (setup.py is not run)."""
    for node in ast.walk(ast.parse((REPO / "setup.py").read_text())):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values, strict=True):
                if isinstance(key, ast.Constant) and key.value == "console_scripts":
                    assert isinstance(value, ast.List)
                    return [
                        str(ast.literal_eval(item)).split("=")[0].strip() for item in value.elts
                    ]
    raise AssertionError("setup.py declares no console_scripts")


DECLARED = declared_console_scripts()


def repo_artefacts() -> set[Path]:
    """What a build could leave in the source tree: build/, install/, log/, *.egg-info."""
    found = {REPO / name for name in BUILD_ARTEFACTS if (REPO / name).exists()}
    for path in REPO.rglob("*.egg-info"):
        if not {".venv", ".git"} & set(path.relative_to(REPO).parts):
            found.add(path)
    return found


@dataclass(frozen=True)
class Workspace:
    install: Path
    env: dict[str, str]
    artefacts_before: set[Path]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Workspace]:
    root = tmp_path_factory.mktemp("colcon")
    before = repo_artefacts()
    build = subprocess.run(
        [
            str(COLCON),
            "--log-base",
            str(root / "log"),
            "build",
            "--base-paths",
            str(REPO),
            "--build-base",
            str(root / "build"),
            "--install-base",
            str(root / "install"),
        ],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=900,  # the install step compiles the kernels (docs/controller.md)
        check=False,
    )
    assert build.returncode == 0, build.stdout + build.stderr
    base_env = {
        key: value
        for key, value in os.environ.items()
        if key not in ("AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH", "PYTHONPATH")
    }
    sourced = subprocess.run(
        ["bash", "-c", f"source {root / 'install' / 'setup.bash'} && env -0"],
        env=base_env,
        capture_output=True,
        timeout=60,
        check=True,
    )
    env = dict(entry.split("=", 1) for entry in sourced.stdout.decode().split("\0") if entry)
    yield Workspace(root / "install", env, before)


def ros2_run_path(workspace: Workspace, executable: str) -> Path:
    """What `ros2 run pronav_ros <executable>` would execute."""
    query = (
        "from ament_index_python.packages import get_package_prefix; "
        f"print(get_package_prefix({PACKAGE!r}))"
    )
    prefix = subprocess.run(
        [sys.executable, "-c", query],
        env=workspace.env,
        cwd=workspace.install,
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout.strip()
    return Path(prefix) / "lib" / PACKAGE / executable


def test_colcon_build_leaves_nothing_in_the_source_tree(workspace: Workspace) -> None:
    assert repo_artefacts() - workspace.artefacts_before == set()


def test_installed_entry_points_are_those_setup_py_declares(workspace: Workspace) -> None:
    [entry_points] = workspace.install.glob(
        f"{PACKAGE}/lib/python3*/site-packages/{PACKAGE}-*.egg-info/entry_points.txt"
    )
    parser = configparser.ConfigParser()
    parser.read(entry_points)
    assert sorted(parser["console_scripts"]) == sorted(DECLARED)
    assert "pronav" in DECLARED


def test_ament_index_prefix_is_the_temporary_install(workspace: Workspace) -> None:
    path = ros2_run_path(workspace, "pronav")
    assert path == workspace.install / PACKAGE / "lib" / PACKAGE / "pronav"


def test_ros2_run_pronav_help(workspace: Workspace) -> None:
    done = subprocess.run(
        [str(ros2_run_path(workspace, "pronav")), "--help"],
        env=workspace.env,
        cwd=workspace.install,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "predict" in done.stdout and "plan" in done.stdout


def test_ros2_run_pronav_predict_uses_the_installed_package(workspace: Workspace) -> None:
    done = subprocess.run(
        [
            str(ros2_run_path(workspace, "pronav")),
            "predict",
            "--start",
            "20",
            "0",
            "--goal",
            "20",
            "20",
            "--N",
            "3",
            "--a",
            "-1.0471975511965976",
            "--json",
        ],
        env=workspace.env,
        cwd=workspace.install,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["reaches"] is True
    assert result["final_los"] == pytest.approx(0.5235987755982988)
    where = subprocess.run(
        [sys.executable, "-c", "import pronav_core; print(pronav_core.__file__)"],
        env=workspace.env,
        cwd=workspace.install,
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout.strip()
    assert Path(where).is_relative_to(workspace.install)


@pytest.mark.parametrize("executable", DECLARED)
def test_ros2_run_finds_each_declared_executable(workspace: Workspace, executable: str) -> None:
    """pronav and, once setup.py declares them, the nodes: installed and executable."""
    path = ros2_run_path(workspace, executable)
    assert path.is_file() and os.access(path, os.X_OK)


def test_declared_executables_are_known() -> None:
    assert set(DECLARED) <= {"pronav", *NODES}


def test_colcon_installs_the_launch_files_and_the_views_where_ros2_launch_finds_them(
    workspace: Workspace,
) -> None:
    """`ros2 launch pronav_ros FILE` looks in <share>/launch; rviz2 -d and Foxglove take the
    files from <share>/config."""
    share = workspace.install / PACKAGE / "share" / PACKAGE
    shipped = {
        path.relative_to(REPO).as_posix()
        for pattern in ("launch/*.launch.py", "config/*.rviz", "config/*.json", "config/*.yaml")
        for path in REPO.glob(pattern)
    }
    assert {"launch/sim.launch.py", "launch/controller.launch.py", "config/pronav.rviz"} <= shipped
    for relative in shipped:
        assert (share / relative).read_bytes() == (REPO / relative).read_bytes(), relative
