"""A load for the recorder (not collected by pytest): numbered odom and cmd_vel at a high rate.

Waits until every topic has `--subscribers` subscriptions, prints `ready`, then for `--seconds`
publishes, every 10 ms, the next `--odom-rate / 100` Odometry messages (header.stamp.sec = its
sequence number) and `--cmd-rate / 100` Twist messages (linear.x = its sequence number), both
reliable with a history of one second, and prints `tick T ODOM CMD` (time.monotonic() after the
batch and the counts sent so far). Prints `done ODOM CMD` and spins until SIGINT.

    python test/helpers/load_talker.py --odom-rate 1000 --cmd-rate 200 --seconds 30 --subscribers 2
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from talker import spin_until_stopped, talker_node

BATCH_PERIOD = 0.01


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--odom-rate", type=int, default=1000)
    parser.add_argument("--cmd-rate", type=int, default=200)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--subscribers", type=int, default=1)
    args = parser.parse_args()
    with talker_node("load_talker") as node:
        depth = max(args.odom_rate, args.cmd_rate)  # one second of messages kept for resending
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        odom = node.create_publisher(Odometry, "odom", qos)
        cmd = node.create_publisher(Twist, "cmd_vel", qos)
        odometry = Odometry()
        odometry.header.frame_id = "odom"
        odometry.pose.pose.orientation.w = 1.0
        twist = Twist()
        while min(odom.get_subscription_count(), cmd.get_subscription_count()) < (args.subscribers):
            rclpy.spin_once(node, timeout_sec=0.05)
        print("ready", flush=True)
        sent_odom = sent_cmd = 0
        batches = round(args.seconds / BATCH_PERIOD)
        start = time.monotonic()
        for batch in range(1, batches + 1):
            for _ in range(args.odom_rate * batch // 100 - sent_odom):
                odometry.header.stamp.sec = sent_odom
                odom.publish(odometry)
                sent_odom += 1
            for _ in range(args.cmd_rate * batch // 100 - sent_cmd):
                twist.linear.x = float(sent_cmd)
                cmd.publish(twist)
                sent_cmd += 1
            print(f"tick {time.monotonic():.6f} {sent_odom} {sent_cmd}", flush=True)
            time.sleep(max(0.0, start + batch * BATCH_PERIOD - time.monotonic()))
        print(f"done {sent_odom} {sent_cmd}", flush=True)
        spin_until_stopped(node)
    return 0


if __name__ == "__main__":
    sys.exit(main())
