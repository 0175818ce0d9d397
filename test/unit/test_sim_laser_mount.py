"""The laser where the world mounts it: offset, turned, upside down (mirrored), refused tilted."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pronav_core.controllers import make_controller
from pronav_core.types import Command, Pose2D
from sim_node.engine import Engine
from sim_node.episode import run_episode
from sim_node.world import LaserMountSpec, WorldFileError, load_world, world_from_dict

# a pillar on the robot's left and a smaller one ahead, so that a mirror is not a symmetry
OBSTACLES = [
    {"type": "circle", "x": 0.0, "y": 2.0, "radius": 0.5},
    {"type": "circle", "x": 4.0, "y": 0.0, "radius": 0.3},
    {"type": "polygon", "points": [[-3, -4], [3, -4], [3, -3.5], [-3, -3.5]]},
]


def engine_with(mount=None, laser=None, **extra):
    laser = {**(laser or {}), **({"mount": mount} if mount is not None else {})}
    return Engine(world_from_dict({"laser": laser, "obstacles": OBSTACLES, **extra}))


def beam_at(scan, angle):
    """Index of the beam of `scan` nearest laser-frame `angle`."""
    offsets = np.remainder(scan.angles - angle + math.pi, 2 * math.pi) - math.pi
    return int(np.argmin(np.abs(offsets)))


def robot_frame_points(scan):
    valid = np.isfinite(scan.ranges)
    return scan.points(scan.ranges[valid], scan.angles[valid])


def test_an_upside_down_laser_measures_beam_angle_a_along_minus_a():
    upright = engine_with().laser_scan()
    flipped = engine_with({"roll": math.pi}).laser_scan()
    np.testing.assert_array_equal(flipped.angles, upright.angles)  # the laser's own beams
    beams = upright.ranges.size
    mirror = (beams - np.arange(beams)) % beams  # the beam at -a of the upright laser
    np.testing.assert_allclose(flipped.ranges, upright.ranges[mirror], rtol=0, atol=1e-9)
    # the pillar on the left (+y) is seen by the beam at -pi/2 of the laser's own frame
    assert flipped.ranges[beam_at(flipped, -math.pi / 2)] == pytest.approx(1.5)
    assert flipped.ranges[beam_at(flipped, math.pi / 2)] == pytest.approx(3.5)  # the wall right
    assert upright.ranges[beam_at(upright, math.pi / 2)] == pytest.approx(1.5)


def test_a_mirrored_scan_read_through_its_mount_puts_each_return_where_the_obstacle_is():
    upright = engine_with().scan()
    flipped = engine_with({"roll": math.pi}).scan()
    np.testing.assert_allclose(
        np.sort(robot_frame_points(flipped), axis=0),
        np.sort(robot_frame_points(upright), axis=0),
        atol=1e-9,
    )
    narrow = {"beams": 181, "fov": math.pi}
    front = engine_with({"roll": math.pi}, laser=narrow)
    scan = front.scan()
    assert scan.angle_min == pytest.approx(-math.pi / 2)
    np.testing.assert_allclose(scan.ranges, front.laser_scan().ranges[::-1], atol=1e-9)


def test_pitch_pi_is_an_upside_down_laser_turned_backwards():
    by_pitch = engine_with({"pitch": math.pi}).laser_scan()
    by_roll = engine_with({"roll": math.pi, "yaw": math.pi}).laser_scan()
    np.testing.assert_allclose(by_pitch.ranges, by_roll.ranges, atol=1e-9)
    assert LaserMountSpec(pitch=math.pi).upside_down
    assert abs(LaserMountSpec(pitch=math.pi).heading) == pytest.approx(math.pi)


def test_an_offset_and_turned_mount_casts_from_where_the_laser_sits():
    ahead = engine_with({"x": 0.2, "y": 0.1, "z": 0.3})
    scan = ahead.laser_scan()
    assert scan.ranges[beam_at(scan, 0.0)] == pytest.approx(4.0 - 0.2 - math.sqrt(0.3**2 - 0.1**2))
    backwards = engine_with({"yaw": math.pi})
    scan = backwards.laser_scan()
    assert scan.ranges[beam_at(scan, math.pi)] == pytest.approx(3.7)  # looking back at the front
    assert backwards.scan().mount == Pose2D(0.0, 0.0, math.pi)
    # the robot turned a quarter: the laser's offset turns with it
    turned = Engine(
        world_from_dict(
            {
                "robot": {"yaw": math.pi / 2},
                "laser": {"mount": {"x": 0.2}},
                "obstacles": OBSTACLES,
            }
        )
    )
    scan = turned.laser_scan()
    assert scan.ranges[beam_at(scan, 0.0)] == pytest.approx(2.0 - 0.2 - 0.5)


def test_a_sweeping_upside_down_laser_at_rest_gives_its_instant_scan():
    swept = engine_with({"roll": math.pi, "x": 0.1}, laser={"sweep_time": 0.05})
    instant = engine_with({"roll": math.pi, "x": 0.1})
    swept.step({"robot": Command(0.0, 0.0)}, 0.05)
    instant.step({"robot": Command(0.0, 0.0)}, 0.05)
    np.testing.assert_allclose(swept.laser_scan().ranges, instant.laser_scan().ranges, atol=1e-9)


def test_a_default_mount_gives_the_scan_at_the_robot_centre_bit_for_bit():
    engine = engine_with()
    scan = engine.scan()
    assert scan.mount == Pose2D(0.0, 0.0, 0.0)
    np.testing.assert_array_equal(scan.ranges, engine.laser_scan().ranges)
    assert scan.angle_min == -math.pi


@pytest.mark.parametrize(
    ("mount", "message"),
    [
        ({"roll": 0.2}, r"laser.mount roll = 0.2, pitch = 0.0 tilt the scan plane by 0.200 rad"),
        ({"pitch": -0.5, "roll": math.pi}, r"tilt the scan plane by 0.500 rad"),
        ({"height": 0.1}, r"laser.mount.height is not a known key"),
        ({"yaw": "pi"}, r"laser.mount.yaw = 'pi' must be a number"),
    ],
)
def test_a_mount_that_tilts_the_scan_plane_or_is_malformed_is_refused(mount, message):
    with pytest.raises(WorldFileError, match=message):
        world_from_dict({"laser": {"mount": mount}}, "tilted.yaml")


def test_the_mount_quaternion_follows_ros_roll_pitch_yaw():
    assert LaserMountSpec(roll=math.pi).quaternion() == pytest.approx((1.0, 0.0, 0.0, 0.0))
    x, y, z, w = LaserMountSpec(yaw=math.pi / 2).quaternion()
    assert (x, y, z, w) == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))
    x, y, z, w = LaserMountSpec(roll=0.3, pitch=0.2, yaw=-1.0).quaternion()
    # the laser's x axis, rotated by the quaternion, is (cos y cos p, sin y cos p, -sin p)
    axis = (1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y))
    assert axis == pytest.approx(
        (math.cos(-1.0) * math.cos(0.2), math.sin(-1.0) * math.cos(0.2), -math.sin(0.2))
    )


def test_the_upside_down_world_is_driven_around_its_pillar_on_the_free_side():
    world = load_world(Path(__file__).resolve().parents[2] / "worlds" / "upside_down_laser.yaml")
    assert world.laser.mount.upside_down
    result = run_episode(world, make_controller("pronav", world.robot_limits()))
    assert result.success and not result.collision
    path = result.trajectory
    beside = int(np.argmin(np.abs(path.x - 5.0)))  # abreast of the pillar at (5, 0.4)
    assert path.y[beside] < -0.5  # passed on its right, away from the side it stands on
