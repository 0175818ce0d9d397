"""The choice of the nodes' executor (pronav_ros.node_runner): PRONAV_EXECUTOR, its default and
its refusals. The nodes spinning on each executor are test/ros/test_controller_node.py's."""

from __future__ import annotations

import pytest

from pronav_ros.node_runner import (
    DEFAULT_EXECUTOR,
    EXECUTOR_VARIABLE,
    EXECUTORS,
    ExecutorChoiceError,
    executor_name,
)


def test_the_events_executor_is_the_default_when_the_variable_is_unset_or_empty() -> None:
    assert DEFAULT_EXECUTOR == "events" == EXECUTORS[0]
    assert executor_name({}) == "events"
    assert executor_name({EXECUTOR_VARIABLE: "  "}) == "events"


@pytest.mark.parametrize(("value", "name"), [("single", "single"), (" Events ", "events")])
def test_the_variable_chooses_an_executor_whatever_its_case_and_spaces(
    value: str, name: str
) -> None:
    assert executor_name({EXECUTOR_VARIABLE: value}) == name


def test_an_unknown_executor_is_refused_naming_the_variable_its_value_and_the_choices() -> None:
    with pytest.raises(ExecutorChoiceError) as error:
        executor_name({EXECUTOR_VARIABLE: "multi"})
    assert str(error.value) == "PRONAV_EXECUTOR = 'multi' must be one of events, single"
