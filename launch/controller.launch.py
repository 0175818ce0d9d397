"""`ros2 launch pronav_ros controller.launch.py`: the controller alone, for a robot.

The node `pronav_controller` (or, with `managed:=true`, the same node as a lifecycle node that
a lifecycle manager configures and activates) with the parameters of `params_file` (default the
package's config/controller.yaml; its `ros__parameters` are taken whatever node key the file
uses, so the file works under any `namespace`), its topics remapped to the robot's with the
`odom`, `scan`, `cmd_vel` and `goal_pose` arguments. docs/launch.md lists the arguments.
"""

from __future__ import annotations

from pathlib import Path

from launch import LaunchContext, LaunchDescription
from launch.action import Action
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from pronav_ros.cli.launcher import parameters_in_file

PACKAGE = "pronav_ros"
TOPICS = ("odom", "scan", "cmd_vel", "goal_pose")


def controller_node(context: LaunchContext) -> list[Action]:
    """The controller (or the managed controller) with the file's parameters and remappings."""
    managed = LaunchConfiguration("managed").perform(context).strip().lower() in ("true", "1")
    params_file = Path(LaunchConfiguration("params_file").perform(context))
    return [
        Node(
            package=PACKAGE,
            executable="managed_controller" if managed else "controller",
            namespace=LaunchConfiguration("namespace"),
            parameters=[parameters_in_file(params_file, "pronav_controller")],
            remappings=[(topic, LaunchConfiguration(topic)) for topic in TOPICS],
            output="screen",
        )
    ]


def generate_launch_description() -> LaunchDescription:
    """The arguments and the controller."""
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "params_file",
                default_value=PathJoinSubstitution(
                    [FindPackageShare(PACKAGE), "config", "controller.yaml"]
                ),
                description="Controller parameters YAML",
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
