"""The engine among moving circles: contact times, fault, pieces, scans at their instant."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pronav_core.types import STOP, Command
from sim_node.engine import Engine
from sim_node.sweep import Motion
from sim_node.world import world_from_dict

FAST_LIMITS = {"v_max": 5.0, "w_max": 5.0, "a_max": 1e6, "alpha_max": 1e6}


def moving_engine(*obstacles: dict[str, object], **data: object) -> Engine:
    return Engine(
        world_from_dict(
            {"limits": FAST_LIMITS, "obstacles": list(obstacles), **data}, "moving.yaml"
        )
    )


def drive(engine: Engine, command: Command, steps: int, dt: float = 0.05):
    events = []
    for _ in range(steps):
        events += engine.step({"robot": command}, dt)
    return events


def test_a_circle_moving_into_a_robot_at_rest_touches_it_on_time():
    # radius 0.5 at (5, 0.3) toward -x at 1.3 m/s; reach 0.75: |(5 - 1.3 t, 0.3)| = 0.75
    engine = moving_engine(
        {"type": "circle", "x": 5.0, "y": 0.3, "radius": 0.5, "velocity": [-1.3, 0.0]}
    )
    [event] = drive(engine, STOP, 100)
    expected = (5.0 - math.sqrt(0.75**2 - 0.3**2)) / 1.3
    assert event.time == pytest.approx(expected, abs=1e-3)
    assert abs(event.time - expected) < 1e-9  # closed form: exact
    assert event.obstacle.startswith("moving circle 0 at (")
    assert not event.robot_at_fault
    assert (event.x, event.y) == (0.0, 0.0) and engine.pose().x == 0.0


def test_a_head_on_approach_touches_at_the_closing_time_and_the_robot_is_at_fault():
    engine = moving_engine(
        {"type": "circle", "x": 6.0, "y": 0.0, "radius": 0.5, "velocity": [-1.5, 0.0]}
    )
    [event] = drive(engine, Command(1.0, 0.0), 60)
    expected = (6.0 - 0.75) / 2.5
    assert abs(event.time - expected) < 1e-9
    assert event.x == pytest.approx(expected) and event.robot_at_fault
    assert engine.collision_count() == 1  # reported once while it passes over the robot


def test_a_robot_driving_away_from_a_faster_circle_is_not_at_fault():
    engine = moving_engine(
        {"type": "circle", "x": -3.0, "y": 0.0, "radius": 0.5, "velocity": [2.0, 0.0]}
    )
    [event] = drive(engine, Command(0.5, 0.0), 60)
    assert abs(event.time - (3.0 - 0.75) / 1.5) < 1e-9
    assert not event.robot_at_fault


def test_a_contact_after_a_keyframe_corner_is_found_on_the_new_segment():
    # the circle comes down along x = 3, turns at (3, 0) at t = 2 and runs toward the robot
    engine = moving_engine(
        {
            "type": "circle",
            "radius": 0.25,
            "keyframes": [[0.0, 3.0, 2.0], [2.0, 3.0, 0.0], [4.0, -1.0, 0.0]],
        }
    )
    [event] = drive(engine, STOP, 100, dt=0.3)  # steps longer than the pieces
    assert abs(event.time - (2.0 + (3.0 - 0.5) / 2.0)) < 1e-9


def test_a_looping_circle_that_jumps_onto_the_robot_touches_it_at_the_jump():
    engine = moving_engine(
        {
            "type": "circle",
            "radius": 0.3,
            "keyframes": [[0.0, 0.0, 0.0], [1.0, 0.0, 10.0]],
            "loop": True,
        },
        robot={"x": -3.0, "y": 0.0},
    )
    # the circle leaves (0, 0) upward at 10 m/s and is back there every second; the robot
    # drives up to (-0.1, 0) by t = 2.9 and waits: the jump at t = 3 lands on it
    assert drive(engine, Command(1.0, 0.0), 58) == []
    [event] = drive(engine, STOP, 4)
    assert abs(event.time - 3.0) < 1e-9 and not event.robot_at_fault


def gap_on_arc(motion: Motion, centre, velocity, reach, t):
    x, y = motion.positions(t)
    return np.hypot(centre[0] + velocity[0] * t - x, centre[1] + velocity[1] * t - y) - reach


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(0.3, 2.0),
    w=st.floats(0.3, 2.5) | st.floats(-2.5, -0.3),
    ox=st.floats(1.0, 4.0),
    oy=st.floats(-3.0, 3.0),
    vx=st.floats(-2.0, 2.0),
    vy=st.floats(-2.0, 2.0),
    radius=st.floats(0.1, 0.8),
)
def test_on_an_arc_the_advancement_agrees_with_a_fine_numerical_search(
    v, w, ox, oy, vx, vy, radius
):
    obstacle = {"type": "circle", "x": ox, "y": oy, "radius": radius, "velocity": [vx, vy]}
    try:
        engine = moving_engine(obstacle, robot={"radius": 0.3})
    except ValueError:
        return  # overlaps at the start
    duration = 1.2
    events = engine.step({"robot": Command(v, w)}, duration)  # one step: the whole arc
    motion = Motion(0.0, 0.0, 0.0, v, w, duration, 0.3)
    grid = np.linspace(0.0, duration, 120_001)  # 1e-5 s
    gaps = gap_on_arc(motion, (ox, oy), (vx, vy), radius + 0.3, grid)
    inside = np.flatnonzero(gaps <= 0.0)
    if inside.size == 0:
        # no contact on the grid: none, or a graze between two samples that really touches
        if events:
            t = events[0].time
            assert gap_on_arc(motion, (ox, oy), (vx, vy), radius + 0.3, np.array([t]))[0] < 1e-8
            assert gaps.min() < 1e-4
        return
    low, high = grid[max(inside[0] - 1, 0)], grid[inside[0]]
    for _ in range(60):  # bisection to the first crossing
        middle = 0.5 * (low + high)
        if gap_on_arc(motion, (ox, oy), (vx, vy), radius + 0.3, np.array([middle]))[0] > 0.0:
            low = middle
        else:
            high = middle
    assert events, "the engine skipped a contact"
    assert events[0].time == pytest.approx(high, abs=1e-6)
    assert events[0].time <= high + 1e-9  # never after the contact
    before = np.linspace(0.0, events[0].time, 2000)
    assert gap_on_arc(motion, (ox, oy), (vx, vy), radius + 0.3, before).min() > -1e-8


def test_scans_see_a_moving_circle_where_it_is_at_the_scan_instant():
    engine = moving_engine(
        {"type": "circle", "x": 4.0, "y": -2.0, "radius": 0.5, "velocity": [0.0, 1.0]},
        laser={"beams": 360},
    )
    ahead = int(np.argmin(np.abs(engine.scan().angles)))
    assert math.isinf(engine.scan().ranges[ahead])
    drive(engine, STOP, 40)  # t = 2: the circle is at (4, 0)
    assert engine.scan().ranges[ahead] == pytest.approx(3.5)
    circles, velocities = engine.moving_obstacles()
    np.testing.assert_allclose(circles, [[4.0, 0.0, 0.5]], atol=1e-12)
    np.testing.assert_allclose(velocities, [[0.0, 1.0]])
    assert engine.clearance() == pytest.approx(3.25)


def test_a_sweeping_laser_sees_each_beam_from_where_the_robot_was_then():
    # the robot drives +x at 2 m/s; a wall at x = 5 across; beams taken over 0.1 s: the first
    # beam (looking right-back, 270 deg fan) from 0.2 m behind, the middle one from 0.1 m behind
    wall = {"type": "polygon", "points": [[5.0, -20.0], [6.0, -20.0], [6.0, 20.0], [5.0, 20.0]]}
    laser = {"beams": 1081, "fov": math.radians(270.0), "range_max": 30.0, "sweep_time": 0.1}
    engine = Engine(world_from_dict({"limits": FAST_LIMITS, "obstacles": [wall], "laser": laser}))
    still = Engine(
        world_from_dict(
            {"limits": FAST_LIMITS, "obstacles": [wall], "laser": {**laser, "sweep_time": 0.0}}
        )
    )
    for sim in (engine, still):
        for _ in range(10):
            sim.step({"robot": Command(2.0, 0.0)}, 0.05)
    middle = 540  # straight ahead
    assert still.scan().ranges[middle] == pytest.approx(5.0 - 1.0)
    assert engine.scan().ranges[middle] == pytest.approx(5.0 - 1.0 + 0.1)
    assert engine.scan().ranges[-1] == pytest.approx(still.scan().ranges[-1])  # the last: now
    beam = 720  # 45 deg left, taken 0.1 s / 3 before the scan instant: from x = 1 - 2 / 30
    origin = 1.0 - 2.0 * (0.1 - 0.1 * beam / 1080)
    assert engine.scan().ranges[beam] == pytest.approx((5.0 - origin) * math.sqrt(2.0))


def test_a_sweeping_laser_sees_a_moving_circle_where_it_was_for_each_beam():
    laser = {"beams": 721, "fov": math.radians(180.0), "range_max": 30.0, "sweep_time": 0.5}
    circle = {"type": "circle", "x": 5.0, "y": 0.0, "radius": 0.5, "velocity": [-2.0, 0.0]}
    engine = moving_engine(circle, laser=laser)
    drive(engine, STOP, 20)  # t = 1: the circle at (3, 0); the middle beam at t = 0.75: (3.5, 0)
    assert engine.scan().ranges[360] == pytest.approx(3.0)


def test_a_robot_that_reached_nothing_stands_still_while_a_circle_passes_over_it():
    engine = moving_engine(
        {"type": "circle", "x": 3.0, "y": 0.0, "radius": 0.3, "velocity": [-1.0, 0.0]},
        {"type": "circle", "x": -3.0, "y": 0.0, "radius": 0.3, "velocity": [1.0, 0.0]},
    )
    events = drive(engine, STOP, 100)
    assert [(round(e.time, 9), e.obstacle[:15]) for e in events] == [
        (2.45, "moving circle 0"),
        (2.45, "moving circle 1"),
    ]
    assert engine.clearance() > 0.0
