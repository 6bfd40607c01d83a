# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The EuRoC-style folder of one vehicle, ``OUT/mav<id>/`` (design.md section 5).

The body frame B of EuRoC is the frame of the vehicle's first IMU (imu0): the
ground truth is the pose of B in the world frame R = W, and each sensor's
``T_BS`` is its pose in B. Every sensor.yaml also carries ``T_base_link_S``,
the sensor's mount on the REP-103 base_link.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from uw_dataset.config.scenario import Scenario
from uw_dataset.config.sensors import Mount
from uw_dataset.core.dataset import VehicleData
from uw_dataset.base.rotations import matrix_quaternion_wxyz
from uw_dataset.io.fast_csv import write_table_file
from uw_dataset.io.opencv_yaml import matrix_node, write_opencv_yaml
from uw_dataset.io.output import atomic_write_text

__all__ = ['IMU_HEADER', 'GT_HEADER', 'CAM_HEADER', 'PRESSURE_HEADER', 'CAM_GT_HEADER',
           'write_vehicle_folder', 'mav_folder', 'T_b_s']

IMU_HEADER = ('#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],'
              'a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]')
GT_HEADER = ('#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], '
             'q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], '
             'b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], '
             'b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]')
CAM_HEADER = '#timestamp [ns],filename'
PRESSURE_HEADER = '#timestamp [ns],p [Pa],depth [m]'
CAM_GT_HEADER = ('#timestamp [ns],p_RC_R_x [m],p_RC_R_y [m],p_RC_R_z [m],q_RC_w [],q_RC_x [],'
                 'q_RC_y [],q_RC_z []')


def mav_folder(out: Path, vehicle_id: str) -> Path:
    """``OUT/mav<id>``."""
    return Path(out) / f'mav{vehicle_id}'


def T_b_s(body: Mount, sensor: Mount) -> np.ndarray:  # noqa: N802 (the frame names)
    """Pose of ``sensor`` in the frame of ``body`` (both mounted on base_link)."""
    return np.linalg.inv(body.matrix) @ sensor.matrix


def _common(kind: str, comment: str, t_bs: np.ndarray, mount: Mount) -> list:
    return [('sensor_type', kind, ''), ('comment', comment, ''),
            ('T_BS', matrix_node(t_bs), 'sensor pose in the body frame B (= imu0)'),
            ('T_base_link_S', matrix_node(mount.matrix), 'sensor pose in base_link (REP-103)')]


