# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Kalibr-style ``imu.yaml`` and ``camchain.yaml`` (paste into OpenVINS/VINS/Kalibr).

``camchain.yaml`` follows Kalibr's camchain-imucam output: per camera
``T_cam_imu`` (the IMU frame expressed in the camera frame, i.e. the transform
taking IMU-frame points into the camera frame), intrinsics, distortion,
resolution, ``timeshift_cam_imu`` and the ROS topic.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from uw_dataset.config.scenario import dump_flow_yaml
from uw_dataset.core.dataset import VehicleData
from uw_dataset.core.port import published_model
from uw_dataset.io.euroc import T_b_s
from uw_dataset.io.output import atomic_write_text

__all__ = ['write_kalibr']


def write_kalibr(folder: Path, data: VehicleData) -> None:
    """Write ``imu.yaml`` (imu0, configured noise) and ``camchain.yaml`` into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    imu0 = data.spec.sensors.imus[0]
    noise = imu0.noise
    imu_doc = {
        'imu0': {
            'T_i_b': [[float(v) for v in row] for row in np.eye(4)],
            'accelerometer_noise_density': noise.accelerometer_noise_density,
            'accelerometer_random_walk': noise.accelerometer_random_walk,
            'gyroscope_noise_density': noise.gyroscope_noise_density,
            'gyroscope_random_walk': noise.gyroscope_random_walk,
            'model': 'calibrated',
            'rostopic': f'/{imu0.name}',
            'time_offset': 0.0,
            'update_rate': imu0.rate_hz,
        },
    }
    atomic_write_text(folder / 'imu.yaml', dump_flow_yaml(imu_doc))
    chain = {}
    for i, cam in enumerate(data.spec.sensors.cameras):
        t_cam_imu = np.linalg.inv(T_b_s(imu0.mount, cam.mount))
        intrinsics, (model, coefficients) = published_model(cam)
        chain[f'cam{i}'] = {
            'T_cam_imu': [[float(v) + 0.0 for v in row] for row in t_cam_imu],
            'cam_overlaps': [j for j in range(len(data.spec.sensors.cameras)) if j != i],
            'camera_model': 'pinhole',
            'distortion_coeffs': list(coefficients),
            'distortion_model': model,
            'intrinsics': list(intrinsics),
            'resolution': list(cam.resolution),
            'rostopic': f'/{cam.name}/image_raw',
            'timeshift_cam_imu': float(cam.timing.time_offset_s),
        }
    atomic_write_text(folder / 'camchain.yaml', dump_flow_yaml(chain))
