"""The obstacle tracker on recorded scans with known motion, hand-worked filter cases, and fuzzing.

Scans are cast with the simulator's exact ray caster (sim_node.raycast) at 40 Hz, 270 deg, 1081
beams, 10 m, range noise 0.02 m (seeded), while the test moves circles and the robot itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pronav_core.navigation.moving import MovingObstacles
from pronav_core.navigation.safety import SafetyTunables
from pronav_core.navigation.scan_objects import scan_segments
from pronav_core.navigation.scan_processing import valid_beams
from pronav_core.navigation.tracking import (
    _IMPOSSIBLE,
    ObstacleTracker,
    TrackedObstacles,
    TrackerConfig,
    TrackerConfigError,
    TrackingStatus,
    kalman_predict,
    kalman_update,
    laser_pose,
    mahalanobis_squared,
    points_near,
    position_sigmas,
    predict_positions,
)
from pronav_core.navigation.tracking import _assignment as assignment
from pronav_core.types import LASER_AT_ORIGIN, FloatArray, Pose2D, Scan
from sim_node.geometry import PolygonSet
from sim_node.raycast import cast_circles, cast_segments

BEAMS = 1081
FOV = math.radians(270.0)
INCREMENT = FOV / (BEAMS - 1)
ANGLE_MIN = -0.5 * FOV
RANGE_MIN, RANGE_MAX = 0.1, 10.0
RATE = 40.0
NOISE = 0.02
CONFIG = TrackerConfig()
NO_EDGES = (np.empty((0, 2)), np.empty((0, 2)))
Edges = tuple[FloatArray, FloatArray]


# ----------------------------------------------------------------------------- recordings
def cast_scan(
    pose: Pose2D,
    circles: FloatArray,
    edges: Edges = NO_EDGES,
    rng: np.random.Generator | None = None,
    mount: Pose2D = LASER_AT_ORIGIN,
) -> Scan:
    """The scan of circles (n, 3) and edges from the laser at `mount` on a robot at `pose`, as
    the simulator makes it: exact ranges, Gaussian noise, +inf beyond range_max, -inf below
    range_min."""
    laser = laser_pose(pose, mount)
    origin = np.array([laser.x, laser.y])
    first = laser.yaw + ANGLE_MIN
    ranges = cast_circles(origin, first, INCREMENT, BEAMS, circles.reshape(-1, 3), RANGE_MAX)
    if edges[0].shape[0]:
        ranges = np.minimum(
            ranges, cast_segments(origin, first, INCREMENT, BEAMS, *edges, RANGE_MAX)
        )
    if rng is not None:
        ranges = ranges + rng.normal(0.0, NOISE, BEAMS)
        ranges[ranges > RANGE_MAX] = np.inf
    ranges[ranges < RANGE_MIN] = -np.inf
    return Scan(ANGLE_MIN, INCREMENT, RANGE_MIN, RANGE_MAX, ranges, mount)


def polygon_edges(*polygons: Sequence[tuple[float, float]]) -> Edges:
    """The edges of polygons, as the simulator's PolygonSet keeps them."""
    shapes = PolygonSet([np.asarray(polygon, dtype=np.float64) for polygon in polygons])
    return shapes.starts, shapes.ends


@dataclass(frozen=True)
class Frame:
    """One recorded scan: its time, the robot's pose, the scan and the circles it saw."""

    time: float
    pose: Pose2D
    scan: Scan
    circles: FloatArray


def record(
    duration: float,
    circles_at: Callable[[float], FloatArray],
    pose_at: Callable[[float], Pose2D] = lambda _: Pose2D(0.0, 0.0, 0.0),
    edges: Edges = NO_EDGES,
    seed: int = 0,
) -> list[Frame]:
    """Scans at RATE over `duration` s of a world whose circles and robot move as given."""
    rng = np.random.default_rng(seed)
    frames = []
    for index in range(round(duration * RATE)):
        time = index / RATE
        circles = np.asarray(circles_at(time), dtype=np.float64).reshape(-1, 3)
        pose = pose_at(time)
        frames.append(Frame(time, pose, cast_scan(pose, circles, edges, rng), circles))
    return frames


def track(frames: Sequence[Frame], config: TrackerConfig = CONFIG) -> list[TrackedObstacles]:
    """The tracker's answer to every frame, in turn."""
    tracker = ObstacleTracker(config)
    return [tracker.update(frame.scan, frame.pose, frame.time) for frame in frames]


def linear(start: tuple[float, float], velocity: tuple[float, float], radius: float):
    """A circle moving at constant velocity from `start` (time 0)."""
    return lambda time: np.array(
        [start[0] + velocity[0] * time, start[1] + velocity[1] * time, radius]
    )


def nearest(result: TrackedObstacles, point: FloatArray, within: float) -> int | None:
    """Index of the reported track nearest to `point`, if one lies within `within` m."""
    if result.ids.size == 0:
        return None
    distances = np.hypot(*(result.positions - point[:2]).T)
    index = int(np.argmin(distances))
    return index if distances[index] <= within else None


# ----------------------------------------------------------------------------- moving obstacles
CROSSINGS = [
    # radius, start, velocity (m/s), robot: None at rest, else its speed along x
    (0.3, (4.0, -1.5), (0.0, 1.5), None),
    (0.4, (5.5, 1.2), (-1.06, -1.06), None),
    (0.5, (3.5, -1.5), (0.0, 1.5), None),
    (0.4, (6.0, -2.0), (-0.5, 1.414), 1.0),
    (0.35, (2.5, 1.0), (1.3, -0.75), 0.5),
]


