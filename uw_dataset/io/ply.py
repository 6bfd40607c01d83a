# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Point clouds as binary PLY: ``x y z`` (float32) and a per-point ``frame_count`` (uint16)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uw_dataset.errors import DatasetError
from uw_dataset.io.output import atomic_write

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['write_point_cloud', 'read_point_cloud']

_DTYPE = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('frame_count', '<u2')])


def write_point_cloud(path: Path, xyz: FloatArray, frame_count: IntArray) -> None:
    """Write (N, 3) points with their frame counts (clipped to 65535)."""
    rows = np.empty(len(xyz), dtype=_DTYPE)
    rows['x'], rows['y'], rows['z'] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    rows['frame_count'] = np.clip(frame_count, 0, 65535)
    header = ('ply\nformat binary_little_endian 1.0\ncomment uw_dataset observed surface\n'
              f'element vertex {len(xyz)}\nproperty float x\nproperty float y\n'
              'property float z\nproperty ushort frame_count\nend_header\n').encode('ascii')
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write(Path(path), lambda stream: (stream.write(header), stream.write(rows.tobytes())))


def read_point_cloud(path: Path) -> tuple[FloatArray, IntArray]:
    """Read a file written by :func:`write_point_cloud`: (points (N, 3), frame counts)."""
    data = Path(path).read_bytes()
    end = data.find(b'end_header\n')
    if not data.startswith(b'ply\n') or end < 0:
        raise DatasetError(f'{path}: not a PLY file')
    count = [int(line.split()[2]) for line in data[:end].decode('ascii').splitlines()
             if line.startswith('element vertex')]
    rows = np.frombuffer(data, dtype=_DTYPE, count=count[0] if count else 0,
                         offset=end + len(b'end_header\n'))
    return np.column_stack([rows['x'], rows['y'], rows['z']]).astype(np.float64), \
        rows['frame_count'].astype(np.int64)
