"""`ros2 launch pronav_ros controller.launch.py`: the controller alone, for a robot.

The node `pronav_controller` (or, with `managed:=true`, the same node as a lifecycle node that
a lifecycle manager configures and activates) with the parameters of the robot preset `robot`
(config/robots/NAME.yaml) or of config/controller.yaml, then those of `params_file` over them
(their `ros__parameters` are taken whatever node key the file uses, so a file works under any
`namespace`), its topics remapped to the robot's with the `odom`, `scan`, `cmd_vel` and
`goal_pose` arguments. docs/launch.md lists the arguments.
"""

from __future__ import annotations

from pathlib import Path

from launch import LaunchContext, LaunchDescription
from launch.action import Action
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from pronav_ros.cli.launcher import parameters_in_file, robot_preset

PACKAGE = "pronav_ros"
TOPICS = ("odom", "scan", "cmd_vel", "goal_pose")


def controller_node(context: LaunchContext) -> list[Action]:
    """The controller (or the managed controller) with the file's parameters and remappings."""
    managed = LaunchConfiguration("managed").perform(context).strip().lower() in ("true", "1")
    share = Path(FindPackageShare(PACKAGE).perform(context))
    robot = LaunchConfiguration("robot").perform(context)
    default = PathJoinSubstitution([FindPackageShare(PACKAGE), "config", "controller.yaml"])
    base = robot_preset(share, robot)[0] if robot else Path(default.perform(context))
    values = parameters_in_file(base, "pronav_controller")
    params_file = LaunchConfiguration("params_file").perform(context)
    if params_file:
        values |= parameters_in_file(Path(params_file), "pronav_controller")
    return [
        Node(
            package=PACKAGE,
            executable="managed_controller" if managed else "controller",
            namespace=LaunchConfiguration("namespace"),
            parameters=[values],
            remappings=[(topic, LaunchConfiguration(topic)) for topic in TOPICS],
            output="screen",
        )
    ]


def generate_launch_description() -> LaunchDescription:
    """The arguments and the controller."""
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "robot",
                default_value="",
                description="Robot preset of config/robots/ (turtlebot3_burger, "
                "turtlebot3_waffle_pi, turtlebot4, jackal); empty: config/controller.yaml",
            ),
            DeclareLaunchArgument(
                "params_file",
                default_value="",
                description="Controller parameters YAML over the preset's; empty: none",
            ),
            DeclareLaunchArgument(
                "namespace", default_value="", description="Namespace of the node and its topics"
            ),
            DeclareLaunchArgument(
                "odom", default_value="odom", description="Odometry topic (nav_msgs/Odometry)"
            ),
            DeclareLaunchArgument(
                "scan", default_value="scan", description="Laser topic (sensor_msgs/LaserScan)"
            ),
            DeclareLaunchArgument(
                "cmd_vel", default_value="cmd_vel", description="Command topic (Twist)"
            ),
            DeclareLaunchArgument(
                "goal_pose",
                default_value="goal_pose",
                description="Goal topic (geometry_msgs/PoseStamped)",
            ),
            DeclareLaunchArgument(
                "managed",
                default_value="false",
                description="true: the managed (lifecycle) controller, to configure and activate",
            ),
            OpaqueFunction(function=controller_node),
        ]
    )
