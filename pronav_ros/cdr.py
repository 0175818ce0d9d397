"""CDR bytes of the controller's outputs, packed here; its odometry and scans, read here.

Also the simulator's /tf of every step. rclpy builds a message from Python objects before it
serializes it, nested messages and strings one by one. These functions pack the bytes
directly, and a publisher sends them as they are (`Publisher.publish(bytes)`). A raw
subscription hands over the bytes of odometry and scans; `read_odometry` and `read_scan` take
only the fields the navigator reads. docs/controller.md ("Reading odometry and scans") says
what that saves against rclpy and rosbags.

The bytes are XCDR1 little-endian, what rmw's serializer writes. Only the padding bytes may
differ: CDR leaves them undefined. rclpy reads the bytes back to the messages built from the
same values (test_cdr.py).
"""

from __future__ import annotations

import contextlib
import functools
import math
import struct
from collections.abc import Iterator, Sequence

import numpy as np
from builtin_interfaces.msg import Time

from pronav_core.types import FloatArray
from pronav_ros.conversions import ConversionError, OdometryFields, ScanFields, seconds

ENCAPSULATION = b"\x00\x01\x00\x00"
"""The 4 bytes before a message's data: CDR, little-endian (the data's offsets count after it)."""
_UINT32 = struct.Struct("<I")


def _encoded(text: str) -> bytes:
    """A string's UTF-8 bytes up to its first NUL, as rclpy sends it (a C string)."""
    return text.encode().partition(b"\x00")[0]


def _string(text: str) -> bytes:
    """A CDR string that starts at a multiple of 4 from the data's start.

    Its length with the NUL (a uint32), its bytes (`_encoded`), the NUL, then the padding that
    brings the next value to a multiple of 4 again. The last value of a message has none
    (`_unpadded`).
    """
    encoded = _encoded(text)
    length = len(encoded) + 1
    return _UINT32.pack(length) + encoded + b"\x00" * (1 + -length % 4)


_key = functools.lru_cache(maxsize=256)(_string)
"""_string of a diagnostics key: the same few dozen at every step."""


def _unpadded(chunks: list[bytes], last: str) -> bytes:
    """The chunks joined, without the padding after `last`, the message's last string."""
    data = b"".join(chunks)
    return data[: len(data) - (-(len(_encoded(last)) + 1) % 4)]


def diagnostic_array(
    stamp: Time, level: int, name: str, message: str, pairs: Sequence[tuple[str, str]]
) -> bytes:
    """A diagnostic_msgs/DiagnosticArray (empty frame_id) of one DiagnosticStatus: its level
    (0 OK, 1 WARN, 2 ERROR, 3 STALE), name, message, hardware_id (the name) and key/value
    pairs."""
    chunks = [
        ENCAPSULATION,
        struct.pack("<iI", stamp.sec, stamp.nanosec),
        _string(""),  # header.frame_id
        struct.pack("<IB3x", 1, level),  # one status; its level, an octet, then padding
        _string(name),
        _string(message),
        _string(name),  # hardware_id
        _UINT32.pack(len(pairs)),
    ]
    for key, value in pairs:
        chunks += (_key(key), _string(value))
    return _unpadded(chunks, pairs[-1][1]) if pairs else b"".join(chunks)


@functools.lru_cache(maxsize=8)
def _path_layout(frame_length: int, poses: int) -> struct.Struct:
    """The packing of a nav_msgs/Path of `poses` poses, each frame_id of `frame_length` bytes.

    A value sits at a multiple of its size from the data's start. The padding before each
    pose's doubles thus depends on where the pose begins; the first may begin 4 bytes off the
    others.
    """
    string = f"I{frame_length + 1}s"  # the length with the NUL, the bytes and the NUL
    fields, offset = ["<4s", "iI", string], 12 + frame_length + 1

    def pad(alignment: int) -> None:
        nonlocal offset
        fields.append(f"{-offset % alignment}x")
        offset += -offset % alignment

    pad(4)
    fields.append("I")  # the number of poses
    offset += 4
    for _ in range(poses):
        pad(4)
        fields += ["iI", string]
        offset += 12 + frame_length + 1
        pad(8)
        fields.append("7d")  # position x, y, z, orientation x, y, z, w
        offset += 56
    return struct.Struct("".join(fields))