@pytest.mark.parametrize(("radius", "start", "velocity", "robot"), CROSSINGS)
@pytest.mark.parametrize("seed", [0, 1])
def test_an_obstacle_crossing_at_one_and_a_half_metres_per_second_is_measured_within_a_tenth(
    radius: float,
    start: tuple[float, float],
    velocity: tuple[float, float],
    robot: float | None,
    seed: int,
) -> None:
    """The issue's bar: 0.5 s after the obstacle comes into view, its velocity is known within
    0.1 m/s, and it is one track, classified moving."""
    speed = 0.0 if robot is None else robot
    frames = record(
        2.0,
        linear(start, velocity, radius),
        lambda time: Pose2D(speed * time, 0.0, 0.0),
        seed=seed,
    )
    results = track(frames)
    ids = set()
    for frame, result in zip(frames, results, strict=True):
        if frame.time < 0.5:
            continue
        index = nearest(result, frame.circles[0], within=0.3)
        assert index is not None, f"no track at t = {frame.time}"
        ids.add(int(result.ids[index]))
        error = math.hypot(*(result.velocities[index] - np.array(velocity)))
        assert error <= 0.1, f"velocity error {error:.3f} m/s at t = {frame.time}"
        assert result.moving[index]
        assert abs(result.radii[index] - radius) < 0.1
    assert len(ids) == 1


def test_two_obstacles_crossing_each_other_keep_their_identities() -> None:
    near = linear((3.0, -2.0), (0.0, 1.5), 0.3)
    far = linear((4.2, 2.0), (0.0, -1.5), 0.3)
    frames = record(2.6, lambda time: np.stack((near(time), far(time))), seed=3)
    results = track(frames)
    identities: list[set[int]] = [set(), set()]
    for frame, result in zip(frames, results, strict=True):
        for which in (0, 1):
            index = nearest(result, frame.circles[which], within=0.35)
            if index is not None:
                identities[which].add(int(result.ids[index]))
    # each one track only, and not the other's
    assert len(identities[0]) == 1 and len(identities[1]) == 1
    assert identities[0] != identities[1]
    last = results[-1]
    assert last.moving.sum() == 2


def test_an_obstacle_hidden_for_a_few_scans_keeps_its_track_and_velocity() -> None:
    velocity = (0.0, 1.5)
    mover = linear((5.0, -2.2), velocity, 0.3)
    pillar = np.array([2.0, 0.0, 0.15])
    frames = record(3.0, lambda time: np.stack((pillar, mover(time))), seed=4)
    results = track(frames)
    before = results[round(1.0 * RATE)]  # the obstacle at y = -0.7, before the pillar's shadow
    after = results[round(2.2 * RATE)]  # at y = 1.1, out of it again
    first = nearest(before, frames[round(1.0 * RATE)].circles[1], within=0.3)
    again = nearest(after, frames[round(2.2 * RATE)].circles[1], within=0.3)
    assert first is not None and again is not None
    assert before.ids[first] == after.ids[again]
    assert math.hypot(*(after.velocities[again] - np.array(velocity))) < 0.15
    assert after.moving[again]
    # the pillar hid it: some scans in between gave it no measurement
    measured = [
        np.any(np.hypot(*(frame_centres(frame) - frame.circles[1, :2]).T) < 0.1)
        for frame in frames[round(1.0 * RATE) : round(2.2 * RATE)]
    ]
    assert not all(measured)


def frame_centres(frame: Frame) -> FloatArray:
    """The candidates' centres of a frame's scan, in the odometry frame (the robot at rest at
    the origin in these tests)."""
    segments = scan_segments(frame.scan, CONFIG)
    return segments.centres[segments.candidate]


# ----------------------------------------------------------------------------- a static world
CORRIDOR = polygon_edges(
    [(-5.0, 3.0), (40.0, 3.0), (40.0, 3.5), (-5.0, 3.5)],
    [(-5.0, -4.0), (40.0, -4.0), (40.0, -4.3), (-5.0, -4.3)],
    [(8.0, -2.6), (9.0, -2.6), (9.0, -1.8), (8.0, -1.8)],
)
DRIVES = [
    # speed along the corridor (m/s), swerve amplitude (m) and period (s)
    (1.0, 1.0, 8.0),
    (1.5, 1.5, 6.0),
    (2.0, 0.5, 10.0),
    (2.0, 1.8, 5.0),
]


def drive(speed: float, amplitude: float, period: float) -> Callable[[float], Pose2D]:
    """A robot driving along the corridor while swerving (turning at up to 1.5 rad/s)."""
    rate = 2.0 * math.pi / period

    def pose(time: float) -> Pose2D:
        lateral = amplitude * rate * math.cos(rate * time)
        return Pose2D(
            -2.0 + speed * time,
            -0.5 + amplitude * math.sin(rate * time),
            math.atan2(lateral, speed),
        )

    return pose


def cylinders_beside(seed: int, count: int = 30) -> FloatArray:
    """Cylinders of radius 0.2-0.5 m in the corridor, clear of every drive by 0.35 m."""
    rng = np.random.default_rng(seed)
    times = np.arange(0.0, 15.0, 0.05)
    paths = [np.array([[p.x, p.y] for p in map(drive(*d), times)]) for d in DRIVES]
    circles: list[FloatArray] = []
    while len(circles) < count:
        circle = np.array([rng.uniform(0.0, 30.0), rng.uniform(-3.5, 2.5), rng.uniform(0.2, 0.5)])
        clear = all(np.min(np.hypot(*(path - circle[:2]).T)) > circle[2] + 0.6 for path in paths)
        off_the_box = not (7.5 < circle[0] < 9.5 and -3.0 < circle[1] < -1.4)
        if clear and off_the_box:
            circles.append(circle)
    return np.array(circles)


