# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The vehicle's batched state read, and fixed-layout messages written, as CDR bytes in numpy.

The vehicle publishes its exact state a chunk at a time on ``~/state``
(a trajectory_msgs/MultiDOFJointTrajectory: one point per ground-truth sample, see
nodes/_common.STATE_TOPIC). rclpy turns each of its points into nine Python message
objects; the nodes that follow it need only the numbers, which sit in every point at
the same offsets. :func:`decode_state` reads them with numpy from the raw bytes;
:func:`fixed_messages` writes messages made of a header, constant strings and float64
fields (PoseStamped, Odometry, AccelStamped) for many samples at once, the bytes rosbags
serialises (test/test_cdr_state.py). Both little-endian plain CDR only; anything else is
None for :func:`decode_state` (the caller deserialises the message instead).
"""
from __future__ import annotations

import struct

import numpy as np
from numpy.typing import NDArray

from uw_dataset.io.bag.cdr_arrays import CDR_LE

__all__ = ['STATE_COLUMNS', 'decode_state', 'encode_state', 'fixed_messages', 'pose_fields',
           'pack_records', 'unpack_records']

# the columns of decode_state's rows: orientation w x y z, position, body velocity and
# rate, body acceleration (no gravity) and angular acceleration
STATE_COLUMNS = ('qw', 'qx', 'qy', 'qz', 'px', 'py', 'pz', 'vx', 'vy', 'vz', 'wx', 'wy', 'wz',
                 'ax', 'ay', 'az', 'dwx', 'dwy', 'dwz')
# one point with one transform, one velocity and one acceleration, starting 8-aligned:
# the sequence counts (uint32) at 0, 64, 120, translation xyz and rotation xyzw at 8,
# linear and angular velocity at 72, acceleration at 128, time_from_start at 176
_COUNTS = (0, 64, 120)
_STRIDE = 184


def _align(at: int, n: int) -> int:
    return at + (-at) % n


def _skip_string(data: bytes, at: int) -> int:
    at = _align(at, 4)
    length: int = struct.unpack_from('<I', data, 4 + at)[0]
    return at + 4 + length


def _points_start(data: bytes) -> tuple[int, int, int] | None:
    """(offset of the points' count, the count, the header stamp in ns) after the names."""
    if data[:4] != CDR_LE or len(data) < 16:
        return None
    sec, nanosec = struct.unpack_from('<iI', data, 4)
    at = _skip_string(data, 8)                  # offsets from the data after the 4 bytes
    at = _align(at, 4)
    (names,) = struct.unpack_from('<I', data, 4 + at)
    at += 4
    for _ in range(names):
        at = _skip_string(data, at)
    at = _align(at, 4)
    (count,) = struct.unpack_from('<I', data, 4 + at)
    return at + 4, count, sec * 1_000_000_000 + nanosec


def pose_fields(rows: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the (N, 7) position xyz and orientation xyzw (a Pose's order) of state rows."""
    return np.concatenate([rows[:, 4:7], rows[:, 1:4], rows[:, 0:1]], axis=1)


def decode_state(data: bytes) -> tuple[NDArray[np.int64], NDArray[np.float64]] | None:
    """Return (stamps in ns, (N, 19) rows in :data:`STATE_COLUMNS` order) of a state message.

    None where the bytes are not little-endian plain CDR or a point does not hold
    exactly one transform, velocity and acceleration.
    """
    try:
        found = _points_start(data)
    except struct.error:
        return None
    if found is None:
        return None
    at, count, first_ns = found
    if count == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 19))
    # the points from the 8-aligned offset at or before the first: a first point that
    # starts 4 bytes short of it has its count there (the points' count before it) and no
    # padding after; from there on every point is _STRIDE bytes at the same offsets
    shift = at % 8
    start = 4 + at - shift
    if len(data) - start != count * _STRIDE:
        return None
    points = np.frombuffer(data, dtype=np.uint8, offset=start).reshape(count, _STRIDE)
    counts = [points[:, offset:offset + 4] for offset in _COUNTS]
    counts[0] = np.concatenate([points[:1, shift:shift + 4], counts[0][1:]])
    if any(np.any(c.copy().view('<u4') != 1) for c in counts):
        return None
    rows = np.empty((count, 19))
    xyz_q = points[:, 8:64].copy().view('<f8')              # translation xyz, rotation xyzw
    rows[:, 0] = xyz_q[:, 6]
    rows[:, 1:4] = xyz_q[:, 3:6]
    rows[:, 4:7] = xyz_q[:, 0:3]
    rows[:, 7:13] = points[:, 72:120].copy().view('<f8')
    rows[:, 13:19] = points[:, 128:176].copy().view('<f8')
    times = points[:, 176:184].copy()
    sec = times[:, 0:4].copy().view('<i4')[:, 0].astype(np.int64)
    nsec = times[:, 4:8].copy().view('<u4')[:, 0].astype(np.int64)
    return first_ns + sec * 1_000_000_000 + nsec, rows


def _string(text: str, at: int) -> tuple[bytes, int]:
    """Return a CDR string at body offset ``at`` (padding, uint32 length with NUL, bytes)."""
    raw = text.encode() + b'\x00'
    pad = (-at) % 4
    return b'\x00' * pad + struct.pack('<I', len(raw)) + raw, at + pad + 4 + len(raw)


def encode_state(stamps_ns: NDArray[np.int64], rows: NDArray[np.float64], frame_id: str,
                 joint_names: tuple[str, ...]) -> bytes:
    """Return the CDR bytes of a state message: the inverse of :func:`decode_state`.

    ``rows``: (N >= 1, 19) in :data:`STATE_COLUMNS` order; the header is stamped with
    the first stamp, each point's time_from_start is its stamp minus that one.
    """
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    count = stamps.size
    head = bytearray(CDR_LE) + struct.pack('<iI', *divmod(int(stamps[0]), 1_000_000_000))
    raw, at = _string(frame_id, 8)
    head += raw
    head += b'\x00' * ((-at) % 4)
    at += (-at) % 4
    head += struct.pack('<I', len(joint_names))
    at += 4
    for text in joint_names:
        raw, at = _string(text, at)
        head += raw
    head += b'\x00' * ((-at) % 4)
    at += (-at) % 4
    head += struct.pack('<I', count)
    at += 4
    shift = at % 8                      # as in decode_state: rows from the 8-aligned offset
    points = np.zeros((count, _STRIDE), dtype=np.uint8)
    one = np.frombuffer(struct.pack('<I', 1), dtype=np.uint8)
    for offset in _COUNTS:
        points[:, offset:offset + 4] = one
    if shift:
        points[0, 0:4] = np.frombuffer(struct.pack('<I', count), dtype=np.uint8)
        points[0, 4:8] = one
    rows = np.asarray(rows, dtype=float)
    points[:, 8:64] = np.ascontiguousarray(pose_fields(rows), dtype='<f8').view(np.uint8)
    points[:, 72:120] = np.ascontiguousarray(rows[:, 7:13], dtype='<f8').view(np.uint8)
    points[:, 128:176] = np.ascontiguousarray(rows[:, 13:19], dtype='<f8').view(np.uint8)
    offsets = stamps - stamps[0]
    points[:, 176:180] = (offsets // 1_000_000_000).astype('<i4').view(np.uint8).reshape(-1, 4)
    points[:, 180:184] = (offsets % 1_000_000_000).astype('<u4').view(np.uint8).reshape(-1, 4)
    return bytes(head[:len(head) - shift]) + points.tobytes()


def fixed_messages(stamps_ns: NDArray[np.int64], strings: tuple[str, ...],
                   values: NDArray[np.float64]) -> list[bytes]:
    """CDR messages of a header (stamp, ``strings[0]`` as frame_id), further strings, floats.

    One message per row of ``values`` (N, F) float64, stamped ``stamps_ns``: a
    PoseStamped is ``(frame,)`` and 7 floats, an Odometry ``(frame, child)`` and 85,
    an AccelStamped ``(frame,)`` and 6.
    """
    prefix = bytearray()
    at = 8                                        # after the stamp (offsets after the 4 bytes)
    for text in strings:
        raw, at = _string(text, at)
        prefix += raw
    prefix += b'\x00' * ((-at) % 8)
    n, floats = values.shape
    head = 4 + 8 + len(prefix)
    out = np.zeros((n, head + 8 * floats), dtype=np.uint8)
    out[:, 0:4] = np.frombuffer(CDR_LE, dtype=np.uint8)
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    out[:, 4:8] = (stamps // 1_000_000_000).astype('<i4').view(np.uint8).reshape(n, 4)
    out[:, 8:12] = (stamps % 1_000_000_000).astype('<u4').view(np.uint8).reshape(n, 4)
    out[:, 12:head] = np.frombuffer(bytes(prefix), dtype=np.uint8)
    out[:, head:] = np.ascontiguousarray(values, dtype='<f8').view(np.uint8).reshape(n, -1)
    size = out.shape[1]
    flat = out.tobytes()
    return [flat[i * size:(i + 1) * size] for i in range(n)]


def pack_records(raws: list[bytes]) -> bytes:
    """Return one std_msgs/UInt8MultiArray (CDR) holding messages of one size back to back.

    layout.dim[0]: label ``messages``, size = their count, stride = their size in bytes.
    """
    size = len(raws[0]) if raws else 0
    if any(len(r) != size for r in raws):
        raise ValueError('pack_records: the messages differ in size')
    label, at = _string('messages', 4)           # after the dimensions' count
    data = b''.join(raws)
    return CDR_LE + struct.pack('<I', 1) + label + b'\x00' * ((-at) % 4) + \
        struct.pack('<IIII', len(raws), size, 0, len(data)) + data


def unpack_records(data: bytes) -> list[bytes]:
    """Return the messages of a :func:`pack_records` UInt8MultiArray (or rclpy's own).

    Raises:
        ValueError: Not little-endian CDR, or not one dimension of messages.
    """
    if data[:4] != CDR_LE:
        raise ValueError('records: not little-endian CDR')
    dims, length = struct.unpack_from('<II', data, 4)
    at = 12 + length
    at += -(at - 4) % 4
    count, size, _, total = struct.unpack_from('<IIII', data, at)
    start = at + 16
    if dims != 1 or total != count * size or len(data) < start + total:
        raise ValueError('records: expected one dimension of equal-sized messages')
    return [data[start + k * size:start + (k + 1) * size] for k in range(count)]
