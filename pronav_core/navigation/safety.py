"""The last word: a command the base can obey whose way to rest touches nothing the robot saw.

Passive safety (inevitable collision states, Fraichard and Asama 2004). Before a command is
sent, the motion it starts is checked together with the stop that must be able to follow it. The
base reaches the command from its measured (v, w) at max_linear_accel and max_angular_accel and
holds it for one control period. Then it brakes to rest at the same limits, v and w ramping down
together (the arc it really drives while braking, not the commanded one).

That motion is swept by the robot's disc against the scan's returns (static) and against the
moving obstacles wherever they may have reached at each instant. People change speed at once:
they stop, turn back or start. A track seen moving (b_i = 1, below) at p with velocity v, t
seconds ahead, may be anywhere on the segment from p - v t to p + v t; another track is
predicted at p + v t. Its disc is grown by its uncertainty (V3 of
`pronav_core.navigation.moving`), by half obstacle_accel t^2 (a swerve) and, for a track seen
moving that is slower than start_speed, by the difference times t (a start):

    reach_i(t) = { x : dist(x, [p_i - b_i v_i t, p_i + v_i t]) <= d_i + kappa s_i(t)
                       + accel t^2 / 2 + b_i max(start_speed - |v_i|, 0) t }              (R1)

`TrackGuard` picks the tracks so predicted, scan after scan: those classified moving or faster
than track_speed. A track is seen moving once it went seen_distance in at least seen_time
while faster than track_speed all along, from a place that the scan then sees empty. A still
post's track that slides over its surface or jumps to a neighbour is classified moving and may
be fast for a while, but the post is still where the track began. From then on a track seen
moving is predicted even at rest (a person who stopped may start again). A predicted track
that the tracker lost is predicted for lost_time more, from where it was last seen (it may be
hidden). One that turns slow is predicted for slow_time more, as it is now: a person who brakes
may go on, and two people close together merge into one slow track. For crowd_time after a
track was seen moving, the nearest return near either edge of the laser's fan is one too, seen
moving and at rest (a person may come out of the blind side).

A command whose motion and stop are free is safe. The wanted command is tried first, then the
same curvature at lower speeds. When none is free the robot brakes at its limits, which
continues the stop that the previous step found free. Once (nearly) at rest it turns in place
toward the freest direction (a disc turning in place sweeps no new area). A motion never counts
as blocked by a return it moves away from, so a robot that already touches something may leave
it.

A robot already within the reach of a track seen moving (a person came close) would find every
motion blocked and freeze. So a motion counts as blocked by such a track only where it comes
closer to its reach than the stop at the limits does: the robot may still leave.

The guarantee is tested as a property, for any scan, speed and limits. While the robot moves,
every command keeps a stop at its own limits that reaches no return of the scan. So it never
enters a state from which a collision with a static obstacle it has seen is inevitable. With a
moving one it holds as long as the obstacle keeps within its reach (R1) (passive motion
safety: a contact then finds the robot at rest). A robot at rest may still be hit. The
command_latency of the base is the navigator's: it moves the pose forward along the current arc
before the command is chosen (`pronav_core.navigation.navigator`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pronav_core.compiled import kernel
from pronav_core.navigation.moving import MovingObstacles
from pronav_core.navigation.scan_objects import full_circle
from pronav_core.navigation.tracking import (
    TrackedObstacles,
    confidently_faster,
    laser_pose,
)
from pronav_core.navigation.tunables import tunable
from pronav_core.types import BoolArray, Command, FloatArray, Pose2D, Scan


@dataclass(frozen=True)
class SafetyTunables:
    """The safety layer's design constants (not ROS parameters; docs/controller.md)."""

    contact_margin: float = tunable(0.02, "m added to the robot radius for contact.")
    speed_shares: tuple[float, ...] = tunable(
        (1.0, 0.7, 0.45, 0.25, 0.1),
        "Shares of the wanted speed tried, at the same curvature, until one can stop in time.",
    )
    substep: float = tunable(0.04, "s between two samples of the swept motion and stop.")
    creep_speed: float = tunable(
        0.02, "m/s: at or below this speed a robot that cannot go on turns in place instead."
    )
    prediction_sigmas: float = tunable(
        1.0, "Standard deviations of a moving obstacle's predicted position added to its radius."
    )
    obstacle_accel: float = tunable(
        1.0,
        "m/s^2: a moving obstacle may swerve this fast; its predicted disc grows by half this "
        "times the time ahead squared.",
    )
    start_speed: float = tunable(
        1.0,
        "m/s: a track seen moving (seen_distance) may start at once up to this speed; one slower "
        "than this grows by the difference times the time ahead.",
    )
    seen_distance: float = tunable(
        0.5,
        "m: a track is seen moving once it went this far in at least seen_time while faster "
        "than track_speed, from a place the scan then sees empty; from then on it may start.",
    )
    seen_time: float = tunable(1.0, "s: that least time (a still object's noise is quicker).")
    lost_time: float = tunable(
        0.5, "s: a predicted track that the tracker lost is still predicted this long."
    )
    slow_time: float = tunable(
        0.5,
        "s: a predicted track that turns slower than track_speed (it brakes, or merges with a "
        "neighbour) is still predicted this long.",
    )
    crowd_time: float = tunable(
        10.0, "s: this long after a track was seen moving, the fan's edges are watched."
    )
    edge_angle: float = tunable(
        0.1,
        "rad: while watched, the nearest return within this of an edge of the laser's fan may "
        "be a person coming out of the blind side, predicted as one that may start.",
    )
    edge_range: float = tunable(1.5, "m: only such a return this close to the laser counts.")
    track_speed: float = tunable(
        0.2,
        "m/s: a track not classified moving is still predicted when faster than this by "
        "track_sigmas of its speed's uncertainty.",
    )
    track_sigmas: float = tunable(1.0, "Standard deviations of that margin.")
    freest_directions: int = tunable(
        37, "Directions over the field of view among which a stopped robot looks for the freest."
    )
    min_period: float = tunable(
        0.05,
        "s: the shortest control period a command is assumed to be held (the first step has none).",
    )