@pytest.mark.parametrize(("layout", "drive_index"), [(100, 0), (101, 1), (102, 2), (103, 3)])
def test_walls_and_cylinders_seen_from_a_robot_driving_past_make_no_moving_track(
    layout: int, drive_index: int
) -> None:
    circles = cylinders_beside(layout)
    frames = record(10.0, lambda _: circles, drive(*DRIVES[drive_index]), CORRIDOR, seed=layout)
    results = track(frames)
    confirmed = {int(i) for result in results for i in result.ids}
    moving = {int(i) for result in results for i in result.ids[result.moving]}
    assert len(confirmed) >= 10  # the cylinders are tracked...
    assert moving == set()  # ...and none is taken for a moving one


def test_no_track_lies_on_a_wall_seen_along_and_end_on_from_a_turning_robot() -> None:
    wall = polygon_edges([(1.0, 1.0), (12.0, 1.0), (12.0, 1.3), (1.0, 1.3)])

    def turning(time: float) -> Pose2D:
        return Pose2D(2.0 * time, 0.0, 1.2 * math.sin(1.5 * time))

    frames = record(4.0, lambda _: np.empty((0, 3)), turning, wall, seed=5)
    for result in track(frames):
        assert result.ids.size == 0


def test_a_wall_at_the_edge_of_the_range_whose_visible_piece_slides_makes_no_track() -> None:
    # only about a metre of it is within range_max, and that piece moves with the robot
    far_wall = polygon_edges([(-20.0, 9.985), (40.0, 9.985), (40.0, 10.3), (-20.0, 10.3)])
    frames = record(
        3.0,
        lambda _: np.empty((0, 3)),
        lambda time: Pose2D(2.0 * time, 0.0, 1.4),
        far_wall,
        seed=17,
    )
    assert any(np.isfinite(frame.scan.ranges).any() for frame in frames)
    assert all(result.ids.size == 0 for result in track(frames))


def test_an_object_seen_only_in_part_from_the_start_is_never_reported() -> None:
    # always half hidden behind a nearer pillar: partial views update tracks, never start one
    pillar = np.array([2.0, 0.0, 0.3])
    hidden = np.array([4.0, 0.45, 0.4])
    frames = record(1.0, lambda _: np.stack((pillar, hidden)), seed=18)
    for result in track(frames):
        assert nearest(result, hidden, within=0.5) is None
        assert nearest(result, pillar, within=0.1) is not None or result.time < 0.1


# ----------------------------------------------------------------------------- births, deaths
def test_an_object_that_appears_is_reported_after_birth_hits_scans() -> None:
    appears = 0.5

    def circles(time: float) -> FloatArray:
        return np.array([[3.0, 1.0, 0.3]]) if time >= appears else np.empty((0, 3))

    frames = record(1.5, circles, seed=6)
    results = track(frames)
    first_seen = round(appears * RATE)
    for index, result in enumerate(results):
        expected = 1 if index >= first_seen + CONFIG.birth_hits - 1 else 0
        assert result.ids.size == expected, f"scan {index}"
    assert not results[-1].moving[0]


def test_an_object_that_leaves_the_field_of_view_is_dropped() -> None:
    # passing the robot's left side toward its back, out of the 270 deg fan
    mover = linear((1.0, 1.5), (-1.5, 0.0), 0.3)
    frames = record(3.0, mover, seed=7)
    results = track(frames)
    half_fan = 0.5 * FOV
    out = [
        index
        for index, frame in enumerate(frames)
        if abs(math.atan2(frame.circles[0, 1], frame.circles[0, 0]))
        - math.asin(0.3 / math.hypot(*frame.circles[0, :2]))
        > half_fan
    ]
    assert out, "the scenario must take the object out of view"
    assert results[out[0] - 1].ids.size <= 1
    gone = out[0] + CONFIG.death_misses
    assert all(result.ids.size == 0 for result in results[gone:])
    assert results[round(0.5 * RATE)].ids.size == 1


def test_an_object_removed_in_plain_view_is_dropped_after_death_misses_scans() -> None:
    vanish = 1.0

    def circles(time: float) -> FloatArray:
        return np.array([[4.0, 0.5, 0.4]]) if time < vanish else np.empty((0, 3))

    frames = record(2.0, circles, seed=8)
    results = track(frames)
    gone = round(vanish * RATE)
    assert results[gone - 1].ids.size == 1
    assert all(result.ids.size == 1 for result in results[gone : gone + CONFIG.death_misses - 1])
    assert all(result.ids.size == 0 for result in results[gone + CONFIG.death_misses - 1 :])


# ----------------------------------------------------------------------------- moving beams
def test_the_beams_of_a_moving_obstacle_are_masked_and_those_of_static_things_are_not() -> None:
    mover = linear((4.0, -2.0), (0.0, 1.5), 0.4)
    still = np.array([2.5, 1.5, 0.3])
    wall = polygon_edges([(7.0, -5.0), (7.5, -5.0), (7.5, 5.0), (7.0, 5.0)])
    frames = record(2.0, lambda time: np.stack((still, mover(time))), edges=wall, seed=9)
    results = track(frames)
    checked = 0
    for frame, result in zip(frames, results, strict=True):
        if frame.time < 0.5:
            continue
        origin, first = np.zeros(2), ANGLE_MIN
        own = cast_circles(origin, first, INCREMENT, BEAMS, frame.circles[1:], RANGE_MAX)
        others = np.minimum(
            cast_circles(origin, first, INCREMENT, BEAMS, frame.circles[:1], RANGE_MAX),
            cast_segments(origin, first, INCREMENT, BEAMS, *wall, RANGE_MAX),
        )
        on_mover = own < others
        masked = result.moving_beams
        assert masked[on_mover].mean() >= 0.95
        # static returns are masked only right beside the moving disc
        centre = frame.circles[1]
        angles = ANGLE_MIN + INCREMENT * np.arange(BEAMS)
        hits = np.stack((others * np.cos(angles), others * np.sin(angles)), axis=1)
        far_from_it = np.hypot(*(hits - centre[:2]).T) > centre[2] + 2.0 * CONFIG.mask_margin
        assert not np.any(masked & ~on_mover & far_from_it)
        checked += 1
    assert checked > 50