def write_vehicle_folder(out: Path, scenario: Scenario, data: VehicleData) -> list[Path]:
    """Write ``OUT/mav<id>/`` and return the written sensor folders."""
    root = mav_folder(out, data.spec.id)
    body = data.spec.sensors.imus[0].mount
    folders = []
    for imu in data.imus:
        cfg = imu.config
        noise = cfg.noise
        for suffix, gyro, accel, noise_on in (('', imu.gyro, imu.accel, True),
                                              ('_clean', imu.gyro_clean, imu.accel_clean, False)):
            folder = root / f'{cfg.name}{suffix}'
            write_table_file(folder / 'data.csv', IMU_HEADER, imu.motion.stamps_ns,
                             np.hstack([gyro, accel]))
            scale = 1.0 if noise_on else 0.0
            what = (f'noise profile {noise.profile}' if noise_on
                    else 'clean: no noise, bias or quantisation')
            write_opencv_yaml(folder / 'sensor.yaml', _common(
                'imu', f'uw_dataset {cfg.name} ({what})', T_b_s(body, cfg.mount), cfg.mount) + [
                ('rate_hz', cfg.rate_hz, ''),
                ('gyroscope_noise_density', scale * noise.gyroscope_noise_density,
                 '[ rad / s / sqrt(Hz) ]'),
                ('gyroscope_random_walk', scale * noise.gyroscope_random_walk,
                 '[ rad / s^2 / sqrt(Hz) ]'),
                ('accelerometer_noise_density', scale * noise.accelerometer_noise_density,
                 '[ m / s^2 / sqrt(Hz) ]'),
                ('accelerometer_random_walk', scale * noise.accelerometer_random_walk,
                 '[ m / s^3 / sqrt(Hz) ]'),
                ('gyroscope_resolution', scale * cfg.gyroscope_resolution_rad_s, '[ rad / s ]'),
                ('accelerometer_resolution', scale * cfg.accelerometer_resolution_m_s2,
                 '[ m / s^2 ]'),
            ])
            folders.append(folder)
    imu0 = data.imus[0]
    gt = root / 'state_groundtruth_estimate0'
    quat = matrix_quaternion_wxyz(imu0.motion.rotation)
    write_table_file(gt / 'data.csv', GT_HEADER, imu0.motion.stamps_ns,
                     np.hstack([imu0.motion.position_m, quat, imu0.motion.velocity_m_s,
                                imu0.gyro_bias, imu0.accel_bias]))
    write_opencv_yaml(gt / 'sensor.yaml', [
        ('sensor_type', 'visual-inertial', ''),
        ('comment', 'uw_dataset exact ground truth: pose and velocity of B (imu0) in the world '
                    'frame, and the simulated biases of the imu0 stream', ''),
        ('T_BS', matrix_node(np.eye(4)), ''),
    ])
    folders.append(gt)
    env = scenario.environment
    for pressure in data.pressures:
        cfg = pressure.config
        for suffix, p_pa, depth, noise_on in (
                ('', pressure.pressure_pa, pressure.depth_m, True),
                ('_clean', pressure.pressure_clean_pa, pressure.depth_clean_m, False)):
            folder = root / f'{cfg.name}{suffix}'
            write_table_file(folder / 'data.csv', PRESSURE_HEADER, pressure.stamps_ns,
                             np.column_stack([p_pa, depth]))
            write_opencv_yaml(folder / 'sensor.yaml', _common(
                'pressure', f'uw_dataset {cfg.name}: absolute pressure = atmosphere + rho g depth'
                + ('' if noise_on else ' (clean)'), T_b_s(body, cfg.mount), cfg.mount) + [
                ('rate_hz', cfg.rate_hz, ''),
                ('noise_pa', cfg.noise_pa if noise_on else 0.0, '[ Pa ] white noise std'),
                ('resolution_pa', cfg.resolution_pa if noise_on else 0.0, '[ Pa ]'),
                ('water_density_kg_m3', env.water_density_kg_m3, ''),
                ('gravity_m_s2', env.gravity_m_s2, ''),
                ('atmosphere_pa', env.atmosphere_pa, ''),
                ('depth_offset_m', env.depth_offset_m, 'depth = depth_offset_m - z_world'),
            ])
            folders.append(folder)
    for cam in data.cameras:
        cfg = cam.config
        folder = root / cfg.name
        folder.mkdir(parents=True, exist_ok=True)
        stamps = cam.motion.stamps_ns
        atomic_write_text(folder / 'data.csv', CAM_HEADER + '\n'
                          + ''.join(f'{s},{s}.png\n' for s in stamps))
        write_table_file(folder / 'groundtruth.csv', CAM_GT_HEADER, stamps,
                         np.hstack([cam.motion.position_m,
                                    matrix_quaternion_wxyz(cam.motion.rotation)]))
        write_opencv_yaml(folder / 'sensor.yaml', _common(
            'camera', f'uw_dataset {cfg.name}: type {cfg.type}{cfg.number}, preset {cfg.preset}',
            T_b_s(body, cfg.mount), cfg.mount) + [
            ('rate_hz', cfg.rate_hz, ''),
            ('resolution', list(cfg.resolution), '[ width, height ] pixels'),
            ('camera_model', 'pinhole', ''),
            ('intrinsics', list(cfg.intrinsics), 'fu, fv, cu, cv'),
            ('distortion_model', 'radial-tangential', ''),
            ('distortion_coefficients', [0.0, 0.0, 0.0, 0.0], 'k1, k2, p1, p2'),
            ('lens_mm', cfg.lens_mm, ''),
            ('sensor_width_mm', cfg.sensor_width_mm, ''),
            ('f_stop', cfg.f_stop, ''),
            ('focus_distance_m', cfg.focus_distance_m, ''),
        ])
        folders.append(folder)
    return folders
