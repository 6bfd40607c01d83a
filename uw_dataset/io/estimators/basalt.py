# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Basalt: the calibration JSON (cereal), as its ``data/euroc_ds_calib.json``.

Conventions (basalt-headers' calibration.hpp and serialization): ``T_imu_cam`` each
camera's pose in the IMU frame (our ``T_BS``) as ``px py pz qx qy qz qw``; the noise
figures continuous-time densities and random walks per axis (Basalt multiplies by
sqrt(rate) for its discrete noise); ``cam_time_offset_ns`` the camera clock's offset
(t_imu = t_cam + offset). Camera types: ``pinhole`` (no distortion), ``pinhole-radtan8``
(k1 k2 p1 p2, k3..k6 and rpmax zero) or ``kb4`` (OpenCV fisheye's k1..k4).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.base.rotations import matrix_quaternion_wxyz
from uw_dataset.io.estimators.rig import Rig, RigCamera
from uw_dataset.io.output import atomic_write_text

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['write', 'FILES', 'camera_intrinsics']

FILES = ('basalt_calib.json',)


def _pose(matrix: FloatArray) -> dict[str, float]:
    w, x, y, z = matrix_quaternion_wxyz(matrix[:3, :3])
    px, py, pz = (float(v) for v in matrix[:3, 3])
    return {'px': px, 'py': py, 'pz': pz, 'qx': float(x), 'qy': float(y), 'qz': float(z),
            'qw': float(w)}


def camera_intrinsics(cam: RigCamera) -> dict[str, Any]:
    """Basalt's ``{camera_type, intrinsics}`` of a camera."""
    fu, fv, cu, cv = (float(v) for v in cam.intrinsics)
    base = {'fx': fu, 'fy': fv, 'cx': cu, 'cy': cv}
    k = [float(v) for v in cam.coefficients]
    if cam.model == 'equidistant':
        return {'camera_type': 'kb4', 'intrinsics': {**base, **dict(zip(
            ('k1', 'k2', 'k3', 'k4'), k))}}
    if not any(k):
        return {'camera_type': 'pinhole', 'intrinsics': base}
    return {'camera_type': 'pinhole-radtan8', 'intrinsics': {
        **base, 'k1': k[0], 'k2': k[1], 'p1': k[2], 'p2': k[3], 'k3': 0.0, 'k4': 0.0,
        'k5': 0.0, 'k6': 0.0, 'rpmax': 0.0}}


def calibration(rig: Rig, noise_scale: float = 1.0) -> dict[str, Any]:
    """Return the ``value0`` document Basalt reads."""
    imu = rig.imu
    offsets = {round(c.time_offset_s * 1e9) for c in rig.cameras}
    return {'value0': {
        'T_imu_cam': [_pose(c.T_B_C) for c in rig.cameras],
        'intrinsics': [camera_intrinsics(c) for c in rig.cameras],
        'resolution': [list(c.resolution) for c in rig.cameras],
        'calib_accel_bias': [0.0] * 9, 'calib_gyro_bias': [0.0] * 12,
        'imu_update_rate': imu.rate_hz,
        'accel_noise_std': [imu.accelerometer_noise_density * noise_scale] * 3,
        'gyro_noise_std': [imu.gyroscope_noise_density * noise_scale] * 3,
        'accel_bias_std': [imu.accelerometer_random_walk * noise_scale] * 3,
        'gyro_bias_std': [imu.gyroscope_random_walk * noise_scale] * 3,
        'T_mocap_world': _pose(np.eye(4)), 'T_imu_marker': _pose(np.eye(4)),
        'mocap_time_offset_ns': 0, 'mocap_to_imu_offset_ns': 0,
        'cam_time_offset_ns': int(max(offsets, key=abs)), 'vignette': []}}


def write(rig: Rig, folder: Path, noise_scale: float = 1.0) -> list[Path]:
    """Write Basalt's calibration JSON into ``folder``; returns its path."""
    path = Path(folder) / FILES[0]
    atomic_write_text(path, json.dumps(calibration(rig, noise_scale), indent=4) + '\n')
    return [path]