class SafetyLimits(Protocol):
    """The configuration values the safety layer reads (NavigatorConfig has them)."""

    @property
    def robot_radius(self) -> float: ...

    @property
    def max_linear_accel(self) -> float: ...

    @property
    def max_angular_accel(self) -> float: ...

    @property
    def max_angular_speed(self) -> float: ...

    @property
    def linear_speed(self) -> float: ...


@dataclass(frozen=True)
class SafetyVerdict:
    """The command to send; limited: slower than wanted to keep a stop in time; stopped: no
    speed kept one, so the robot brakes (or, at rest, turns toward free space)."""

    command: Command
    limited: bool
    stopped: bool


OVERSPEED_BOUND = 2.0  # measured speeds beyond this many times the limits are a faulty twist


def plausible(measured: Command, config: SafetyLimits) -> Command:
    """The measured (v, w) within OVERSPEED_BOUND times the limits: a base may overshoot its
    limits a little, but an odometry twist far beyond them is a fault, and a stop from it
    would be swept over an unbounded time."""
    v_bound = OVERSPEED_BOUND * config.linear_speed
    w_bound = OVERSPEED_BOUND * config.max_angular_speed
    # plain floats: this runs in every odometry's answer, where np.clip's call costs more
    return Command(min(max(measured.v, -v_bound), v_bound), min(max(measured.w, -w_bound), w_bound))


@kernel("(float64, float64, float64, float64)")
def _reached(start: float, target: float, rate: float, elapsed: float) -> float:
    """A value moving from start toward target at `rate` per second, `elapsed` s later."""
    return start + min(max(target - start, -rate * elapsed), rate * elapsed)


@kernel("(float64, float64, float64)")
def _braked(held: float, rate: float, elapsed: float) -> float:
    """A value braked from `held` toward 0 at `rate` per second, `elapsed` s later."""
    return math.copysign(max(abs(held) - rate * elapsed, 0.0), held)


