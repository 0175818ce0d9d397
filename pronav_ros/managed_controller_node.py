"""Node `pronav_controller` as a managed node (executable `managed_controller`).

The controller of `controller_node` (the same parameters, topics and behaviour) brought up
through the lifecycle transitions of rclpy.lifecycle, as Nav2 brings up its servers; a lifecycle
manager drives it through the services `~/get_state` and `~/change_state`:

  unconfigured  the parameters are declared (a bad start-up value stops the process, as with
                `controller`); no topics
  configure     -> inactive: the publishers (cmd_vel and the views) exist; nothing is published,
                nothing is subscribed, no timer runs
  activate      -> active: the subscriptions, the control timer and the watchdog; the node
                drives exactly as `controller` does
  deactivate    -> inactive: a zero Twist (acknowledged), the goal dropped (state IDLE
                published), the subscriptions and timers removed
  cleanup       -> unconfigured: a zero Twist, the publishers removed
  shutdown      -> finalized: a zero Twist if the publishers exist, everything removed
A transition whose work raised is logged and leaves the node unconfigured with the robot stopped.
A transition that the current state does not offer (activate while unconfigured, ...) is
refused (success false) with the cause logged once: rclpy's own service would raise and end
the process.
Ctrl-C or SIGTERM in any state: a zero Twist if configured, then exit status 0.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass

import rclpy
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn
from rclpy.publisher import Publisher
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription
from rclpy.timer import Timer
from rclpy.utilities import try_shutdown

from pronav_core.navigation.config import NavigatorConfig
from pronav_core.navigation.supervisor import ControlSupervisor, SupervisorTiming
from pronav_ros.cause_log import CauseLog
from pronav_ros.controller_node import WATCHDOG_PERIOD, ControllerNode, ControllerStartupError
from pronav_ros.controller_params import NODE_NAME, NodeSettings
from pronav_ros.node_runner import spin_until_stopped, stop_on_signals

SUCCESS = TransitionCallbackReturn.SUCCESS


@dataclass(frozen=True)
class Baseline:
    """The node's publishers, subscriptions and timers before a bring-up step: whatever is not
    in it was created by that step (or since, as a control timer restarted by an update)."""

    publishers: frozenset[Publisher]
    subscriptions: frozenset[Subscription]
    timers: frozenset[Timer]


class ManagedControllerNode(LifecycleNodeMixin, ControllerNode):
    """`pronav_controller` with the lifecycle state machine: it drives only while active."""

    def __init__(self) -> None:
        ControllerNode.__init__(self, managed=True)
        LifecycleNodeMixin.__init__(self)
        self._outputs: Baseline | None = None
        """Set while configured: the entities before the publishers were created."""
        self._inputs: Baseline | None = None
        """Set while active: the entities before the subscriptions and timers were created."""
        self._refusals = CauseLog(self.get_logger().get_child("lifecycle").warning)
        self._guard_change_state()
        self.get_logger().info("unconfigured: waiting for a lifecycle manager (configure)")

    # ---------------------------------------------------------- transitions
    def _guard_change_state(self) -> None:
        """Answer a request for a transition the current state does not offer with success
        false, before rclpy's handler (which raises on it) sees it."""
        service = self._service_change_state
        handle = service.callback

        def change_state(
            request: ChangeState.Request, response: ChangeState.Response
        ) -> ChangeState.Response:
            if self._offered(request.transition):
                return handle(request, response)
            label = self._state_machine.current_state[1]
            wanted = request.transition.label or str(request.transition.id)
            self._refusals.report(
                f"{label} {wanted}",
                f"transition {wanted!r} refused: not offered in state {label!r}",
            )
            response.success = False
            return response

        service.callback = change_state

    def _offered(self, transition: Transition) -> bool:
        """Whether the current state offers `transition` (by label if it has one, else by id,
        as rclpy's service reads a request)."""
        for offered in self._state_machine.available_transitions:
            offered_id, offered_label = offered[0], offered[1]
            if (
                offered_label == transition.label
                if transition.label
                else offered_id == transition.id
            ):
                return True
        return False

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Unconfigured -> inactive: settings from the current parameters, the publishers."""
        return self._transition("configure", self._configure)

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Inactive -> active: the subscriptions, the control timer, the watchdog."""
        return self._transition("activate", self._activate)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Active -> inactive: a zero Twist, the goal dropped, the inputs closed."""
        return self._transition("deactivate", self._deactivate)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Inactive -> unconfigured: a zero Twist, the publishers removed."""
        return self._transition("cleanup", self._cleanup)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Any primary state -> finalized: the robot stopped, everything removed."""
        return self._transition("shutdown", self._tear_down)

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """A transition's work raised: stop the robot and go back to unconfigured."""
        self._tear_down()
        return SUCCESS

    def _transition(self, name: str, work: Callable[[], None]) -> TransitionCallbackReturn:
        """Run a transition's work; an exception is logged (rclpy would swallow it) and raised
        again, which sends the state machine to error processing (`on_error`)."""
        try:
            work()
        except Exception as error:
            self.get_logger().error(f"{name} failed: {error!r}")
            raise
        self.get_logger().info(f"{name}: done")
        return SUCCESS

    def _configure(self) -> None:
        self._settings = NodeSettings.from_values(self._values)
        self._outputs = baseline(self)
        self._open_outputs()

    def _activate(self) -> None:
        self._inputs = baseline(self)
        self._open_inputs()

    def _deactivate(self) -> None:
        self.stop_robot()
        self._close_inputs()
        self._supervisor = ControlSupervisor(
            NavigatorConfig.from_parameters(self._values),
            SupervisorTiming.from_parameters(self._values),
        )
        self._publish_state()

    def _cleanup(self) -> None:
        self.stop_robot()
        self._close_outputs()

    def _tear_down(self) -> None:
        self.stop_robot()
        self._close_inputs()
        self._close_outputs()

    # -------------------------------------------------------------- entities
    def _close_inputs(self) -> None:
        if self._inputs is None:
            return
        for subscription in set(self.subscriptions) - self._inputs.subscriptions:
            self.destroy_subscription(subscription)
        for timer in set(self.timers) - self._inputs.timers:
            self.destroy_timer(timer)
        self._control_timer = None
        self._inputs = None

    def _close_outputs(self) -> None:
        if self._outputs is None:
            return
        for publisher in set(self.publishers) - self._outputs.publishers:
            self.destroy_publisher(publisher)
        self._outputs = None

    def _restart_control_timer(self) -> None:
        """A control timer only while active (a parameter update may ask for one earlier)."""
        if self._inputs is not None:
            super()._restart_control_timer()

    def stop_robot(self) -> None:
        """The zero Twist, once the publishers exist (configured)."""
        if self._outputs is not None:
            super().stop_robot()


def baseline(node: ControllerNode) -> Baseline:
    """The node's publishers, subscriptions and timers now."""
    return Baseline(
        frozenset(node.publishers), frozenset(node.subscriptions), frozenset(node.timers)
    )


def main(args: list[str] | None = None) -> int:
    """Entry point of `managed_controller`: spin in whatever state the manager asks for until
    Ctrl-C or SIGTERM, then stop the robot (if configured) and exit."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals()
    try:
        node = ManagedControllerNode()
    except ControllerStartupError as error:
        print(f"{NODE_NAME}: {error}", file=sys.stderr)
        try_shutdown()
        return 2
    return spin_until_stopped(node, stop, WATCHDOG_PERIOD, last_word=node.stop_robot)


if __name__ == "__main__":
    sys.exit(main())