def test_no_beam_is_masked_in_a_static_world() -> None:
    circles = cylinders_beside(104)
    frames = record(4.0, lambda _: circles, drive(*DRIVES[1]), CORRIDOR, seed=10)
    assert not any(result.moving_beams.any() for result in track(frames))


# ----------------------------------------------------------------------------- segments
def test_a_one_metre_cylinder_is_one_object_whose_centre_is_not_pulled_toward_the_laser() -> None:
    rng = np.random.default_rng(11)
    for distance in (1.5, 3.0, 6.0):
        circle = np.array([[distance, 0.4, 0.5]])
        segments = scan_segments(cast_scan(Pose2D(0.0, 0.0, 0.0), circle, rng=rng), CONFIG)
        assert segments.candidate.sum() == 1
        index = int(np.flatnonzero(segments.candidate)[0])
        assert segments.fitted[index]
        assert np.hypot(*(segments.centres[index] - circle[0, :2])) < 0.04
        assert abs(segments.radii[index] - 0.5) < 0.05
        # the visible arc's centroid lies well in front of the centre
        start, count = segments.starts[index], segments.counts[index]
        centroid = np.array(
            [segments.x[start : start + count].mean(), segments.y[start : start + count].mean()]
        )
        assert np.hypot(*(centroid - circle[0, :2])) > 0.25


def test_walls_boxes_and_partial_views_are_not_candidates() -> None:
    pose = Pose2D(0.0, 0.0, 0.0)
    wall = polygon_edges([(3.0, -4.0), (3.3, -4.0), (3.3, 4.0), (3.0, 4.0)])
    # a wall: one long segment, no candidate
    segments = scan_segments(cast_scan(pose, np.empty((0, 3)), wall), CONFIG)
    assert segments.counts.size == 1 and not segments.candidate.any()
    # the wall seen between two pillars: the piece between them is open
    pillars = np.array([[2.0, -0.4, 0.2], [2.0, 0.4, 0.2]])
    segments = scan_segments(cast_scan(pose, pillars, wall), CONFIG)
    between = np.flatnonzero(np.abs(segments.centres[:, 1]) < 0.1)
    assert between.size == 1 and segments.open_ends[between[0]]
    assert segments.candidate.sum() == 2  # the pillars
    # a cylinder half behind another is open; the one in front is a candidate
    segments = scan_segments(cast_scan(pose, np.array([[2.0, 0.0, 0.3], [4.0, 0.5, 0.4]])), CONFIG)
    assert segments.candidate.sum() == 1
    assert np.hypot(*(segments.centres[segments.candidate][0] - [2.0, 0.0])) < 0.05
    # a cylinder cut by the edge of the fan is open
    edge = ANGLE_MIN + 0.02
    cut = np.array([[3.0 * math.cos(edge), 3.0 * math.sin(edge), 0.3]])
    segments = scan_segments(cast_scan(pose, cut), CONFIG)
    assert segments.counts.size == 1 and segments.open_ends[0]
    # a square box seen on a face is not round
    box = polygon_edges([(3.0, -0.3), (3.6, -0.3), (3.6, 0.3), (3.0, 0.3)])
    segments = scan_segments(cast_scan(pose, np.empty((0, 3)), box), CONFIG)
    assert not segments.candidate.any()


def test_an_object_across_the_seam_of_a_full_circle_scan_is_one_segment() -> None:
    beams = 720
    increment = 2.0 * math.pi / beams
    ranges = cast_circles(np.zeros(2), 0.0, increment, beams, np.array([[3.0, 0.0, 0.4]]), 10.0)
    scan = Scan(0.0, increment, 0.1, 10.0, ranges)
    segments = scan_segments(scan, CONFIG)
    assert segments.counts.size == 1 and segments.candidate[0]
    assert np.hypot(*(segments.centres[0] - [3.0, 0.0])) < 1e-6


def test_a_mounted_laser_gives_the_same_tracks_in_the_odometry_frame() -> None:
    mount = Pose2D(0.3, -0.1, 0.4)
    mover = linear((4.0, -1.5), (0.0, 1.5), 0.4)
    rng = np.random.default_rng(12)
    tracker = ObstacleTracker()
    for index in range(40):
        time = index / RATE
        pose = Pose2D(0.5 * time, 0.2, 0.1)
        result = tracker.update(cast_scan(pose, mover(time), rng=rng, mount=mount), pose, time)
    assert result.ids.size == 1
    assert np.hypot(*(result.positions[0] - mover(time)[:2])) < 0.05
    assert math.hypot(*(result.velocities[0] - [0.0, 1.5])) < 0.15


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, 0.1, 0.5, 9.99, 10.0,
                              10.01, 1e300]), max_size=40),
    st.sampled_from([(0.1, 10.0), (0.0, 0.5), (0.5, 0.6)]),
)  # fmt: skip
def test_the_returns_are_the_beams_scan_processing_calls_valid(
    values: list[float], limits: tuple[float, float]
) -> None:
    scan = Scan(0.0, 0.01, limits[0], limits[1], np.array(values, dtype=np.float64))
    segments = scan_segments(scan, CONFIG)
    np.testing.assert_array_equal(np.sort(segments.beam), np.flatnonzero(valid_beams(scan)))