@kernel("(float64, float64, float64[:, :], float64, float64, float64, float64)")
def stopping_motions(
    v0: float,
    w0: float,
    commands: FloatArray,
    period: float,
    accel: float,
    angular_accel: float,
    substep: float,
) -> tuple[FloatArray, FloatArray]:
    """The motions (robot frame at their start) of each command (c, 2) of (v, w) held for
    `period`, reached from (v0, w0) at the limits, then brought to rest at the limits.

    Returns the sample times (k,) from 0 and the poses (c, k, 3) there: positions integrated
    exactly along each substep's arc at its middle's velocities (second order in the substep).
    Compiled: a loop over a few dozen samples.
    """
    count_commands = commands.shape[0]
    v_held = np.empty(count_commands)
    w_held = np.empty(count_commands)
    stop = 0.0
    for c in range(count_commands):
        v_held[c] = _reached(v0, commands[c, 0], accel, period)
        w_held[c] = _reached(w0, commands[c, 1], angular_accel, period)
        stop = max(stop, period + max(abs(v_held[c]) / accel, abs(w_held[c]) / angular_accel))
    count = max(2, math.ceil(stop / substep) + 1)
    times = np.empty(count)
    for k in range(count):
        times[k] = k * (stop / (count - 1))
    times[-1] = stop
    poses = np.zeros((count_commands, count, 3))
    for c in range(count_commands):
        x = y = heading = 0.0
        for k in range(count - 1):
            h = times[k + 1] - times[k]
            middle = 0.5 * (times[k] + times[k + 1])
            if middle <= period:
                v = _reached(v0, commands[c, 0], accel, middle)
                w = _reached(w0, commands[c, 1], angular_accel, middle)
            else:
                v = _braked(v_held[c], accel, middle - period)
                w = _braked(w_held[c], angular_accel, middle - period)
            turn = w * h
            half = 0.5 * turn
            chord = v * h * (math.sin(half) / half if half != 0.0 else 1.0)
            x += chord * math.cos(heading + half)
            y += chord * math.sin(heading + half)
            heading += turn
            poses[c, k + 1, 0] = x
            poses[c, k + 1, 1] = y
            poses[c, k + 1, 2] = heading
    return times, poses


@kernel("(float64[:, :, :], float64[:, :], float64)")
def _touching(positions: FloatArray, points: FloatArray, radius: float) -> BoolArray:
    """Which motions (c,) of positions (c, k, 2) bring the disc within `radius` of a point
    (p, 2) closer than it is at their start (compiled: only the points within reach count)."""
    count_motions, count_samples = positions.shape[0], positions.shape[1]
    reach = 0.0
    for c in range(count_motions):
        for k in range(count_samples):
            reach = max(reach, abs(positions[c, k, 0]), abs(positions[c, k, 1]))
    reach += radius
    touching = np.zeros(count_motions, dtype=np.bool_)
    for p in range(points.shape[0]):
        px, py = points[p, 0], points[p, 1]
        if max(abs(px), abs(py)) >= reach:
            continue
        for c in range(count_motions):
            if touching[c]:
                continue
            dx, dy = positions[c, 0, 0] - px, positions[c, 0, 1] - py
            limit = min(radius, math.sqrt(dx * dx + dy * dy) - 1e-6)
            for k in range(count_samples):
                dx, dy = positions[c, k, 0] - px, positions[c, k, 1] - py
                if math.sqrt(dx * dx + dy * dy) < limit:
                    touching[c] = True
                    break
    return touching


