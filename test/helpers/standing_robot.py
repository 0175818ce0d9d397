"""A robot standing still, played by the probe: odometry at a fixed pose and an empty 360-beam
scan at 50 Hz, and goals sent as RViz's "2D Goal Pose" sends them (a controller's inputs under
the test's control)."""

from __future__ import annotations

import math

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.qos import qos_profile_sensor_data
from ros_probe import Probe
from sensor_msgs.msg import LaserScan

from pronav_ros.conversions import stamp_to_seconds

__all__ = ["StandingRobot", "is_zero"]


class StandingRobot:
    """Publishes odometry and scans of a robot at rest at (x, y) every `period` seconds; each
    stream can be stopped on its own (a driver that dies), and what was sent is noted. It
    starts once a controller subscribes to all its topics, unless `wait` is False (a managed
    controller subscribes only once configured)."""

    def __init__(
        self,
        probe: Probe,
        x: float = 0.0,
        y: float = 0.0,
        period: float = 0.02,
        prefix: str = "",
        wait: bool = True,
    ) -> None:
        self.probe = probe
        self.odom_pub = probe.publisher(Odometry, f"{prefix}odom")
        self.scan_pub = probe.publisher(LaserScan, f"{prefix}scan", qos_profile_sensor_data)
        self.goal_pub = probe.publisher(PoseStamped, f"{prefix}goal_pose")
        self.odometry = Odometry()
        self.odometry.header.frame_id = "odom"
        self.odometry.child_frame_id = "base_link"
        self.odometry.pose.pose.position.x = x
        self.odometry.pose.pose.position.y = y
        self.odometry.pose.pose.orientation.w = 1.0
        self.scan = LaserScan(
            angle_min=-math.pi,
            angle_max=math.pi - math.pi / 180,
            angle_increment=math.pi / 180,
            range_min=0.05,
            range_max=10.0,
            ranges=[math.inf] * 360,
        )
        self.scan.header.frame_id = "base_link"
        self.sending_odometry = True
        self.sending_scans = True
        self.published = 0  # odometry messages
        self.stamps: set[float] = set()  # header stamps (s) of the odometry and scans sent
        self.goal_stamps: list[float] = []
        probe.node.create_timer(period, self._publish)
        if wait:
            assert probe.wait_for_subscribers([self.odom_pub, self.scan_pub, self.goal_pub])

    def _publish(self) -> None:
        stamp = self.probe.node.get_clock().now().to_msg()
        self.stamps.add(stamp_to_seconds(stamp))
        if self.sending_odometry:
            self.odometry.header.stamp = stamp
            self.odom_pub.publish(self.odometry)
            self.published += 1
        if self.sending_scans:
            self.scan.header.stamp = stamp
            self.scan_pub.publish(self.scan)

    def send_goal(self, x: float, y: float, frame: str = "odom") -> None:
        goal = PoseStamped()
        goal.header.frame_id = frame
        goal.header.stamp = self.probe.node.get_clock().now().to_msg()
        goal.pose.position.x = x
        goal.pose.position.y = y
        goal.pose.orientation.w = 1.0
        self.goal_stamps.append(stamp_to_seconds(goal.header.stamp))
        self.goal_pub.publish(goal)


def is_zero(twist: Twist) -> bool:
    """A Twist of six zeros: the robot told to stop."""
    return (
        twist.linear.x,
        twist.linear.y,
        twist.linear.z,
        twist.angular.x,
        twist.angular.y,
        twist.angular.z,
    ) == (0.0,) * 6
