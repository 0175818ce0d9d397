"""`ros2 launch pronav_ros sim.launch.py`: the simulator and the controller, as `pronav demo`.

The same nodes and parameters `pronav demo` starts (pronav_ros.cli.launcher): the simulator on
`world`, in lockstep with `real_time_factor:=0.0` (the default) and publishing /clock; one
controller per robot of the world (namespaced by the robot's name when there are several),
configured for that robot's limits, radius and goal tolerance, answering every odometry message;
the recorder with `record:=true`, the Foxglove viewer with `foxglove:=true`. `params_file` is a
controller YAML applied over the world's values; `avoidance_mode` (if given) over both. Send a
goal with RViz's "2D Goal Pose" (fixed frame odom) or on /goal_pose. `robot:=NAME` runs a robot
preset instead of `world`: its world worlds/robots/NAME.yaml, the controller with
config/robots/NAME.yaml (the laser where the simulator has it) and the simulator naming the
preset's frames. docs/launch.md lists the arguments.
"""

from __future__ import annotations

from pathlib import Path

from launch import LaunchContext, LaunchDescription
from launch.action import Action
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from pronav_ros.cli.launcher import (
    LauncherError,
    controller_parameters_for,
    parameters_in_file,
    preset_in_simulator,
    robot_preset,
    simulator_parameters_for,
)
from sim_node.world import load_world

PACKAGE = "pronav_ros"


def truth(text: str) -> bool:
    """A launch argument's boolean: true/false (any case), 1/0."""
    return text.strip().lower() in ("true", "1")


def robot_nodes(context: LaunchContext) -> list[Action]:
    """The simulator and one controller per robot, for the world the arguments name."""
    robot = LaunchConfiguration("robot").perform(context)
    world_text = LaunchConfiguration("world").perform(context)
    preset = None
    if robot and world_text:
        raise LauncherError(f"give robot:={robot} or world:={world_text}, not both")
    if robot:
        preset, world_path = robot_preset(Path(FindPackageShare(PACKAGE).perform(context)), robot)
    else:
        demo = PathJoinSubstitution([FindPackageShare(PACKAGE), "worlds", "demo.yaml"])
        world_path = Path(world_text or demo.perform(context))
    mode = LaunchConfiguration("avoidance_mode").perform(context) or None
    use_sim_time = truth(LaunchConfiguration("use_sim_time").perform(context))
    params_file = LaunchConfiguration("params_file").perform(context)
    world = load_world(world_path)
    simulator = simulator_parameters_for(world_path) | {
        "real_time_factor": float(LaunchConfiguration("real_time_factor").perform(context)),
        "publish_clock": use_sim_time,
    }
    preset_values, frames = preset_in_simulator(preset, world) if preset else (None, {})
    actions: list[Action] = [
        Node(package=PACKAGE, executable="simulator", parameters=[simulator | frames])
    ]
    for spec in world.robots:
        values = (
            dict(preset_values)
            if preset_values is not None
            else controller_parameters_for(world, mode, spec.name)
        )
        if params_file:
            values |= parameters_in_file(Path(params_file), "pronav_controller")
        if mode is not None:
            values["avoidance_mode"] = mode
        values["use_sim_time"] = use_sim_time
        actions.append(
            Node(
                package=PACKAGE,
                executable="controller",
                namespace=spec.name if len(world.robots) > 1 else "",
                parameters=[values],
            )
        )
    return actions


def generate_launch_description() -> LaunchDescription:
    """The arguments, the simulator and controllers, and the optional recorder and viewer."""
    use_sim_time = LaunchConfiguration("use_sim_time")
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "world",
                default_value="",
                description="World file (sim_node.world schema); empty: worlds/demo.yaml",
            ),
            DeclareLaunchArgument(
                "robot",
                default_value="",
                description="Robot preset (config/robots/NAME.yaml) in its world "
                "worlds/robots/NAME.yaml instead of world; empty: none",
            ),
            DeclareLaunchArgument(
                "avoidance_mode",
                default_value="",
                description="Controller avoidance_mode, family or paper; empty: the default",
            ),
            DeclareLaunchArgument(
                "use_sim_time",
                default_value="true",
                description="Follow the simulator's /clock; false: wall clock (real_time_factor 1)",
            ),
            DeclareLaunchArgument(
                "real_time_factor",
                default_value="0.0",
                description="Simulator speed: sim seconds per wall second; 0.0 = lockstep",
            ),
            DeclareLaunchArgument(
                "params_file",
                default_value="",
                description="Controller parameters YAML over the world's values; empty: none",
            ),
            DeclareLaunchArgument(
                "record", default_value="false", description="Also run the recorder (bags/)"
            ),
            DeclareLaunchArgument(
                "foxglove",
                default_value="false",
                description="Also run the viewer: the run served to Foxglove on ws://127.0.0.1:8765",
            ),
            OpaqueFunction(function=robot_nodes),
            Node(
                package=PACKAGE,
                executable="recorder",
                parameters=[{"use_sim_time": use_sim_time}],
                condition=IfCondition(LaunchConfiguration("record")),
            ),
            Node(
                package=PACKAGE,
                executable="viewer",
                parameters=[{"use_sim_time": use_sim_time}],
                condition=IfCondition(LaunchConfiguration("foxglove")),
            ),
        ]
    )