@kernel(
    "(float64[:, :, :], float64[:], float64[:, :], float64[:, :], float64[:], float64[:],"
    " float64[:], float64[:], boolean[:], float64, float64, float64, float64, boolean)"
)
def reach_blocked(
    positions: FloatArray,
    ahead: FloatArray,
    centres: FloatArray,
    velocities: FloatArray,
    radii: FloatArray,
    position_sigmas: FloatArray,
    velocity_sigmas: FloatArray,
    unseen: FloatArray,
    starts: BoolArray,
    kappa: float,
    accel: float,
    start_speed: float,
    radius: float,
    brake: bool,
) -> BoolArray:
    """Which motions (c,) of positions (c, k, 2), sampled `ahead` (k,) s after the obstacles'
    time, come within `radius` of where an obstacle may have reached by then (R1; compiled).

    Obstacle i was last seen unseen_i before its time, at o_i = p_i - v_i unseen_i. It is
    t = ahead + unseen_i later at o_i + v_i t or, where it starts_i (seen moving), on the
    segment from o_i back or forth by |v_i| t (it went on, stopped or turned back at once). Its
    disc is grown by kappa (s_p + s_v t), by half accel t^2 and, where it starts_i and is slower
    than start_speed, by the difference times t. With `brake`, the last motion is the stop:
    another counts only where it comes closer to the reach of an obstacle that starts than the
    stop does.
    """
    count, samples = positions.shape[0], positions.shape[1]
    blocked = np.zeros(count, dtype=np.bool_)
    stop = np.empty(samples)
    for m in range(radii.size):
        vx, vy = velocities[m, 0], velocities[m, 1]
        speed = math.hypot(vx, vy)
        ux, uy = (vx / speed, vy / speed) if speed > 0.0 else (1.0, 0.0)
        ox = centres[m, 0] - vx * unseen[m]
        oy = centres[m, 1] - vy * unseen[m]
        slow = max(start_speed - speed, 0.0) if starts[m] else 0.0
        for c in range(count - 1, -1, -1):  # the stop first: the others are compared with it
            if blocked[c] and not (brake and c == count - 1):
                continue
            for k in range(samples):
                t = max(ahead[k], 0.0) + unseen[m]
                dx, dy = positions[c, k, 0] - ox, positions[c, k, 1] - oy
                along = dx * ux + dy * uy
                past = max(abs(along) - speed * t, 0.0) if starts[m] else along - speed * t
                lateral = dx * uy - dy * ux
                grown = kappa * (position_sigmas[m] + t * velocity_sigmas[m])
                grown += 0.5 * accel * t * t + slow * t
                value = math.sqrt(past * past + lateral * lateral) - radii[m] - grown
                if brake and c == count - 1:
                    stop[k] = value
                    blocked[c] = blocked[c] or value < radius
                elif value < radius and not (brake and starts[m] and value >= stop[k] - 1e-6):
                    blocked[c] = True
                    break
    return blocked


def blocked_motions(
    poses: FloatArray,
    times: FloatArray,
    points: FloatArray,
    moving: MovingObstacles,
    now: float,
    radius: float,
    tunables: SafetyTunables,
    brake: bool = False,
) -> BoolArray:
    """Which motions (c,) bring the disc within `radius` of a return or of a moving obstacle.

    A return (robot frame) counts where the disc comes closer than it is at the motion's
    start. A moving obstacle counts wherever it may have reached then (R1): going on, stopping
    or turning back at once, swerving at obstacle_accel and, where it `starts`, starting up to
    start_speed. With `brake`, the last motion is the stop at the limits. A motion then counts
    as blocked by an obstacle that starts only where it comes closer to its reach than that
    stop does: a robot already within reach may still leave it.
    """
    positions = poses[..., :2]
    blocked = _touching(positions, np.asarray(points, dtype=np.float64), float(radius))
    if len(moving):
        unseen = moving.unseen if moving.unseen is not None else np.zeros(len(moving))
        starts = moving.starts if moving.starts is not None else np.zeros(len(moving), bool)
        blocked |= reach_blocked(
            np.ascontiguousarray(positions, dtype=np.float64),
            np.array(now + times - moving.time, dtype=np.float64),
            np.ascontiguousarray(moving.centres, dtype=np.float64),
            np.ascontiguousarray(moving.velocities, dtype=np.float64),
            np.ascontiguousarray(moving.radii, dtype=np.float64),
            np.ascontiguousarray(moving.position_sigmas, dtype=np.float64),
            np.ascontiguousarray(moving.velocity_sigmas, dtype=np.float64),
            np.ascontiguousarray(unseen, dtype=np.float64),
            np.ascontiguousarray(starts, dtype=np.bool_),
            float(tunables.prediction_sigmas),
            float(tunables.obstacle_accel),
            float(tunables.start_speed),
            float(radius),
            brake,
        )
    return blocked