@settings(max_examples=80, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(1, 30),
    st.booleans(),
)
def test_segments_cut_the_returns_where_the_module_says_and_fit_their_circles_by_least_squares(
    seed: int, circles: int, full: bool
) -> None:
    rng = np.random.default_rng(seed)
    beams = 720 if full else BEAMS
    increment = 2.0 * math.pi / beams if full else INCREMENT
    angle_min = -math.pi if full else ANGLE_MIN
    world = np.column_stack((rng.uniform(-6.0, 6.0, (circles, 2)), rng.uniform(0.05, 1.0, circles)))
    ranges = cast_circles(np.zeros(2), angle_min, increment, beams, world, RANGE_MAX)
    ranges = ranges + rng.normal(0.0, NOISE, beams)
    ranges[rng.random(beams) < 0.02] = np.nan
    ranges[ranges > RANGE_MAX] = np.inf
    scan = Scan(angle_min, increment, RANGE_MIN, RANGE_MAX, ranges)
    segments = scan_segments(scan, CONFIG)
    # every return once, each segment's returns on consecutive beams (across the seam of a full
    # circle) and within segment_gap of each other, and no two segments that should be one
    np.testing.assert_array_equal(np.sort(segments.beam), np.flatnonzero(valid_beams(scan)))
    assert segments.counts.sum() == segments.beam.size
    steps = np.hypot(*np.diff(segments.points, axis=1))
    joined = (steps <= CONFIG.segment_gap) & (np.diff(segments.beam) % beams == 1)
    cut = np.zeros(segments.beam.size, dtype=bool)
    cut[segments.starts] = True
    np.testing.assert_array_equal(cut[1:], ~joined)
    # each fitted circle is the least-squares solution of (K)
    for index in np.flatnonzero(segments.fitted):
        first, count = segments.starts[index], segments.counts[index]
        x, y = segments.points[:, first : first + count]
        design = np.column_stack((2.0 * x, 2.0 * y, np.ones(count)))
        (a, b, c), *_ = np.linalg.lstsq(design, x * x + y * y, rcond=None)
        radius = math.sqrt(c + a * a + b * b)
        np.testing.assert_allclose(segments.centres[index], [a, b], atol=1e-8)
        assert segments.radii[index] == pytest.approx(radius, abs=1e-8)
        residuals = design @ [a, b, c] - (x * x + y * y)
        roughness = math.sqrt(np.mean(residuals**2)) / (2.0 * radius)
        assert segments.roughness[index] == pytest.approx(roughness, abs=1e-6)


# ----------------------------------------------------------------------------- the filter by hand
def test_prediction_and_update_match_the_equations_worked_by_hand() -> None:
    state = np.array([[0.0, 0.0, 1.0, 0.0]])
    covariance = np.eye(4)[None]
    predicted, spread = kalman_predict(state, covariance, 1.0, 0.0)
    np.testing.assert_allclose(predicted, [[1.0, 0.0, 1.0, 0.0]])
    # F P F^T with P = I, dt = 1
    np.testing.assert_allclose(
        spread[0],
        [[2.0, 0.0, 1.0, 0.0], [0.0, 2.0, 0.0, 1.0], [1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0]],
    )
    # z = (2, 0), R = I: S = 3 I, K = [[2/3, 0], [0, 2/3], [1/3, 0], [0, 1/3]], nu = (1, 0)
    updated, posterior = kalman_update(predicted, spread, np.array([[2.0, 0.0]]), np.ones(1))
    np.testing.assert_allclose(updated, [[5.0 / 3.0, 0.0, 4.0 / 3.0, 0.0]])
    third = 1.0 / 3.0
    np.testing.assert_allclose(
        posterior[0],
        [
            [2 * third, 0.0, third, 0.0],
            [0.0, 2 * third, 0.0, third],
            [third, 0.0, 2 * third, 0.0],
            [0.0, third, 0.0, 2 * third],
        ],
        atol=1e-15,
    )


def test_the_prediction_adds_the_white_acceleration_noise() -> None:
    # q = 3, dt = 1: q dt^3 / 3 = 1, q dt^2 / 2 = 1.5, q dt = 3, added to F P F^T = 0
    _, spread = kalman_predict(np.zeros((1, 4)), np.zeros((1, 4, 4)), 1.0, 3.0)
    np.testing.assert_allclose(
        spread[0],
        [[1.0, 0.0, 1.5, 0.0], [0.0, 1.0, 0.0, 1.5], [1.5, 0.0, 3.0, 0.0], [0.0, 1.5, 0.0, 3.0]],
    )


