"""A process that speaks TF as a robot's drivers do: `odom -> base_link` at 20 Hz
(TransformBroadcaster) and `base_link -> laser` once on /tf_static, the laser 0.2 m ahead and
0.1 m up, mounted upside down (roll pi). Runs until killed."""

from __future__ import annotations

import contextlib
import math

import rclpy
from geometry_msgs.msg import TransformStamped
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from tf2_ros import StaticTransformBroadcaster, TransformBroadcaster


def transform(
    node: Node,
    parent: str,
    child: str,
    xyz: tuple[float, float, float],
    quaternion: tuple[float, ...],
) -> TransformStamped:
    message = TransformStamped()
    message.header.stamp = node.get_clock().now().to_msg()
    message.header.frame_id = parent
    message.child_frame_id = child
    # floats: an int given to a float field is stored as its bits
    translation = message.transform.translation
    translation.x, translation.y, translation.z = map(float, xyz)
    rotation = message.transform.rotation
    rotation.x, rotation.y, rotation.z, rotation.w = map(float, quaternion)
    return message


def main() -> None:
    rclpy.init()
    node = Node("tf_talker")
    static = StaticTransformBroadcaster(node)
    static.sendTransform(transform(node, "base_link", "laser", (0.2, 0.0, 0.1), (1, 0, 0, 0)))
    dynamic = TransformBroadcaster(node)
    yaw = math.pi / 2  # the robot at (1, 2) facing +y
    odom = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    node.create_timer(
        0.05, lambda: dynamic.sendTransform(transform(node, "odom", "base_link", (1, 2, 0), odom))
    )
    with contextlib.suppress(KeyboardInterrupt, ExternalShutdownException):
        rclpy.spin(node)  # until SIGINT or SIGTERM: the test is done with it


if __name__ == "__main__":
    main()
