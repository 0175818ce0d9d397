"""Faults across processes over real DDS: nodes killed and restarted, scans lost, a goal that
cannot be reached, the recorder under load and killed.

The simulator, the controller and the recorder run as the package's executables in their own
processes on the test's domain; the test process (the probe) sends goals as RViz does and
records odom, cmd_vel, collision and ~/state with their arrival times. Bounds on waits are
generous and never asserted on; the timed assertions are the timeouts the issue names, measured
in sim time where the simulator provides it (odometry stamps), else on the wall clock with the
margin written beside them.
"""

from __future__ import annotations

import math
import random
import signal
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.qos import qos_profile_sensor_data
from reliability_rig import (
    DRIVING,
    Arrivals,
    Child,
    first_index,
    odometry_time,
)
from ros_probe import LATCHED, NodeProcess, Probe, executable, ros_arguments
from sensor_msgs.msg import LaserScan
from standing_robot import is_zero
from std_msgs.msg import String

from pronav_core.navigation.config import NavigatorConfig
from pronav_ros.bags import topics
from pronav_ros.bags.reader import read_bag
from pronav_ros.cli.launcher import (
    controller_parameters_for,
    simulator_parameters_for,
    write_parameters_file,
)
from pronav_ros.command_record import parse_record
from pronav_ros.controller_node import WATCHDOG_PERIOD
from pronav_ros.controller_params import NODE_NAME
from pronav_ros.diagnostics import diagnostics_values
from pronav_ros.recorder_node import SPLIT_CHECK_PERIOD
from sim_node.world import World, load_world

pytestmark = pytest.mark.dds

WAIT = 60.0  # wall seconds: bound on every wait, never asserted on
STEP = 0.05  # sim seconds per simulator step (its default step_rate of 20 Hz)
DELIVERY = 0.25  # wall seconds a message may take from a publish to the probe, generous
EPS = 1e-6  # sim seconds: float rounding of sums of steps
STATE_TOPIC = f"/{NODE_NAME}/state"
DEFAULTS = NavigatorConfig()

LASER = "laser: {beams: 180, fov: 6.283185307179586, range_min: 0.05, range_max: 10.0, rate: 20.0}"
LIMITS = "limits: {v_max: 1.0, w_max: 2.0, a_max: 2.0, alpha_max: 4.0}"
OPEN_WORLD = f"""\
robot: {{x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}}
{LASER}
{LIMITS}
obstacles:
  - {{type: circle, x: 4.0, y: 1.6, radius: 0.5}}
"""
BLOCKED_WORLD = f"""\
robot: {{x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}}
{LASER}
{LIMITS}
obstacles:
  - {{type: circle, x: 3.5, y: 0.0, radius: 0.6}}
  - {{type: circle, x: 5.0, y: 1.5, radius: 0.4}}
"""
ENCLOSED_WORLD = f"""\
robot: {{x: 0.0, y: 0.0, yaw: 0.0, radius: 0.25}}
{LASER}
{LIMITS}
obstacles:
  - {{type: polygon, points: [[4.5, -1.5], [7.5, -1.5], [7.5, -1.3], [4.5, -1.3]]}}
  - {{type: polygon, points: [[4.5, 1.3], [7.5, 1.3], [7.5, 1.5], [4.5, 1.5]]}}
  - {{type: polygon, points: [[4.5, -1.5], [4.7, -1.5], [4.7, 1.5], [4.5, 1.5]]}}
  - {{type: polygon, points: [[7.3, -1.5], [7.5, -1.5], [7.5, 1.5], [7.3, 1.5]]}}
"""


