# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""When each camera frame and row is really exposed, and the vehicle's motion then.

config/camera_timing.py defines the keys. Frame k, stamped t_k (its grid stamp, the
exported one), marks the instant

    s_k = t_k (1 + clock_drift_ppm 1e-6) + time_offset_s + jitter_s z_k

of IMU time (z_k a seeded standard normal, a pure function of seed, vehicle, camera
and k: resumed and parallel renders agree). ``exposure_stamp`` says which instant of
the middle row's exposure s_k is; the middle row is exposed over
[c_k - e/2, c_k + e/2], c_k = s_k + centre_offset_s, and row r (0 = top) over the
same interval shifted by (r - (H - 1) / 2) readout_s / (H - 1).

Poses between the sim samples of trajectory.csv come from cubic Hermite
interpolation of position and Euler angles with their exact derivatives (the
other columns linearly), within ~1e-12 of the sampled motion at 1 kHz; instants
before the first or after the last sample take that sample's motion.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.camera_timing import CameraTiming
from uw_dataset.config.sensors import Mount
from uw_dataset.core.noise import sensor_rng
from uw_dataset.core.sensors import BodyKinematics, SensorMotion, body_kinematics, sensor_motion

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['stamp_instants_s', 'kinematics_at', 'exposure_samples_s',
           'CameraExposure', 'camera_exposure', 'JITTER_STREAM']

JITTER_STREAM = 31          # sensor_rng sub-stream of a camera's trigger jitter


def stamp_instants_s(timing: CameraTiming, seed: int, vehicle_id: str, name: str,
                     stamps_ns: IntArray) -> FloatArray:
    """Return s_k, the IMU-clock instant (s) each stamp marks.

    k is the index in ``stamps_ns``, the camera's whole stamp list.
    """
    t = np.asarray(stamps_ns, dtype=np.int64) * 1e-9
    out = t * (1.0 + timing.clock_drift_ppm * 1e-6) + timing.time_offset_s
    if timing.jitter_s:
        out = out + timing.jitter_s * np.array([
            sensor_rng(seed, vehicle_id, name, JITTER_STREAM, k).standard_normal()
            for k in range(t.size)])
    return out


def _hermite(t0: FloatArray, t1: FloatArray, y0: FloatArray, y1: FloatArray,
             d0: FloatArray, d1: FloatArray, t: FloatArray) -> FloatArray:
    h = (t1 - t0)[:, None]
    u = ((t - t0) / (t1 - t0))[:, None]
    h00, h10 = 2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u
    h01, h11 = -2 * u ** 3 + 3 * u ** 2, u ** 3 - u ** 2
    return np.asarray(h00 * y0 + h10 * h * d0 + h01 * y1 + h11 * h * d1, dtype=np.float64)


def kinematics_at(stamps_ns: IntArray, data: FloatArray, t_s: FloatArray,
                  out_stamps_ns: IntArray | None = None) -> BodyKinematics:
    """Return base_link's motion at arbitrary instants ``t_s`` of a sim-rate trajectory.

    ``out_stamps_ns``: the stamps the result carries (default: ``t_s`` rounded to ns).
    """
    times = np.asarray(stamps_ns, dtype=np.int64) * 1e-9
    t = np.clip(np.asarray(t_s, dtype=float), times[0], times[-1])
    i = np.clip(np.searchsorted(times, t, side='right') - 1, 0, max(times.size - 2, 0))
    j = np.minimum(i + 1, times.size - 1)
    t0, t1 = times[i], times[j]
    span = np.where(t1 > t0, t1 - t0, 1.0)
    w = ((t - t0) / span)[:, None]
    rows = (1.0 - w) * data[i] + w * data[j]
    same = (t1 <= t0)
    if (~same).any():
        k = ~same
        rows[k, 0:3] = _hermite(t0[k], t1[k], data[i[k], 0:3], data[j[k], 0:3],
                                data[i[k], 6:9], data[j[k], 6:9], t[k])
        rows[k, 3:6] = _hermite(t0[k], t1[k], data[i[k], 3:6], data[j[k], 3:6],
                                data[i[k], 9:12], data[j[k], 9:12], t[k])
    exact = np.isin(t, times)               # on a sample: that sample, bit for bit
    rows[exact] = data[np.searchsorted(times, t[exact])]
    stamps = np.round(np.asarray(t_s, dtype=float) * 1e9).astype(np.int64) \
        if out_stamps_ns is None else np.asarray(out_stamps_ns, dtype=np.int64)
    return body_kinematics(stamps, rows, 1)


def exposure_samples_s(timing: CameraTiming, height_px: int, sim_hz: int) -> FloatArray:
    """Return the instants, relative to the middle row's exposure centre, the render keys.

    The whole interval any row of the frame is exposed in (first row's start to last
    row's end), at the sim rate and always including both ends (at least 3 keys).
    """
    half = timing.interval_s(height_px) / 2.0
    n = max(3, int(np.ceil(2 * half * sim_hz)) + 1)
    return np.linspace(-half, half, n)


@dataclasses.dataclass(frozen=True)
class CameraExposure:
    """When a camera's frames were exposed, and where its first and last rows were.

    Per frame: the instant its stamp marks, its first row's start, its last row's end
    (IMU clock, s), and the optical-frame poses at the first and last rows' exposure
    centres.
    """

    marks_s: FloatArray
    start_s: FloatArray
    end_s: FloatArray
    first_row: SensorMotion
    last_row: SensorMotion


def camera_exposure(timing: CameraTiming, height_px: int, marks_s: FloatArray,
                    traj_stamps_ns: IntArray, traj: FloatArray, mount: Mount,
                    stamps_ns: IntArray) -> CameraExposure:
    """Return the exposure record of a camera's frames (``marks_s``: stamp_instants_s)."""
    centre = marks_s + timing.centre_offset_s
    first = centre - timing.readout_s / 2.0
    last = centre + timing.readout_s / 2.0
    if height_px < 2:
        first = last = centre

    def at(t: FloatArray) -> SensorMotion:
        return sensor_motion(kinematics_at(traj_stamps_ns, traj, t, stamps_ns), mount)
    return CameraExposure(marks_s=marks_s, start_s=first - timing.exposure_s / 2.0,
                          end_s=last + timing.exposure_s / 2.0, first_row=at(first),
                          last_row=at(last))
