"""tools/build_ros_sources.py, the step of `make venv` that gives tf2 and launch: with neither
the OS's nor the tools to build them, one message names what is missing."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "tools" / "build_ros_sources.py"


def from_the_venv(name: str) -> bool:
    spec = importlib.util.find_spec(name)
    assert spec is not None and spec.origin is not None, f"{name} is not importable"
    return Path(spec.origin).resolve().is_relative_to(Path(sys.prefix).resolve())


def test_without_a_compiler_and_cmake_the_build_stops_naming_them(tmp_path: Path) -> None:
    # requirements of its own: the stamp of the venv's build does not match, a build is due
    requirements = tmp_path / "requirements.txt"
    requirements.write_text("numpy==0.0.0\n")
    env = dict(os.environ, PATH=str(tmp_path))  # no c++, no cmake
    env.pop("CXX", None)
    done = subprocess.run(
        [sys.executable, str(SCRIPT), sys.prefix, "--requirements", str(requirements)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    if not from_the_venv("tf2_ros"):  # a robot's ROS 2: nothing to build
        assert done.returncode == 0 and "come from the OS" in done.stdout, done.stderr
        return
    assert done.returncode == 1, done.stdout + done.stderr
    [message] = done.stderr.splitlines()
    assert message.startswith("make venv: ROS 2 Jazzy's tf2_ros and launch_ros are not importable")
    assert "a C++ compiler (c++" in message and "cmake" in message
    assert not (Path(sys.prefix) / "ros-build" / "src").exists()  # nothing was started
