"""What the recorder tests' talker processes share: a node, and a quiet end on Ctrl-C."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


@contextlib.contextmanager
def talker_node(name: str) -> Iterator[Node]:
    """rclpy up and a node `name`; on leaving, also by Ctrl-C, the node destroyed, rclpy down."""
    rclpy.init()
    node = Node(name)
    try:
        yield node
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def spin_until_stopped(node: Node) -> None:
    """Keep the node's publishers alive, answering requests, until Ctrl-C (SIGINT)."""
    while True:
        rclpy.spin_once(node, timeout_sec=0.1)
