"""pronav_core.transforms: 3-D rigid transforms and what the planar robot takes of them."""

from __future__ import annotations

import math

import pytest

from pronav_core.transforms import (
    Transform,
    TransformError,
    heading,
    multiply,
    normalized,
    planar_mount,
    planar_pose,
    tilt,
)


def about_z(angle: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(0.5 * angle), math.cos(0.5 * angle))


def about_x(angle: float) -> tuple[float, float, float, float]:
    return (math.sin(0.5 * angle), 0.0, 0.0, math.cos(0.5 * angle))


def about_y(angle: float) -> tuple[float, float, float, float]:
    return (0.0, math.sin(0.5 * angle), 0.0, math.cos(0.5 * angle))


def close(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return all(math.isclose(x, y, abs_tol=1e-12) for x, y in zip(a, b, strict=True))


def test_a_quarter_turn_about_z_takes_x_to_y_and_the_translation_is_added() -> None:
    transform = Transform((1.0, 2.0, 0.5), about_z(0.5 * math.pi))
    assert close(transform.apply((1.0, 0.0, 0.0)), (1.0, 3.0, 0.5))
    assert close(transform.apply((0.0, 1.0, 0.0)), (0.0, 2.0, 0.5))


def test_composition_applies_the_inner_transform_first() -> None:
    map_to_odom = Transform((3.0, 0.0, 0.0), about_z(0.5 * math.pi))
    odom_to_base = Transform((1.0, 0.0, 0.0), about_z(0.5 * math.pi))
    composed = map_to_odom.compose(odom_to_base)
    point = (0.5, 0.25, 0.0)
    assert close(composed.apply(point), map_to_odom.apply(odom_to_base.apply(point)))
    assert math.isclose(heading(composed.rotation), math.pi, abs_tol=1e-12)


def test_rotations_multiply_in_order() -> None:
    # a yaw of a quarter turn after a roll of a half: x stays along the yawed x, z points down
    q = multiply(about_z(0.5 * math.pi), about_x(math.pi))
    t = Transform(rotation=q)
    assert close(t.apply((1.0, 0.0, 0.0)), (0.0, 1.0, 0.0))
    assert close(t.apply((0.0, 0.0, 1.0)), (0.0, 0.0, -1.0))


def test_planar_pose_is_the_translation_and_the_heading_of_the_x_axis() -> None:
    pose = planar_pose(Transform((2.0, -1.0, 0.3), about_z(0.7)))
    assert (pose.x, pose.y) == (2.0, -1.0)
    assert math.isclose(pose.yaw, 0.7, abs_tol=1e-12)


def test_an_upside_down_laser_is_not_tilted_but_mirrored() -> None:
    for upside_down in (
        about_x(math.pi),
        about_y(math.pi),
        multiply(about_z(1.0), about_x(math.pi)),
    ):
        assert tilt(upside_down) == pytest.approx(0.0, abs=1e-7)
        assert planar_mount(Transform(rotation=upside_down), 0.1).mirrored
    assert not planar_mount(Transform(rotation=about_z(1.0)), 0.1).mirrored


def test_the_heading_of_an_upside_down_laser_facing_backwards_is_pi() -> None:
    # pitch pi: the laser's x axis points backwards, its z axis down
    mount = planar_mount(Transform((-0.1, 0.0, 0.2), about_y(math.pi)), 0.1)
    assert mount.mirrored
    assert math.isclose(abs(mount.pose.yaw), math.pi, abs_tol=1e-9)
    assert (mount.pose.x, mount.pose.y) == (-0.1, 0.0)


def test_a_laser_tilted_beyond_the_tolerance_is_refused_with_its_tilt() -> None:
    assert tilt(about_x(0.3)) == pytest.approx(0.3)
    assert not planar_mount(Transform(rotation=about_y(0.05)), 0.1).mirrored
    with pytest.raises(TransformError, match=r"laser tilted 0\.300 rad .*max_laser_tilt 0\.1"):
        planar_mount(Transform(rotation=about_x(0.3)), 0.1)
    with pytest.raises(TransformError, match="tilted"):
        planar_mount(Transform(rotation=about_x(math.pi - 0.3)), 0.1)


def test_quaternions_that_are_no_rotation_are_refused() -> None:
    with pytest.raises(TransformError, match="norm 0 is not 1"):
        normalized((0.0, 0.0, 0.0, 0.0))
    with pytest.raises(TransformError, match="non-finite"):
        Transform.checked((0.0, 0.0, 0.0), (math.nan, 0.0, 0.0, 1.0))
    with pytest.raises(TransformError, match="translation"):
        Transform.checked((math.inf, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    assert Transform.checked((1.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.001)).rotation[3] == 1.0
