"""The packages import downward only, and no package imports one that imports it back.

Layers (docs/architecture.md), from the bottom: `pronav_core` (the paper's equations in `paper/`,
the runtime in `navigation/`, which may use `paper/` but not the other way round), `sim_node`
(the simulator's engine), `pronav_ros` (nodes, conversions, bags), its command line
`pronav_ros.cli`, and last the development package `pronav_bench`, which the robot's install
leaves out. Every import statement of every module, also inside functions, is read.
"""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
LAYERS = (
    (
        "pronav_core",
        "pronav_core.paper",
        "pronav_core.types",
        "pronav_core.angles",
        "pronav_core.errors",
    ),
    ("pronav_core.navigation",),
    ("pronav_core.baselines", "pronav_core.controllers"),
    ("sim_node",),
    ("pronav_ros",),
    ("pronav_ros.cli",),
    ("pronav_bench",),
)
"""From the lowest up; a module belongs to the layer of its longest matching prefix."""


def layer_of(module: str) -> int | None:
    best: tuple[int, int] | None = None
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and (
                best is None or len(prefix) > best[1]
            ):
                best = (index, len(prefix))
    return None if best is None else best[0]


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


PACKAGES = ("pronav_core", "sim_node", "pronav_ros", "pronav_bench")
"""The top-level packages of the repository, the robot's three and the development one."""


def modules() -> list[Path]:
    return [path for package in PACKAGES for path in sorted((REPO / package).rglob("*.py"))]


def upward_imports() -> list[str]:
    found = []
    for path in modules():
        own = layer_of(module_name(path))
        assert own is not None, path
        for name in sorted(imports(path)):
            other = layer_of(name)
            if other is not None and other > own:
                found.append(f"{module_name(path)} (layer {own}) imports {name} (layer {other})")
    return found


def test_the_layer_map_places_modules_by_their_longest_prefix() -> None:
    assert layer_of("pronav_core.paper.law") == 0
    assert layer_of("pronav_core.navigation.navigator") == 1
    assert layer_of("sim_node.engine") == 3
    assert layer_of("pronav_ros.conversions") == 4
    assert layer_of("pronav_ros.cli.launcher") == 5
    assert layer_of("pronav_bench.paper.page") == 6
    assert layer_of("numpy") is None


def test_no_module_imports_a_layer_above_its_own() -> None:
    assert upward_imports() == []


def package_graph() -> dict[str, set[str]]:
    """Top-level package -> the other top-level packages of PACKAGES its modules import."""
    graph: dict[str, set[str]] = {package: set() for package in PACKAGES}
    for path in modules():
        own = module_name(path).split(".")[0]
        for name in imports(path):
            other = name.split(".")[0]
            if other in graph and other != own:
                graph[own].add(other)
    return graph


def cycle_in(graph: dict[str, set[str]]) -> list[str]:
    """One cycle of `graph` as its packages in order (the first again at the end), or []."""
    done: set[str] = set()
    for start in sorted(graph):
        stack = [(start, iter(sorted(graph[start])))]
        on_path = [start]
        while stack:
            node, successors = stack[-1]
            successor = next(successors, None)
            if successor is None:
                stack.pop()
                on_path.pop()
                done.add(node)
            elif successor in on_path:
                return [*on_path[on_path.index(successor) :], successor]
            elif successor not in done:
                stack.append((successor, iter(sorted(graph[successor]))))
                on_path.append(successor)
    return []


def test_the_cycle_search_finds_a_cycle_of_three_and_none_in_a_chain() -> None:
    assert cycle_in({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle_in({"a": {"b", "c"}, "b": {"c"}, "c": set()}) == []


def test_no_package_imports_a_package_that_imports_it_back() -> None:
    assert cycle_in(package_graph()) == []


def test_the_robots_packages_import_nothing_of_the_development_package() -> None:
    development = [
        f"{module_name(path)} imports {name}"
        for path in modules()
        if not module_name(path).startswith("pronav_bench")
        for name in sorted(imports(path))
        if name == "pronav_bench" or name.startswith("pronav_bench.")
    ]
    assert development == []
