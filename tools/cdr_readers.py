"""Time cdr.py's readers against rosbags' deserializer on the controller's two raw inputs.

    .venv/bin/python tools/cdr_readers.py [--repeat 15] [--number 2000]

Both sides read the same CDR bytes, as rclpy serializes them, to the same fields: `cdr.read_*`
directly; rosbags as `Typestore.deserialize_cdr` then `odometry_fields` / `scan_fields` (what
a node would do with rosbags' message); rclpy's `deserialize_message` likewise, for what a
subscription that is not raw costs. The messages: a nav_msgs/Odometry and a
sensor_msgs/LaserScan of SCAN_BEAMS beams. Prints, per message, the best of `--repeat` rounds of
`--number` reads each (microseconds per read) and the median of the rounds' ratios rosbags /
cdr.py, both readers timed back to back in each round.
Then what rosbags costs a process once: its import and Jazzy typestore (the controller
imports neither), and the first read of each type, which generates its deserializer.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
import timeit
from collections.abc import Callable

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header

from pronav_ros import cdr
from pronav_ros.conversions import odometry_fields, scan_fields

SCAN_BEAMS = 1081
"""A 270-degree laser at a quarter degree (a Hokuyo UTM-30LX's scan)."""


def odometry_bytes() -> bytes:
    message = Odometry(header=Header(stamp=Time(sec=12, nanosec=345), frame_id="odom"))
    message.child_frame_id = "base_link"
    message.pose.pose.position.x, message.pose.pose.position.y = 1.5, -2.0
    message.pose.pose.orientation.z, message.pose.pose.orientation.w = 0.6, 0.8
    message.twist.twist.linear.x, message.twist.twist.angular.z = 0.5, 0.1
    return bytes(serialize_message(message))


def scan_bytes() -> bytes:
    message = LaserScan(header=Header(stamp=Time(sec=12, nanosec=345), frame_id="laser"))
    message.angle_min, message.angle_max = -0.75 * math.pi, 0.75 * math.pi
    message.angle_increment = 1.5 * math.pi / (SCAN_BEAMS - 1)
    message.range_min, message.range_max = 0.1, 30.0
    ranges = np.random.default_rng(0).uniform(0.1, 30.0, SCAN_BEAMS).astype(np.float32)
    message.ranges = ranges.tolist()
    message.intensities = ranges.tolist()
    return bytes(serialize_message(message))


def interleaved(
    ours: Callable[[], object], theirs: Callable[[], object], repeat: int, number: int
) -> tuple[float, float, float]:
    """Microseconds per read, ours and theirs (best of `repeat` rounds), and the median of the
    rounds' ratios theirs / ours: each round times both back to back, under the same load."""
    rounds = [
        (
            timeit.timeit(ours, number=number) / number * 1e6,
            timeit.timeit(theirs, number=number) / number * 1e6,
        )
        for _ in range(repeat)
    ]
    ratio = statistics.median(other / mine for mine, other in rounds)
    return min(mine for mine, _ in rounds), min(other for _, other in rounds), ratio


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--number", type=int, default=2000)
    args = parser.parse_args()
    odometry, scan = odometry_bytes(), scan_bytes()
    started = time.perf_counter()
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    loaded = time.perf_counter()
    first_odometry = store.deserialize_cdr(odometry, "nav_msgs/msg/Odometry")
    store.deserialize_cdr(scan, "sensor_msgs/msg/LaserScan")
    first_reads = time.perf_counter()
    assert cdr.read_odometry(odometry) == odometry_fields(first_odometry), "readers disagree"
    ours_scan = cdr.read_scan(scan)
    theirs_scan = scan_fields(store.deserialize_cdr(scan, "sensor_msgs/msg/LaserScan"))
    assert ours_scan[:7] == theirs_scan[:7], "the scan readers disagree"
    np.testing.assert_array_equal(np.asarray(ours_scan.ranges), np.asarray(theirs_scan.ranges))
    cases = {
        "nav_msgs/Odometry": (
            lambda: cdr.read_odometry(odometry),
            lambda: odometry_fields(store.deserialize_cdr(odometry, "nav_msgs/msg/Odometry")),
            lambda: odometry_fields(deserialize_message(odometry, Odometry)),
        ),
        f"sensor_msgs/LaserScan, {SCAN_BEAMS} beams": (
            lambda: cdr.read_scan(scan),
            lambda: scan_fields(store.deserialize_cdr(scan, "sensor_msgs/msg/LaserScan")),
            lambda: scan_fields(deserialize_message(scan, LaserScan)),
        ),
    }
    print("message | cdr.py (us) | rosbags (us) | rosbags / cdr.py | rclpy (us) | rclpy / cdr.py")
    print("--- | ---: | ---: | ---: | ---: | ---:")
    for name, (ours, theirs, rclpys) in cases.items():
        mine, other, ratio = interleaved(ours, theirs, args.repeat, args.number)
        _, built, built_ratio = interleaved(ours, rclpys, args.repeat, args.number)
        print(f"{name} | {mine:.1f} | {other:.1f} | {ratio:.1f} | {built:.1f} | {built_ratio:.1f}")
    print(
        f"\nrosbags once per process: import and typestore {1e3 * (loaded - started):.0f} ms, "
        f"first Odometry and LaserScan reads {1e3 * (first_reads - loaded):.0f} ms"
    )


if __name__ == "__main__":
    main()
