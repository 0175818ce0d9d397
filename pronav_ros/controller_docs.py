"""config/controller.yaml and the parameter table of docs/controller.md, written from the table.

    python -m pronav_ros.controller_docs     # rewrite both after a parameter changed

The tests check that both files are what this module writes, so the parameter table of the
node (pronav_ros.controller_params), the YAML file and the documentation cannot drift apart.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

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


def doc_with_table(doc: str) -> str:
    """`doc` with the table of its "Parameters" section replaced by doc_table()."""
    head, rest = doc.split(DOC_SECTION, 1)
    lines = rest.split("\n")
    start = lines.index(TABLE_HEADER)
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    lines[start:end] = doc_table().split("\n")
    return head + DOC_SECTION + "\n".join(lines)


def main() -> None:
    CONFIG_FILE.write_text(config_yaml())
    DOC_FILE.write_text(doc_with_table(DOC_FILE.read_text()))


if __name__ == "__main__":
    main()