def test_the_mahalanobis_distance_weighs_each_axis_by_its_uncertainty() -> None:
    state = np.zeros((1, 4))
    covariance = np.diag([3.0, 0.5, 1.0, 1.0])[None]
    measurements = np.array([[2.0, 0.0], [0.0, 1.0], [2.0, 1.0]])
    # S = diag(3 + s^2, 0.5 + s^2): with s^2 = 1, 4 / 4; with s^2 = 0.5, 1 / 1 and 4 / 3.5 + 1 / 1
    distances = mahalanobis_squared(state, covariance, measurements, np.array([1.0, 0.5, 0.5]))
    np.testing.assert_allclose(distances, [[1.0, 1.0, 15.0 / 7.0]])
    correlated = np.array([[[2.0, 1.0, 0, 0], [1.0, 2.0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]])
    # S = [[2, 1], [1, 2]], S^-1 = [[2, -1], [-1, 2]] / 3: along (1, 1) 2/3, across (1, -1) 2
    distances = mahalanobis_squared(
        state, correlated, np.array([[1.0, 1.0], [1.0, -1.0]]), np.zeros(2)
    )
    np.testing.assert_allclose(distances, [[2.0 / 3.0, 2.0]])


def test_a_measurement_outside_the_gate_starts_a_new_track_instead_of_moving_the_old_one() -> None:
    config = TrackerConfig(birth_hits=1)
    tracker = ObstacleTracker(config)
    rng = np.random.default_rng(13)
    pose = Pose2D(0.0, 0.0, 0.0)
    for index in range(20):
        tracker.update(cast_scan(pose, np.array([3.0, 0.0, 0.3]), rng=rng), pose, index / RATE)
    before = tracker.update(cast_scan(pose, np.array([3.0, 0.0, 0.3]), rng=rng), pose, 0.5)
    (old_id,) = before.ids
    sigma = math.sqrt(before.covariances[0, 0, 0] + config.measurement_noise**2)
    # inside the gate: sqrt(gate) sigmas less a margin
    inside = 3.0 + 0.7 * math.sqrt(config.gate) * sigma
    after = tracker.update(cast_scan(pose, np.array([inside, 0.0, 0.3]), rng=rng), pose, 0.525)
    assert list(after.ids) == [old_id]  # the same track, drawn toward the measurement
    assert after.positions[0, 0] > before.positions[0, 0] + 0.02
    # far outside it: a new track there, the old one left where it was
    far = inside + 1.0
    jumped = tracker.update(cast_scan(pose, np.array([far, 0.0, 0.3]), rng=rng), pose, 0.55)
    assert old_id in jumped.ids and len(jumped.ids) == 2
    old = list(jumped.ids).index(old_id)
    assert jumped.positions[old, 0] < after.positions[0, 0] + 0.1
    assert abs(jumped.positions[1 - old, 0] - far) < 0.05


def test_predicted_positions_are_vectorized_over_tracks_and_times() -> None:
    positions = np.array([[0.0, 0.0], [1.0, 2.0]])
    velocities = np.array([[1.0, 0.0], [0.0, -2.0]])
    predicted = predict_positions(positions, velocities, 10.0, np.array([10.0, 10.5, 12.0]))
    np.testing.assert_allclose(
        predicted,
        [[[0.0, 0.0], [0.5, 0.0], [2.0, 0.0]], [[1.0, 2.0], [1.0, 1.0], [1.0, -2.0]]],
    )
    covariance = np.diag([0.01, 0.04, 0.25, 1.0])[None]
    # worst axis: y, 0.04 + t^2 * 1.0
    np.testing.assert_allclose(
        position_sigmas(covariance, 0.0, np.array([0.0, 1.0])), [[0.2, math.sqrt(1.04)]]
    )


def test_points_near_discs_are_found_as_by_the_distance_itself() -> None:
    points = np.array([[1.0, 2.0, 3.0, 0.0, -1.0], [0.0, 0.0, 0.0, 1.0, -1.0]])
    centres = np.array([[2.0, 0.0], [0.0, 0.0]])
    # distances to (2, 0): 1, 0, 1, sqrt 5, sqrt 10; to (0, 0): 1, 2, 3, 1, sqrt 2
    near = points_near(points, centres, np.array([0.5, 1.2]))
    np.testing.assert_array_equal(near, [True, True, False, True, False])
    rng = np.random.default_rng(20)
    points = rng.uniform(-10.0, 10.0, (2, 400))
    centres = rng.uniform(-10.0, 10.0, (9, 2))
    reach = rng.uniform(0.1, 3.0, 9)
    distances = np.hypot(points[0][:, None] - centres[:, 0], points[1][:, None] - centres[:, 1])
    expected = (distances <= reach).any(axis=1)
    np.testing.assert_array_equal(points_near(points, centres, reach), expected)


def test_the_moving_tracks_helpers_leave_the_static_ones_out() -> None:
    frames = record(
        1.5,
        lambda time: np.stack((linear((4.0, -1.0), (0.0, 1.5), 0.3)(time), [2.5, 1.5, 0.3])),
        seed=14,
    )
    result = track(frames)[-1]
    assert result.ids.size == 2 and result.moving.sum() == 1
    times = result.time + np.array([0.0, 0.5, 1.0])
    predicted = result.moving_positions(times)
    assert predicted.shape == (1, 3, 2)
    np.testing.assert_allclose(predicted[0, 2] - predicted[0, 0], [0.0, 1.5], atol=0.1)
    assert result.moving_position_sigmas(times).shape == (1, 3)
    tracks = result.tracks()
    assert [track.moving for track in tracks] == list(result.moving)
    assert all(not track.covariance.flags.writeable for track in tracks)


# ----------------------------------------------------------------------------- time
def test_time_that_stalls_changes_no_track_and_time_that_goes_back_resets() -> None:
    frames = record(0.5, linear((3.0, -1.0), (0.0, 1.0), 0.3), seed=15)
    tracker = ObstacleTracker()
    for frame in frames:
        last = tracker.update(frame.scan, frame.pose, frame.time)
    again = tracker.update(frames[0].scan, frames[0].pose, frames[-1].time)
    assert again.status is TrackingStatus.STALLED
    np.testing.assert_array_equal(again.positions, last.positions)
    np.testing.assert_array_equal(again.covariances, last.covariances)
    back = tracker.update(frames[-1].scan, frames[-1].pose, frames[-1].time - 1.0)
    assert back.status is TrackingStatus.RESET and back.ids.size == 0
    jump = tracker.update(frames[-1].scan, frames[-1].pose, frames[-1].time + 100.0)
    assert jump.status is TrackingStatus.RESET


def test_a_scan_with_a_non_finite_pose_or_time_is_refused_and_changes_nothing() -> None:
    frames = record(0.5, linear((3.0, -1.0), (0.0, 1.0), 0.3), seed=16)
    tracker = ObstacleTracker()
    for frame in frames:
        last = tracker.update(frame.scan, frame.pose, frame.time)
    for pose, time in [
        (Pose2D(math.nan, 0.0, 0.0), 1.0),
        (Pose2D(0.0, 0.0, math.inf), 1.0),
        (frames[-1].pose, math.nan),
    ]:
        refused = tracker.update(frames[-1].scan, pose, time)
        assert refused.status is TrackingStatus.REFUSED
        np.testing.assert_array_equal(refused.positions, last.positions)
        assert not refused.moving_beams.any()
    later = tracker.update(frames[-1].scan, frames[-1].pose, frames[-1].time + 1.0 / RATE)
    assert later.status is TrackingStatus.UPDATED and later.ids.size == 1


def test_a_scan_of_no_beam_sees_nothing_and_counts_a_miss_for_every_track() -> None:
    frames = record(0.5, lambda _: np.array([3.0, 0.5, 0.3]), seed=19)
    tracker = ObstacleTracker()
    for frame in frames:
        tracker.update(frame.scan, frame.pose, frame.time)
    empty = Scan(ANGLE_MIN, INCREMENT, RANGE_MIN, RANGE_MAX, np.empty(0))
    for index in range(1, CONFIG.death_misses + 1):
        result = tracker.update(empty, frames[-1].pose, frames[-1].time + index / RATE)
        assert result.moving_beams.shape == (0,)
    assert result.ids.size == 0


def test_the_configuration_refuses_values_out_of_range() -> None:
    with pytest.raises(TrackerConfigError, match="gate"):
        TrackerConfig(gate=-1.0)
    with pytest.raises(TrackerConfigError, match="finite"):
        TrackerConfig(moving_speed=math.nan)
    with pytest.raises(TrackerConfigError, match="min_radius"):
        TrackerConfig(min_radius=1.0, max_radius=0.5)
    assert replace(CONFIG, gate=9.0).gate == 9.0


# ----------------------------------------------------------------------------- fuzzing
FUZZ = settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
any_float = st.floats(allow_nan=True, allow_infinity=True)
odd_range = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -1.0, 1e300, 5.0, 0.3])


