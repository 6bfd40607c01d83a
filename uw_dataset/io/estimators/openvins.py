# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""OpenVINS (v2.7): its three files, as in its ``config/euroc_mav/``.

``estimator_config.yaml``, ``kalibr_imu_chain.yaml`` and ``kalibr_imucam_chain.yaml``.

Conventions (ov_msckf/src/core/VioManagerOptions.h): ``T_imu_cam`` is the camera's pose
in the IMU frame (R_CtoI, p_CinI: our ``T_BS``, not Kalibr's ``T_cam_imu``);
``timeshift_cam_imu`` Kalibr's (t_imu = t_cam + shift); the IMU noise Kalibr's
continuous-time densities and random walks. Files are read with OpenCV's FileStorage
(``%YAML:1.0``). The calibration is exact, so OpenVINS is told not to refine it.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.io.estimators.rig import GRAVITY_M_S2, Rig
from uw_dataset.io.opencv_yaml import write_opencv_yaml

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['write', 'FILES']

FILES = ('estimator_config.yaml', 'kalibr_imu_chain.yaml', 'kalibr_imucam_chain.yaml')
EYE3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def _rows(matrix: FloatArray) -> list[list[float]]:
    return [[float(v) + 0.0 for v in row] for row in matrix]


def _estimator(rig: Rig) -> list[tuple[str, Any, str]]:
    cams = rig.cameras
    width = cams[0].resolution[0]
    return [
        ('verbosity', 'INFO', ''), ('use_fej', True, ''), ('integration', 'rk4', ''),
        ('use_stereo', len(cams) > 1, 'more than one camera, track stereo pairs'),
        ('max_cameras', len(cams), ''),
        ('calib_cam_extrinsics', False, 'the dataset\'s calibration is exact'),
        ('calib_cam_intrinsics', False, ''),
        ('calib_cam_timeoffset', any(c.time_offset_s for c in cams),
         'estimate the offset only where the dataset has one'),
        ('calib_imu_intrinsics', False, ''), ('calib_imu_g_sensitivity', False, ''),
        ('max_clones', 11, ''), ('max_slam', 50, ''), ('max_slam_in_update', 25, ''),
        ('max_msckf_in_update', 40, ''), ('dt_slam_delay', 1, ''),
        ('gravity_mag', GRAVITY_M_S2, 'the simulation\'s gravity'),
        ('feat_rep_msckf', 'GLOBAL_3D', ''),
        ('feat_rep_slam', 'ANCHORED_MSCKF_INVERSE_DEPTH', ''),
        ('feat_rep_aruco', 'ANCHORED_MSCKF_INVERSE_DEPTH', ''),
        ('try_zupt', False, ''), ('zupt_chi2_multipler', 0, ''), ('zupt_max_velocity', 0.1, ''),
        ('zupt_noise_multiplier', 10, ''), ('zupt_max_disparity', 0.5, ''),
        ('zupt_only_at_beginning', False, ''),
        ('init_window_time', 2.0, ''), ('init_imu_thresh', 1.5, ''),
        ('init_max_disparity', round(10.0 * width / 752, 2), 'EuRoC\'s 10 px at 752 wide'),
        ('init_max_features', 50, ''), ('init_dyn_use', False, ''),
        ('init_dyn_mle_opt_calib', False, ''), ('init_dyn_mle_max_iter', 50, ''),
        ('init_dyn_mle_max_time', 0.05, ''), ('init_dyn_mle_max_threads', 6, ''),
        ('init_dyn_num_pose', 6, ''), ('init_dyn_min_deg', 10.0, ''),
        ('init_dyn_inflation_ori', 10, ''), ('init_dyn_inflation_vel', 100, ''),
        ('init_dyn_inflation_bg', 10, ''), ('init_dyn_inflation_ba', 100, ''),
        ('init_dyn_min_rec_cond', 1e-12, ''), ('init_dyn_bias_g', [0.0, 0.0, 0.0], ''),
        ('init_dyn_bias_a', [0.0, 0.0, 0.0], ''),
        ('record_timing_information', False, ''),
        ('record_timing_filepath', '/tmp/traj_timing.txt', ''),
        ('save_total_state', False, ''), ('filepath_est', '/tmp/ov_estimate.txt', ''),
        ('filepath_std', '/tmp/ov_estimate_std.txt', ''),
        ('filepath_gt', '/tmp/ov_groundtruth.txt', ''),
        ('use_klt', True, ''), ('num_pts', 200, ''), ('fast_threshold', 20, ''),
        ('grid_x', 5, ''), ('grid_y', 5, ''), ('min_px_dist', max(3, round(10 * width / 752)), ''),
        ('knn_ratio', 0.7, ''),
        ('track_frequency', max(c.rate_hz for c in cams), 'the camera rate'),
        ('downsample_cameras', False, ''), ('num_opencv_threads', 4, ''),
        ('histogram_method', 'HISTOGRAM', ''), ('use_aruco', False, ''),
        ('num_aruco', 1024, ''), ('downsize_aruco', True, ''),
        ('up_msckf_sigma_px', 1, ''), ('up_msckf_chi2_multipler', 1, ''),
        ('up_slam_sigma_px', 1, ''), ('up_slam_chi2_multipler', 1, ''),
        ('up_aruco_sigma_px', 1, ''), ('up_aruco_chi2_multipler', 1, ''),
        ('use_mask', False, ''),
        ('relative_config_imu', 'kalibr_imu_chain.yaml', ''),
        ('relative_config_imucam', 'kalibr_imucam_chain.yaml', ''),
    ]


def _imu_chain(rig: Rig, noise_scale: float) -> dict[str, Any]:
    imu = rig.imu
    return {'T_i_b': _rows(np.eye(4)),
            'accelerometer_noise_density': imu.accelerometer_noise_density * noise_scale,
            'accelerometer_random_walk': imu.accelerometer_random_walk * noise_scale,
            'gyroscope_noise_density': imu.gyroscope_noise_density * noise_scale,
            'gyroscope_random_walk': imu.gyroscope_random_walk * noise_scale,
            'rostopic': imu.topic, 'time_offset': 0.0, 'update_rate': imu.rate_hz,
            'model': 'kalibr', 'Tw': EYE3, 'R_IMUtoGYRO': EYE3, 'Ta': EYE3, 'R_IMUtoACC': EYE3,
            'Tg': [[0.0] * 3] * 3}


def _camera(rig: Rig, index: int) -> dict[str, Any]:
    cam = rig.cameras[index]
    return {'T_imu_cam': _rows(cam.T_B_C),
            'cam_overlaps': [j for j in range(len(rig.cameras)) if j != index],
            'camera_model': 'pinhole', 'distortion_coeffs': list(cam.coefficients),
            'distortion_model': cam.model, 'intrinsics': list(cam.intrinsics),
            'resolution': list(cam.resolution), 'rostopic': cam.topic,
            'timeshift_cam_imu': cam.time_offset_s}


def write(rig: Rig, folder: Path, noise_scale: float = 1.0) -> list[Path]:
    """Write OpenVINS's three files into ``folder``; returns their paths."""
    folder = Path(folder)
    write_opencv_yaml(folder / FILES[0], _estimator(rig))
    write_opencv_yaml(folder / FILES[1], [('imu0', _imu_chain(rig, noise_scale),
                                           'Kalibr noise model (continuous time)')])
    write_opencv_yaml(folder / FILES[2], [(f'cam{i}', _camera(rig, i), cam.name)
                                          for i, cam in enumerate(rig.cameras)])
    return [folder / name for name in FILES]
