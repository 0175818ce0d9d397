"""A process that looks up `TARGET <- SOURCE` through tf2_ros's Buffer and TransformListener and
prints it as JSON (translation x, y, z; quaternion x, y, z, w), or exits 1 after a timeout.

Usage: tf_lookup.py TARGET SOURCE TIMEOUT_S
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.time import Time
from tf2_ros import Buffer, TransformListener


def main() -> int:
    target, source, timeout = sys.argv[1], sys.argv[2], float(sys.argv[3])
    rclpy.init()
    node = Node("tf_lookup")
    buffer = Buffer()
    TransformListener(buffer, node, spin_thread=False)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + timeout
    while not buffer.can_transform(target, source, Time()):
        if time.monotonic() > deadline:
            print(f"no transform {target} <- {source}", file=sys.stderr)
            return 1
        executor.spin_once(timeout_sec=0.1)
    found = buffer.lookup_transform(target, source, Time()).transform
    t, q = found.translation, found.rotation
    print(json.dumps({"translation": [t.x, t.y, t.z], "rotation": [q.x, q.y, q.z, q.w]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
