"""A real publisher process for the recorder tests (not collected by pytest).

Node `pronav_controller` (so the recorder stores its parameters) with a parameter
navigation_constant; publishes odom (reliable, sequence number k as header.stamp = k ms),
scan (sensor-data QoS) and ~/state (transient local) once the recorder subscribes to all three.
Prints `ready`, then `sent K T` for odometry message K at time.monotonic() T, then `done`.

    python test/helpers/bag_talker.py --rate 100 --count 0      # 0: until killed
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String
from talker import spin_until_stopped, talker_node

NAVIGATION_CONSTANT = 4.0


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--count", type=int, default=0)
    args = parser.parse_args()
    with talker_node("pronav_controller") as node:
        node.declare_parameter("navigation_constant", NAVIGATION_CONSTANT)
        odom = node.create_publisher(Odometry, "odom", 10)
        scan = node.create_publisher(LaserScan, "scan", qos_profile_sensor_data)
        state = node.create_publisher(
            String, "~/state", QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        )
        while min(p.get_subscription_count() for p in (odom, scan, state)) == 0:
            rclpy.spin_once(node, timeout_sec=0.05)
        state.publish(String(data="TRACKING"))
        print("ready", flush=True)
        sequence = 0
        period = 1.0 / args.rate
        next_time = time.monotonic()
        while args.count == 0 or sequence < args.count:
            message = Odometry()
            message.header.frame_id = "odom"
            message.header.stamp.sec, message.header.stamp.nanosec = divmod(sequence, 1000)
            message.header.stamp.nanosec *= 1_000_000
            message.pose.pose.orientation.w = 1.0
            message.pose.pose.position.x = 0.01 * sequence
            odom.publish(message)
            print(f"sent {sequence} {time.monotonic():.6f}", flush=True)
            if sequence % 10 == 0:
                scan.publish(LaserScan(angle_increment=0.1, range_max=10.0, ranges=[1.0] * 8))
            sequence += 1
            next_time += period
            rclpy.spin_once(node, timeout_sec=0.0)  # answers the recorder's parameter requests
            time.sleep(max(0.0, next_time - time.monotonic()))
        print("done", flush=True)
        spin_until_stopped(node)
    return 0


if __name__ == "__main__":
    sys.exit(main())
