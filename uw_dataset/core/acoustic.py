# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""DVL and altimeter from ray casts: bottom lock, beam velocities, the fix, dropouts.

The ray caster is passed in (``cast(origins, directions) -> distances``, inf where a ray
meets nothing): pipeline/navigation.py casts against OUT/scene/scene.ply with Embree.

DVL, per sample, in the DVL frame S (z along the look direction, x forward):
- beam i along d_i; its range r_i is the cast from the DVL's position along R_WS d_i;
  it locks on the bottom where min_altitude <= r_i cos(beam_angle) <= max_altitude;
- beam velocity b_i = d_i . v_S, v_S = R_WS^T v_WS (positive: closing on the bottom);
  with noise b_i + (fraction |b_i| + constant) n_i;
- bottom fix with >= 3 locked beams: v = least squares over them (exactly v_S without
  noise); else, with water track, v relative to the water, v_S - R_WS^T v_current, from
  the same beam model over all beams; else no fix.
Noise is drawn for every beam of every sample whether used or not, so the sequence is a
pure function of seed and sample index.
"""
from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.nav_sensors import AltimeterConfig, DvlConfig
from uw_dataset.core.sensors import SensorMotion

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['Caster', 'DvlFix', 'dvl_fixes', 'AltimeterReadings', 'altimeter_readings',
           'MODE_NONE', 'MODE_BOTTOM', 'MODE_WATER']

Caster = Callable[[FloatArray, FloatArray], FloatArray]
MODE_NONE, MODE_BOTTOM, MODE_WATER = 0, 1, 2


@dataclasses.dataclass(frozen=True)
class DvlFix:
    """One DVL stream: per sample the fix, per beam range and velocity.

    Attributes:
        velocity_m_s: (N, 3) in the DVL frame (NaN without a fix).
        mode: (N,) MODE_NONE, MODE_BOTTOM or MODE_WATER.
        altitude_m: (N,) mean vertical range of the locked beams (NaN without lock).
        range_m: (N, n) slant range of each beam (NaN where it is not locked).
        beam_velocity_m_s: (N, n).
        locked: (N, n) bool.
    """

    stamps_ns: IntArray
    velocity_m_s: FloatArray
    mode: FloatArray
    altitude_m: FloatArray
    range_m: FloatArray
    beam_velocity_m_s: FloatArray
    locked: FloatArray


def _cast_beams(motion: SensorMotion, beams_s: FloatArray, cast: Caster) -> FloatArray:
    n, m = motion.stamps_ns.size, beams_s.shape[0]
    dirs_w = np.einsum('nij,bj->nbi', motion.rotation, beams_s).reshape(-1, 3)
    origins = np.repeat(motion.position_m, m, axis=0)
    return cast(origins, dirs_w).reshape(n, m)


def _solve(beams_s: FloatArray, beam_v: FloatArray, use: FloatArray) -> FloatArray:
    """Least-squares velocity per sample from the beams in ``use`` (>= 3 of them)."""
    out = np.full((beam_v.shape[0], 3), np.nan)
    for pattern in np.unique(use, axis=0):
        if pattern.sum() < 3:
            continue
        rows = np.all(use == pattern, axis=1)
        d = beams_s[pattern]
        out[rows] = np.linalg.lstsq(d, beam_v[rows][:, pattern].T, rcond=None)[0].T
    return out


def dvl_fixes(cfg: DvlConfig, motion: SensorMotion, cast: Caster, current_w: FloatArray,
              rng: np.random.Generator | None) -> DvlFix:
    """Compute a DVL stream (``rng`` None: the clean stream); current (3,) or per sample."""
    beams = cfg.beam_directions()
    n, m = motion.stamps_ns.size, beams.shape[0]
    ranges = _cast_beams(motion, beams, cast)
    cos_a = float(np.cos(np.radians(cfg.beam_angle_deg)))
    vertical = ranges * cos_a
    locked = np.isfinite(ranges) & (vertical >= cfg.min_altitude_m) & \
        (vertical <= cfg.max_altitude_m)
    r_t = motion.rotation.transpose(0, 2, 1)
    v_s = np.einsum('nij,nj->ni', r_t, motion.velocity_m_s)
    current = np.broadcast_to(np.asarray(current_w, dtype=float), (n, 3))
    v_water = v_s - np.einsum('nij,nj->ni', r_t, current)
    bottom = locked.sum(axis=1) >= 3
    water = ~bottom & cfg.water_track
    truth = np.where(bottom[:, None], v_s, v_water)
    beam_v = truth @ beams.T
    if rng is not None:
        draws = rng.standard_normal((n, 2 * m))
        beam_v = beam_v + (cfg.velocity_noise_fraction * np.abs(beam_v)
                           + cfg.velocity_noise_m_s) * draws[:, :m]
        ranges = ranges + cfg.range_noise_m * draws[:, m:]
    velocity = np.full((n, 3), np.nan)
    velocity[bottom] = _solve(beams, beam_v[bottom], locked[bottom])
    velocity[water] = _solve(beams, beam_v[water], np.ones((int(water.sum()), m), bool))
    mode = np.where(bottom, MODE_BOTTOM, np.where(water, MODE_WATER, MODE_NONE))
    shown = np.where(locked, ranges, np.nan)
    with np.errstate(invalid='ignore'):
        altitude = np.where(locked.any(axis=1),
                            np.nansum(shown, axis=1) * cos_a / np.maximum(locked.sum(axis=1), 1),
                            np.nan)
    return DvlFix(stamps_ns=motion.stamps_ns, velocity_m_s=velocity, mode=mode,
                  altitude_m=altitude, range_m=shown, beam_velocity_m_s=beam_v, locked=locked)


@dataclasses.dataclass(frozen=True)
class AltimeterReadings:
    """Range along the altimeter's z axis (m); inf where nothing lies within its range."""

    stamps_ns: IntArray
    range_m: FloatArray
    valid: FloatArray


def altimeter_readings(cfg: AltimeterConfig, motion: SensorMotion, cast: Caster,
                       rng: np.random.Generator | None) -> AltimeterReadings:
    """Compute an altimeter stream (``rng`` None: the clean stream)."""
    r = _cast_beams(motion, np.array([[0.0, 0.0, 1.0]]), cast)[:, 0]
    valid = np.isfinite(r) & (r >= cfg.min_range_m) & (r <= cfg.max_range_m)
    if rng is not None:
        r = r + cfg.noise_m * rng.standard_normal(r.shape)
    return AltimeterReadings(stamps_ns=motion.stamps_ns, range_m=np.where(valid, r, np.inf),
                             valid=valid)
