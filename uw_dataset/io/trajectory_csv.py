# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``trajectory.csv``: vehicle states at sim rate, and the waypoint event list."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uw_dataset.core.simulate import TRAJECTORY_COLUMNS, Trajectory, WaypointEvent
from uw_dataset.errors import DatasetError
from uw_dataset.io.fast_csv import write_table_file
from uw_dataset.io.output import atomic_write_text

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['EVENTS_COLUMNS', 'write_trajectory', 'read_trajectory', 'write_events',
           'read_events']

EVENTS_COLUMNS = ('t_ns', 'waypoint_index', 'reason')


def write_trajectory(path: Path, traj: Trajectory) -> None:
    """Write the trajectory with the exact header of TRAJECTORY_COLUMNS."""
    write_table_file(path, TRAJECTORY_COLUMNS, traj.stamps_ns, traj.data)


def read_trajectory(path: Path) -> tuple[IntArray, FloatArray]:
    """Read ``trajectory.csv`` back as (stamps_ns int64, data (N, 24) float64).

    Raises:
        DatasetError: Missing file, wrong header or malformed rows.
    """
    path = Path(path)
    try:
        with open(path, encoding='ascii') as stream:
            header = stream.readline().rstrip('\n').split(',')
            if tuple(header) != TRAJECTORY_COLUMNS:
                raise DatasetError(f'{path}: header does not match the trajectory format')
            rows = np.loadtxt(stream, delimiter=',', dtype=np.float64, ndmin=2)
    except FileNotFoundError:
        raise DatasetError(f'{path}: no such file') from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise DatasetError(f'{path}: malformed row: {str(exc).splitlines()[0]}') from None
    if rows.shape[1] != len(TRAJECTORY_COLUMNS):
        raise DatasetError(f'{path}: expected {len(TRAJECTORY_COLUMNS)} columns')
    stamps = rows[:, 0].astype(np.int64)
    return stamps, rows[:, 1:]


def write_events(path: Path, events: tuple[WaypointEvent, ...]) -> None:
    """Write the handover list as CSV (t_ns, waypoint_index, reason)."""
    lines = [','.join(EVENTS_COLUMNS)]
    lines += [f'{e.stamp_ns},{e.waypoint_index},{e.reason}' for e in events]
    atomic_write_text(Path(path), '\n'.join(lines) + '\n')


def read_events(path: Path) -> list[WaypointEvent]:
    """Read ``waypoint_events.csv``."""
    path = Path(path)
    try:
        with open(path, newline='', encoding='ascii') as stream:
            reader = csv.DictReader(stream)
            if tuple(reader.fieldnames or ()) != EVENTS_COLUMNS:
                raise DatasetError(f'{path}: header does not match the events format')
            return [WaypointEvent(int(r['t_ns']), int(r['waypoint_index']), r['reason'])
                    for r in reader]
    except FileNotFoundError:
        raise DatasetError(f'{path}: no such file') from None
    except ValueError as exc:
        raise DatasetError(f'{path}: malformed row: {exc}') from None
