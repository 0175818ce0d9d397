"""A bare rclpy relay: one zero Twist on cmd_vel per Odometry on odom, nothing else.

The floor that `pronav bench --perf` compares the controller node's odometry-to-cmd_vel latency
with: the same middleware, QoS and Python, and no navigation. Run as
`python -m pronav_ros.bench.relay --ros-args -r __ns:=/relay`.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.utilities import try_shutdown

NODE_NAME = "pronav_relay"


class Relay(Node):
    """Republishes a Twist per odometry message, with the controller's QoS (reliable, depth 10)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self._publisher = self.create_publisher(Twist, "cmd_vel", reliable)
        self.create_subscription(Odometry, "odom", self._on_odometry, reliable)
        self._twist = Twist()

    def _on_odometry(self, message: Odometry) -> None:
        del message
        self._publisher.publish(self._twist)


def main(argv: Sequence[str] | None = None) -> int:
    rclpy.init(args=list(sys.argv if argv is None else argv))
    node = Relay()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
