"""A bare rclpy relay: one zero Twist on cmd_vel per Odometry on odom, nothing else.

The floor that `pronav bench --perf` compares the controller node's odometry-to-cmd_vel latency
with: the same middleware, QoS and Python, and no navigation. Run as
`python -m pronav_bench.relay --ros-args -r __ns:=/relay`.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from pronav_ros.node_runner import spin_until_stopped, stop_on_signals

NODE_NAME = "pronav_relay"
SPIN_PERIOD = 0.05  # wall seconds between checks of the stop request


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
    """Spin as the controller node does (`pronav_ros.node_runner`) until Ctrl-C or SIGTERM."""
    rclpy.init(
        args=list(sys.argv if argv is None else argv),
        signal_handler_options=SignalHandlerOptions.NO,
    )
    stop = stop_on_signals()
    return spin_until_stopped(Relay(), stop, SPIN_PERIOD)


if __name__ == "__main__":
    sys.exit(main())
