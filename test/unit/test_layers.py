"""The packages import downward only: core <- simulator engine <- ROS adapters <- tools.

Layers (docs/architecture.md): 1 `pronav_core` (the paper's equations in `paper/`, the runtime in
`navigation/`, which may use `paper/` but not the other way round), 2 `sim_node` (the engine),
3 `pronav_ros` outside its tools (nodes, conversions, bags), 4 the tools `pronav_ros.bench` and
`pronav_ros.cli`. Every import statement of every module, also inside functions, is read.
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
    ("pronav_ros.bench", "pronav_ros.cli"),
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


def upward_imports() -> list[str]:
    found = []
    for package in ("pronav_core", "sim_node", "pronav_ros"):
        for path in sorted((REPO / package).rglob("*.py")):
            own = layer_of(module_name(path))
            assert own is not None, path
            for name in sorted(imports(path)):
                other = layer_of(name)
                if other is not None and other > own:
                    found.append(
                        f"{module_name(path)} (layer {own}) imports {name} (layer {other})"
                    )
    return found


def test_the_layer_map_places_modules_by_their_longest_prefix() -> None:
    assert layer_of("pronav_core.paper.law") == 0
    assert layer_of("pronav_core.navigation.navigator") == 1
    assert layer_of("sim_node.engine") == 3
    assert layer_of("pronav_ros.conversions") == 4
    assert layer_of("pronav_ros.cli.launcher") == 5
    assert layer_of("numpy") is None


def test_no_module_imports_a_layer_above_its_own() -> None:
    assert upward_imports() == []