@kernel("(boolean[:], float64[:, :], float64[:, :], float64[:], float64[:, :, :])")
def _guarded_rows(
    picked: BoolArray,
    positions: FloatArray,
    velocities: FloatArray,
    radii: FloatArray,
    covariances: FloatArray,
) -> FloatArray:
    """Rows (x, y, vx, vy, radius, s_p, s_v) of the `picked` tracks, s_p and s_v the standard
    deviations of position and velocity on their worst axes (V3; compiled)."""
    rows = np.empty((int(picked.sum()), 7))
    row = 0
    for track in range(picked.size):
        if not picked[track]:
            continue
        rows[row, 0], rows[row, 1] = positions[track, 0], positions[track, 1]
        rows[row, 2], rows[row, 3] = velocities[track, 0], velocities[track, 1]
        rows[row, 4] = radii[track]
        for column, first in ((5, 0), (6, 2)):  # the position block, then the velocity block
            a = covariances[track, first, first]
            b = covariances[track, first, first + 1]
            c = covariances[track, first + 1, first + 1]
            worst = 0.5 * (a + c) + math.sqrt(max(0.25 * (a - c) ** 2 + b * b, 0.0))
            rows[row, column] = math.sqrt(max(worst, 0.0))
        row += 1
    return rows


class TrackGuard:
    """The tracks the safety layer predicts, scan after scan (module doc).

    Those classified moving or faster than track_speed, and for slow_time after; those seen
    moving, which may start again; those lost within lost_time; in a crowd, the returns at the
    fan's edges.
    """

    def __init__(self, tunables: SafetyTunables) -> None:
        self.tunables = tunables
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        # id -> where and when its streak faster than track_speed began
        self._fast_since: dict[int, tuple[float, float, float]] = {}
        self._seen_moving: set[int] = set()
        self._last_moving: dict[int, float] = {}  # id -> when it was last predicted for a cause
        # the last prediction's tracks: ids, rows (x, y, vx, vy, radius, s_p, s_v), whether each
        # may start, and when each was last seen
        self._ids: list[int] = []
        self._rows = np.empty((0, 7))
        self._starts = np.empty(0, dtype=bool)
        self._seen = np.empty(0)
        self._time = self._crowd = -math.inf  # the last scan's; when a track was seen moving

    def update(self, tracked: TrackedObstacles, scan: Scan, pose: Pose2D) -> MovingObstacles:
        """The obstacles to predict after this scan (taken at `pose`) and its tracks (odometry
        frame)."""
        tunables, time = self.tunables, tracked.time
        if time < self._time:  # time went back: the tracks are another run's
            self.reset()
        self._time = time
        fast = confidently_faster(
            tracked.velocities, tracked.covariances, tunables.track_speed, tunables.track_sigmas
        )
        ids = tracked.ids.tolist()
        starts = self._seen_moving_now(tracked, ids, fast, scan, pose)
        if starts.any():
            self._crowd = time
        moving = fast | tracked.moving | starts
        last_moving = {i: time for i, m in zip(ids, moving.tolist(), strict=True) if m}
        last_moving |= {
            i: since
            for i, since in self._last_moving.items()
            if i not in last_moving and time - since <= tunables.slow_time
        }
        self._last_moving = last_moving
        guarded = np.array([i in last_moving for i in ids], dtype=bool)
        present = set(ids)
        lost = [
            k
            for k, i in enumerate(self._ids)
            if i not in present and time - self._seen[k] <= tunables.lost_time
        ]
        edges = self._edges(scan, pose) if time - self._crowd <= tunables.crowd_time else []
        if not guarded.any() and not lost and not edges:
            self._ids, self._rows = [], np.empty((0, 7))
            self._starts, self._seen = np.empty(0, dtype=bool), np.empty(0)
            return MovingObstacles.none(time)
        rows = _guarded_rows(
            guarded, tracked.positions, tracked.velocities, tracked.radii, tracked.covariances
        )
        starts, seen = starts[guarded], np.full(rows.shape[0], time)
        kept = [i for i, g in zip(ids, guarded.tolist(), strict=True) if g]
        if lost:  # predicted on from where they were last seen
            kept += [self._ids[k] for k in lost]
            rows = np.concatenate((rows, self._rows[lost]))
            starts = np.concatenate((starts, self._starts[lost]))
            seen = np.concatenate((seen, self._seen[lost]))
        self._ids, self._rows, self._starts, self._seen = kept, rows, starts, seen
        if edges:
            rows = np.concatenate((rows, *edges))
            starts = np.concatenate((starts, np.ones(len(edges), dtype=bool)))
            seen = np.concatenate((seen, np.full(len(edges), time)))
        unseen = time - seen
        centres = rows[:, :2] + rows[:, 2:4] * unseen[:, None]  # predicted to `time`
        return MovingObstacles(
            time, centres, rows[:, 2:4], rows[:, 4], rows[:, 5], rows[:, 6], unseen, starts
        )

    def _seen_moving_now(
        self, tracked: TrackedObstacles, ids: list[int], fast: BoolArray, scan: Scan, pose: Pose2D
    ) -> BoolArray:
        """Which tracks were ever seen moving: far while fast for seen_time, from a place the
        scan now sees empty. The tracker's class is not enough: a still post's track that slides
        or jumps to a neighbour is classified so, and the post stays where it was."""
        tunables, time = self.tunables, tracked.time
        since, streaks, seen_moving = self._fast_since, {}, self._seen_moving
        moved = [False] * len(ids)
        reach, quick = tunables.seen_distance**2, fast.tolist()
        positions, radii = tracked.positions.tolist(), tracked.radii.tolist()
        for k, i in enumerate(ids):  # plain lists: a numpy scalar per track costs more
            if quick[k] and i not in seen_moving:
                x, y = positions[k]
                streaks[i] = x0, y0, t0 = since.get(i, (x, y, time))
                if (x - x0) ** 2 + (y - y0) ** 2 >= reach and time - t0 >= tunables.seen_time:
                    left = _left_empty(scan, pose, x0, y0, radii[k])
                    moved[k] = left is True
                    if left is False:  # a jump from something still there: start again here
                        streaks[i] = (x, y, time)
            moved[k] = moved[k] or i in seen_moving
        self._fast_since = streaks
        self._seen_moving = {i for i, m in zip(ids, moved, strict=True) if m}
        return np.array(moved, dtype=bool)

    def _edges(self, scan: Scan, pose: Pose2D) -> list[FloatArray]:
        """A row (1, 7) at rest for the nearest return near each edge of the fan, if close."""
        tunables, ranges = self.tunables, scan.ranges
        if full_circle(scan) or ranges.size == 0:
            return []
        beams = min(max(int(tunables.edge_angle / abs(scan.angle_increment)), 1), ranges.size)
        laser = laser_pose(pose, scan.mount)
        low, high = scan.range_min, min(scan.range_max, tunables.edge_range)
        rows = []
        for first in (0, ranges.size - beams):
            near = [
                (r, b)
                for b, r in enumerate(ranges[first : first + beams].tolist())
                if low <= r <= high
            ]
            if not near:
                continue
            beam = first + min(near)[1]
            angle = laser.yaw + scan.angle_min + scan.angle_increment * beam
            row = np.zeros((1, 7))
            row[0, 0] = laser.x + ranges[beam] * math.cos(angle)
            row[0, 1] = laser.y + ranges[beam] * math.sin(angle)
            rows.append(row)
        return rows


