"""The recorder node over real DDS, in its own process: complete bags on SIGINT and SIGTERM,
a SIGKILL losing no more than the documented bound."""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from child_process import Child
from rosbags.highlevel import AnyReader

from pronav_ros.bags import topics
from pronav_ros.bags.reader import Bag, read_bag
from pronav_ros.recorder_node import SPLIT_CHECK_PERIOD

pytestmark = [pytest.mark.dds, pytest.mark.wall_clock]

TALKER = [
    sys.executable,
    str(Path(__file__).parents[1] / "helpers" / "bag_talker.py"),
    "--rate",
    "100",
]
SPLIT_SECONDS = 1.0
DELIVERY_MARGIN = 0.25  # seconds from a publish to the recorder's callback, generous
# Seconds a part takes to close (rosbags writes its metadata): 0.06 s on an idle 2-core machine,
# allowed three times that under load. A kill during a close loses that part too, and the
# messages queued meanwhile start the next part that much after they were sent.
PART_CLOSE = 0.2


@contextmanager
def recording(bag: Path, env: dict[str, str]) -> Iterator[tuple[Child, Child]]:
    """The talker and a recorder writing `bag` in parts of SPLIT_SECONDS; both stopped after."""
    recorder = Child(
        [
            sys.executable,
            "-m",
            "pronav_ros.recorder_node",
            "--ros-args",
            "-p",
            f"output:={bag}",
            "-p",
            f"split_seconds:={SPLIT_SECONDS}",
        ],
        env,
    )
    talker = Child(TALKER, env)
    try:
        recorder.wait_for(lambda line: "recording /odom" in line)
        talker.wait_for(lambda line: line == "ready")
        yield talker, recorder
    finally:
        talker.stop()
        recorder.stop()


def sent_times(talker: Child) -> dict[int, float]:
    """Sequence number -> time.monotonic() of each odometry message the talker sent."""
    sent = {}
    for line in talker.drain():
        if line.startswith("sent "):
            _, sequence, when = line.split()
            sent[int(sequence)] = float(when)
    return sent


def odometry_sequence(bag: Bag) -> list[int]:
    """The talker's sequence numbers (header.stamp in ms) of the recorded odometry."""
    return [
        m.message.header.stamp.sec * 1000 + m.message.header.stamp.nanosec // 1_000_000
        for m in bag.on(topics.ODOM)
    ]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_mid_run_leaves_a_complete_bag(
    tmp_path: Path, dds_env: dict[str, str], signum: signal.Signals
) -> None:
    bag_path = tmp_path / "bag"
    with recording(bag_path, dds_env) as (talker, recorder):
        talker.wait_for(lambda line: line.startswith("sent 150 "))
        signalled_at = time.monotonic()
        recorder.process.send_signal(signum)
        status = recorder.process.wait(timeout=15)
        time.sleep(0.2)  # the reader thread takes the last lines
        assert status == 0, "recorder output:\n" + "\n".join(recorder.drain()[-30:])
    sent = sent_times(talker)
    bag = read_bag(bag_path)  # every count checked against the bag's metadata
    recorded = odometry_sequence(bag)
    assert recorded == list(range(len(recorded))), "a message is missing or out of order"
    before = [k for k, when in sent.items() if when < signalled_at - DELIVERY_MARGIN]
    assert len(before) > 100 and len(recorded) >= len(before), "messages lost before the signal"
    assert bag.unfinished_parts == ()
    with AnyReader([bag_path]) as reader:
        assert sum(1 for _ in reader.messages()) == reader.message_count == len(bag.messages)
    assert [q.reliability.name for q in bag.topics[topics.SCAN].offered_qos] == ["BEST_EFFORT"]
    assert [q.durability.name for q in bag.topics[topics.STATE].offered_qos] == ["TRANSIENT_LOCAL"]
    assert bag.parameters(topics.CONTROLLER_NODE)["navigation_constant"] == 4.0


def test_a_sigkill_loses_no_more_than_the_last_split_seconds(
    tmp_path: Path, dds_env: dict[str, str]
) -> None:
    bag_path = tmp_path / "bag"
    with recording(bag_path, dds_env) as (talker, recorder):
        talker.wait_for(lambda line: line.startswith("sent 390 "))
        killed_at = time.monotonic()
        recorder.process.kill()
        recorder.process.wait()
    sent = sent_times(talker)
    bag = read_bag(bag_path)
    recorded = odometry_sequence(bag)
    assert recorded == list(range(len(recorded))) and len(recorded) >= 100
    assert len(bag.unfinished_parts) == 1
    lost_seconds = killed_at - sent[len(recorded)]
    bound = SPLIT_SECONDS + SPLIT_CHECK_PERIOD + 2 * PART_CLOSE
    print(
        f"SIGKILL after {killed_at - sent[0]:.2f} s of recording: lost the last "
        f"{lost_seconds:.2f} s (bound {bound:g} s + delivery)"
    )
    assert lost_seconds <= bound + DELIVERY_MARGIN
