"""The controller node's parameter table: every NavigatorConfig field plus the node's own.

The navigator's rows come from the NavigatorConfig field metadata (description, minimum,
maximum, choices), so the core and the node cannot disagree on a name, a default or a range.
config/controller.yaml and the table of docs/controller.md are checked against this table.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

from pronav_core.navigation.config import NavigatorConfig
from pronav_ros.conversions import DEFAULT_LASER, LaserMount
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
        "Frame of the odometry pose; odometry and goals in any other frame are refused",
        read_only=True,
    ),
    ParameterSpec(
        "base_frame",
        "base_link",
        "Robot frame: frame of the stamped command and of the laser's pose",
        read_only=True,
    ),
    ParameterSpec(
        "laser_frame",
        DEFAULT_LASER.frame,
        "Frame of the scans; scans in any other frame are refused (no tf: the laser's pose in "
        "base_frame is laser_x, laser_y, laser_yaw)",
        read_only=True,
    ),
    ParameterSpec(
        "laser_x",
        DEFAULT_LASER.pose.x,
        "Laser position ahead of the base_frame origin (m)",
        minimum=-10.0,
        maximum=10.0,
        read_only=True,
    ),
    ParameterSpec(
        "laser_y",
        DEFAULT_LASER.pose.y,
        "Laser position left of the base_frame origin (m)",
        minimum=-10.0,
        maximum=10.0,
        read_only=True,
    ),
    ParameterSpec(
        "laser_yaw",
        DEFAULT_LASER.pose.yaw,
        "Laser yaw in base_frame (rad; pi for a laser mounted backwards)",
        minimum=-math.pi,
        maximum=math.pi,
        read_only=True,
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
    laser: LaserMount

    @classmethod
    def from_values(cls, values: Mapping[str, ParameterValue]) -> NodeSettings:
        return cls(
            control_frequency=float(values["control_frequency"]),
            odom_timeout=float(values["odom_timeout"]),
            scan_timeout=float(values["scan_timeout"]),
            use_stamped_cmd_vel=bool(values["use_stamped_cmd_vel"]),
            odom_frame=str(values["odom_frame"]),
            base_frame=str(values["base_frame"]),
            laser=LaserMount.from_parameters(values),
        )