SURFACE_TOLERANCE = 0.1  # m: a return this much nearer than a disc's edge still ends on it


def _left_empty(scan: Scan, pose: Pose2D, x: float, y: float, radius: float) -> bool | None:
    """Whether the scan taken at `pose` sees the disc at (x, y) (odometry frame) empty.

    True where its beams go past the disc, False where one ends on it, None where it is out of
    the fan or hidden behind something nearer.
    """
    laser = laser_pose(pose, scan.mount)
    dx, dy = x - laser.x, y - laser.y
    distance = math.hypot(dx, dy)
    if distance <= radius or distance + radius > scan.range_max:
        return None  # the laser is on it, or would not see it there
    step, size = abs(scan.angle_increment), scan.ranges.size
    turn = math.atan2(dy, dx) - laser.yaw - scan.angle_min
    beam = (turn if scan.angle_increment > 0.0 else -turn) % math.tau / step
    half = math.asin(radius / distance) / step
    nearest_beam = round(beam)  # a far disc may fall between two beams
    beams = np.arange(
        min(math.ceil(beam - half), nearest_beam), max(math.floor(beam + half), nearest_beam) + 1
    )
    if full_circle(scan):
        beams %= size
    elif beams[0] < 0 or beams[-1] >= size:  # not all in the fan
        return None
    ranges = scan.ranges[beams]
    valid = (ranges >= scan.range_min) & (ranges <= scan.range_max)
    nearest = float(ranges[valid].min()) if valid.any() else math.inf  # no return: nothing there
    if nearest > distance + radius:
        return True
    return False if nearest >= distance - radius - SURFACE_TOLERANCE else None


