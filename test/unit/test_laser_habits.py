"""A real laser's habits, as drivers publish them, read the way REP-117 means them.

Drivers differ: 0.0 or range_max for no return, runs of NaN, intensities sent or not, 360 beams
at 5 Hz, a scan that starts behind the robot (0 .. 2 pi) or turns clockwise (a negative
angle_increment), a stamp at the first beam with time_increment set. docs/controller.md
("A real laser's habits") states what the controller does with each; the node's side is in
test/ros/test_controller_node.py.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import LaserScan

from pronav_core.compiled import record
from pronav_core.navigation.config import config_for_robot
from pronav_core.navigation.family import _PATH_LIMITS
from pronav_core.navigation.family import _path_measures as path_measures
from pronav_core.navigation.navigator import Navigator
from pronav_core.navigation.scan_processing import scan_obstacles
from pronav_core.types import Observation, Pose2D, Scan, StepResult
from pronav_ros import cdr, conversions
from pronav_ros.conversions import ConversionError, ScanFields
from sim_node.episode import run_episode
from sim_node.world import world_from_dict

LDS_INCREMENT = 2.0 * math.pi / 360.0
CONFIG = config_for_robot(
    world_from_dict({"robot": {"radius": 0.105}, "goal_tolerance": 0.25}).robot_limits()
)


def lds_scan(ranges: list[float] | np.ndarray, range_min: float = 0.12) -> LaserScan:
    """A scan as hls_lfcd_lds_driver sends the LDS-01's: 360 beams counter-clockwise from the
    robot's heading (angle_min 0, angle_max 2 pi), 0.12-3.5 m, intensities, 5 Hz."""
    return LaserScan(
        angle_min=0.0,
        angle_max=2.0 * math.pi,
        angle_increment=LDS_INCREMENT,
        time_increment=1.0 / (5.0 * 360.0),
        scan_time=0.2,
        range_min=range_min,
        range_max=3.5,
        ranges=[float(r) for r in ranges],
        intensities=[100.0] * len(ranges),
    )


def converted(msg: LaserScan) -> Scan:
    """The scan as the controller reads it: from its CDR bytes (the node's raw subscription)."""
    return conversions.fields_to_scan(cdr.read_scan(serialize_message(msg)))


def wall(beams: slice, distance: float = 1.0, count: int = 360) -> np.ndarray:
    """Ranges of a scan of `count` beams seeing a wall at `distance` on `beams`, 0.0 elsewhere."""
    ranges = np.zeros(count)
    ranges[beams] = distance
    return ranges


@pytest.mark.parametrize("range_min", [0.12, 0.0])
def test_a_zero_range_is_no_return_and_never_an_object_at_the_laser(range_min: float) -> None:
    scan = converted(lds_scan(wall(slice(80, 100)), range_min=range_min))
    assert np.isnan(scan.ranges).sum() == 340
    obstacles = scan_obstacles(scan, Pose2D(0.0, 0.0, 0.0), CONFIG)
    distances = np.hypot(*obstacles.points.T)
    assert obstacles.points.shape == (20, 2)
    np.testing.assert_allclose(distances, 1.0, rtol=1e-6)
    assert (obstacles.free_ranges == 0.0).sum() == 340  # says nothing: neither object nor free
    ranges = wall(slice(80, 100))
    ranges[:5] = -math.inf  # REP-117's too close stays an object, at range_min
    assert np.isneginf(converted(lds_scan(ranges, range_min=range_min)).ranges).sum() == 5


def test_a_range_equal_to_range_max_is_no_return_free_as_far_as_the_laser_sees() -> None:
    ranges = np.full(360, 3.5)
    ranges[10:20] = 3.4999  # a return just short of range_max is an object
    scan = converted(lds_scan(ranges))
    assert np.isposinf(scan.ranges).sum() == 350
    obstacles = scan_obstacles(scan, Pose2D(0.0, 0.0, 0.0), CONFIG)
    assert obstacles.points.shape == (10, 2)
    assert (obstacles.free_ranges == 3.5).sum() == 350


def test_a_run_of_nan_splits_a_wall_and_says_nothing_about_its_beams() -> None:
    ranges = wall(slice(60, 120))
    ranges[85:95] = math.nan
    scan = converted(lds_scan(ranges))
    obstacles = scan_obstacles(scan, Pose2D(0.0, 0.0, 0.0), CONFIG)
    assert obstacles.points.shape == (50, 2)
    bearings = np.degrees(np.arctan2(obstacles.points[:, 1], obstacles.points[:, 0]))
    assert not ((bearings > 85.5) & (bearings < 93.5)).any()
    # no circle of the wall spans the gap: each lies on one side of it
    for centre, radius in zip(obstacles.local_centres, obstacles.raw_radii, strict=True):
        bearing = math.degrees(math.atan2(centre[1], centre[0]))
        assert bearing + math.degrees(radius) < 86.0 or bearing - math.degrees(radius) > 93.0


