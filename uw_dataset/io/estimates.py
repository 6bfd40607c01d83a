# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Trajectory estimates as estimators write them: TUM, EuRoC CSV, KITTI poses.

* ``tum``: ``t tx ty tz qx qy qz qw`` (seconds; spaces or commas; ``#`` comments).
* ``euroc``: ``#timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z[, ...]`` (the EuRoC
  ground-truth layout; extra columns such as velocity and biases are ignored).
* ``kitti``: one row-major 3x4 ``[R | t]`` per line, no stamps: the i-th pose is the
  i-th image of the camera it was estimated from (the caller gives those stamps).

Every reader returns stamps in integer nanoseconds, positions (N, 3) and rotation
matrices (N, 3, 3); a file that cannot be read is a ConfigError naming it (it is the
user's input).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uw_dataset.errors import ConfigError

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['FORMATS', 'Poses', 'read_estimate', 'quaternion_matrices']

FORMATS = ('tum', 'euroc', 'kitti')


@dataclass
class Poses:
    """Timed poses of one frame in some world frame."""

    stamps_ns: IntArray        # (N,) int64
    position_m: FloatArray       # (N, 3)
    rotation: FloatArray         # (N, 3, 3), world <- frame


def _lines(path: Path) -> list[str]:
    text = Path(path).read_text(errors='replace').replace(',', ' ')
    return [line for line in text.splitlines() if line.strip() and not line.startswith('#')]


def _rows(path: Path, lines: list[str], columns: int) -> FloatArray:
    try:
        rows = np.array([[float(v) for v in line.split()] for line in lines], dtype=np.float64)
    except ValueError as exc:
        raise ConfigError(f'{path}: not a table of numbers ({exc})') from None
    if rows.ndim != 2 or rows.shape[0] == 0:
        raise ConfigError(f'{path}: no poses')
    if rows.shape[1] < columns:
        raise ConfigError(f'{path}: expected at least {columns} columns, got {rows.shape[1]}')
    return rows


def _first_column_ns(path: Path, lines: list[str], scale: int) -> IntArray:
    """Read the first column in ns, exactly: a float holds an epoch stamp to 256 ns only.

    ``scale``: ns per unit of the column (1e9 for TUM's seconds, 1 for EuRoC's ns).
    """
    from decimal import Decimal, InvalidOperation
    try:
        return np.array([int((Decimal(line.split()[0]) * scale).to_integral_value())
                         for line in lines], dtype=np.int64)
    except (InvalidOperation, ValueError, OverflowError) as exc:
        raise ConfigError(f'{path}: a stamp is not a number ({exc})') from None


def quaternion_matrices(quats_wxyz: FloatArray) -> FloatArray:
    """Rotation matrices of (N, 4) quaternions [w, x, y, z], normalised.

    Vectorised (scipy), for long trajectories; base.rotations.quaternions_wxyz_matrices
    stays the per-row loop whose exact bits the render job's fingerprints depend on.
    """
    from scipy.spatial.transform import Rotation
    matrices: FloatArray = Rotation.from_quat(
        np.asarray(quats_wxyz, dtype=float)[:, [1, 2, 3, 0]]).as_matrix()
    return matrices


def _matrices(quats_wxyz: FloatArray, path: Path) -> FloatArray:
    if np.any(np.linalg.norm(quats_wxyz, axis=1) < 1e-6):
        raise ConfigError(f'{path}: a quaternion of norm 0')
    return quaternion_matrices(quats_wxyz)


def read_estimate(path: Path, fmt: str, image_stamps_ns: IntArray | None = None) -> Poses:
    """Read an estimate file of format ``fmt`` (one of FORMATS)."""
    path = Path(path)
    if fmt not in FORMATS:
        raise ConfigError(f'--format {fmt}: unknown (known: {", ".join(FORMATS)})')
    if not path.is_file():
        raise ConfigError(f'{path}: no such estimate file')
    lines = _lines(path)
    if fmt == 'tum':
        rows = _rows(path, lines, 8)
        stamps = _first_column_ns(path, lines, 1_000_000_000)
        return Poses(stamps, rows[:, 1:4], _matrices(rows[:, [7, 4, 5, 6]], path))
    if fmt == 'euroc':
        rows = _rows(path, lines, 8)
        return Poses(_first_column_ns(path, lines, 1), rows[:, 1:4],
                     _matrices(rows[:, 4:8], path))
    if image_stamps_ns is None:
        raise ConfigError('--format kitti: KITTI poses carry no stamps; give --frame camK (the '
                          'camera whose images they were estimated from)')
    rows = _rows(path, lines, 12)
    if rows.shape[0] > len(image_stamps_ns):
        raise ConfigError(f'{path}: {rows.shape[0]} KITTI poses but the camera has only '
                          f'{len(image_stamps_ns)} images')
    matrices = rows[:, :12].reshape(-1, 3, 4)
    return Poses(np.asarray(image_stamps_ns[:rows.shape[0]], dtype=np.int64),
                 matrices[:, :, 3].copy(), matrices[:, :, :3].copy())