@st.composite
def scans(draw: st.DrawFn) -> Scan:
    """Scans of any REP-117 content: sane or odd geometry, ranges of every kind, in runs."""
    count = draw(st.sampled_from([0, 1, 2, 3, 50, 360, 1081, 20000]))
    if draw(st.integers(0, 3)):
        increment = draw(st.sampled_from([INCREMENT, 2 * math.pi / max(count, 1), -INCREMENT]))
        angle_min = draw(st.floats(-4.0, 4.0))
        range_min, range_max = draw(st.sampled_from([(0.1, 10.0), (0.0, 30.0), (0.5, 0.6)]))
    else:
        increment, angle_min = draw(any_float), draw(any_float)
        range_min, range_max = draw(any_float), draw(any_float)
    style = draw(st.integers(0, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    if style == 0:  # arbitrary values
        ranges = rng.choice(
            np.array([math.nan, math.inf, -math.inf, -1.0, 0.0, 1e300, 1e-300]), count
        )
        ranges = np.where(rng.random(count) < 0.5, rng.uniform(-1.0, 40.0, count), ranges)
    elif style == 1:  # runs of one kind, so that segments of every length occur
        values = [draw(odd_range) for _ in range(4)]
        ranges = np.repeat(values, math.ceil(count / 4))[:count].astype(np.float64)
    elif style == 2:  # plausible objects with holes
        ranges = rng.uniform(0.5, 9.0, count)
        ranges[rng.random(count) < 0.1] = draw(odd_range)
    else:  # a real scan of circles
        circles = np.column_stack(
            (rng.uniform(-6, 6, 8), rng.uniform(-6, 6, 8), rng.uniform(0.1, 0.6, 8))
        )
        first = angle_min if math.isfinite(angle_min) else 0.0
        ranges = cast_circles(np.zeros(2), first, INCREMENT, count, circles, 10.0)
    mount = draw(st.sampled_from([LASER_AT_ORIGIN, Pose2D(0.2, 0.1, 0.5)]))
    return Scan(angle_min, increment, range_min, range_max, np.asarray(ranges, float), mount)


poses = st.builds(
    Pose2D,
    st.one_of(st.floats(-20.0, 20.0), any_float, st.floats(-1e15, 1e15)),
    st.one_of(st.floats(-20.0, 20.0), any_float),
    st.one_of(st.floats(-10.0, 10.0), any_float),
)
steps = st.one_of(
    st.sampled_from([1.0 / RATE, 0.0, -0.5, 2.0, 1e-9]), st.floats(-10.0, 10.0), any_float
)


def assert_sane(result: TrackedObstacles, scan: Scan) -> None:
    """Finite numbers everywhere, covariances symmetric positive semi-definite, one flag per
    beam."""
    assert math.isfinite(result.time)
    for values in (result.positions, result.velocities, result.radii, result.ages):
        assert np.all(np.isfinite(values))
    assert np.all(np.isfinite(result.covariances))
    np.testing.assert_array_equal(result.covariances, result.covariances.transpose(0, 2, 1))
    for covariance in result.covariances:
        scale = 1.0 + float(np.max(np.abs(covariance)))
        assert np.linalg.eigvalsh(covariance).min() >= -1e-9 * scale
    assert result.moving_beams.dtype == np.bool_
    assert result.moving_beams.shape == scan.ranges.shape
    assert len(set(result.ids.tolist())) == result.ids.size
    assert np.all(result.hits >= CONFIG.birth_hits)
    assert all(isinstance(track.id, int) for track in result.tracks())


@FUZZ
@given(st.lists(st.tuples(scans(), poses, steps), min_size=1, max_size=8))
def test_any_scans_poses_and_times_never_raise_and_give_finite_symmetric_covariances(
    inputs: list[tuple[Scan, Pose2D, float]],
) -> None:
    tracker = ObstacleTracker()
    time = 0.0
    for scan, pose, step in inputs:
        time = time + step if math.isfinite(step) else step
        result = tracker.update(scan, pose, time)
        assert_sane(result, scan)
        result.moving_positions(result.time + np.array([0.0, 1.0]))


@FUZZ
@given(
    st.integers(0, 2**16),
    st.lists(
        st.sampled_from([1.0 / RATE, 1.0 / RATE, 0.1, 0.0, -0.2, 0.9, 1.5]),
        min_size=20,
        max_size=60,
    ),
)
def test_tracks_among_moving_circles_stay_sane_whatever_the_clock_does(
    seed: int, steps: list[float]
) -> None:
    rng = np.random.default_rng(seed)
    circles = np.column_stack(
        (rng.uniform(-6, 8, 12), rng.uniform(-6, 6, 12), rng.uniform(0.15, 0.6, 12))
    )
    velocities = rng.normal(0.0, 1.2, (12, 2))
    tracker = ObstacleTracker()
    time = 0.0
    for step in steps:
        time += step
        world = circles.copy()
        world[:, :2] += velocities * time
        pose = Pose2D(0.3 * time, 0.0, 0.2 * time)
        scan = cast_scan(pose, world, rng=rng)
        assert_sane(tracker.update(scan, pose, time), scan)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 12), st.integers(0, 12), st.integers(0, 2**32 - 1))
