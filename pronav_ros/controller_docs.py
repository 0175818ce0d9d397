"""config/controller.yaml and the tables of docs/controller.md, written from the code.

    python -m pronav_ros.controller_docs     # rewrite them after a parameter or constant changed

The tests check that the files are what this module writes, so the parameter table of the node
(pronav_ros.controller_params), the navigator's design constants (NavigatorTunables, each
field carrying its meaning), the YAML file and the documentation cannot drift apart.
"""

from __future__ import annotations

import dataclasses
import textwrap
from pathlib import Path
from typing import Any

from pronav_core.navigation.navigator import NavigatorTunables
from pronav_ros.controller_params import (
    NODE_NAME,
    NODE_PARAMETER_SPECS,
    controller_parameter_specs,
)
from pronav_ros.parameters import ParameterSpec, ParameterValue

ROOT = Path(__file__).resolve().parent.parent
CONFIG_FILE = ROOT / "config" / "controller.yaml"
DOC_FILE = ROOT / "docs" / "controller.md"
DOC_SECTION = "\n## Parameters\n"
TABLE_HEADER = "| Parameter | Default | Range | Description |"
TUNABLES_SECTION = "\n## Design constants\n"
TUNABLES_HEADER = "| Constant | Value | Meaning |"
CONFIG_HEADER = f"""\
# Parameters of the controller node ({NODE_NAME}), with their defaults.
#   ros2 run pronav_ros controller --ros-args --params-file config/controller.yaml
# Every value is range-checked at start-up (a bad value stops the node with the reason) and
# at run time (ros2 param set refuses it with the reason). Units are SI: m, rad, s.
# Written by `python -m pronav_ros.controller_docs` from the node's parameter table
# (pronav_ros/controller_params.py); a test checks that they agree.
{NODE_NAME}:
  ros__parameters:
"""


def _yaml_value(value: ParameterValue) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


def _limits(spec: ParameterSpec) -> str:
    parts = []
    if spec.choices:
        parts.append("one of " + ", ".join(spec.choices))
    if spec.minimum is not None or spec.maximum is not None:
        low = "-inf" if spec.minimum is None else f"{spec.minimum:g}"
        high = "inf" if spec.maximum is None else f"{spec.maximum:g}"
        parts.append(f"[{low}, {high}]")
    if spec.read_only:
        parts.append("read-only (start-up only)")
    return "; ".join(parts)


def config_yaml() -> str:
    """config/controller.yaml: every parameter at its default, its description as a comment."""
    node_names = {spec.name for spec in NODE_PARAMETER_SPECS}
    lines = [CONFIG_HEADER.rstrip("\n")]
    section = ""
    for spec in controller_parameter_specs():
        kind = "node" if spec.name in node_names else "navigator"
        if kind != section:
            section = kind
            lines.append("")
            lines.append(
                "    # --- navigator (pronav_core.navigation.navigator) ---"
                if kind == "navigator"
                else "    # --- node: timing, inputs, frames ---"
            )
        text = spec.description[0].upper() + spec.description[1:]
        limits = _limits(spec)
        text += f". Range: {limits}." if limits else ("" if text.endswith(".") else ".")
        lines.extend("    # " + line for line in textwrap.wrap(text, 94))
        lines.append(f"    {spec.name}: {_yaml_value(spec.default)}")
    return "\n".join(lines) + "\n"


def _markdown_default(value: ParameterValue) -> str:
    return f"`{_yaml_value(value)}`"


def _markdown_range(spec: ParameterSpec) -> str:
    if spec.choices:
        return " \\| ".join(f"`{choice}`" for choice in spec.choices)
    if spec.minimum is None and spec.maximum is None:
        return "read-only" if spec.read_only else ""
    low = "" if spec.minimum is None else f"{spec.minimum:.4g}"
    high = "" if spec.maximum is None else f"{spec.maximum:.4g}"
    return f"[{low}, {high}]" + (", read-only" if spec.read_only else "")


def doc_table() -> str:
    """The parameter table of the controller node (markdown) for docs/controller.md."""
    rows = [TABLE_HEADER, "|---|---|---|---|"]
    for spec in controller_parameter_specs():
        description = spec.description.replace("|", "\\|")
        rows.append(
            f"| `{spec.name}` | {_markdown_default(spec.default)} | "
            f"{_markdown_range(spec)} | {description} |"
        )
    return "\n".join(rows)


def tunable_rows(tunables: Any, prefix: str = "") -> list[tuple[str, object, str]]:
    """(dotted name, value, meaning) of every design constant, part by part."""
    rows: list[tuple[str, object, str]] = []
    for item in dataclasses.fields(tunables):
        value = getattr(tunables, item.name)
        if dataclasses.is_dataclass(value):
            rows.extend(tunable_rows(value, f"{prefix}{item.name}."))
        else:
            rows.append((f"{prefix}{item.name}", value, str(item.metadata["description"])))
    return rows


def tunables_table() -> str:
    """The navigator's design constants (markdown) for docs/controller.md."""
    rows = [TUNABLES_HEADER, "|---|---|---|"]
    for name, value, meaning in tunable_rows(NavigatorTunables()):
        escaped = meaning.replace("|", "\\|")
        rows.append(f"| `{name}` | `{value!r}` | {escaped} |")
    return "\n".join(rows)


def _with_table(doc: str, section: str, header: str, table: str) -> str:
    head, rest = doc.split(section, 1)
    lines = rest.split("\n")
    start = lines.index(header)
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    lines[start:end] = table.split("\n")
    return head + section + "\n".join(lines)


def doc_with_table(doc: str) -> str:
    """`doc` with its "Parameters" and "Design constants" tables rewritten from the code."""
    doc = _with_table(doc, DOC_SECTION, TABLE_HEADER, doc_table())
    return _with_table(doc, TUNABLES_SECTION, TUNABLES_HEADER, tunables_table())


def main() -> None:
    CONFIG_FILE.write_text(config_yaml())
    DOC_FILE.write_text(doc_with_table(DOC_FILE.read_text()))


if __name__ == "__main__":
    main()
