"""The controller's diagnostics: its values as one diagnostic_msgs/DiagnosticArray, and back.

The level follows the state (OK while navigating or done, WARN when STALE, ERROR when FAILED);
floats are written with repr precision, so that a recorded run can be read back exactly (the
command records of `pronav_ros.command_record` travel in these values).
"""

from __future__ import annotations

from collections.abc import Mapping

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Header

from pronav_core.types import NavState

DIAGNOSTIC_LEVELS: Mapping[NavState, bytes] = {
    NavState.IDLE: DiagnosticStatus.OK,
    NavState.ALIGNING: DiagnosticStatus.OK,
    NavState.TRACKING: DiagnosticStatus.OK,
    NavState.AVOIDING: DiagnosticStatus.OK,
    NavState.REACHED: DiagnosticStatus.OK,
    NavState.STALE: DiagnosticStatus.WARN,
    NavState.FAILED: DiagnosticStatus.ERROR,
}


def diagnostics_to_array(
    name: str,
    state: NavState,
    message: str,
    values: Mapping[str, float | str],
    stamp: Time,
) -> DiagnosticArray:
    """The navigator's diagnostics (N, a, range, LOS angle, mode, ...) as one DiagnosticStatus.

    Level: OK while navigating or done, WARN when STALE, ERROR when FAILED; floats are written
    with repr precision so a recorded run can be read back exactly.
    """
    key_values = [KeyValue(key="state", value=state.value)]
    key_values.extend(
        KeyValue(key=key, value=repr(value) if isinstance(value, float) else str(value))
        for key, value in values.items()
    )
    status = DiagnosticStatus(
        level=DIAGNOSTIC_LEVELS[state],
        name=name,
        message=message,
        hardware_id=name,
        values=key_values,
    )
    return DiagnosticArray(header=Header(stamp=stamp), status=[status])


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
