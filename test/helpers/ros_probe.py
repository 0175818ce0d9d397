"""Test-side helpers for DDS tests: a probe node; nodes run as processes (pronav_ros.cli.launcher).

The probe is a real rclpy node in the test process, in its own Context on the test's domain:
it publishes inputs (odometry, scans, goals), records what the node under test publishes and
calls its parameter services. It spins on rclpy's EventsExecutor, as the nodes do by default:
it shares the cores with the loop it watches, and a callback costs less there. Waiting is
bounded (`spin_until` returns False on timeout); tests assert on what arrived, never on how
long it took.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import rclpy
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import SetParametersResult
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.context import Context
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from pronav_ros.cli.launcher import NodeProcess, find_executable, ros_arguments

__all__ = ["LATCHED", "NodeProcess", "Probe", "executable", "ros_arguments"]

RETRY_PERIOD = 2.0
"""Seconds the probe waits for a service's reply before it asks again (Probe._call)."""
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


def executable(name: str) -> str:
    """The path of an installed executable of the package."""
    found = find_executable(name)
    if found is None:
        raise FileNotFoundError(f"executable {name!r} is not installed (run make venv)")
    return found


class Probe:
    """A node of the test process on the test's DDS domain."""

    def __init__(self, domain_id: int, name: str = "probe") -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = Node(name, context=self.context)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

    def spin_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Spin until `done()` holds or `timeout` seconds (wall) passed; return done()."""
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)

    def record(self, msg_type: Any, topic: str, qos: QoSProfile | int = 10) -> list[Any]:
        """Every message that arrives on `topic`, appended to the returned list."""
        received: list[Any] = []
        self.node.create_subscription(msg_type, topic, received.append, qos)
        return received

    def publisher(self, msg_type: Any, topic: str, qos: QoSProfile | int = 10) -> Publisher:
        return self.node.create_publisher(msg_type, topic, qos)

    def wait_for_subscribers(self, publishers: Iterable[Publisher], timeout: float = 20.0) -> bool:
        return self.spin_until(
            lambda: all(p.get_subscription_count() > 0 for p in publishers), timeout
        )

    def set_parameters(
        self,
        node: str,
        values: Mapping[str, object] | list[tuple[str, object]],
        timeout: float = 10.0,
    ) -> list[SetParametersResult]:
        """Set each value through the node's ~/set_parameters service, one result per value
        (rclpy sets them one by one, in order)."""
        pairs = list(values.items()) if isinstance(values, Mapping) else values
        request = SetParameters.Request(
            parameters=[
                ParameterMsg(name=name, value=Parameter(name, value=value).get_parameter_value())
                for name, value in pairs
            ]
        )
        response = self._call(SetParameters, f"/{node}/set_parameters", request, timeout)
        return list(response.results)

    def get_parameters(self, node: str, names: list[str], timeout: float = 10.0) -> list[Any]:
        request = GetParameters.Request(names=names)
        response = self._call(GetParameters, f"/{node}/get_parameters", request, timeout)
        return [
            Parameter.from_parameter_msg(ParameterMsg(name=name, value=value)).value
            for name, value in zip(names, response.values, strict=True)
        ]

    def _call(self, service_type: Any, service: str, request: Any, timeout: float) -> Any:
        """The response to an idempotent request, asked again every RETRY_PERIOD: a reply is
        lost when the server answers before its reply writer has matched this client's reader,
        which wait_for_service, seeing the request side only, does not wait for."""
        client = self.node.create_client(service_type, service)
        try:
            assert client.wait_for_service(timeout_sec=timeout), f"no {service}"
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                future = client.call_async(request)
                if self.spin_until(future.done, min(RETRY_PERIOD, deadline - time.monotonic())):
                    return future.result()
            raise AssertionError(f"{service} did not answer within {timeout:g} s")
        finally:
            self.node.destroy_client(client)
