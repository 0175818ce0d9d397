"""ament_python package pronav_ros: nodes, numerics (pronav_core) and simulator (sim_node).

What a robot runs, and nothing more: the benchmarks, their BARN and DynaBARN data and the pages
are the development package pronav_bench (its own pyproject.toml), which this leaves out.
"""

import os
import subprocess
import sys
from glob import glob
from pathlib import Path

from setuptools import find_packages, setup
from setuptools.command.install import install

PACKAGE = "pronav_ros"
COMPILE_KERNELS = """
import compileall
import sys
from pathlib import Path
from pronav_core.compiled import compile_all
for package in ("pronav_core", "pronav_ros", "sim_node"):
    compileall.compile_dir(Path(sys.argv[1]) / package, quiet=1)
files = compile_all()
outside = [f for f in files if not Path(f).resolve().is_relative_to(Path(sys.argv[1]).resolve())]
sys.exit(f"kernels imported from outside the install: {outside}" if outside else 0)
"""


class InstallWithKernels(install):
    """install (as colcon build runs it), then the installed package's bytecode (also where
    PYTHONDONTWRITEBYTECODE turns install_lib's off) and the navigator's numba kernels compiled
    into its caches, so that a node's first start loads them instead of compiling them
    (docs/controller.md, "First start"). A failure is a warning: the first start then compiles
    the kernels, as without this step."""

    def run(self) -> None:
        super().run()
        if os.environ.get("PRONAV_SKIP_KERNEL_CACHE"):
            return
        site = str(Path(self.install_lib))
        path = os.pathsep.join(filter(None, [site, os.environ.get("PYTHONPATH")]))
        print(f"compiling the navigator's kernels into {site}", flush=True)
        done = subprocess.run(
            [sys.executable, "-c", COMPILE_KERNELS, site],
            env={**os.environ, "PYTHONPATH": path},
            cwd=site,  # the interpreter's first path entry: not the source tree
            capture_output=True,
            text=True,
            check=False,
        )
        if done.returncode != 0:
            print(
                f"warning: the kernels were not compiled at install ({done.stderr.strip()}); "
                "the first start compiles them",
                file=sys.stderr,
            )


setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(
        include=[
            "pronav_ros",
            "pronav_ros.*",
            "pronav_core",
            "pronav_core.*",
            "sim_node",
            "sim_node.*",
        ]
    ),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (
            f"share/{PACKAGE}/config",
            glob("config/*.yaml") + glob("config/*.rviz") + glob("config/*.json"),
        ),
        (f"share/{PACKAGE}/config/robots", glob("config/robots/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/worlds", glob("worlds/*.yaml")),
        (f"share/{PACKAGE}/worlds/robots", glob("worlds/robots/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="pronav_ros maintainers",
    maintainer_email="maintainers@pronav-ros.org",
    description="Proportional navigation for wheeled mobile robots on ROS 2 Jazzy",
    license="Apache-2.0",
    cmdclass={"install": InstallWithKernels},
    entry_points={
        "console_scripts": [
            "pronav = pronav_ros.cli:main",
            "recorder = pronav_ros.recorder_node:main",
            "controller = pronav_ros.controller_node:main",
            "managed_controller = pronav_ros.managed_controller_node:main",
            "simulator = pronav_ros.simulator_node:main",
            "viewer = pronav_ros.viewer_node:main",
        ],
    },
)
