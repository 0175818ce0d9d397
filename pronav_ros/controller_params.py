"""The controller node's parameter table: every NavigatorConfig field plus the node's own.

The navigator's rows come from the NavigatorConfig field metadata (description, minimum,
maximum, choices), so the core and the node cannot disagree on a name, a default or a range.
config/controller.yaml and the table of docs/controller.md are checked against this table.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

from pronav_core.navigation.config import NavigatorConfig
from pronav_ros.parameters import ParameterSpec, ParameterValue

NODE_NAME = "pronav_controller"


def navigator_parameter_specs() -> tuple[ParameterSpec, ...]:
    """One ParameterSpec per NavigatorConfig field, in declaration order."""
    specs = []
    for field in dataclasses.fields(NavigatorConfig):
        metadata = field.metadata
        default = field.default
        if isinstance(default, int) and not isinstance(default, bool) and field.type == "float":
            default = float(default)
        specs.append(
            ParameterSpec(
                name=field.name,
                default=default,  # type: ignore[arg-type]
                description=str(metadata["description"]),
                minimum=metadata.get("minimum"),
                maximum=metadata.get("maximum"),
                choices=tuple(metadata.get("choices") or ()),
            )
        )
    return tuple(specs)


NODE_PARAMETER_SPECS: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "control_frequency",
        20.0,
        "Control steps per second (Hz, node clock); 0 = one step on every odometry message "
        "(use 0 with the simulator in lockstep, real_time_factor 0)",
        minimum=0.0,
        maximum=1000.0,
    ),
    ParameterSpec(
        "odom_timeout",
        0.5,
        "Odometry older than this (s, node clock: sim time with use_sim_time) stops the "
        "robot: state STALE until odometry returns",
        minimum=0.01,
        maximum=60.0,
    ),
    ParameterSpec(
        "scan_timeout",
        0.5,
        "A scan older than this (s, node clock: sim time with use_sim_time) stops the "
        "robot: state STALE until scans return",
        minimum=0.01,
        maximum=60.0,
    ),
    ParameterSpec(
        "clock_timeout",
        2.0,
        "Steady seconds the node clock may stand still since the last odometry (fall behind "
        "the steady clock: a stopped /clock, a dead simulator) before the robot is stopped "
        "(STALE); keep it above the lockstep simulator's lockstep_timeout, which holds the "
        "sim clock until the slowest robot answered",
        minimum=0.01,
        maximum=60.0,
    ),
    ParameterSpec(
        "scan_lag_limit",
        0.3,
        "Longest lag or lead (s) of a scan's header stamp from the latest odometry's that is "
        "bridged by placing the scan where the robot was then (along the odometry's arc, back "
        "or forward); a longer one is taken for clocks out of step: the scan is placed at the "
        "latest pose, logged",
        minimum=0.0,
        maximum=5.0,
    ),
    ParameterSpec(
        "use_stamped_cmd_vel",
        False,
        "Publish cmd_vel as geometry_msgs/TwistStamped instead of Twist (Nav2's "
        "enable_stamped_cmd_vel)",
        read_only=True,
    ),
    ParameterSpec(
        "odom_frame",
        "odom",
        "Frame of the odometry pose, in which the robot is steered; odometry in any other frame "
        "is refused, goals in another frame are transformed into it through TF",
        read_only=True,
    ),
    ParameterSpec(
        "base_frame",
        "base_link",
        "Robot frame: frame of the stamped command; the laser's mount is TF's base_frame <- "
        "the scans' frame (none needed for scans in base_frame)",
        read_only=True,
    ),
    ParameterSpec(
        "transform_timeout",
        1.0,
        "A transform the controller needs (the goal's frame to odom_frame, the scans' frame to "
        "base_frame) that TF cannot give for this long, or whose latest is this old (s, node "
        "clock), stops the robot: state STALE naming the frame pair, until it comes back",
        minimum=0.01,
        maximum=60.0,
    ),
    ParameterSpec(
        "max_laser_tilt",
        0.1,
        "Largest tilt (rad) of the laser's scan plane from the robot's plane, upright or upside "
        "down (an upside-down laser's scan is mirrored); scans of a laser tilted more are "
        "refused",
        minimum=0.0,
        maximum=1.0,
        read_only=True,
    ),
    ParameterSpec(
        "localization_jump_distance",
        0.5,
        "A change of the goal frame's transform (a localization correction of map -> odom) "
        "that moves the goal in odom_frame by more than this (m) at once is logged as a jump",
        minimum=0.0,
        maximum=100.0,
    ),
)


def controller_parameter_specs() -> tuple[ParameterSpec, ...]:
    """The whole table of the controller node: the navigator's rows, then the node's."""
    return navigator_parameter_specs() + NODE_PARAMETER_SPECS


@dataclass(frozen=True)
class NodeSettings:
    """The node-only parameters, typed."""

    control_frequency: float
    odom_timeout: float
    scan_timeout: float
    use_stamped_cmd_vel: bool
    odom_frame: str
    base_frame: str
    transform_timeout: float
    max_laser_tilt: float
    localization_jump_distance: float

    @classmethod
    def from_values(cls, values: Mapping[str, ParameterValue]) -> NodeSettings:
        return cls(
            control_frequency=float(values["control_frequency"]),
            odom_timeout=float(values["odom_timeout"]),
            scan_timeout=float(values["scan_timeout"]),
            use_stamped_cmd_vel=bool(values["use_stamped_cmd_vel"]),
            odom_frame=str(values["odom_frame"]),
            base_frame=str(values["base_frame"]),
            transform_timeout=float(values["transform_timeout"]),
            max_laser_tilt=float(values["max_laser_tilt"]),
            localization_jump_distance=float(values["localization_jump_distance"]),
        )
