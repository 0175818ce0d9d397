"""What a lifecycle manager (Nav2's lifecycle_manager) does to a managed node, from the test
process: it calls the node's `<node>/get_state` and `<node>/change_state` services
(lifecycle_msgs) with a transition id and waits for the answer."""

from __future__ import annotations

import time

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from ros_probe import Probe

__all__ = ["LifecycleClient", "Transition"]

STATE_RETRY = 2.0  # s before get_state is asked again


class LifecycleClient:
    """The lifecycle services of one node, called through the probe's node."""

    def __init__(self, probe: Probe, node: str, timeout: float = 20.0) -> None:
        self.probe = probe
        self.timeout = timeout
        self._get_state = probe.node.create_client(GetState, f"/{node}/get_state")
        self._change_state = probe.node.create_client(ChangeState, f"/{node}/change_state")
        for client in (self._get_state, self._change_state):
            assert client.wait_for_service(timeout_sec=timeout), f"no {client.srv_name}"

    def state(self) -> str:
        """The label of the node's current state: unconfigured, inactive, active, finalized.

        Asked again, up to `timeout` in all, when an answer does not come within
        STATE_RETRY: a response sent before the server's response writer matched this client's
        reader is lost (the service discovery race of ros2/ros2#1253), and get_state changes
        nothing, so asking again is safe (a transition is not).
        """
        deadline = time.monotonic() + self.timeout
        while True:
            future = self._get_state.call_async(GetState.Request())
            wait = min(STATE_RETRY, deadline - time.monotonic())
            if self.probe.spin_until(future.done, max(wait, 0.0)):
                return str(future.result().current_state.label)
            self._get_state.remove_pending_request(future)
            assert time.monotonic() < deadline, "get_state did not answer"

    def change(self, transition: int) -> bool:
        """Ask for a transition (a lifecycle_msgs/Transition id); whether it succeeded."""
        future = self._change_state.call_async(
            ChangeState.Request(transition=Transition(id=transition))
        )
        assert self.probe.spin_until(future.done, self.timeout), "change_state did not answer"
        return bool(future.result().success)
