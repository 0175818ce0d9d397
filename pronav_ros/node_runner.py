"""Spinning a node until Ctrl-C or SIGTERM, with a last word before the context goes down.

rclpy's own signal handlers shut the context down at once, so a node could not send its last
message (the controller's zero Twist). Nodes started through this module init rclpy with
`SignalHandlerOptions.NO`, and the loop below leaves the spin itself on a signal.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable
from types import FrameType

from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.utilities import try_shutdown


def stop_on_signals() -> threading.Event:
    """An event set by SIGINT or SIGTERM (install before the node exists)."""
    stop = threading.Event()

    def request_stop(signum: int, frame: FrameType | None) -> None:
        del signum, frame
        stop.set()

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    return stop


def spin_until_stopped(
    node: Node, stop: threading.Event, period: float, last_word: Callable[[], None] | None = None
) -> int:
    """Spin `node` until `stop` is set or rclpy is shut down; then call `last_word` (the context
    is still up unless rclpy was shut down elsewhere: see `ok()`), destroy the node and shut
    rclpy down. Returns the exit status 0."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while not stop.is_set():
            executor.spin_once(timeout_sec=period)
    except ExternalShutdownException:
        pass
    finally:
        if last_word is not None:
            last_word()
        executor.shutdown()
        node.destroy_node()
        try_shutdown()
    return 0