class Loop:
    """A world's simulator and controller in their own processes, and what the probe sees."""

    def __init__(
        self,
        probe: Probe,
        env: dict[str, str],
        log_dir: Path,
        world_text: str,
        simulator: dict[str, object] | None = None,
        controller: dict[str, object] | None = None,
        scan_topic: str = "scan",
    ) -> None:
        self.probe = probe
        self.env = env
        self.log_dir = log_dir
        self.world_file = log_dir / "world.yaml"
        self.world_file.write_text(world_text)
        self.world: World = load_world(self.world_file)
        self.odometry: Arrivals[Odometry] = Arrivals(probe, Odometry, "odom")
        self.commands: Arrivals[Twist] = Arrivals(probe, Twist, "cmd_vel")
        self.states: Arrivals[String] = Arrivals(probe, String, STATE_TOPIC, LATCHED)
        self.collisions: Arrivals[String] = Arrivals(probe, String, "collision")
        self.diagnostics: Arrivals[DiagnosticArray] = Arrivals(
            probe, DiagnosticArray, f"/{NODE_NAME}/diagnostics"
        )
        self.goal_pub = probe.publisher(PoseStamped, "goal_pose")
        self.simulator_parameters = simulator_parameters_for(self.world_file) | (simulator or {})
        self.scan_topic = scan_topic
        self.processes: list[NodeProcess] = []
        self.controller_parameters = controller_parameters_for(self.world) | (controller or {})
        params = write_parameters_file(
            log_dir / "controller.yaml", NODE_NAME, self.controller_parameters
        )  # type: ignore[arg-type]
        self.controller = self._start(
            "controller", [executable("controller"), "--ros-args", "--params-file", str(params)]
        )
        self.simulator = self.start_simulator()
        assert probe.spin_until(
            lambda: (
                bool(self.odometry)
                and self.state == "IDLE"
                and self.goal_pub.get_subscription_count() > 0
            ),
            WAIT,
        ), self.logs()

    def _start(self, name: str, command: list[str]) -> NodeProcess:
        process = NodeProcess(
            name, command, self.env, self.log_dir / f"{name}{len(self.processes)}.log"
        )
        self.processes.append(process)
        return process

    def start_simulator(self) -> NodeProcess:
        command = [executable("simulator"), *ros_arguments(self.simulator_parameters)]  # type: ignore[arg-type]
        if self.scan_topic != "scan":
            command += ["-r", f"scan:={self.scan_topic}"]
        return self._start("simulator", command)

    def logs(self) -> str:
        return "\n".join(f"--- {p.name}\n{p.log()[-3000:]}" for p in self.processes)

    def stop(self) -> None:
        for process in self.processes:
            process.stop()

    # -- what the probe sees
    @property
    def state(self) -> str | None:
        last = self.states.last
        return None if last is None else last.data

    @property
    def position(self) -> tuple[float, float]:
        last = self.odometry.last
        assert last is not None
        return last.pose.pose.position.x, last.pose.pose.position.y

    def answered_odometry(self, state: str | None = None) -> list[float]:
        """The stamps (sim time) of the odometry the controller's command records answered, in
        order; only those of records in `state` if given."""
        stamps = []
        for item in self.diagnostics.items:
            values = diagnostics_values(item.message)
            record = parse_record(values)
            if record is None or record.answered.odometry is None:
                continue
            if state is None or values.get("state") == state:
                stamps.append(record.answered.odometry)
        return stamps

    def last_answered_odometry(self) -> float:
        """The stamp (sim time) of the odometry the controller's last command record answered."""
        stamps = self.answered_odometry()
        assert stamps, "no command records from the controller"
        return stamps[-1]

    def send_goal(self, x: float, y: float) -> None:
        goal = PoseStamped()
        goal.header.frame_id = "odom"
        goal.pose.position.x = x
        goal.pose.position.y = y
        goal.pose.orientation.w = 1.0
        self.goal_pub.publish(goal)

    def driving(self) -> bool:
        last = self.commands.last
        return self.state in DRIVING and last is not None and last.linear.x > 0.0

    def describe(self) -> str:
        states = [s.message.data for s in self.states.items]
        return (
            f"states {states}, at {self.position}, collisions "
            f"{[c.message.data for c in self.collisions.items]}\n{self.logs()}"
        )


