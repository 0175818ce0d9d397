"""The launch files, loaded by ROS 2's `launch` and read as source.

Each file of launch/ is loaded as `ros2 launch` loads it (its imports run, its description is
built) and must declare exactly the arguments, with their defaults, that its table in
docs/launch.md lists. Its source (ast) must start only executables that setup.py installs and
name only package files that setup.py installs, on every branch, the optional nodes too.
test/ros/test_launch.py runs sim.launch.py with its nodes.
"""

from __future__ import annotations

import ast
import glob
import re
from pathlib import Path

import pytest
from launch import LaunchContext
from launch.launch_description_sources import get_launch_description_from_python_launch_file
from launch.utilities import perform_substitutions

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


@pytest.fixture
def share(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The package's share folder in an ament index of its own (FindPackageShare finds it)."""
    marker = tmp_path / "share" / "ament_index" / "resource_index" / "packages" / PACKAGE
    marker.parent.mkdir(parents=True)
    marker.touch()
    (tmp_path / SHARE).mkdir()
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    return tmp_path / SHARE


def declared_arguments(path: Path, share: Path) -> dict[str, str]:
    """Argument -> default as docs/launch.md writes it (<share>/... for a package file), from
    the description `launch` builds from the file."""
    description = get_launch_description_from_python_launch_file(str(path))
    context = LaunchContext()
    declared = {}
    for argument in description.get_launch_arguments():
        assert argument.default_value is not None, f"{argument.name} has no default"
        default = perform_substitutions(context, argument.default_value)
        declared[argument.name] = default.replace(str(share), "<share>")
    return declared


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=lambda path: path.name)
def test_a_launch_file_declares_exactly_the_arguments_docs_launch_md_lists(
    path: Path, share: Path
) -> None:
    assert declared_arguments(path, share) == documented_arguments(path.name)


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