def test_a_scan_of_nothing_but_no_returns_is_refused() -> None:
    with pytest.raises(ConversionError, match="no usable beam"):
        converted(lds_scan(np.zeros(360)))
    with pytest.raises(ConversionError, match="no usable beam"):
        converted(lds_scan(np.full(360, math.nan)))


def test_intensities_sent_or_not_give_the_same_scan() -> None:
    with_them = lds_scan(wall(slice(0, 90)))
    without = lds_scan(wall(slice(0, 90)))
    without.intensities = []
    first, second = converted(with_them), converted(without)
    np.testing.assert_array_equal(first.ranges, second.ranges)
    assert (first.angle_min, first.angle_increment) == (second.angle_min, second.angle_increment)


def test_a_full_circle_from_the_heading_is_turned_to_start_behind_the_robot() -> None:
    scan = converted(lds_scan(wall(slice(350, 360)) + wall(slice(0, 10))))
    assert math.isclose(scan.angle_min, -math.pi, abs_tol=1e-6)
    obstacles = scan_obstacles(scan, Pose2D(0.0, 0.0, 0.0), CONFIG)
    assert obstacles.centres.shape[0] >= 1
    # the wall across the heading is one chain of returns: its clusters touch end to end
    assert np.hypot(*np.diff(obstacles.points, axis=0).T).max() < 0.02
    mounted = conversions.fields_to_scan(
        cdr.read_scan(serialize_message(lds_scan(wall(slice(0, 10))))),
        conversions.LaserMount("", Pose2D(0.0, 0.0, math.pi)),
    )
    assert math.isclose(mounted.angle_min, -2.0 * math.pi, abs_tol=1e-6)  # behind the robot


def test_a_clockwise_scan_is_read_as_the_same_beams_counter_clockwise() -> None:
    ranges = wall(slice(30, 60), distance=1.5)
    counter = converted(lds_scan(ranges))
    clockwise = lds_scan(np.concatenate((ranges[:1], ranges[1:][::-1])))
    # hls_lfcd_lds_driver's chronological order: from 0 down to -359 deg
    clockwise.angle_max, clockwise.angle_increment = -359 * LDS_INCREMENT, -LDS_INCREMENT
    turned = converted(clockwise)
    assert turned.angle_increment > 0.0
    first = scan_obstacles(counter, Pose2D(0.0, 0.0, 0.0), CONFIG)
    second = scan_obstacles(turned, Pose2D(0.0, 0.0, 0.0), CONFIG)
    order = np.lexsort(first.points.T)
    np.testing.assert_allclose(
        first.points[order], second.points[np.lexsort(second.points.T)], atol=1e-9
    )


def test_a_scan_is_taken_at_its_middle_beam_from_a_stamp_at_its_first() -> None:
    fields = cdr.read_scan(serialize_message(lds_scan(wall(slice(0, 10)))))
    fields = fields._replace(stamp=100.0)
    assert math.isclose(conversions.scan_time_of(fields), 100.0 + 359 / 1800 / 2, rel_tol=1e-6)
    assert conversions.scan_time_of(fields._replace(time_increment=0.0)) == 100.0
    # a clockwise scan's beams are no later or earlier for it: the middle is the middle
    assert math.isclose(
        conversions.scan_time_of(fields._replace(time_increment=-1 / 1800)),
        100.0 - 359 / 1800 / 2,
        rel_tol=1e-6,
    )


@pytest.mark.parametrize("increment", [0.01, math.nan, math.inf])
def test_a_time_increment_that_is_no_sweep_is_refused(increment: float) -> None:
    fields = ScanFields(0.0, "laser", 0.0, 1.0, 0.01, 0.1, 10.0, [1.0] * 101, increment)
    if increment == 0.01:
        assert math.isclose(conversions.scan_time_of(fields), 0.5)
        fields = fields._replace(ranges=[1.0] * 1001, angle_max=10.0)
    with pytest.raises(ConversionError, match="time_increment"):
        conversions.scan_time_of(fields)


