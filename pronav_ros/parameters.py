"""One typed table of node parameters: declared, described, range-checked, documented.

A node lists its parameters once as ParameterSpec rows. From that table it declares each
parameter with a ParameterDescriptor (description and range), validates every run-time update
in one callback, and the tests check the tables of docs/ and config/*.yaml against the same rows.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

ParameterValue = bool | int | float | str

RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})
"""The parameters rclpy declares on every node itself: an override of one is not unknown."""


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: name, default (its type is the parameter's type), description, limits.

    minimum/maximum are inclusive bounds for numbers; choices lists the allowed strings;
    read_only parameters are fixed at start-up (set them from YAML or the command line).
    """

    name: str
    default: ParameterValue
    description: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()
    read_only: bool = False

    def descriptor(self) -> ParameterDescriptor:
        descriptor = ParameterDescriptor(
            name=self.name, description=self.description, read_only=self.read_only
        )
        if self.choices:
            descriptor.additional_constraints = "one of: " + ", ".join(self.choices)
        if isinstance(self.default, bool) or (self.minimum is None and self.maximum is None):
            return descriptor
        if isinstance(self.default, int):
            # an open side of an integer range is the int64 limit of the parameter's type
            descriptor.integer_range = [
                IntegerRange(
                    from_value=-(2**63) if self.minimum is None else int(self.minimum),
                    to_value=2**63 - 1 if self.maximum is None else int(self.maximum),
                    step=0,
                )
            ]
        else:
            descriptor.floating_point_range = [
                FloatingPointRange(
                    from_value=-1e300 if self.minimum is None else self.minimum,
                    to_value=1e300 if self.maximum is None else self.maximum,
                    step=0.0,
                )
            ]
        return descriptor

    def check(self, value: object) -> str | None:
        """The reason `value` is refused, or None when it is acceptable."""
        expected = type(self.default)
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if type(value) is not expected:
            return (
                f"{self.name} = {value!r} has type {type(value).__name__}, "
                f"expected {expected.__name__}"
            )
        if isinstance(value, float) and value != value:
            return f"{self.name} = nan is not a number"
        if isinstance(value, int | float) and not isinstance(value, bool):
            if self.minimum is not None and value < self.minimum:
                return f"{self.name} = {value} must be >= {self.minimum}"
            if self.maximum is not None and value > self.maximum:
                return f"{self.name} = {value} must be <= {self.maximum}"
        if self.choices and value not in self.choices:
            return f"{self.name} = {value!r} must be one of {', '.join(self.choices)}"
        return None


def unknown_parameters(node: Node, specs: Sequence[ParameterSpec]) -> list[str]:
    """The names given to `node` at start-up that no spec and not rclpy declares, sorted.

    Build the node with `automatically_declare_parameters_from_overrides=True`. rclpy then
    declares every override (a params file, `-p`, the constructor's list). `list_parameters` is
    its one public view of them.
    """
    known = {spec.name for spec in specs} | RCLPY_PARAMETERS
    declared = node.list_parameters([], 0).names  # depth 0: every name, dotted ones too
    return sorted(name for name in declared if name not in known)


def declare_parameters(node: Node, specs: Sequence[ParameterSpec]) -> dict[str, ParameterValue]:
    """Declare every parameter of `specs` on `node` and return their start-up values.

    A start-up value that fails its check raises ValueError naming the parameter and the reason,
    so a bad YAML file stops the node with a clear message instead of running with it. A
    parameter rclpy declared from an override (`unknown_parameters`) is declared again with its
    descriptor; the override stays its value.
    """
    values: dict[str, ParameterValue] = {}
    for spec in specs:
        if node.has_parameter(spec.name):
            node.undeclare_parameter(spec.name)
        value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        reason = spec.check(value)
        if reason is not None:
            raise ValueError(f"parameter {reason}")
        values[spec.name] = float(value) if isinstance(spec.default, float) else value
    return values


def check_updates(
    specs: Mapping[str, ParameterSpec], parameters: Iterable[Parameter]
) -> SetParametersResult:
    """The verdict on a run-time update: refused, with every reason, if any value is invalid."""
    reasons = []
    for parameter in parameters:
        spec = specs.get(parameter.name)
        if spec is None:
            continue  # parameters of rclpy itself, such as use_sim_time
        reason = spec.check(parameter.value)
        if reason is not None:
            reasons.append(reason)
    return SetParametersResult(successful=not reasons, reason="; ".join(reasons))
