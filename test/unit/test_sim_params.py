"""The simulator's parameter table, config/simulator.yaml and docs/simulator.md agree."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from pronav_ros.parameters import ParameterSpec
from pronav_ros.simulator_node import NODE_NAME, SIMULATOR_PARAMETERS

ROOT = Path(__file__).resolve().parents[2]
TABLE_ROW = re.compile(r"^\| `(?P<name>\w+)` \| `(?P<default>[^`]*)` \|")


def spec_defaults() -> dict[str, object]:
    return {spec.name: spec.default for spec in SIMULATOR_PARAMETERS}


def test_config_file_sets_every_parameter_to_its_default_with_a_comment() -> None:
    text = (ROOT / "config" / "simulator.yaml").read_text()
    values = yaml.safe_load(text)[NODE_NAME]["ros__parameters"]
    assert values == spec_defaults()
    assert {n: type(v) for n, v in values.items()} == {
        n: type(v) for n, v in spec_defaults().items()
    }
    lines = text.splitlines()
    for spec in SIMULATOR_PARAMETERS:
        (index,) = [i for i, line in enumerate(lines) if line.strip().startswith(f"{spec.name}:")]
        assert lines[index - 1].strip().startswith("#"), f"{spec.name} has no comment"


def test_doc_table_lists_every_parameter_with_its_default() -> None:
    text = (ROOT / "docs" / "simulator.md").read_text()
    section = text.split("\n## Node parameters\n", 1)[1].split("\n## ", 1)[0]
    rows = [TABLE_ROW.match(line) for line in section.splitlines()]
    assert {row["name"]: yaml.safe_load(row["default"]) for row in rows if row} == spec_defaults()


@pytest.mark.parametrize("spec", SIMULATOR_PARAMETERS, ids=lambda spec: spec.name)
def test_every_parameter_is_described_and_its_default_passes_its_own_check(
    spec: ParameterSpec,
) -> None:
    assert spec.description
    assert spec.check(spec.default) is None
