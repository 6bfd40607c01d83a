# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A velocity pilot's file: the setpoints core/reference.py integrates.

pilot.csv: ``#t_ns,surge_m_s,sway_m_s,heave_m_s,roll_rate_rad_s,pitch_rate_rad_s,
yaw_rate_rad_s``; each row's setpoint holds from the sim step of its stamp until the
next row (zero before the first). Stamps strictly increase and lie on the sim grid
(as ``teleop_bridge`` records them).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uw_dataset.base.timebase import stamp_ns, step_of_stamp
from uw_dataset.base.untrusted import DATA_FILE_LIMITS, read_user_text
from uw_dataset.errors import ConfigError

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['PILOT_HEADER', 'PilotSchedule', 'read_pilot', 'format_pilot_row']

PILOT_COLUMNS = ('t_ns', 'surge_m_s', 'sway_m_s', 'heave_m_s', 'roll_rate_rad_s',
                 'pitch_rate_rad_s', 'yaw_rate_rad_s')
PILOT_HEADER = '#' + ','.join(PILOT_COLUMNS)


class PilotSchedule:
    """Setpoints held from sim steps: ``steps`` (m,) int64 increasing, ``setpoints`` (m, 6)."""

    def __init__(self, steps: IntArray, setpoints: FloatArray) -> None:
        self.steps = np.asarray(steps, dtype=np.int64)
        self.setpoints = np.asarray(setpoints, dtype=float).reshape(-1, 6)

    def held(self, first: int, n: int) -> FloatArray:
        """Return the (n, 6) setpoints of sim steps first .. first + n - 1."""
        k = first + np.arange(n)
        row = np.searchsorted(self.steps, k, side='right') - 1
        out = np.zeros((n, 6))
        have = row >= 0
        out[have] = self.setpoints[row[have]]
        return out


def _fail(path: Path, line: int, message: str) -> ConfigError:
    return ConfigError(f'{path}: line {line}: {message}')


def read_pilot(path: str | Path, sim_hz: int) -> PilotSchedule:
    """Read a pilot.csv; ConfigError naming the file and line on anything malformed."""
    path = Path(path)
    lines = read_user_text(path, DATA_FILE_LIMITS.max_bytes, ConfigError).splitlines()
    if not lines or lines[0].strip() != PILOT_HEADER:
        raise _fail(path, 1, f'expected the header {PILOT_HEADER}')
    steps: list[int] = []
    values: list[list[float]] = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(',')
        if len(cells) != 7:
            raise _fail(path, number, f'expected 7 columns, got {len(cells)}')
        try:
            stamp = int(cells[0])
            setpoint = [float(c) for c in cells[1:]]
        except ValueError:
            raise _fail(path, number, f'not a stamp and six numbers: {line[:80]!r}') from None
        if not all(math.isfinite(v) for v in setpoint):
            raise _fail(path, number, 'setpoint not finite')
        step = step_of_stamp(stamp, sim_hz)
        if stamp < 0 or stamp_ns(step, sim_hz) != stamp:
            raise _fail(path, number, f'stamp {stamp} ns is not on the {sim_hz} Hz sim grid')
        if steps and step <= steps[-1]:
            raise _fail(path, number, f'stamp {stamp} ns is not after the previous row\'s '
                                      '(stamps must increase)')
        steps.append(step)
        values.append(setpoint)
    return PilotSchedule(np.array(steps, dtype=np.int64), np.array(values).reshape(-1, 6))


def format_pilot_row(stamp_ns: int, setpoint: FloatArray) -> str:
    """One pilot.csv line (repr floats: the file replays bit for bit)."""
    return ','.join([str(int(stamp_ns))] + [repr(float(v)) for v in setpoint])
