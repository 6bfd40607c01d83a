# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The velocity reference: a body-velocity setpoint integrated into a moving pose reference.

A setpoint nu_ref = [surge, sway, heave (m/s), roll, pitch, yaw rate (rad/s)] is a
body velocity of the *reference* frame. The reference pose starts at the first
waypoint and moves, one sim step at a time (explicit Euler at f_sim, in sequence, so
any chunking gives the same numbers), by

    p_ref  += dt R(theta_ref) v_ref,     theta_ref += dt T(theta_ref) omega_ref

with R = Rz Ry Rx and T the Euler-rate matrix of that order. The controllers track the
moving pose (both models) and the Fossen controller also the velocity itself, so a
held setpoint becomes the vehicle's velocity once the transient has passed, and a
zero setpoint holds the pose (station keeping).

pilot.csv: ``#t_ns,surge_m_s,sway_m_s,heave_m_s,roll_rate_rad_s,pitch_rate_rad_s,
yaw_rate_rad_s``; each row's setpoint holds from the sim step of its stamp until the
next row (zero before the first). Stamps strictly increase and lie on the sim grid
(as ``teleop_bridge`` records them).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit

from uw_dataset.base.timebase import stamp_ns, step_of_stamp
from uw_dataset.base.untrusted import DATA_FILE_LIMITS, read_user_text
from uw_dataset.core.euler_jit import euler_rates, rotation
from uw_dataset.errors import ConfigError

__all__ = ['PILOT_HEADER', 'PilotSchedule', 'read_pilot', 'format_pilot_row',
           'VelocityReference']

PILOT_COLUMNS = ('t_ns', 'surge_m_s', 'sway_m_s', 'heave_m_s', 'roll_rate_rad_s',
                 'pitch_rate_rad_s', 'yaw_rate_rad_s')
PILOT_HEADER = '#' + ','.join(PILOT_COLUMNS)


class PilotSchedule:
    """Setpoints held from sim steps: ``steps`` (m,) int64 increasing, ``setpoints`` (m, 6)."""

    def __init__(self, steps: np.ndarray, setpoints: np.ndarray) -> None:
        self.steps = np.asarray(steps, dtype=np.int64)
        self.setpoints = np.asarray(setpoints, dtype=float).reshape(-1, 6)

    def held(self, first: int, n: int) -> np.ndarray:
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


def format_pilot_row(stamp_ns: int, setpoint: np.ndarray) -> str:
    """One pilot.csv line (repr floats: the file replays bit for bit)."""
    return ','.join([str(int(stamp_ns))] + [repr(float(v)) for v in setpoint])


@njit(cache=True)
def _integrate(pose: np.ndarray, setpoints: np.ndarray, dt: float, ref_pose: np.ndarray,
               ref_vel: np.ndarray) -> None:
    rates = np.empty(3)
    for k in range(setpoints.shape[0]):
        for i in range(6):
            ref_pose[k, i] = pose[i]
            ref_vel[k, i] = setpoints[k, i]
        r_wb = rotation(pose[3:6])
        euler_rates(pose[3:6], setpoints[k, 3:6], rates)
        for i in range(3):
            pose[i] += dt * (r_wb[i, 0] * setpoints[k, 0] + r_wb[i, 1] * setpoints[k, 1]
                             + r_wb[i, 2] * setpoints[k, 2])
        for i in range(3):
            pose[3 + i] += dt * rates[i]


class VelocityReference:
    """The moving pose reference of a velocity setpoint stream, advanced in steps."""

    def __init__(self, start_pose: np.ndarray, sim_hz: int) -> None:
        self.pose = np.array(start_pose, dtype=float)
        self.dt = 1.0 / sim_hz

    def advance(self, setpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return the (n, 6) reference poses and velocities of the next n steps."""
        setpoints = np.ascontiguousarray(setpoints, dtype=float)
        ref_pose = np.empty_like(setpoints)
        ref_vel = np.empty_like(setpoints)
        _integrate(self.pose, setpoints, self.dt, ref_pose, ref_vel)
        return ref_pose, ref_vel