def path(plan: FloatArray, stamp: Time, frame: str) -> bytes:
    """A predicted path (k, 2) of the odometry frame as a nav_msgs/Path stamped `stamp` in
    `frame`, each pose sharing its header and facing along the path (the last as the one
    before it; a single pose along +x)."""
    points = np.asarray(plan, dtype=np.float64).reshape(-1, 2).tolist()
    name = _encoded(frame)
    header = (stamp.sec, stamp.nanosec, len(name) + 1, name)
    values: list[object] = [ENCAPSULATION, *header, len(points)]
    yaw = 0.0
    for index, (x, y) in enumerate(points):
        if index + 1 < len(points):
            yaw = math.atan2(points[index + 1][1] - y, points[index + 1][0] - x)
        values += [*header, x, y, 0.0, 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)]
    return _path_layout(len(name), len(points)).pack(*values)


@functools.lru_cache(maxsize=8)
def _transforms_layout(lengths: tuple[tuple[int, int], ...]) -> struct.Struct:
    """The packing of a tf2_msgs/TFMessage whose frame_ids and child_frame_ids have these lengths.

    Each header and child frame sits at a multiple of 4 from the data's start, each transform's
    doubles at a multiple of 8. The padding thus depends on the names.
    """
    fields, offset = ["<4sI"], 4  # the encapsulation, the number of transforms

    def pad(alignment: int) -> None:
        nonlocal offset
        fields.append(f"{-offset % alignment}x")
        offset += -offset % alignment

    for parent, child in lengths:
        pad(4)
        fields += ["iI", f"I{parent + 1}s"]
        offset += 12 + parent + 1
        pad(4)
        fields.append(f"I{child + 1}s")
        offset += 4 + child + 1
        pad(8)
        fields.append("7d")  # translation x, y, z, rotation x, y, z, w
        offset += 56
    return struct.Struct("".join(fields))


def planar_transforms(
    stamp: Time, frames: Sequence[tuple[str, str]], poses: Sequence[tuple[float, float, float]]
) -> bytes:
    """A tf2_msgs/TFMessage of the transforms parent -> child of `frames`, each the planar pose
    (x, y, yaw) of the child in its parent at `stamp` (the simulator's odom -> base_link)."""
    names = [(_encoded(parent), _encoded(child)) for parent, child in frames]
    values: list[object] = [ENCAPSULATION, len(names)]
    for (parent, child), (x, y, yaw) in zip(names, poses, strict=True):
        values += [stamp.sec, stamp.nanosec, len(parent) + 1, parent, len(child) + 1, child]
        values += [x, y, 0.0, 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)]
    lengths = tuple((len(parent), len(child)) for parent, child in names)
    return _transforms_layout(lengths).pack(*values)


_TWIST = struct.Struct("<4s6d")


def twist(v: float, w: float) -> bytes:
    """The unicycle command (1) as geometry_msgs/Twist: linear.x = v, angular.z = w."""
    return _TWIST.pack(ENCAPSULATION, v, 0.0, 0.0, 0.0, 0.0, w)


@functools.lru_cache(maxsize=8)
def _twist_stamped_layout(frame_length: int) -> struct.Struct:
    """The packing of a geometry_msgs/TwistStamped whose frame_id has `frame_length` bytes: the
    header, then the padding that brings the doubles to a multiple of 8."""
    return struct.Struct(f"<4siII{frame_length + 1}s{-(13 + frame_length) % 8}x6d")


def twist_stamped(v: float, w: float, stamp: Time, frame: str) -> bytes:
    """The unicycle command (1) as geometry_msgs/TwistStamped stamped `stamp` in `frame`."""
    name = _encoded(frame)
    return _twist_stamped_layout(len(name)).pack(
        ENCAPSULATION, stamp.sec, stamp.nanosec, len(name) + 1, name, v, 0.0, 0.0, 0.0, 0.0, w
    )


_HEADER = struct.Struct("<iII")  # header.stamp, the length of header.frame_id
_ODOMETRY_DOUBLES = struct.Struct("<7d288x6d288x")
"""An Odometry's doubles: the pose, its covariance (36, skipped), the twist, its covariance."""


