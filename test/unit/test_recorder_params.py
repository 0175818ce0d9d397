"""The recorder's parameter table, config/recorder.yaml and docs/bags.md agree."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from pronav_ros.recorder_node import NODE_NAME, RECORDER_PARAMETER_SPECS

ROOT = Path(__file__).resolve().parents[2]
TABLE_ROW = re.compile(r"^\| `(?P<name>\w+)` \| `(?P<default>[^`]*)` \|")
DEFAULTS = {spec.name: spec.default for spec in RECORDER_PARAMETER_SPECS}


def test_config_file_sets_every_parameter_to_its_default() -> None:
    document = yaml.safe_load((ROOT / "config" / "recorder.yaml").read_text())
    assert document[NODE_NAME]["ros__parameters"] == DEFAULTS


def test_doc_table_lists_every_parameter_with_its_default() -> None:
    text = (ROOT / "docs" / "bags.md").read_text()
    section = text.split("\n## Recorder parameters\n", 1)[1].split("\n## ", 1)[0]
    rows = [TABLE_ROW.match(line) for line in section.splitlines()]
    assert {row["name"]: yaml.safe_load(row["default"]) for row in rows if row} == DEFAULTS
