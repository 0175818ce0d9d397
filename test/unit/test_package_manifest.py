"""package.xml names every ROS package the code and the launch files import, so that rosdep
installs them on a robot: a module is a ROS package's when the ament index lists it (the
venv's, or those on AMENT_PREFIX_PATH)."""

from __future__ import annotations

import ast
import os
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("pronav_core", "pronav_ros", "sim_node", "launch")
# a Python module -> the ROS package that installs it, where the names differ
PROVIDED_BY = {"tf2_ros": "tf2_ros_py"}


def registered_packages() -> set[str]:
    prefixes = [*os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep), sys.prefix]
    found: set[str] = set()
    for prefix in filter(None, prefixes):
        index = Path(prefix) / "share" / "ament_index" / "resource_index" / "packages"
        if index.is_dir():
            found.update(path.name for path in index.iterdir())
    return found


def imported_modules() -> set[str]:
    """The top-level names of every module the package's sources import."""
    modules = set()
    for folder in SOURCES:
        for path in (ROOT / folder).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
                if isinstance(node, ast.Import):
                    modules.update(alias.name.split(".")[0] for alias in node.names)
                elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                    modules.add(node.module.split(".")[0])
    return modules


def exec_depends() -> set[str]:
    tree = ElementTree.parse(ROOT / "package.xml")
    return {element.text or "" for element in tree.getroot().iter("exec_depend")}


def test_the_ament_index_lists_the_ros_packages_of_the_environment() -> None:
    assert {"rclpy", "geometry_msgs", "tf2_ros_py", "tf2_msgs", "launch", "launch_ros"} <= (
        registered_packages()
    )


def test_package_xml_names_every_ros_package_the_sources_import() -> None:
    registered = registered_packages()
    ros_packages = {PROVIDED_BY.get(module, module) for module in imported_modules()}
    needed = (ros_packages & registered) - {"pronav_ros"}
    assert "launch_ros" in needed  # the launch files are read
    assert needed - exec_depends() == set()
