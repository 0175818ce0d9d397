"""The controller's parameter table, config/controller.yaml and docs/controller.md agree."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest
import yaml

from pronav_core.navigation.config import NavigatorConfig
from pronav_ros import controller_docs
from pronav_ros.controller_params import (
    NODE_NAME,
    NODE_PARAMETER_SPECS,
    controller_parameter_specs,
)
from pronav_ros.parameters import ParameterSpec, ParameterValue

ROOT = Path(__file__).resolve().parents[2]
TABLE_ROW = re.compile(r"^\| `(?P<name>\w+)` \| `(?P<default>[^`]*)` \|")


def spec_defaults() -> dict[str, ParameterValue]:
    return {spec.name: spec.default for spec in controller_parameter_specs()}


def doc_defaults() -> dict[str, object]:
    text = (ROOT / "docs" / "controller.md").read_text()
    section = text.split("\n## Parameters\n", 1)[1].split("\n## ", 1)[0]
    rows = [TABLE_ROW.match(line) for line in section.splitlines()]
    return {row["name"]: yaml.safe_load(row["default"]) for row in rows if row}


def test_every_navigator_config_field_is_a_node_parameter_with_its_default() -> None:
    defaults = spec_defaults()
    for field in dataclasses.fields(NavigatorConfig):
        assert defaults[field.name] == field.default
        assert type(defaults[field.name]) is type(field.default)
    assert not {spec.name for spec in NODE_PARAMETER_SPECS} & {
        field.name for field in dataclasses.fields(NavigatorConfig)
    }


def test_the_default_parameters_make_the_default_navigator_config() -> None:
    assert NavigatorConfig.from_parameters(spec_defaults()) == NavigatorConfig()


def test_config_file_sets_every_parameter_to_its_default() -> None:
    document = yaml.safe_load((ROOT / "config" / "controller.yaml").read_text())
    values = document[NODE_NAME]["ros__parameters"]
    assert values == spec_defaults()
    assert {name: type(value) for name, value in values.items()} == {
        name: type(value) for name, value in spec_defaults().items()
    }


def test_config_file_documents_every_parameter_with_a_comment() -> None:
    lines = (ROOT / "config" / "controller.yaml").read_text().splitlines()
    for spec in controller_parameter_specs():
        (index,) = [i for i, line in enumerate(lines) if line.strip().startswith(f"{spec.name}:")]
        assert lines[index - 1].strip().startswith("#"), f"{spec.name} has no comment"


def test_doc_table_lists_every_parameter_with_its_default() -> None:
    assert doc_defaults() == spec_defaults()


@pytest.mark.parametrize("spec", controller_parameter_specs(), ids=lambda spec: spec.name)
def test_every_parameter_is_described_and_its_default_passes_its_own_check(
    spec: ParameterSpec,
) -> None:
    assert spec.description
    assert spec.check(spec.default) is None


def test_config_file_and_doc_table_are_what_controller_docs_writes() -> None:
    """After a parameter changed: `python -m pronav_ros.controller_docs` rewrites both."""
    assert (ROOT / "config" / "controller.yaml").read_text() == controller_docs.config_yaml()
    doc = (ROOT / "docs" / "controller.md").read_text()
    assert controller_docs.doc_with_table(doc) == doc
