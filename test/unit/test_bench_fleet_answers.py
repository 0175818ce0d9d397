"""The fleet probe's answer times (pronav_bench.loops.RobotWatch.answers): each odometry sent
while the robot drives, paired with its robot's first command sent after it, by the DDS source
timestamps, whatever order the probe took the two topics' messages in; and the end of a run
(RobotWatch.ended_at) at the source timestamp of its controller's REACHED or FAILED."""

from __future__ import annotations

import pytest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from pronav_bench.loops import MessageInfo, RobotWatch

MS = 1_000_000  # ns


def info(sent_ms: float) -> MessageInfo:
    """The message info of a message sent at `sent_ms` ms."""
    return MessageInfo(source_timestamp=int(sent_ms * MS), received_timestamp=0)


def test_each_odometry_pairs_with_the_first_command_sent_after_it_in_any_order_taken() -> None:
    watch = RobotWatch("r1", "/r1")
    watch.on_state(String(data="TRACKING"), info(0.0))
    # taken by the probe in this order: a command before the odometry it answers, then
    # the rest; sent: odometry at 0, 50, 100, 150 ms, commands at 2, 95 (the answer to 50,
    # later than it would be at once), 104; none for 150 before the end
    watch.on_command(Twist(), info(2.0))
    watch.on_odometry(Odometry(), info(0.0))
    watch.on_odometry(Odometry(), info(50.0))
    watch.on_command(Twist(), info(95.0))
    watch.on_odometry(Odometry(), info(100.0))
    watch.on_command(Twist(), info(104.0))
    watch.on_odometry(Odometry(), info(150.0))
    answers, late = watch.answers()
    assert answers == pytest.approx([0.002, 0.045, 0.004])
    assert late == 1


def test_an_odometry_not_answered_before_the_next_is_late_and_its_answer_not_counted() -> None:
    watch = RobotWatch("r1", "/r1")
    watch.on_state(String(data="AVOIDING"), info(0.0))
    for sent in (0.0, 50.0, 100.0):
        watch.on_odometry(Odometry(), info(sent))
    watch.on_command(Twist(), info(60.0))  # after the second odometry: its answer, not the first's
    answers, late = watch.answers()
    assert answers == pytest.approx([0.010])
    assert late == 2  # the first (nothing before 50) and the last (nothing after 100)


def test_odometry_while_the_robot_does_not_drive_counts_neither_way() -> None:
    watch = RobotWatch("r1", "/r1")
    watch.on_state(String(data="REACHED"), info(0.0))
    watch.on_odometry(Odometry(), info(0.0))
    watch.on_odometry(Odometry(), info(50.0))
    watch.on_state(String(data="TRACKING"), info(90.0))
    watch.on_odometry(Odometry(), info(100.0))
    watch.on_command(Twist(), info(103.0))
    assert watch.answers() == (pytest.approx([0.003]), 0)


def test_a_run_ends_when_its_controller_published_the_end_not_when_the_probe_took_it() -> None:
    watch = RobotWatch("r1", "/r1")
    watch.on_state(String(data="REACHED"), info(10.0))
    mark = len(watch.states)
    watch.on_state(String(data="TRACKING"), info(20.0))
    assert watch.ended_at(mark) is None and not watch.ended_since(mark)
    watch.on_state(String(data="FAILED"), info(630.0))
    watch.on_state(String(data="IDLE"), info(640.0))
    assert watch.ended_at(mark) == pytest.approx(0.63)
