"""Motion of moving circles and goals: piecewise-linear keyframe tracks, vectorized over tracks.

A Track is a list of keyframes (t, x, y), times strictly increasing, first time >= 0, and what
happens after the last keyframe:
- "hold": it stays at the last keyframe (the world file's `loop: false`);
- "loop": it starts again from the first keyframe (`loop: true`), period t_last - t_first; the
  position jumps back from the last keyframe to the first;
- "extend": it goes on along its last segment at that segment's velocity forever (the world
  file's `velocity: [vx, vy]` shorthand is the track [[0, x, y], [1, x + vx, y + vy]], extended).
Before its first keyframe a track sits at the first keyframe, at rest. Between keyframes it
moves in a straight line at constant speed. Positions are right-continuous in time: at a
keyframe instant the velocity is that of the segment that starts there.

TrackSet evaluates many tracks at one time t (positions and velocities, shape (m, 2)) and
gives each track's next change of velocity after t (`next_change`), which the engine uses to
split a step into pieces of constant obstacle velocity.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pronav_core.types import FloatArray

TRACK_ENDS = ("hold", "loop", "extend")
TIME_EPSILON = 1e-12  # s: a keyframe this close after t is not a change after t


class TrackError(ValueError):
    """A track whose keyframes are not strictly increasing in time, or an unknown end."""


@dataclass(frozen=True, eq=False)
class Track:
    """One keyframed motion: times (k,) strictly increasing from >= 0, points (k, 2), end."""

    times: FloatArray
    points: FloatArray
    end: str = "hold"

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=np.float64)
        points = np.asarray(self.points, dtype=np.float64).reshape(-1, 2)
        if self.end not in TRACK_ENDS:
            raise TrackError(f"track end {self.end!r} must be one of {', '.join(TRACK_ENDS)}")
        if times.ndim != 1 or times.size < 2 or points.shape[0] != times.size:
            raise TrackError(f"a track needs at least 2 keyframes (got {times.size})")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(points))):
            raise TrackError("track keyframes must be finite")
        if times[0] < 0.0 or np.any(np.diff(times) <= 0.0):
            raise TrackError(f"track times {times.tolist()} must increase strictly from >= 0")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "points", points)

    @classmethod
    def constant_velocity(cls, x: float, y: float, vx: float, vy: float) -> Track:
        """From (x, y) at t = 0 at velocity (vx, vy) forever."""
        return cls(np.array([0.0, 1.0]), np.array([[x, y], [x + vx, y + vy]]), "extend")

    @property
    def max_speed(self) -> float:
        """The largest segment speed (m/s)."""
        steps = np.diff(self.points, axis=0)
        return float(np.max(np.hypot(steps[:, 0], steps[:, 1]) / np.diff(self.times)))

    def at(self, t: float) -> tuple[float, float]:
        """Position (x, y) at time t."""
        positions, _ = TrackSet((self,)).state(t)
        return float(positions[0, 0]), float(positions[0, 1])

    def velocity(self, t: float) -> tuple[float, float]:
        """Velocity (vx, vy) at time t."""
        _, velocities = TrackSet((self,)).state(t)
        return float(velocities[0, 0]), float(velocities[0, 1])


class TrackSet:
    """Tracks evaluated together: keyframes padded into (m, K) arrays, every query vectorized."""

    def __init__(self, tracks: Sequence[Track]) -> None:
        self.count = len(tracks)
        width = max((track.times.size for track in tracks), default=2)
        self._times = np.full((self.count, width), np.inf)
        self._x = np.zeros((self.count, width))
        self._y = np.zeros((self.count, width))
        self._last = np.zeros(self.count, dtype=np.intp)  # index of each track's last keyframe
        for index, track in enumerate(tracks):
            k = track.times.size
            self._times[index, :k] = track.times
            self._x[index, :k], self._y[index, :k] = track.points[:, 0], track.points[:, 1]
            self._x[index, k:], self._y[index, k:] = track.points[-1]
            self._last[index] = k - 1
        rows = np.arange(self.count)
        self._rows = rows
        self._first_time = self._times[:, 0].copy()
        self._last_time = self._times[rows, self._last]
        self._period = self._last_time - self._first_time
        ends = [track.end for track in tracks]
        self._loop = np.array([end == "loop" for end in ends], dtype=bool)
        self._hold = np.array([end == "hold" for end in ends], dtype=bool)
        self._extend = np.array([end == "extend" for end in ends], dtype=bool)
        self.max_speed = np.array([track.max_speed for track in tracks], dtype=np.float64)
        # Local times (in a track's own keyframe clock) at which its velocity changes: the
        # keyframes after the first (extended tracks: not the last one); a looping track's
        # changes for two periods, so one always lies ahead of a local time within a period.
        columns = np.arange(width)
        interior = (columns >= 1) & (columns[None, :] <= self._last[:, None])
        interior &= ~(self._extend[:, None] & (columns[None, :] == self._last[:, None]))
        changes = np.where(interior, self._times, np.inf)
        self._changes = np.concatenate(
            (changes, np.where(self._loop[:, None], changes + self._period[:, None], np.inf)),
            axis=1,
        )

    def _local(
        self, t: float | FloatArray, rows: np.ndarray
    ) -> tuple[FloatArray, FloatArray, np.ndarray]:
        """Times t broadcast against the tracks `rows`, each track's local time there (within its
        keyframes, or beyond for extended tracks), and whether it is at rest there (before its
        start, or after a hold's end)."""
        first, last, period = self._first_time[rows], self._last_time[rows], self._period[rows]
        times = np.broadcast_to(
            np.asarray(t, dtype=np.float64), np.broadcast_shapes(np.shape(t), rows.shape)
        )
        before = times < first
        cycle = np.mod(times - first, period)
        # a loop's jump back is right-continuous even where rounding leaves t a hair before it
        cycle = np.where(cycle > period - TIME_EPSILON, 0.0, cycle)
        local = np.where(self._loop[rows] & ~before, first + cycle, times)
        ended = self._hold[rows] & (local >= last)
        local = np.where(before, first, np.where(ended, last, local))
        return times, local, before | ended

    def state(
        self, t: float | FloatArray, rows: np.ndarray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Positions and velocities (..., m, 2) of the tracks `rows` (default all) at times t.

        t is a float or an array broadcast against the rows, e.g. (m,) for one time per track
        or (b, 1) for b times of every track."""
        rows = self._rows if rows is None else rows
        _, local, resting = self._local(t, rows)
        segment = np.minimum(
            np.sum(self._times[rows, 1:] <= local[..., None], axis=-1), self._last[rows] - 1
        ).astype(np.intp)
        t0, t1 = self._times[rows, segment], self._times[rows, segment + 1]
        x0, y0 = self._x[rows, segment], self._y[rows, segment]
        duration = t1 - t0
        vx = (self._x[rows, segment + 1] - x0) / duration
        vy = (self._y[rows, segment + 1] - y0) / duration
        elapsed = local - t0
        positions = np.stack((x0 + vx * elapsed, y0 + vy * elapsed), axis=-1)
        velocities = np.stack((vx, vy), axis=-1)
        velocities[resting] = 0.0
        return positions, velocities

    def jumps_within(self, t: float, duration: float) -> np.ndarray:
        """Per track, whether it jumps (a loop back to its first keyframe) in [t, t + duration]."""
        _, local, _ = self._local(t, self._rows)
        result: np.ndarray = self._loop & (local + duration >= self._last_time)
        return result

    def next_change(self, t: float | FloatArray, rows: np.ndarray | None = None) -> FloatArray:
        """Per track of `rows` (default all), the first time after t at which its velocity
        changes or its position jumps (inf if never); t as in `state`.

        A change closer after t than TIME_EPSILON does not count, so pieces made by walking
        from change to change always advance."""
        rows = self._rows if rows is None else rows
        times, local, _ = self._local(t, rows)
        before = times < self._first_time[rows]
        changes = self._changes[rows]
        ahead = np.where(changes > local[..., None] + TIME_EPSILON, changes, np.inf)
        upcoming = ahead.min(axis=-1)
        with np.errstate(invalid="ignore"):
            result: FloatArray = np.where(
                before, self._first_time[rows], times + (upcoming - local)
            )
        # a held track after its end, or an extended one on its last segment, never changes
        return np.where(~before & ~np.isfinite(upcoming), np.inf, result)