def freest_direction(
    points: FloatArray, fov: tuple[float, float], range_max: float, radius: float, count: int
) -> float:
    """Robot-frame direction (rad) of the scan with the most room for the disc.

    Per direction, the distance along it at which the disc of `radius` would touch a point.
    """
    directions = np.linspace(fov[0], fov[1], count)
    if points.shape[0] == 0:
        return 0.0
    unit = np.stack((np.cos(directions), np.sin(directions)), axis=-1)
    along = unit @ points.T
    lateral = np.abs(unit[:, 0:1] * points[None, :, 1] - unit[:, 1:2] * points[None, :, 0])
    hits = (along > 0.0) & (lateral < radius)
    touch = np.where(hits, along - np.sqrt(np.maximum(radius**2 - lateral**2, 0.0)), range_max)
    room = touch.min(axis=1)
    return float(directions[int(np.argmax(room - 0.1 * np.abs(directions)))])


@dataclass(frozen=True)
class Surroundings:
    """What the safety layer checks a command against, in the robot frame at the pose the
    command is chosen for.

    points: the scan's returns (k, 2); fov: the directions (rad) of its first and last beam;
    range_max: its range. moving: the moving obstacles, predicted from their time; now: the
    time of that pose.
    """

    points: FloatArray
    fov: tuple[float, float]
    range_max: float
    moving: MovingObstacles
    now: float


def safe_command(
    wanted: Command,
    measured: Command,
    surroundings: Surroundings,
    config: SafetyLimits,
    period: float,
    tunables: SafetyTunables,
) -> SafetyVerdict:
    """The wanted command, or the fastest share of it whose motion and stop are free, or a
    stop at the limits (module doc).

    measured: the base's (v, w) now; period: the control period (s) the command is held.
    """
    points, moving, now = surroundings.points, surroundings.moving, surroundings.now
    fov, range_max = surroundings.fov, surroundings.range_max
    if wanted.v <= 0.0 and measured.v <= tunables.creep_speed:
        return SafetyVerdict(wanted, False, False)  # turning in place sweeps no new area
    radius = config.robot_radius + tunables.contact_margin
    accel, angular_accel = config.max_linear_accel, config.max_angular_accel
    shares = tunables.speed_shares if wanted.v > 0.0 else (1.0,)
    commands = np.array([(wanted.v * share, wanted.w * share) for share in shares] + [(0.0, 0.0)])
    times, poses = stopping_motions(
        measured.v, measured.w, commands, period, accel, angular_accel, tunables.substep
    )
    blocked = blocked_motions(
        poses, times, points, moving, now, radius, tunables, brake=True
    ).tolist()[:-1]
    if not all(blocked):
        first = blocked.index(False)
        command = Command(float(commands[first, 0]), float(commands[first, 1]))
        return SafetyVerdict(command, first > 0, False)
    if measured.v > tunables.creep_speed:  # brake along the stop the last command kept
        v = min(max(measured.v - accel * period, 0.0), config.linear_speed)
        w = math.copysign(
            min(max(abs(measured.w) - angular_accel * period, 0.0), config.max_angular_speed),
            measured.w,
        )
        return SafetyVerdict(Command(v, w), True, True)
    turn = freest_direction(points, fov, range_max, radius, tunables.freest_directions)
    w = math.copysign(
        max(min(2.0 * abs(turn), config.max_angular_speed), 0.3 * config.max_angular_speed), turn
    )
    return SafetyVerdict(Command(0.0, w), True, True)


__all__ = [
    "SafetyTunables",
    "SafetyVerdict",
    "Surroundings",
    "TrackGuard",
    "blocked_motions",
    "freest_direction",
    "reach_blocked",
    "safe_command",
    "stopping_motions",
]
