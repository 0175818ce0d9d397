"""The launch files, checked without ROS 2's `launch` (not on the package index used here).

Each file of launch/ is read as Python source (ast): it must parse, start only executables that
setup.py installs, name only package files that setup.py installs, import from this package
only names that exist, and declare exactly the arguments (with their defaults) that its table
in docs/launch.md lists. docs/launch.md also says how the files were run for real.
"""

from __future__ import annotations

import ast
import glob
import importlib
import re
from pathlib import Path

import pytest

from pronav_ros.cli.launcher import LauncherError, parameters_in_file
from pronav_ros.controller_params import controller_parameter_specs

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "pronav_ros"
SHARE = f"share/{PACKAGE}"
LAUNCH_FILES = sorted((ROOT / "launch").glob("*.launch.py"))
ARGUMENT_ROW = re.compile(r"^\| `(?P<name>\w+)` \| `(?P<default>[^`]*)` \|")


def setup_call() -> ast.Call:
    for node in ast.walk(ast.parse((ROOT / "setup.py").read_text())):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "setup":
            return node
    raise AssertionError("setup.py calls no setup()")


def setup_keyword(name: str) -> ast.expr:
    [value] = [keyword.value for keyword in setup_call().keywords if keyword.arg == name]
    return value


def text_of(node: ast.expr, constants: dict[str, str]) -> str:
    """A string constant, a module-level name bound to one, or an f-string of those."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.Name) and node.id in constants:
        return constants[node.id]
    if isinstance(node, ast.JoinedStr):
        return "".join(
            text_of(part.value if isinstance(part, ast.FormattedValue) else part, constants)
            for part in node.values
        )
    raise AssertionError(f"not a constant string: {ast.unparse(node)}")


def module_constants(tree: ast.Module) -> dict[str, str]:
    return {
        target.id: node.value.value
        for node in tree.body
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant)
        for target in node.targets
        if isinstance(target, ast.Name) and isinstance(node.value.value, str)
    }


SETUP_CONSTANTS = module_constants(ast.parse((ROOT / "setup.py").read_text()))


def source_files(node: ast.expr) -> list[str]:
    """The files a data_files entry lists: literals, glob("pattern") calls and their sums."""
    if isinstance(node, ast.List):
        return [text_of(item, SETUP_CONSTANTS) for item in node.elts]
    if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "glob":
        return sorted(glob.glob(text_of(node.args[0], SETUP_CONSTANTS), root_dir=ROOT))
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return source_files(node.left) + source_files(node.right)
    raise AssertionError(f"unread data_files entry: {ast.unparse(node)}")


def installed_share_files() -> set[str]:
    """Paths relative to share/pronav_ros of every file setup.py's data_files installs."""
    installed = set()
    entries = setup_keyword("data_files")
    assert isinstance(entries, ast.List)
    for entry in entries.elts:
        assert isinstance(entry, ast.Tuple)
        destination = text_of(entry.elts[0], SETUP_CONSTANTS)
        for source in source_files(entry.elts[1]):
            if destination == SHARE or destination.startswith(SHARE + "/"):
                folder = destination[len(SHARE) :].strip("/")
                installed.add(f"{folder}/{Path(source).name}".strip("/"))
    return installed


def console_scripts() -> set[str]:
    entry_points = setup_keyword("entry_points")
    assert isinstance(entry_points, ast.Dict)
    [scripts] = [
        value
        for key, value in zip(entry_points.keys, entry_points.values, strict=True)
        if isinstance(key, ast.Constant) and key.value == "console_scripts"
    ]
    assert isinstance(scripts, ast.List)
    return {text_of(item, {}).split("=")[0].strip() for item in scripts.elts}


def call_name(node: ast.Call) -> str | None:
    func = node.func
    return func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)


def keyword(node: ast.Call, name: str) -> ast.expr | None:
    return next((item.value for item in node.keywords if item.arg == name), None)


