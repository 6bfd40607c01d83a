# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""VINS-Fusion: the settings file and one camodocal file per camera.

As its ``config/euroc/euroc_mono_imu_config.yaml`` + ``cam0_pinhole.yaml`` (a pair: the
``euroc_stereo_imu_config.yaml`` keys and two camera files).

Conventions (vins_estimator/src/factor/integration_base.h, estimator/parameters.cpp):
``body_T_cam0`` is the camera's pose in the body (IMU) frame (our ``T_BS``); ``td`` the
camera clock's offset (image stamp + td = IMU time: Kalibr's ``timeshift_cam_imu``).
The IMU noise is **discrete-time**: VINS adds ``acc_n^2`` per IMU sample with a ``dt/2``
Jacobian on velocity and ``acc_w^2`` with a ``dt`` Jacobian on the bias, so the
continuous densities and random walks are multiplied by sqrt(rate). Camera models:
``PINHOLE`` (k1 k2 p1 p2) or ``KANNALA_BRANDT`` (k2..k5 are OpenCV fisheye's k1..k4).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from uw_dataset.io.estimators.rig import GRAVITY_M_S2, Rig, RigCamera
from uw_dataset.io.opencv_yaml import OpenCvMatrix, write_opencv_yaml

__all__ = ['write', 'SETTINGS', 'camera_file', 'discrete_noise']

SETTINGS = 'vins_config.yaml'


def camera_file(index: int, cam: RigCamera) -> str:
    """Return the camodocal file name of camera ``index``."""
    return f'cam{index}_{"kannala_brandt" if cam.model == "equidistant" else "pinhole"}.yaml'


def discrete_noise(rig: Rig, noise_scale: float = 1.0) -> dict[str, float]:
    """acc_n, gyr_n, acc_w, gyr_w: the continuous figures times sqrt(IMU rate)."""
    imu, root = rig.imu, math.sqrt(rig.imu.rate_hz) * noise_scale
    return {'acc_n': imu.accelerometer_noise_density * root,
            'gyr_n': imu.gyroscope_noise_density * root,
            'acc_w': imu.accelerometer_random_walk * root,
            'gyr_w': imu.gyroscope_random_walk * root}


def _camodocal(cam: RigCamera) -> list[tuple[str, Any, str]]:
    fu, fv, cu, cv = cam.intrinsics
    head = [('model_type', 'KANNALA_BRANDT' if cam.model == 'equidistant' else 'PINHOLE', ''),
            ('camera_name', cam.name, ''), ('image_width', cam.resolution[0], ''),
            ('image_height', cam.resolution[1], '')]
    if cam.model == 'equidistant':
        k = cam.coefficients
        return head + [('projection_parameters', {
            'k2': k[0], 'k3': k[1], 'k4': k[2], 'k5': k[3], 'mu': fu, 'mv': fv, 'u0': cu,
            'v0': cv}, '')]
    return head + [('distortion_parameters', dict(zip(('k1', 'k2', 'p1', 'p2'),
                                                      cam.coefficients)), ''),
                   ('projection_parameters', {'fx': fu, 'fy': fv, 'cx': cu, 'cy': cv}, '')]


def _settings(rig: Rig, noise_scale: float) -> list[tuple[str, Any, str]]:
    cams = rig.cameras[:2]
    first = cams[0]
    fields: list[tuple[str, Any, str]] = [
        ('imu', 1, ''), ('num_of_cam', len(cams), ''), ('imu_topic', rig.imu.topic, '')]
    fields += [(f'image{i}_topic', c.topic, '') for i, c in enumerate(cams)]
    fields += [('output_path', '~/output/', '')]
    fields += [(f'cam{i}_calib', camera_file(i, c), '') for i, c in enumerate(cams)]
    fields += [('image_width', first.resolution[0], ''),
               ('image_height', first.resolution[1], ''),
               ('estimate_extrinsic', 0, 'the dataset\'s extrinsics are exact')]
    fields += [(f'body_T_cam{i}', OpenCvMatrix(c.T_B_C), 'camera pose in the body (imu0)')
               for i, c in enumerate(cams)]
    fields += [('multiple_thread', 1, ''), ('max_cnt', 150, ''), ('min_dist', 30, ''),
               ('freq', 10, ''), ('F_threshold', 1.0, ''), ('show_track', 0, ''),
               ('flow_back', 1, ''), ('max_solver_time', 0.04, ''),
               ('max_num_iterations', 8, ''), ('keyframe_parallax', 10.0, '')]
    units = {'acc_n': 'm / s^2 (per sample)', 'gyr_n': 'rad / s (per sample)',
             'acc_w': 'm / s^3 * sqrt(s) (per sample)', 'gyr_w': 'rad / s^2 * sqrt(s)'}
    fields += [(k, v, f'{units[k]}, continuous x sqrt({rig.imu.rate_hz:g} Hz)')
               for k, v in discrete_noise(rig, noise_scale).items()]
    fields += [('g_norm', GRAVITY_M_S2, ''),
               ('estimate_td', int(bool(first.time_offset_s)), ''),
               ('td', first.time_offset_s, 'image stamp + td = IMU time'),
               ('load_previous_pose_graph', 0, ''),
               ('pose_graph_save_path', '~/output/pose_graph/', ''), ('save_image', 0, '')]
    return fields


def write(rig: Rig, folder: Path, noise_scale: float = 1.0) -> list[Path]:
    """Write VINS-Fusion's settings and camera files into ``folder``; returns their paths."""
    folder = Path(folder)
    paths = [folder / SETTINGS]
    write_opencv_yaml(paths[0], _settings(rig, noise_scale))
    for i, cam in enumerate(rig.cameras[:2]):
        paths.append(folder / camera_file(i, cam))
        write_opencv_yaml(paths[-1], _camodocal(cam))
    return paths
