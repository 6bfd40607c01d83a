# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The messages of one bag connection decoded together: header stamps and float64 blocks.

rosbags deserialises one message at a time in Python (tens of microseconds each: most of
a bag -> EuRoC conversion). A topic of a type made of a header, up to one more string and
float64 fields only, with one frame id for the whole topic (every stream we write), has
the same CDR layout in every message, so numpy reads all of them at once from the raw
bytes. Anything else (another encoding, differing sizes or frame ids) gives None and the
caller deserialises message by message as before; the values are the same bits either
way (test/test_convert.py compares them with rosbags' own).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['CDR_LE', 'FixedBlock', 'FIXED_TYPES', 'decode_fixed']

CDR_LE = b'\x00\x01\x00\x00'            # encapsulation: plain CDR, little endian


@dataclass(frozen=True)
class FixedBlock:
    """A message type's layout after its header: strings, then ``floats`` float64 values."""

    strings: int                        # strings after the header's frame_id (0 or 1)
    floats: int


# orientation 4 + covariance 9, angular_velocity 3 + 9, linear_acceleration 3 + 9
FIXED_TYPES = {
    'sensor_msgs/msg/Imu': FixedBlock(0, 37),
    'sensor_msgs/msg/FluidPressure': FixedBlock(0, 2),
    'sensor_msgs/msg/MagneticField': FixedBlock(0, 12),
    'geometry_msgs/msg/PoseStamped': FixedBlock(0, 7),
    # child_frame_id; pose 7 + covariance 36, twist 6 + covariance 36
    'nav_msgs/msg/Odometry': FixedBlock(1, 85),
}


def _string_end(data: NDArray[np.uint8], at: int) -> int | None:
    """Offset after the CDR string at ``at`` (uint32 length with its NUL, then the bytes).

    The length is a uint32: aligned to 4 from the data's start.
    """
    at += (-at) % 4
    if at + 4 > data.shape[1]:
        return None
    length = int.from_bytes(bytes(data[0, at:at + 4]), 'little')
    end = at + 4 + length
    return end if end <= data.shape[1] else None


def decode_fixed(raws: list[bytes], msgtype: str
                 ) -> tuple[IntArray, FloatArray] | None:
    """Return (int64 header stamps in ns, (N, floats) float64) of the messages, or None.

    None where the type is not in :data:`FIXED_TYPES` or the messages do not share one
    layout (size, encoding, the bytes of their strings).
    """
    block = FIXED_TYPES.get(msgtype)
    if block is None or not raws:
        return None
    size = len(raws[0])
    if raws[0][:4] != CDR_LE or any(len(r) != size for r in raws):
        return None
    data = np.frombuffer(b''.join(raws), dtype=np.uint8).reshape(len(raws), size)[:, 4:]
    at: int | None = 8                  # after the stamp: int32 sec, uint32 nanosec
    for _ in range(1 + block.strings):
        at = _string_end(data, at) if at is not None else None
        if at is None:
            return None
    assert at is not None
    if np.any(data[:, 8:at] != data[0, 8:at]):
        return None                     # another frame id somewhere: not one layout
    start = at + (-at) % 8              # float64 aligned to 8 from the data's start
    if start + 8 * block.floats != data.shape[1] or np.any(data[:, at:start]):
        return None                     # another size, or padding that is not zeros
    seconds = np.ascontiguousarray(data[:, 0:4]).view('<i4')[:, 0].astype(np.int64)
    nanos = np.ascontiguousarray(data[:, 4:8]).view('<u4')[:, 0].astype(np.int64)
    values = np.ascontiguousarray(data[:, start:]).view('<f8').astype(np.float64)
    return seconds * 1_000_000_000 + nanos, values
