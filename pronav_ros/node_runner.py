"""Spinning a node until Ctrl-C or SIGTERM, with a last word before the context goes down.

rclpy's own signal handlers shut the context down at once, so a node could not send its last
message (the controller's zero Twist). Nodes started through this module init rclpy with
`SignalHandlerOptions.NO`, and the loop below leaves the spin itself on a signal.

The executor is rclpy's `EventsExecutor` (`rclpy.experimental`), written in C++. A callback costs a
fraction of what `SingleThreadedExecutor`'s Python wait-set loop costs (docs/benchmarks.md,
executor figures). The environment variable PRONAV_EXECUTOR=single picks the latter, the fallback
should the experimental executor misbehave somewhere. Every node spun here takes it (controller,
managed controller, simulator, recorder, viewer, the benchmarks' relay); each logs the one it runs
on at start-up.
"""

from __future__ import annotations

import gc
import os
import signal
import threading
from collections.abc import Callable, Mapping
from types import FrameType

from rclpy.context import Context
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.utilities import try_shutdown

EXECUTOR_VARIABLE = "PRONAV_EXECUTOR"
"""The environment variable that chooses the executor of the nodes: one of EXECUTORS."""
EXECUTORS = ("events", "single")
"""`events`: rclpy.experimental.EventsExecutor; `single`: rclpy's SingleThreadedExecutor."""
DEFAULT_EXECUTOR = "events"

PUBLISHER_EVENTS = PublisherEventCallbacks(use_default_callbacks=False)
"""The nodes' publishers' event callbacks: none. rclpy's defaults (a warning on a subscriber of
incompatible QoS or type) are two waitables per publisher. SingleThreadedExecutor's wait set visits
them at every wake: 14 of the controller's 22 (their cost: docs/benchmarks.md). The subscriber's
end warns of the same incompatibility by default (rclpy, rclcpp, RViz), and the nodes'
subscriptions keep their own."""


class ExecutorChoiceError(ValueError):
    """PRONAV_EXECUTOR names no executor."""


def executor_name(environment: Mapping[str, str] | None = None) -> str:
    """The executor PRONAV_EXECUTOR chooses (DEFAULT_EXECUTOR when unset or empty)."""
    env = os.environ if environment is None else environment
    name = env.get(EXECUTOR_VARIABLE, "").strip().lower() or DEFAULT_EXECUTOR
    if name not in EXECUTORS:
        raise ExecutorChoiceError(
            f"{EXECUTOR_VARIABLE} = {env.get(EXECUTOR_VARIABLE)!r} must be one of "
            f"{', '.join(EXECUTORS)}"
        )
    return name


def make_executor(name: str, context: Context | None = None) -> Executor:
    """An executor of the given name (EXECUTORS) on `context` (the default context if None)."""
    if name == "events":
        return EventsExecutor(context=context)
    if name == "single":
        return SingleThreadedExecutor(context=context)
    raise ExecutorChoiceError(f"executor {name!r} must be one of {', '.join(EXECUTORS)}")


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
    """Spin `node` on the executor PRONAV_EXECUTOR chooses until `stop` is set or rclpy is
    shut down; then call `last_word` (the context is still up unless rclpy was shut down
    elsewhere: see `ok()`), destroy the node and shut rclpy down. Returns the exit status: 0,
    or 2 when PRONAV_EXECUTOR names no executor."""
    try:
        name = executor_name()
    except ExecutorChoiceError as error:
        node.get_logger().error(str(error))
        node.destroy_node()
        try_shutdown()
        return 2
    executor = make_executor(name, node.context)
    executor.add_node(node)
    node.get_logger().info(f"spinning on the {name} executor")
    # What start-up built (rclpy, numba's compiler and the kernels: 140 000 objects in the
    # controller) lives as long as the process. Frozen out of the collector's sight, it is
    # walked by no full collection (0.11 s in the controller: two control periods) and not at
    # the exit (the controller's exit on SIGINT took 0.6 s, now 0.26 s).
    gc.collect()
    gc.freeze()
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