class LaunchFile:
    """What a launch file's source says: executables, package files, arguments, imports."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.tree = ast.parse(path.read_text(), filename=str(path))
        self.constants = module_constants(self.tree)
        self.calls = [node for node in ast.walk(self.tree) if isinstance(node, ast.Call)]

    def executables(self) -> set[str]:
        """Every string an `executable=` of a Node of this package can take."""
        found = set()
        for call in self.calls:
            package, executable = keyword(call, "package"), keyword(call, "executable")
            if call_name(call) != "Node" or package is None or executable is None:
                continue
            assert text_of(package, self.constants) == PACKAGE
            found.update(
                node.value
                for node in ast.walk(executable)
                if isinstance(node, ast.Constant) and isinstance(node.value, str)
            )
        return found

    def share_path(self, call: ast.Call) -> str | None:
        """`PathJoinSubstitution([FindPackageShare(PACKAGE), "a", "b"])` -> "a/b"."""
        if call_name(call) != "PathJoinSubstitution":
            return None
        [parts] = call.args
        assert isinstance(parts, ast.List)
        first = parts.elts[0]
        if not (isinstance(first, ast.Call) and call_name(first) == "FindPackageShare"):
            return None
        assert text_of(first.args[0], self.constants) == PACKAGE
        return "/".join(text_of(part, self.constants) for part in parts.elts[1:])

    def share_files(self) -> set[str]:
        return {path for call in self.calls if (path := self.share_path(call)) is not None}

    def arguments(self) -> dict[str, str]:
        """Declared argument -> default as docs/launch.md writes it (<share>/... for a file
        of the package)."""
        declared = {}
        for call in self.calls:
            if call_name(call) != "DeclareLaunchArgument":
                continue
            name = text_of(call.args[0], self.constants)
            default = keyword(call, "default_value")
            assert default is not None, f"{name} has no default"
            share = self.share_path(default) if isinstance(default, ast.Call) else None
            declared[name] = (
                f"<share>/{share}" if share is not None else text_of(default, self.constants)
            )
        return declared

    def own_imports(self) -> list[tuple[str, str]]:
        """(module, name) of every `from pronav_ros... / sim_node... import name`."""
        return [
            (node.module, alias.name)
            for node in ast.walk(self.tree)
            if isinstance(node, ast.ImportFrom)
            and node.module
            and node.module.split(".")[0] in ("pronav_ros", "pronav_core", "sim_node")
            for alias in node.names
        ]


def documented_arguments(file_name: str) -> dict[str, str]:
    text = (ROOT / "docs" / "launch.md").read_text()
    [section] = [part for part in text.split("\n## ")[1:] if part.startswith(f"`{file_name}`")]
    rows = [ARGUMENT_ROW.match(line) for line in section.splitlines()]
    return {row["name"]: row["default"] for row in rows if row}


def test_the_package_ships_the_sim_and_controller_launch_files() -> None:
    assert [path.name for path in LAUNCH_FILES] == ["controller.launch.py", "sim.launch.py"]


def test_setup_py_installs_every_launch_file_to_share_launch() -> None:
    installed = installed_share_files()
    for path in LAUNCH_FILES:
        assert f"launch/{path.name}" in installed


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda path: path.name)
def test_a_launch_file_starts_only_executables_setup_py_installs(path: Path) -> None:
    executables = LaunchFile(path).executables()
    assert executables, f"{path.name} starts no node"
    assert executables <= console_scripts()


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda path: path.name)
def test_a_launch_file_names_only_files_the_package_installs(path: Path) -> None:
    files = LaunchFile(path).share_files()
    assert files, f"{path.name} names no package file"
    assert files <= installed_share_files()


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda path: path.name)
def test_a_launch_file_imports_from_the_package_only_names_that_exist(path: Path) -> None:
    for module, name in LaunchFile(path).own_imports():
        assert hasattr(importlib.import_module(module), name), f"{module}.{name}"


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda path: path.name)
def test_a_launch_file_declares_exactly_the_arguments_docs_launch_md_lists(path: Path) -> None:
    assert LaunchFile(path).arguments() == documented_arguments(path.name)


def test_parameters_in_file_takes_the_node_under_any_namespace_and_the_wildcard(
    tmp_path: Path,
) -> None:
    path = tmp_path / "params.yaml"
    path.write_text(
        "/**:\n  ros__parameters: {use_sim_time: true, linear_speed: 0.3}\n"
        "/robot1/pronav_controller:\n  ros__parameters: {linear_speed: 0.4}\n"
        "pronav_simulator:\n  ros__parameters: {step_rate: 50.0}\n"
    )
    assert parameters_in_file(path, "pronav_controller") == {
        "use_sim_time": True,
        "linear_speed": 0.4,
    }
    assert parameters_in_file(ROOT / "config" / "controller.yaml", "pronav_controller") == {
        spec.name: spec.default for spec in controller_parameter_specs()
    }


def test_parameters_in_file_refuses_a_file_without_the_node(tmp_path: Path) -> None:
    path = tmp_path / "params.yaml"
    path.write_text("pronav_simulator:\n  ros__parameters: {step_rate: 50.0}\n")
    with pytest.raises(LauncherError, match="no ros__parameters for 'pronav_controller'"):
        parameters_in_file(path, "pronav_controller")
