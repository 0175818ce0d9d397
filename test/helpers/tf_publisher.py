"""A real TF publisher process for the DDS tests (not collected by pytest).

Publishes each `--static PARENT CHILD X Y Z ROLL PITCH YAW` once on /tf_static with tf2_ros's
StaticTransformBroadcaster (transient local, as robot_state_publisher does), and each
`--moving PARENT CHILD X Y YAW` on /tf at 20 Hz with tf2_ros's TransformBroadcaster; prints
`ready`, then runs until SIGINT or SIGTERM.

    python test/helpers/tf_publisher.py --static map odom 2 1 0 0 0 1.5707963
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
from types import FrameType

import rclpy
from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from tf2_ros import StaticTransformBroadcaster, TransformBroadcaster

MOVING_PERIOD = 0.05


def transform(
    node: Node, parent: str, child: str, xyz: list[float], rpy: list[float]
) -> TransformStamped:
    message = TransformStamped()
    message.header.stamp = node.get_clock().now().to_msg()
    message.header.frame_id = parent
    message.child_frame_id = child
    message.transform.translation.x, message.transform.translation.y = xyz[0], xyz[1]
    message.transform.translation.z = xyz[2]
    roll, pitch, yaw = (0.5 * angle for angle in rpy)
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rotation = message.transform.rotation
    rotation.x = sr * cp * cy - cr * sp * sy
    rotation.y = cr * sp * cy + sr * cp * sy
    rotation.z = cr * cp * sy - sr * sp * cy
    rotation.w = cr * cp * cy + sr * sp * sy
    return message


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--static", nargs=8, action="append", default=[])
    parser.add_argument("--moving", nargs=5, action="append", default=[])
    args = parser.parse_args()
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    stop = False

    def request_stop(signum: int, frame: FrameType | None) -> None:
        nonlocal stop
        stop = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    node = Node("tf_publisher")
    statics = []
    for parent, child, *values in args.static:
        numbers = [float(value) for value in values]
        statics.append(transform(node, parent, child, numbers[:3], numbers[3:]))
    if statics:
        StaticTransformBroadcaster(node).sendTransform(statics)
    broadcaster = TransformBroadcaster(node)

    def publish_moving() -> None:
        broadcaster.sendTransform(
            [
                transform(node, parent, child, [float(x), float(y), 0.0], [0.0, 0.0, float(yaw)])
                for parent, child, x, y, yaw in args.moving
            ]
        )

    if args.moving:
        node.create_timer(MOVING_PERIOD, publish_moving)
    print("ready", flush=True)
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
