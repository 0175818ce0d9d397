"""A real goal publisher for the recorder tests (not collected by pytest).

Publishes one goal on goal_pose (frame odom, x = 3, y = -1), latched (transient local, depth 1)
or volatile as RViz's "2D Goal Pose" does, prints `sent`, and keeps its publisher alive until
SIGINT, so that a recorder started afterwards sees a publisher of goal_pose.

    python test/helpers/goal_sender.py --latched
"""

from __future__ import annotations

import argparse
import sys

from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from talker import spin_until_stopped, talker_node

GOAL_X, GOAL_Y = 3.0, -1.0


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--latched", action="store_true")
    args = parser.parse_args()
    with talker_node("goal_sender") as node:
        durability = DurabilityPolicy.TRANSIENT_LOCAL if args.latched else DurabilityPolicy.VOLATILE
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=durability)
        publisher = node.create_publisher(PoseStamped, "goal_pose", qos)
        goal = PoseStamped()
        goal.header.frame_id = "odom"
        goal.header.stamp = node.get_clock().now().to_msg()
        goal.pose.position.x, goal.pose.position.y = GOAL_X, GOAL_Y
        goal.pose.orientation.w = 1.0
        publisher.publish(goal)
        print("sent", flush=True)
        spin_until_stopped(node)
    return 0


if __name__ == "__main__":
    sys.exit(main())