def test_an_assignment_without_shared_gates_is_every_gated_pair_as_scipy_finds(
    tracks: int, measurements: int, seed: int
) -> None:
    """The shortcut of stage 3: where no gated pairs share a track or a measurement, the gated
    pairs are what the optimal assignment keeps."""
    rng = np.random.default_rng(seed)
    cost = np.full((tracks, measurements), _IMPOSSIBLE)
    columns = rng.permutation(measurements)[: min(tracks, measurements)]
    for row, column in enumerate(columns):
        if rng.random() < 0.7:
            cost[row, column] = rng.uniform(0.0, CONFIG.gate)
    rows = rng.permutation(tracks)
    cost = cost[rows]  # the gated pairs in any order of the tracks
    shortcut, solved = assignment(cost, False), assignment(cost, True)
    np.testing.assert_array_equal(shortcut[0], solved[0])
    np.testing.assert_array_equal(shortcut[1], solved[1])


def _side_by_side_then_crossing(time: float) -> FloatArray:
    """Two people of 0.25 m walking side by side (0.1 m apart) away from the laser at 1 m/s,
    who at 1.5 s turn toward each other, cross at 2 s and part (each 1 m/s, 37 deg off their
    old way)."""
    turn = 1.5
    walked = min(time, turn)
    after = max(time - turn, 0.0)
    x = 3.0 + walked + 0.8 * after
    return np.array([(x, -0.3 + 0.6 * after, 0.25), (x, 0.3 - 0.6 * after, 0.25)])


PARTED_AT = 2.0 + 0.7 / 1.2  # s: their discs 0.2 m apart again (centres 0.7 m)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_people_side_by_side_who_cross_and_part_are_two_tracks_soon_after(seed: int) -> None:
    """Side by side and crossing they may be one segment for a while; 0.5 s after they part,
    each is a track of its own whose velocity is right within 0.3 m/s."""
    frames = record(PARTED_AT + 1.0, _side_by_side_then_crossing, seed=seed)
    results = track(frames)
    velocities = (np.array([0.8, 0.6]), np.array([0.8, -0.6]))
    checked = 0
    for frame, result in zip(frames, results, strict=True):
        if frame.time < PARTED_AT + 0.5:
            continue
        found = [nearest(result, frame.circles[which], within=0.2) for which in (0, 1)]
        assert None not in found, f"a person without a track at t = {frame.time:.2f}"
        assert found[0] != found[1]
        for which, index in enumerate(found):
            error = math.hypot(*(result.velocities[index] - velocities[which]))
            assert error <= 0.3, f"velocity error {error:.2f} m/s at t = {frame.time:.2f}"
        checked += 1
    assert checked >= 0.4 * RATE


TURN_START, TURN_RATE = 1.5, 0.8  # s, m/s^2: slower than the safety layer's obstacle_accel


def _turning_back_offset(time: float) -> float:
    """How far along y a person walking at 1 m/s has come at `time`: from TURN_START it slows
    at TURN_RATE, stops and walks back, at 1 m/s again once turned."""
    if time <= TURN_START:
        return time
    turning = min(time - TURN_START, 2.0 / TURN_RATE)
    offset = TURN_START + turning - 0.5 * TURN_RATE * turning**2
    return offset - max(time - TURN_START - 2.0 / TURN_RATE, 0.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_person_who_turns_back_stays_within_the_uncertainty_the_safety_layer_predicts(
    seed: int,
) -> None:
    """Over the next second from every scan, the person's true centre lies within the track's
    prediction grown as the safety layer grows it: its sigmas and half obstacle_accel t^2."""
    safety = SafetyTunables()
    frames = record(
        5.0,
        lambda time: np.array([4.0, -2.0 + _turning_back_offset(time), 0.3]),
        seed=seed,
    )
    tracker = ObstacleTracker(CONFIG)
    checked = 0
    for frame in frames:
        result = tracker.update(frame.scan, frame.pose, frame.time)
        if frame.time < 0.5:
            continue
        moving = MovingObstacles.of_tracks(result, safety.track_speed, safety.track_sigmas)
        index = nearest(result, frame.circles[0], within=0.3)
        assert index is not None
        if len(moving) == 0:
            continue  # standing still at the turn: predicted where it stands
        which = int(np.argmin(np.hypot(*(moving.centres - frame.circles[0, :2]).T)))
        for ahead in np.linspace(0.1, 1.0, 10):
            true = np.array([4.0, -2.0 + _turning_back_offset(frame.time + ahead)])
            predicted = moving.centres[which] + ahead * moving.velocities[which]
            grown = (
                safety.prediction_sigmas
                * (moving.position_sigmas[which] + ahead * moving.velocity_sigmas[which])
                + 0.5 * safety.obstacle_accel * ahead**2
            )
            error = math.dist(true, predicted)
            assert error <= grown + 0.05, f"{error:.2f} m > {grown:.2f} m at t = {frame.time:.2f}"
        checked += 1
    assert checked > 0.5 * len(frames)
