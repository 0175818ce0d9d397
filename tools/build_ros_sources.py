"""Build ROS 2 Jazzy's tf2 and launch from ../shared/vendor into a virtual environment.

Usage: `python tools/build_ros_sources.py VENV [--requirements FILE]` (the Makefile's `venv`
target runs it; FILE: the pinned requirements VENV was made from, requirements.txt by default).

Where the OS already gives tf2_ros, launch and launch_ros (ROS 2 Jazzy's setup.bash sourced on a
robot), nothing is done. Otherwise tf2, tf2_msgs, tf2_py, tf2_ros_py and composition_interfaces
are built with colcon and installed merged into the venv's own prefix, beside the ROS wheels, and
launch and launch_ros are pip-installed from their sources: the venv's Python then finds them
with no setup.bash, as it finds rclpy (the ROS wheels' start-up puts the venv's lib/ on the
library path). A stamp keyed by the sources and the requirements skips a build already done
(remove VENV/.ros-sources to force one). When neither the OS nor the sources and tools are
there, it exits with status 1 and a message naming what is missing.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VENDOR = ROOT.parent / "shared" / "vendor"
REQUIREMENTS = ROOT / "requirements-build.txt"
# tarball -> the colcon packages in it (built with colcon) or the folders pip installs
TARBALLS = {
    "geometry2-jazzy-tf2.tar.gz": ["tf2", "tf2_msgs", "tf2_py", "tf2_ros_py"],
    "rcl_interfaces-jazzy-composition.tar.gz": ["composition_interfaces"],
    "launch-jazzy.tar.gz": [],
    "launch_ros-jazzy.tar.gz": [],
}
COLCON_PACKAGES = [name for names in TARBALLS.values() for name in names]
PIP_FOLDERS = ["launch/launch", "launch_ros/launch_ros"]
MODULES = ("tf2_ros", "tf2_py", "tf2_msgs", "launch", "launch_ros")
# The ROS wheels' CMake exports name the include folders of the machine that built them.
BUILDER_PYTHON_INCLUDE = re.compile(r"/opt/python/cp3\d+-cp3\d+/include/python3\.\d+")
BUILDER_NUMPY_INCLUDE = re.compile(
    r"/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/_core/include"
)


class BuildError(RuntimeError):
    """Neither the OS nor the vendored sources give tf2 and launch, or the build failed."""


def from_the_os(venv: Path) -> list[str]:
    """The modules importable from outside the venv (the OS's ROS 2, through PYTHONPATH)."""
    found = []
    for name in MODULES:
        spec = importlib.util.find_spec(name)
        origin = spec.origin if spec is not None else None
        if origin is not None and not Path(origin).resolve().is_relative_to(venv.resolve()):
            found.append(name)
    return found


def stamp_key(requirements: Path) -> str:
    """A hash of the tarballs and the pinned requirements (the wheels built against)."""
    digest = hashlib.sha256()
    files = [VENDOR / name for name in TARBALLS]
    files += [REQUIREMENTS, requirements]
    for path in files:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def missing_tools() -> list[str]:
    """What the build needs and this machine lacks, each named for a user."""
    missing = [f"{VENDOR / name}" for name in TARBALLS if not (VENDOR / name).is_file()]
    compiler = os.environ.get("CXX", "c++")
    if shutil.which(compiler) is None:
        missing.append(f"a C++ compiler ({compiler}; e.g. apt install g++)")
    if shutil.which("cmake") is None:
        missing.append("cmake (e.g. apt install cmake)")
    if not (Path(sysconfig.get_paths()["include"]) / "Python.h").is_file():
        missing.append(f"Python's C headers ({sysconfig.get_paths()['include']}; python3-dev)")
    return missing


def fix_cmake_exports(venv: Path) -> int:
    """Point the wheels' CMake exports at this machine's Python and numpy headers."""
    import numpy  # the venv's; only the build needs it

    python_include = sysconfig.get_paths()["include"]
    numpy_include = numpy.get_include()
    fixed = 0
    for path in sorted((venv / "share").glob("*/cmake/*.cmake")):
        text = path.read_text()
        new = BUILDER_NUMPY_INCLUDE.sub(numpy_include, text)
        new = BUILDER_PYTHON_INCLUDE.sub(python_include, new)
        if new != text:
            path.write_text(new)
            fixed += 1
    return fixed


def run(command: list[str], log: Path, env: dict[str, str] | None = None) -> None:
    """Run a build step with its output in `log`; on failure, its tail and the log's path."""
    with log.open("w") as out:
        result = subprocess.run(command, stdout=out, stderr=subprocess.STDOUT, env=env)
    if result.returncode != 0:
        tail = "\n".join(log.read_text().splitlines()[-30:])
        raise BuildError(f"{' '.join(command[:3])} ... failed (log: {log}):\n{tail}")


def build(venv: Path, work: Path) -> None:
    """Extract the sources, build and install them into the venv."""
    python = str(venv / "bin" / "python")
    if work.exists():
        shutil.rmtree(work)
    source = work / "src"
    source.mkdir(parents=True)
    for name in TARBALLS:
        with tarfile.open(VENDOR / name) as tar:
            tar.extractall(source, filter="data")
    pip = [python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    run([*pip, "-r", str(REQUIREMENTS)], work / "pip-build-tools.log")
    print(f"build_ros_sources: fixed {fix_cmake_exports(venv)} CMake exports of the ROS wheels")
    env = os.environ | {
        "CMAKE_PREFIX_PATH": str(venv),
        "AMENT_PREFIX_PATH": str(venv),
        "MAKEFLAGS": f"-j{os.cpu_count() or 1}",
    }
    colcon = [
        str(venv / "bin" / "colcon"),
        "--log-base",
        str(work / "log"),
        "build",
        "--base-paths",
        str(source),
        "--build-base",
        str(work / "build"),
        "--install-base",
        str(venv),
        "--merge-install",
        "--packages-select",
        *COLCON_PACKAGES,
        "--cmake-args",
        "-DBUILD_TESTING=OFF",
        f"-DPython3_EXECUTABLE={python}",
        "-DCMAKE_BUILD_TYPE=Release",
    ]
    run(colcon, work / "colcon.log", env)
    folders = [str(source / folder) for folder in PIP_FOLDERS]
    run([*pip, "--no-deps", "--no-build-isolation", *folders], work / "pip-launch.log")
    shutil.rmtree(source)
    shutil.rmtree(work / "build")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("venv", type=Path, help="the virtual environment to install into")
    parser.add_argument(
        "--requirements",
        type=Path,
        default=ROOT / "requirements.txt",
        help="the pinned requirements the venv was made from (part of the stamp's key)",
    )
    arguments = parser.parse_args()
    venv = arguments.venv.absolute()
    python = venv / "bin" / "python"
    if Path(sys.prefix).resolve() != venv.resolve():
        # the venv's own interpreter tells what it can import, and builds against its headers
        os.execv(python, [str(python), *sys.argv])
    os_modules = from_the_os(venv)
    if len(os_modules) == len(MODULES):
        print("build_ros_sources: tf2_ros and launch come from the OS; nothing to build")
        return 0
    stamp = venv / ".ros-sources"
    missing = missing_tools()
    key = (
        ""
        if any(not (VENDOR / name).is_file() for name in TARBALLS)
        else stamp_key(arguments.requirements)
    )
    if key and stamp.is_file() and stamp.read_text().strip() == key:
        return 0
    if missing:
        print(
            "make venv: ROS 2 Jazzy's tf2_ros and launch_ros are not importable"
            + (f" (the OS gives only {', '.join(os_modules)})" if os_modules else "")
            + " and cannot be built here. Either source ROS 2 Jazzy with them installed"
            + " (apt install ros-jazzy-tf2-ros-py ros-jazzy-launch-ros), or provide: "
            + "; ".join(missing),
            file=sys.stderr,
        )
        return 1
    start = time.monotonic()
    print(f"build_ros_sources: building {', '.join(COLCON_PACKAGES)}, launch, launch_ros")
    try:
        build(venv, venv / "ros-build")
    except BuildError as error:
        print(f"build_ros_sources: {error}", file=sys.stderr)
        return 1
    stamp.write_text(key + "\n")
    print(f"build_ros_sources: done in {time.monotonic() - start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
