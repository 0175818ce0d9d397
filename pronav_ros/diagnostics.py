"""The controller's diagnostics: its values as one diagnostic_msgs/DiagnosticArray, and back.

The level follows the state: OK while navigating or done, WARN when STALE, ERROR when FAILED.
Floats are written with repr precision, so that a recorded run can be read back exactly: the
command records of `pronav_ros.command_record` travel in these values.
"""

from __future__ import annotations

from collections.abc import Mapping

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray

from pronav_core.types import NavState
from pronav_ros import cdr

STATE_LEVELS: Mapping[NavState, int] = {
    NavState.IDLE: 0,
    NavState.ALIGNING: 0,
    NavState.TRACKING: 0,
    NavState.AVOIDING: 0,
    NavState.REACHED: 0,
    NavState.STALE: 1,
    NavState.FAILED: 2,
}
"""diagnostic_msgs/DiagnosticStatus level of each state: OK 0, WARN 1, ERROR 2."""


def value_text(value: float | str) -> str:
    """A diagnostics value as text: floats with repr precision, so that they read back exactly."""
    return repr(value) if isinstance(value, float) else str(value)


def diagnostic_pairs(state: NavState, values: Mapping[str, float | str]) -> list[tuple[str, str]]:
    """The key/value pairs the controller publishes: the state first, then the values."""
    return [("state", state.value), *((key, value_text(value)) for key, value in values.items())]


def serialized_diagnostics(
    name: str,
    state: NavState,
    message: str,
    values: Mapping[str, float | str],
    stamp: Time,
) -> bytes:
    """The navigator's diagnostics (N, a, range, LOS angle, mode, ...) as the CDR of a
    DiagnosticArray of one DiagnosticStatus, its level from the state (STATE_LEVELS), which a
    publisher sends as they are (pronav_ros.cdr: less than half of what rclpy takes)."""
    return cdr.diagnostic_array(
        stamp, STATE_LEVELS[state], name, message, diagnostic_pairs(state, values)
    )


def diagnostics_values(array: DiagnosticArray) -> dict[str, str]:
    """The key/value pairs of the first status of a DiagnosticArray (empty when none)."""
    if not array.status:
        return {}
    return {pair.key: pair.value for pair in array.status[0].values}


def inputs_fresh(values: Mapping[str, str], limit: float) -> bool:
    """True when diagnostics from the controller show odometry and a scan younger than limit."""
    try:
        return float(values["odometry_age"]) < limit and float(values["scan_age"]) < limit
    except (KeyError, ValueError):
        return False
