"""The oracle: a bench-only controller that knows the world file, every person's future included.

It measures how many worlds can be survived at all, not a way to navigate: no robot knows where
people will be. At every step it rolls out the robot's reachable motions over HORIZON s against
the true futures of the moving circles and the static obstacles. A rollout is a first command
held FIRST_HOLD s, then a second one, both reached through the world's latency, lag and
acceleration limits, reversing allowed. It sends the first command of the best rollout. The best
touches nothing in the horizon and reaches the goal first, or ends nearest it along a grid's
navigation function; failing that, it is the one whose first contact comes latest. It plans from
the odometry pose, which drifts from the truth (MARGIN covers some of it), so a rare contact may
still be its own.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from matplotlib.path import Path as PolygonPath
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from pronav_core.controllers import ControllerFactory
from pronav_core.types import (
    Command,
    FloatArray,
    NavState,
    Observation,
    StepResult,
)
from sim_node.motion import TrackSet
from sim_node.world import RobotSpec, World

HORIZON = 3.0  # s of every rollout
FIRST_HOLD = 1.0  # s the first command is held before the second
SAMPLE = 0.05  # s between two samples of a rollout
CELL = 0.05  # m: the grid of the navigation function
MARGIN = 0.08  # m kept from every obstacle beyond the touching distance and the odometry drift
REVERSE_SHARE = 0.5  # of v_max: the fastest reverse tried
FIRST_SPEEDS = 7
FIRST_TURNS = 9
SECOND_SPEEDS = (-0.5, 0.0, 0.5, 1.0)  # shares of v_max
SECOND_TURNS = (-0.8, 0.0, 0.8)  # shares of w_max


def _segment_distances(points: FloatArray, polygon: FloatArray) -> FloatArray:
    """Distance of every point (n, 2) to the edges of `polygon` (k, 2)."""
    start = polygon
    end = np.roll(polygon, -1, axis=0)
    edge = end - start
    length2 = np.maximum((edge * edge).sum(axis=1), 1e-12)
    offset = points[:, None, :] - start[None, :, :]
    along = np.clip((offset * edge[None]).sum(axis=2) / length2[None], 0.0, 1.0)
    nearest = start[None] + along[..., None] * edge[None]
    return np.asarray(np.hypot(*(points[:, None, :] - nearest).transpose(2, 0, 1)).min(axis=1))


class _StaticField:
    """The static obstacles' clearance and the navigation function (cost to the goal) on a grid."""

    def __init__(self, world: World, spec: RobotSpec) -> None:
        corners = [np.asarray(p, dtype=np.float64) for p in world.polygons]
        xs = [spec.pose.x] + [float(p[:, 0].min()) for p in corners]
        ys = [spec.pose.y] + [float(p[:, 1].min()) for p in corners]
        xe = [spec.pose.x] + [float(p[:, 0].max()) for p in corners]
        ye = [spec.pose.y] + [float(p[:, 1].max()) for p in corners]
        for x, y, r in world.circles:
            xs.append(x - r)
            ys.append(y - r)
            xe.append(x + r)
            ye.append(y + r)
        if spec.goal is not None:
            xs.append(spec.goal.x)
            ys.append(spec.goal.y)
            xe.append(spec.goal.x)
            ye.append(spec.goal.y)
        self.origin = np.array([min(xs) - 1.0, min(ys) - 1.0])
        self.shape = (
            math.ceil((max(xe) + 1.0 - self.origin[0]) / CELL) + 1,
            math.ceil((max(ye) + 1.0 - self.origin[1]) / CELL) + 1,
        )
        gx, gy = np.meshgrid(
            self.origin[0] + CELL * np.arange(self.shape[0]),
            self.origin[1] + CELL * np.arange(self.shape[1]),
            indexing="ij",
        )
        centres = np.column_stack((gx.ravel(), gy.ravel()))
        clearance = np.full(centres.shape[0], np.inf)
        for polygon in corners:
            distance = _segment_distances(centres, polygon)
            distance[PolygonPath(polygon).contains_points(centres)] = 0.0
            clearance = np.minimum(clearance, distance)
        for x, y, r in world.circles:
            clearance = np.minimum(
                clearance, np.maximum(np.hypot(centres[:, 0] - x, centres[:, 1] - y) - r, 0.0)
            )
        self.clearance = clearance.reshape(self.shape)
        self.cost = self._navigation(spec)

    def cell(self, points: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """The grid indices of points (..., 2), clipped to the grid."""
        index = np.rint((points - self.origin) / CELL).astype(np.intp)
        return (
            np.clip(index[..., 0], 0, self.shape[0] - 1),
            np.clip(index[..., 1], 0, self.shape[1] - 1),
        )

    def _navigation(self, spec: RobotSpec) -> FloatArray:
        """Path length (m) to the goal through cells clear of the robot's disc (inf elsewhere)."""
        free = self.clearance > spec.radius + MARGIN
        cost = np.full(self.shape, np.inf)
        if spec.goal is None:
            return cost
        ids = np.full(self.shape, -1, dtype=np.intp)
        ids[free] = np.arange(int(free.sum()))
        rows, cols, weights = [], [], []
        nx, ny = self.shape
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
            a = ids[max(0, -dx) : nx - max(0, dx), max(0, -dy) : ny - max(0, dy)]
            b = ids[max(0, dx) : nx + min(0, dx), max(0, dy) : ny + min(0, dy)]
            both = (a >= 0) & (b >= 0)
            rows.append(a[both])
            cols.append(b[both])
            weights.append(np.full(int(both.sum()), CELL * math.hypot(dx, dy)))
        count = int(free.sum())
        graph = csr_matrix(
            (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
            shape=(count, count),
        )
        gi, gj = self.cell(np.array([spec.goal.x, spec.goal.y]))
        source = int(ids[gi, gj])
        if source < 0:  # the goal's own cell too close to a wall: its free neighbours instead
            near = np.argwhere(free)
            nearest = near[np.argmin(np.hypot(near[:, 0] - gi, near[:, 1] - gj))]
            source = int(ids[nearest[0], nearest[1]])
        distance = dijkstra(graph, directed=False, indices=source)
        cost[free] = distance
        return cost


class Oracle:
    """The bench's oracle controller for one robot of `world` (module doc)."""

    def __init__(self, world: World, spec: RobotSpec) -> None:
        self._spec = spec
        self._limits = world.limits
        self._dynamics = world.dynamics
        self._tracks = TrackSet([circle.track for circle in world.moving_circles])
        self._radii = np.array([circle.radius for circle in world.moving_circles])
        self._field = _StaticField(world, spec)
        self._tolerance = world.goal_tolerance
        limits = world.limits
        first = itertools.product(
            np.linspace(-REVERSE_SHARE * limits.v_max, limits.v_max, FIRST_SPEEDS),
            np.linspace(-limits.w_max, limits.w_max, FIRST_TURNS),
        )
        second = list(
            itertools.product(
                [s * limits.v_max for s in SECOND_SPEEDS], [s * limits.w_max for s in SECOND_TURNS]
            )
        )
        plans = [(a, b) for a in first for b in second]
        self._first = np.array([plan[0] for plan in plans])
        self._second = np.array([plan[1] for plan in plans])
        self._sent: list[tuple[float, Command]] = []

    def reset(self) -> None:
        """Forget the commands sent."""
        self._sent = []

    def observe_scan(self, observation: Observation) -> None:
        """Nothing: the oracle reads the world, not the scan."""

    def _pending(self) -> Command:
        """The command the base still obeys during the latency (the last one sent)."""
        return self._sent[-1][1] if self._sent else Command(0.0, 0.0)

    def _rollouts(self, observation: Observation) -> tuple[FloatArray, FloatArray]:
        """Positions (r, k, 2) of every plan at the sample times (k,) ahead, and those times."""
        limits, dynamics = self._limits, self._dynamics
        times = SAMPLE * np.arange(1, round(HORIZON / SAMPLE) + 1, dtype=np.float64)
        count = self._first.shape[0]
        x = np.full(count, observation.pose.x)
        y = np.full(count, observation.pose.y)
        heading = np.full(count, observation.pose.yaw)
        v = np.full(count, observation.velocity.v)
        w = np.full(count, observation.velocity.w)
        pending = self._pending()
        positions = np.empty((count, times.size, 2))
        lag = dynamics.response_time
        follow = 1.0 - math.exp(-SAMPLE / lag) if lag > 0.0 else 1.0
        for k, t in enumerate(times):
            middle = t - 0.5 * SAMPLE - dynamics.command_latency
            if middle < 0.0:
                target_v = np.full(count, pending.v)
                target_w = np.full(count, pending.w)
            elif middle < FIRST_HOLD:
                target_v, target_w = self._first[:, 0], self._first[:, 1]
            else:
                target_v, target_w = self._second[:, 0], self._second[:, 1]
            dv = np.clip((target_v - v) * follow, -limits.a_max * SAMPLE, limits.a_max * SAMPLE)
            dw = np.clip(
                (target_w - w) * follow, -limits.alpha_max * SAMPLE, limits.alpha_max * SAMPLE
            )
            v_mid, w_mid = v + 0.5 * dv, w + 0.5 * dw
            x += v_mid * SAMPLE * np.cos(heading + 0.5 * w_mid * SAMPLE)
            y += v_mid * SAMPLE * np.sin(heading + 0.5 * w_mid * SAMPLE)
            heading += w_mid * SAMPLE
            v, w = v + dv, w + dw
            positions[:, k, 0], positions[:, k, 1] = x, y
        return positions, times

    def step(self, observation: Observation) -> StepResult:
        """The first command of the best rollout (module doc)."""
        goal = observation.goal
        if goal is None:
            return StepResult(Command(0.0, 0.0), NavState.IDLE)
        positions, times = self._rollouts(observation)
        reach = self._spec.radius + MARGIN
        field = self._field
        i, j = field.cell(positions)
        contact = field.clearance[i, j] < reach
        if self._radii.size:
            people, _ = self._tracks.state(observation.time + times[:, None])  # (k, m, 2)
            gaps = np.hypot(
                positions[:, :, None, 0] - people[None, :, :, 0],
                positions[:, :, None, 1] - people[None, :, :, 1],
            )
            contact |= (gaps < reach + self._radii[None, None, :]).any(axis=2)
        touched = contact.any(axis=1)
        first_contact = np.where(touched, times[np.argmax(contact, axis=1)], np.inf)
        # the way left at the rollout's end along the navigation function, or for a rollout that
        # reaches the goal (the run ends there) how early it does, as a negative way
        near = np.hypot(positions[..., 0] - goal.x, positions[..., 1] - goal.y) < self._tolerance
        reached = near.any(axis=1)
        way = np.minimum(field.cost[i[:, -1], j[:, -1]], 1e3)
        early = (times[np.argmax(near, axis=1)] - times[-1]) * self._limits.v_max
        to_goal = np.where(reached, early, way)
        if not touched.all():
            score = np.where(touched, np.inf, to_goal)
        else:  # every plan touches: the latest contact, then the nearest to the goal
            score = -first_contact * 1e3 + to_goal
        best = int(np.argmin(score))
        command = Command(float(self._first[best, 0]), float(self._first[best, 1]))
        self._sent.append((observation.time, command))
        del self._sent[:-4]
        state = NavState.TRACKING if not touched[best] else NavState.AVOIDING
        diagnostics: dict[str, float | str] = {
            "mode": "oracle",
            "first_contact": float(first_contact[best]),
        }
        return StepResult(command, state, diagnostics=diagnostics)


class OracleFactory:
    """The oracle for the bench: built from the world (`for_world`), never from limits alone."""

    def __call__(self, limits: object) -> Oracle:
        raise TypeError("the oracle needs the world: the bench builds it with for_world")

    def for_world(self, world: World, spec: RobotSpec) -> Oracle:
        """The oracle of robot `spec` in `world`."""
        return Oracle(world, spec)


BENCH_ONLY: dict[str, ControllerFactory] = {"oracle": OracleFactory()}
"""Controllers of the bench alone, by name: never a default, never in `pronav run`."""

__all__ = ["BENCH_ONLY", "Oracle", "OracleFactory"]
