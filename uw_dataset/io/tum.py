# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""TUM trajectory files: ``t tx ty tz qx qy qz qw`` (seconds, single spaces).

evo's ``file_interface.read_tum_trajectory_file`` reads them. Stamps are the
integer-nanosecond sim stamps written as exact decimal seconds.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uw_dataset.base.rotations import matrix_quaternion_wxyz
from uw_dataset.errors import DatasetError
from uw_dataset.io.fast_csv import format_table
from uw_dataset.io.output import atomic_write

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['write_tum', 'read_tum', 'relative_to_first']


def relative_to_first(rotation: FloatArray, position: FloatArray,
                      origin_rotation: FloatArray,
                      origin_position: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Express poses in the frame of a given origin pose (the thesis reference frame r)."""
    rot = origin_rotation.T @ rotation
    pos = (position - origin_position) @ origin_rotation
    return rot, pos


def write_tum(path: Path, stamps_ns: IntArray, rotation: FloatArray,
              position: FloatArray) -> None:
    """Write poses (N, 3, 3) / (N, 3) as a TUM file."""
    quat = matrix_quaternion_wxyz(rotation)
    values = np.hstack([position, quat[:, 1:4], quat[:, 0:1]])
    body = format_table(np.asarray(stamps_ns, dtype=np.int64), values, separator=' ',
                        first_as_seconds=True)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write(Path(path), lambda s: s.write(body))


def read_tum(path: Path) -> tuple[FloatArray, FloatArray]:
    """Read a TUM file as (stamps_s (N,), values (N, 7) tx ty tz qx qy qz qw)."""
    try:
        rows = np.loadtxt(path, ndmin=2)
    except (OSError, ValueError) as exc:
        raise DatasetError(f'{path}: cannot read TUM trajectory: {exc}') from None
    if rows.shape[1] != 8:
        raise DatasetError(f'{path}: expected 8 columns, got {rows.shape[1]}')
    return rows[:, 0], rows[:, 1:]