@pytest.fixture
def probe(dds_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[Probe]:
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    probe = Probe(dds_domain, "faults_probe")
    yield probe
    probe.close()


@pytest.fixture
def loops(probe: Probe, dds_env: dict[str, str], tmp_path: Path) -> Iterator[list[Loop]]:
    started: list[Loop] = []
    yield started
    for loop in started:
        loop.stop()


def start_loop(
    loops: list[Loop],
    probe: Probe,
    env: dict[str, str],
    tmp_path: Path,
    world: str,
    **options: object,
) -> Loop:
    loop = Loop(probe, env, tmp_path, world, **options)  # type: ignore[arg-type]
    loops.append(loop)
    return loop


def assert_reached(loop: Loop, goal: tuple[float, float]) -> None:
    assert loop.probe.spin_until(lambda: loop.state in ("REACHED", "FAILED"), WAIT), loop.describe()
    assert loop.state == "REACHED", loop.describe()
    assert loop.collisions.items == [], loop.describe()
    assert loop.probe.spin_until(lambda: is_zero(loop.commands.items[-1].message), WAIT)
    # where the robot came to rest: the probe's odometry may lag the state by a few steps of
    # a lockstep loop running many times faster than real time
    assert loop.probe.spin_until(
        lambda: loop.odometry.last is not None and loop.odometry.last.twist.twist.linear.x == 0.0,
        WAIT,
    ), loop.describe()
    x, y = loop.position
    assert math.hypot(x - goal[0], y - goal[1]) <= loop.world.goal_tolerance + 0.05


# ---------------------------------------------------------------------- simulator dies
@pytest.mark.wall_clock
def test_a_killed_simulator_makes_the_controller_stale_and_a_restarted_one_resumes_the_goal(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path, loops: list[Loop]
) -> None:
    # twice real time, not lockstep: a lockstep run passes x = 2 m faster than the probe looks
    loop = start_loop(
        loops, probe, dds_env, tmp_path, OPEN_WORLD, simulator={"real_time_factor": 2.0}
    )
    clock_timeout = float(loop.controller_parameters.get("clock_timeout", 2.0))  # type: ignore[arg-type]
    goal = (8.0, 0.0)
    loop.send_goal(*goal)
    assert probe.spin_until(lambda: loop.position[0] > 2.0 and loop.driving(), WAIT), (
        loop.describe()
    )

    loop.simulator.process.kill()
    loop.simulator.process.wait()
    killed = len(loop.commands)
    assert probe.spin_until(
        lambda: (
            loop.state == "STALE"
            and bool(loop.commands.since(killed))
            and is_zero(loop.commands.items[-1].message)
        ),
        WAIT,
    ), loop.describe()
    last_odometry = loop.odometry.items[-1].time
    zero = next(
        item
        for item in loop.commands.items[killed:]
        if is_zero(item.message) and item.time > last_odometry
    )
    stopped_after = zero.time - last_odometry
    print(
        f"simulator killed: zero Twist {stopped_after:.3f} s after the last odometry "
        f"(clock_timeout {clock_timeout:g} s)"
    )
    # on sim time the inputs do not age while /clock stands still: the stopped clock is seen
    # on the steady clock; bound: clock_timeout, one watchdog period and two deliveries
    assert clock_timeout - 0.05 <= stopped_after <= clock_timeout + WATCHDOG_PERIOD + DELIVERY
    assert "STALE: node clock stood still" in loop.controller.log()

    probe.spin_for(0.5)
    assert loop.state == "STALE" and loop.controller.running()
    stale_mark = len(loop.states)
    restarted_at, restarted_commands = len(loop.odometry), len(loop.commands)
    loop.simulator = loop.start_simulator()
    assert probe.spin_until(lambda: len(loop.odometry) > restarted_at, WAIT), loop.describe()
    # the new simulator's time starts at 0 (time went back); when discovery is slow (a loaded
    # machine: 2.5 s once) its time has passed the old one's by its first odometry the
    # controller takes, and the robot's pose jumped back to the start instead: both restart
    assert probe.spin_until(
        lambda: "the navigator restarts from the current pose" in loop.controller.log(), WAIT
    ), f"the controller did not see the simulator start afresh: {loop.describe()}"
    # what follows the restart is judged from the recorded states and commands, not by looks
    assert probe.spin_until(
        lambda: any(command.linear.x > 0.0 for command in loop.commands.since(restarted_commands)),
        WAIT,
    ), loop.describe()
    assert next(s.data for s in loop.states.since(stale_mark)) in DRIVING
    assert_reached(loop, goal)
    assert "resuming the goal" in loop.controller.log()


# --------------------------------------------------------------------- controller dies
def test_a_killed_controller_leaves_the_robot_stopped_by_the_simulator_within_cmd_timeout(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path, loops: list[Loop]
) -> None:
    cmd_timeout = 0.3
    a_max = 2.0
    loop = start_loop(
        loops,
        probe,
        dds_env,
        tmp_path,
        OPEN_WORLD.replace("obstacles:\n  - {type: circle, x: 4.0, y: 1.6, radius: 0.5}\n", ""),
        simulator={"real_time_factor": 1.0, "cmd_timeout": cmd_timeout},
    )
    loop.send_goal(12.0, 0.0)
    assert probe.spin_until(
        lambda: loop.odometry.last is not None and loop.odometry.last.twist.twist.linear.x >= 0.95,
        WAIT,
    ), loop.describe()
    loop.controller.process.kill()
    loop.controller.process.wait()
    # 2 s of sim time after the kill, however long the wall takes: with another test beside
    # it, the probe once received no odometry for the 2 s of wall time it used to wait
    killed = odometry_time(loop.odometry.last)
    assert probe.spin_until(lambda: odometry_time(loop.odometry.last) >= killed + 2.0, WAIT), (
        loop.describe()
    )
    commanded = loop.last_answered_odometry()  # exact: the sim time the controller answered
    after = [
        item.message for item in loop.odometry.items if odometry_time(item.message) >= commanded
    ]
    cruise = after[0].twist.twist.linear.x
    slowing = first_index(after, lambda m: m.twist.twist.linear.x < cruise - 1e-6)
    stopped = first_index(
        after, lambda m: m.twist.twist.linear.x == 0.0 and m.twist.twist.angular.z == 0.0
    )
    assert slowing is not None and stopped is not None, [m.twist.twist.linear.x for m in after]
    slowed_at, stopped_at = odometry_time(after[slowing]), odometry_time(after[stopped])
    print(
        f"controller killed: the simulator slowed the robot {slowed_at - commanded:.3f} s "
        f"(sim) after the last command and stopped it {stopped_at - commanded:.3f} s after "
        f"(cmd_timeout {cmd_timeout:g} s)"
    )
    # slack: the step the command arrived in, the step that sees the timeout, the step slowing,
    # and the step of a last command whose record the kill cut off
    assert cmd_timeout - EPS <= slowed_at - commanded <= cmd_timeout + 4 * STEP + EPS
    assert stopped_at - commanded <= cmd_timeout + cruise / a_max + 4 * STEP + EPS
    assert all(m.twist.twist.linear.x == 0.0 for m in after[stopped:])
    assert loop.collisions.items == []


# ------------------------------------------------------------------------ scans dropped
class LossyScanRelay:
    """Relays the simulator's scans to the controller, losing some (best effort): each scan
    is dropped with probability 1/2, but never more than `max_dropped` in a row, or every scan
    while `blackout` is set."""

    def __init__(self, probe: Probe, source: str, max_dropped: int, seed: int = 7) -> None:
        self.publisher = probe.publisher(LaserScan, "scan", qos_profile_sensor_data)
        self.random = random.Random(seed)
        self.max_dropped = max_dropped
        self.dropped_in_a_row = 0
        self.blackout = False
        self.relayed: list[tuple[float, float]] = []  # (stamp, wall arrival)
        self.dropped = 0
        probe.node.create_subscription(LaserScan, source, self._on_scan, qos_profile_sensor_data)

    def _on_scan(self, scan: LaserScan) -> None:
        drop = self.blackout or (
            self.dropped_in_a_row < self.max_dropped and self.random.random() < 0.5
        )
        if drop:
            self.dropped += 1
            self.dropped_in_a_row += 1
            return
        self.dropped_in_a_row = 0
        self.publisher.publish(scan)
        self.relayed.append((odometry_time(scan), time.monotonic()))


def test_lost_scans_are_driven_through_and_a_gap_longer_than_scan_timeout_stops_the_robot(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path, loops: list[Loop]
) -> None:
    scan_timeout = 0.5
    loop = start_loop(
        loops,
        probe,
        dds_env,
        tmp_path,
        BLOCKED_WORLD,
        controller={"scan_timeout": scan_timeout},
        scan_topic="scan_raw",
    )
    # gaps of at most 5 lost scans (0.3 s at 20 Hz) stay below scan_timeout
    relay = LossyScanRelay(probe, "scan_raw", max_dropped=5)
    goal = (7.0, 0.0)
    assert probe.spin_until(lambda: len(relay.relayed) > 5, WAIT), loop.describe()
    loop.send_goal(*goal)
    assert probe.spin_until(loop.driving, WAIT), loop.describe()
    lossy = len(loop.states)
    assert probe.spin_until(lambda: loop.position[0] > 1.5, WAIT), loop.describe()
    states = [s.data for s in loop.states.since(lossy)]
    assert "STALE" not in states, f"stopped by gaps shorter than scan_timeout: {states}"
    assert relay.dropped > 5, "no scan was lost"

    blackout = len(loop.states)
    relay.blackout = True
    assert probe.spin_until(lambda: loop.state == "STALE", WAIT), loop.describe()
    last_scan = relay.relayed[-1][0]  # its stamp
    assert probe.spin_until(
        lambda: loop.odometry.last is not None and loop.odometry.last.twist.twist.linear.x == 0.0,
        WAIT,
    )
    assert probe.spin_until(lambda: loop.answered_odometry("STALE"), WAIT), loop.describe()
    # exact sim times: the last scan's stamp, the odometry the first STALE command answered and
    # the first odometry at rest after it (the probe's own view of the sim time lags by a step or
    # more when the lockstep runs many times faster than real time: its latest odometry, when it
    # looks, can be seconds of sim time after the robot stopped)
    stale_at = loop.answered_odometry("STALE")[0]
    stopped_at = min(
        odometry_time(item.message)
        for item in loop.odometry.items
        if item.message.twist.twist.linear.x == 0.0 and odometry_time(item.message) >= stale_at
    )
    print(
        f"scans lost: STALE {stale_at - last_scan:.3f} s (sim) after the last scan, robot "
        f"stopped {stopped_at - stale_at:.3f} s after its first STALE command "
        f"(scan_timeout {scan_timeout:g} s)"
    )
    # slack: the relay's hop (the scan's age counts from when the controller has it; the loop,
    # about 7x real time, runs on meanwhile: 0.5-0.65 s measured) and the steps in which the
    # controller sees it stale and publishes the zero
    assert stale_at - last_scan <= scan_timeout + 5 * STEP + EPS
    # then the simulator brakes at a_max = 2 m/s² from at most v_max = 1 m/s
    assert stopped_at - stale_at <= 1.0 / 2.0 + 2 * STEP + EPS
    assert [s.data for s in loop.states.since(blackout)] == ["STALE"]
    assert "STALE: scan" in loop.controller.log()

    relay.blackout = False
    assert_reached(loop, goal)
    assert relay.dropped > 20


# --------------------------------------------------------------------- unreachable goal
def progress_deadline(
    odometry: list[Odometry], goal: tuple[float, float], progress_distance: float
) -> float:
    """Sim time of the last progress toward `goal` by the navigator's rule (the range fell
    progress_distance below its best so far)."""
    best, progress_at = math.inf, odometry_time(odometry[0])
    for message in odometry:
        position = message.pose.pose.position
        goal_range = math.hypot(goal[0] - position.x, goal[1] - position.y)
        if goal_range < best - progress_distance or not math.isfinite(best):
            best, progress_at = goal_range, odometry_time(message)
    return progress_at


def test_an_enclosed_goal_fails_within_progress_timeout_stopped_and_without_collision(
    probe: Probe, dds_env: dict[str, str], tmp_path: Path, loops: list[Loop]
) -> None:
    progress_timeout = 6.0
    loop = start_loop(
        loops,
        probe,
        dds_env,
        tmp_path,
        ENCLOSED_WORLD,
        controller={"progress_timeout": progress_timeout},
    )
    goal = (6.0, 0.0)
    sent = len(loop.odometry)
    loop.send_goal(*goal)
    assert probe.spin_until(lambda: loop.state in ("FAILED", "REACHED"), WAIT), loop.describe()
    assert loop.state == "FAILED", loop.describe()
    # the odometry the first FAILED command answered: the probe's own receipt of the state can
    # lag the loop by a few steps on a loaded machine
    assert probe.spin_until(lambda: loop.answered_odometry("FAILED"), WAIT), loop.describe()
    failed_at = loop.answered_odometry("FAILED")[0]
    assert probe.spin_until(lambda: is_zero(loop.commands.items[-1].message), WAIT)
    assert probe.spin_until(
        lambda: (
            loop.odometry.last is not None
            and (loop.odometry.last.twist.twist.linear.x, loop.odometry.last.twist.twist.angular.z)
            == (0.0, 0.0)
        ),
        WAIT,
    ), "the robot was not stopped"
    resting = loop.position
    probe.spin_for(1.0)
    assert loop.position == resting, "the robot moved after FAILED"
    assert loop.collisions.items == [], loop.describe()
    last_progress = progress_deadline(
        [item.message for item in loop.odometry.items[sent:]],
        goal,
        float(
            loop.controller_parameters.get(
                "progress_distance",  # type: ignore[arg-type]
                DEFAULTS.progress_distance,
            )
        ),
    )
    print(
        f"enclosed goal: FAILED at t = {failed_at:.2f} s (sim), "
        f"{failed_at - last_progress:.2f} s after the last progress "
        f"(progress_timeout {progress_timeout:g} s)"
    )
    assert (
        progress_timeout - 2 * STEP - EPS
        <= failed_at - last_progress
        <= progress_timeout + 3 * STEP + EPS
    )


# ------------------------------------------------------------------ the recorder, loaded
LOAD_SECONDS = 30.0
ODOM_RATE, CMD_RATE = 1000, 200  # messages per second: 1200 in all
KILLED_SPLIT = 2.0  # split_seconds of the recorder that is killed


def recorder(bag: Path, name: str, split_seconds: float, env: dict[str, str]) -> Child:
    return Child(
        [
            executable("recorder"),
            "--ros-args",
            "-r",
            f"__node:={name}",
            "-p",
            f"output:={bag}",
            "-p",
            f"split_seconds:={split_seconds}",
            "-p",
            "topics:=odom,cmd_vel",
            "-p",
            "discovery_period:=0.1",
        ],
        env,
    )


def recorded_sequences(bag_path: Path) -> tuple[list[int], list[int]]:
    bag = read_bag(bag_path)  # every count checked against the bag's own metadata
    return (
        [m.message.header.stamp.sec for m in bag.on(topics.ODOM)],
        [round(m.message.linear.x) for m in bag.on(topics.CMD_VEL)],
    )


@pytest.mark.slow
@pytest.mark.wall_clock
def test_the_recorder_keeps_every_message_of_a_30_s_load_and_a_sigkill_loses_at_most_a_part(
    dds_env: dict[str, str], tmp_path: Path
) -> None:
    complete_bag, killed_bag = tmp_path / "complete", tmp_path / "killed"
    complete = recorder(complete_bag, "recorder_complete", 5.0, dds_env)
    killed = recorder(killed_bag, "recorder_killed", KILLED_SPLIT, dds_env)
    talker = Child(
        [
            sys.executable,
            str(Path(__file__).parents[1] / "helpers" / "load_talker.py"),
            "--odom-rate",
            str(ODOM_RATE),
            "--cmd-rate",
            str(CMD_RATE),
            "--seconds",
            str(LOAD_SECONDS),
            "--subscribers",
            "2",
        ],
        dds_env,
    )
    try:
        for child in (complete, killed):
            child.wait_for(lambda line: "recording /cmd_vel" in line, WAIT)
        talker.wait_for(lambda line: line == "ready", WAIT)
        talker.wait_for(
            lambda line: (
                line.startswith("tick ")
                and int(line.split()[2]) >= ODOM_RATE * (LOAD_SECONDS - 1.0)
            ),
            LOAD_SECONDS + WAIT,
        )
        killed.process.send_signal(signal.SIGKILL)
        killed_at = time.monotonic()
        killed.process.wait()
        done = talker.wait_for(lambda line: line.startswith("done "), WAIT)
        time.sleep(1.0)  # the last messages reach the recorder
        assert complete.stop() == 0, "\n".join(complete.output()[-20:])
    finally:
        talker.stop()
        complete.stop()
        killed.stop()
    sent_odom, sent_cmd = (int(count) for count in done.split()[1:])
    assert sent_odom >= ODOM_RATE * LOAD_SECONDS and sent_cmd >= CMD_RATE * LOAD_SECONDS

    odom, cmd = recorded_sequences(complete_bag)
    print(
        f"recorder under {ODOM_RATE + CMD_RATE} msg/s for {LOAD_SECONDS:g} s: "
        f"{len(odom)} of {sent_odom} odom, {len(cmd)} of {sent_cmd} cmd_vel recorded"
    )
    assert odom == list(range(sent_odom)), "odom: a message is missing or out of order"
    assert cmd == list(range(sent_cmd)), "cmd_vel: a message is missing or out of order"

    odom, cmd = recorded_sequences(killed_bag)
    assert odom == list(range(len(odom))) and cmd == list(range(len(cmd)))
    ticks = [
        (float(t), int(n))
        for line in talker.output()
        if line.startswith("tick ")
        for _, t, n, _ in [line.split()]
    ]
    first_lost = next(t for t, n in ticks if n > len(odom))  # when it was sent (10 ms batches)
    lost_seconds = killed_at - first_lost
    bound = KILLED_SPLIT + SPLIT_CHECK_PERIOD
    print(
        f"SIGKILL under load: {len(odom)} odom kept, the last {lost_seconds:.2f} s lost "
        f"(bound split_seconds + {SPLIT_CHECK_PERIOD:g} s = {bound:g} s)"
    )
    assert len(odom) >= ODOM_RATE * (LOAD_SECONDS - 1.0 - bound - DELIVERY)
    assert lost_seconds <= bound + DELIVERY
