"""Nothing under pronav_core may import rclpy or a ROS message package, directly or not.

Two checks: every pronav_core module is imported in a fresh interpreter and sys.modules is
inspected afterwards (catches indirect imports), and every file's import statements (also
`importlib.import_module("...")` and `__import__("...")` with a literal) are scanned
statically (catches imports inside functions that the first check does not execute).
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pronav_core

CORE = Path(pronav_core.__file__).resolve().parent
ROS_PACKAGES = (
    "rclpy",
    "rcl",
    "rmw",
    "rosidl",
    "builtin_interfaces",
    "rcl_interfaces",
    "unique_identifier_msgs",
    "ament_index_python",
    "launch",
    "launch_ros",
    "tf2_ros",
)
ROS_SUFFIXES = ("_msgs", "_srvs", "_interfaces")

IMPORT_ALL = """
import importlib, json, pkgutil, sys
import pronav_core
names = ["pronav_core"] + [m.name for m in pkgutil.walk_packages(pronav_core.__path__,
                                                                  "pronav_core.")]
for name in names:
    importlib.import_module(name)
print(json.dumps({"imported": names, "modules": sorted(sys.modules)}))
"""


def is_ros(module: str) -> bool:
    top = module.split(".")[0]
    return top in ROS_PACKAGES or top.startswith("rosidl_") or top.endswith(ROS_SUFFIXES)


def static_imports(source: str) -> set[str]:
    """Absolute module names a Python source imports (statements and literal dynamic imports)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
        elif (
            isinstance(node, ast.Call)
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
            and (
                (isinstance(node.func, ast.Attribute) and node.func.attr == "import_module")
                or (isinstance(node.func, ast.Name) and node.func.id == "__import__")
            )
        ):
            names.add(node.args[0].value)
    return names


def test_the_checks_recognise_ros_imports() -> None:
    source = (
        "import numpy\nfrom geometry_msgs.msg import Twist\n"
        "def f():\n    import rclpy.node\n    importlib.import_module('std_srvs.srv')\n"
    )
    assert {name for name in static_imports(source) if is_ros(name)} == {
        "geometry_msgs.msg",
        "rclpy.node",
        "std_srvs.srv",
    }
    assert not is_ros("numpy") and not is_ros("pronav_core.paper.obstacles") and not is_ros("scipy")


def test_importing_every_core_module_loads_no_ros_module() -> None:
    done = subprocess.run(
        [sys.executable, "-c", IMPORT_ALL],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=CORE.parent,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert "pronav_core.paper.closed_form" in report["imported"]
    assert [name for name in report["modules"] if is_ros(name)] == []


def test_no_core_source_imports_ros() -> None:
    offenders = {}
    files = sorted(CORE.rglob("*.py"))
    assert CORE / "paper" / "closed_form.py" in files
    for path in files:
        ros = sorted(name for name in static_imports(path.read_text()) if is_ros(name))
        if ros:
            offenders[str(path.relative_to(CORE.parent))] = ros
    assert offenders == {}
