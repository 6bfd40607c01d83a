# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The /tf message of a pose, written straight from the pose's CDR bytes.

The recorder writes one tf2_msgs/TFMessage (world -> the ground-truth frame) per recorded
ground-truth pose, since tf2_msgs has no PyPI wheel and the vehicle cannot publish it.
Building it through rosbags (deserialise the pose, make three messages, serialise) was a
fifth of the recorder's time; the bytes here are the same (test/test_convert.py).
"""
from __future__ import annotations

import struct

from uw_dataset.io.bag.cdr_arrays import CDR_LE

__all__ = ['tf_from_pose_cdr']


def _pad(buffer: bytearray, alignment: int) -> None:
    """Zero-pad ``buffer`` (after its 4 encapsulation bytes) to ``alignment``."""
    buffer += b'\x00' * (-(len(buffer) - 4) % alignment)


def tf_from_pose_cdr(pose: bytes, child_frame_id: str) -> bytes | None:
    """Return the CDR TFMessage of one transform: the PoseStamped's header, ``child_frame_id``.

    translation = the pose's position, rotation = its orientation. None for a pose that
    is not little-endian plain CDR (the caller then builds the message the slow way).
    """
    if pose[:4] != CDR_LE or len(pose) < 16:
        return None
    sec, nanosec, frame_len = struct.unpack_from('<iII', pose, 4)
    at = 16 + frame_len
    at += -(at - 4) % 8
    if len(pose) < at + 56:
        return None
    child = child_frame_id.encode() + b'\x00'
    out = bytearray(CDR_LE)
    out += struct.pack('<IiII', 1, sec, nanosec, frame_len) + pose[16:16 + frame_len]
    _pad(out, 4)
    out += struct.pack('<I', len(child)) + child
    _pad(out, 8)
    out += pose[at:at + 56]                  # position xyz, orientation xyzw: 7 float64
    return bytes(out)
