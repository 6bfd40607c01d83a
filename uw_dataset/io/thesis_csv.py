# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The thesis's own CSV layout (section 4.1), as an extra export.

IMU: ``timestamp[ns], ax, ay, az, wx, wy, wz`` (accelerometer first, unlike
EuRoC); depth gauge: ``timestamp[ns], depth`` (metres, positive down).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uw_dataset.io.fast_csv import write_table_file

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['THESIS_IMU_HEADER', 'THESIS_DEPTH_HEADER', 'write_thesis_imu', 'write_thesis_depth']

THESIS_IMU_HEADER = 'timestamp[ns],ax,ay,az,wx,wy,wz'
THESIS_DEPTH_HEADER = 'timestamp[ns],depth'


def write_thesis_imu(path: Path, stamps_ns: IntArray, gyro: FloatArray,
                     accel: FloatArray) -> None:
    """Write an IMU stream in the thesis layout."""
    write_table_file(path, THESIS_IMU_HEADER, stamps_ns, np.hstack([accel, gyro]))


def write_thesis_depth(path: Path, stamps_ns: IntArray, depth_m: FloatArray) -> None:
    """Write a depth stream in the thesis layout."""
    write_table_file(path, THESIS_DEPTH_HEADER, stamps_ns, depth_m[:, None])