def read_odometry(data: bytes) -> OdometryFields:
    """The fields the navigator reads of a nav_msgs/Odometry's CDR bytes.

    The bytes are a raw subscription's: rclpy builds no message. ConversionError when they are
    no such message.
    """
    with _truncation("nav_msgs/Odometry", data):
        stamp, frame_id, offset = _read_header(data)
        (child_length,) = _UINT32.unpack_from(data, offset)
        _, offset = _read_string(data, offset + 4, child_length)
        offset += -(offset - 4) % 8  # the doubles sit at multiples of 8 from the data's start
        x, y, _, qx, qy, qz, qw, v, _, _, _, _, w = _ODOMETRY_DOUBLES.unpack_from(data, offset)
    return OdometryFields(stamp, frame_id, x, y, (qx, qy, qz, qw), v, w)


_SCAN_FLOATS = struct.Struct("<7fI")
"""A LaserScan's angles, times and ranges' limits, then the count of its ranges."""


def read_scan(data: bytes) -> ScanFields:
    """The fields the navigator reads of a sensor_msgs/LaserScan's CDR bytes.

    The bytes are a raw subscription's: rclpy builds no message and no list of ranges. The
    ranges are read where they lie. ConversionError when the bytes are no such message.
    """
    with _truncation("sensor_msgs/LaserScan", data):
        stamp, frame_id, offset = _read_header(data)
        (angle_min, angle_max, increment, time_increment, _, range_min, range_max, count) = (
            _SCAN_FLOATS.unpack_from(data, offset)
        )
        offset += _SCAN_FLOATS.size
        intensities = offset + 4 * count
        (intensity_count,) = _UINT32.unpack_from(data, intensities)
        if len(data) < intensities + 4 + 4 * intensity_count:
            raise struct.error(f"{intensity_count} intensities run past the {len(data)} bytes")
    ranges = np.frombuffer(data, "<f4", count, offset)
    return ScanFields(
        stamp, frame_id, angle_min, angle_max, increment, range_min, range_max, ranges,
        time_increment,
    )  # fmt: skip


@contextlib.contextmanager
def _truncation(message: str, data: bytes) -> Iterator[None]:
    """Bytes that end before the `message` they should hold: a ConversionError (truncated)."""
    try:
        yield
    except struct.error as error:
        raise ConversionError(
            "cdr", len(data), f"no {message}: {error}", cause="truncated"
        ) from None


def _read_header(data: bytes) -> tuple[float, str, int]:
    """A message's std_msgs/Header at the start of its data: the stamp (s), the frame, and the
    offset (a multiple of 4 from the data's start) of what follows; ConversionError for another
    encapsulation, struct.error when the bytes end first."""
    if data[:2] != ENCAPSULATION[:2]:
        # a big-endian host's rmw would send 00 00; none of ROS 2's tier-1 platforms is one
        raise ConversionError(
            "encapsulation", bytes(data[:4]).hex(), "not little-endian XCDR1 (00 01) data"
        )
    sec, nanosec, frame_length = _HEADER.unpack_from(data, 4)
    frame_id, offset = _read_string(data, 16, frame_length)
    return seconds(sec, nanosec), frame_id, offset + -(offset - 4) % 4


def _read_string(data: bytes, start: int, length: int) -> tuple[str, int]:
    """The string of `length` bytes with its NUL (0: an empty one) at `start`; where it ends.

    A string whose last byte is not the NUL is refused with a ConversionError.
    """
    end = start + length
    if len(data) < end:
        raise struct.error(f"a string of {length} bytes runs past the {len(data)} bytes")
    if length and data[end - 1] != 0:
        raise ConversionError(
            "cdr",
            bytes(data[start:end]),
            f"a string of {length} bytes whose last is {data[end - 1]:#04x}, not the NUL",
            cause="string without its NUL",
        )
    text = bytes(data[start : max(end - 1, start)])
    try:
        return text.decode(), end
    except UnicodeDecodeError as error:
        raise ConversionError(
            "cdr", text, f"a string that is not UTF-8: {error}", cause="not UTF-8"
        ) from None


__all__ = [
    "ENCAPSULATION",
    "diagnostic_array",
    "path",
    "read_odometry",
    "read_scan",
    "twist",
    "twist_stamped",
]
