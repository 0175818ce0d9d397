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
        self._loop_rows = np.flatnonzero(self._loop)
        self.max_speed = np.array([track.max_speed for track in tracks], dtype=np.float64)
        # segments (m, K - 1): start time, start point and velocity; padding never used
        self._tails = self._times[:, 1:].copy()
        with np.errstate(invalid="ignore"):
            durations = np.diff(self._times, axis=1)
            self._segment_vx = np.nan_to_num(np.diff(self._x, axis=1) / durations)
            self._segment_vy = np.nan_to_num(np.diff(self._y, axis=1) / durations)
        self._segment_t0 = self._times[:, :-1].copy()
        self._segment_x0 = self._x[:, :-1].copy()
        self._segment_y0 = self._y[:, :-1].copy()
        self._offsets = rows * self._tails.shape[1]
        self._flat = {
            name: getattr(self, f"_segment_{name}").ravel()
            for name in ("t0", "x0", "y0", "vx", "vy")
        }
        self._memo: tuple[float, FloatArray, FloatArray, FloatArray] | None = None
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
        local = np.array(times, dtype=np.float64)
        loop = self._loop[rows] & ~before
        if loop.any():
            cycle = np.mod(times - first, period)
            # a loop's jump back is right-continuous even where rounding leaves t a hair before
            cycle[cycle > period - TIME_EPSILON] = 0.0
            local[loop] = (first + cycle)[loop]
        local[before] = np.broadcast_to(first, local.shape)[before]
        ended = self._hold[rows] & (local >= last)
        local[ended] = np.broadcast_to(last, local.shape)[ended]
        return times, local, before | ended

    def state(
        self, t: float | FloatArray, rows: np.ndarray | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """Positions and velocities (..., m, 2) of the tracks `rows` (default all) at times t.

        t is a float or an array broadcast against the rows, e.g. (m,) for one time per track
        or (b, 1) for b times of every track. The last answer for all tracks at one time is
        kept (the engine asks for the same instant several times)."""
        if rows is None and np.ndim(t) == 0:
            _, positions, velocities = self._at(float(t))  # type: ignore[arg-type]
            return positions, velocities
        rows = self._rows if rows is None else rows
        _, local, resting = self._local(t, rows)
        segment = np.minimum(
            np.count_nonzero(self._tails[rows] <= local[..., None], axis=-1), self._last[rows] - 1
        )
        vx, vy = self._segment_vx[rows, segment], self._segment_vy[rows, segment]
        elapsed = local - self._segment_t0[rows, segment]
        positions = np.stack(
            (
                self._segment_x0[rows, segment] + vx * elapsed,
                self._segment_y0[rows, segment] + vy * elapsed,
            ),
            axis=-1,
        )
        velocities = np.stack((vx, vy), axis=-1)
        velocities[resting] = 0.0
        return positions, velocities

    def _at(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Local times, positions and velocities of every track at one time t: `state` and
        `_local` in fewer numpy calls (the engine's hot path), the last answer kept."""
        memo = self._memo
        if memo is not None and memo[0] == t:
            return memo[1], memo[2], memo[3]
        first, last = self._first_time, self._last_time
        local = np.full(self.count, t)
        loops = self._loop_rows
        if loops.size:
            period = self._period[loops]
            cycle = np.mod(t - first[loops], period)
            cycle[cycle > period - TIME_EPSILON] = 0.0
            local[loops] = first[loops] + cycle
        before = t < first
        local[before] = first[before]
        ended = self._hold & (local >= last)
        local[ended] = last[ended]
        segment = np.minimum(
            np.count_nonzero(self._tails <= local[:, None], axis=1), self._last - 1
        )
        flat = self._offsets + segment
        vx, vy = self._flat["vx"][flat], self._flat["vy"][flat]
        elapsed = local - self._flat["t0"][flat]
        positions = np.empty((self.count, 2))
        positions[:, 0] = self._flat["x0"][flat] + vx * elapsed
        positions[:, 1] = self._flat["y0"][flat] + vy * elapsed
        velocities = np.empty((self.count, 2))
        velocities[:, 0], velocities[:, 1] = vx, vy
        velocities[before | ended] = 0.0
        for array in (local, positions, velocities):
            array.flags.writeable = False
        self._memo = (t, local, positions, velocities)
        return local, positions, velocities

    def jumps_within(self, t: float, duration: float) -> np.ndarray:
        """Per track, whether it jumps (a loop back to its first keyframe) in [t, t + duration]."""
        local, _, _ = self._at(t)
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