def test_a_path_behind_the_robot_is_judged_alike_whichever_beam_the_scan_starts_at() -> None:
    """The field of view of a full scan from 0 (LDS-01) or from -pi: the same directions."""
    angles = np.linspace(-math.pi, math.pi, 40, endpoint=False)
    points = np.stack((3.0 * np.cos(angles), 3.0 * np.sin(angles)), axis=-1)[:, None, :]
    points = np.repeat(points, 2, axis=1) * np.array([[[0.5], [1.0]]])  # two samples outward
    clear = np.full(points.shape[:2], 5.0)

    def feasible(fov_low: float, fov_high: float) -> np.ndarray:
        limits = record(
            _PATH_LIMITS, contact=0.0, fov_low=fov_low, fov_high=fov_high, unseen_radius=0.2,
            margin=0.05, comfortable=0.3, heading=0.0,
        )  # fmt: skip
        return path_measures(points, clear, limits)[1]["feasible"]

    from_pi = feasible(-math.pi, math.pi - LDS_INCREMENT)
    from_zero = feasible(0.0, 2.0 * math.pi - LDS_INCREMENT)
    assert from_pi.all()
    np.testing.assert_array_equal(from_zero, from_pi)
    # a 270 deg laser mounted backwards (laser_yaw pi) sees behind, not ahead
    back = feasible(math.pi / 4, 7 * math.pi / 4)
    ahead = np.abs(angles) < math.pi / 4 - 0.05
    assert not back[ahead].any() and back[np.abs(angles) > math.pi / 4 + 0.05].all()


class _AsTheDriverSends:
    """The navigator fed each scan of the simulator as a driver would publish it: rolled to
    start at `angle_min` (its beams the same), clockwise when `clockwise`, then converted."""

    def __init__(self, navigator: Navigator, angle_min: float, clockwise: bool) -> None:
        self.navigator, self.angle_min, self.clockwise = navigator, angle_min, clockwise

    def _scan(self, observation: Observation) -> Observation:
        scan = observation.scan
        if scan is None:
            return observation
        count = scan.ranges.size
        shift = round((self.angle_min - scan.angle_min) / scan.angle_increment)
        ranges = np.roll(scan.ranges, -shift)
        first, increment = scan.angle_min + shift * scan.angle_increment, scan.angle_increment
        if self.clockwise:
            ranges = ranges[::-1]
            first, increment = first + increment * (count - 1), -increment
        fields = ScanFields(
            0.0, "laser", first, first + increment * (count - 1), increment,
            scan.range_min, scan.range_max, ranges.astype(np.float32),
        )  # fmt: skip
        return dataclasses.replace(observation, scan=conversions.fields_to_scan(fields))

    def reset(self) -> None:
        self.navigator.reset()

    def observe_scan(self, observation: Observation) -> None:
        self.navigator.observe_scan(self._scan(observation))

    def step(self, observation: Observation) -> StepResult:
        return self.navigator.step(self._scan(observation))


@pytest.mark.parametrize(("angle_min", "clockwise"), [(0.0, False), (0.0, True), (-1.0, True)])
def test_the_robot_drives_alike_whichever_way_the_driver_orders_the_beams(
    angle_min: float, clockwise: bool
) -> None:
    """A goal behind and right of the robot among posts: the run of the scans as the
    simulator sends them (from -pi) and the run of the same beams from angle_min (or
    clockwise) are one run (the conversion turns a full circle's seam behind the robot, where
    an object across it is split in two)."""
    world = world_from_dict(
        {
            "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0, "radius": 0.2},
            "goal": {"x": -3.0, "y": -4.0},
            "laser": {"beams": 360, "range_max": 6.0, "rate": 20.0},
            "timeout": 40.0,
            "obstacles": [
                {"type": "circle", "x": -0.5, "y": -2.0, "radius": 0.4},
                {"type": "circle", "x": -2.0, "y": -1.0, "radius": 0.3},
                {"type": "circle", "x": 0.8, "y": -1.0, "radius": 0.3},
            ],
        }
    )
    config = config_for_robot(world.robot_limits())
    reference = run_episode(world, Navigator(config))
    habit = run_episode(world, _AsTheDriverSends(Navigator(config), angle_min, clockwise))
    assert reference.success and habit.success
    assert habit.time == reference.time
    ours = np.stack((habit.trajectory.x, habit.trajectory.y), axis=-1)
    theirs = np.stack((reference.trajectory.x, reference.trajectory.y), axis=-1)
    gaps = np.linalg.norm(ours[:, None, :] - theirs[None, :, :], axis=-1)
    assert gaps.min(axis=1).max() < 1e-3  # float32 ranges
