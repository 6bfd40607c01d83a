# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""IMU synthesis: gravity, lever arm, true body rates; thesis figs. 3.5 / 3.6 cases."""
from __future__ import annotations

import numpy as np
import pytest

from helpers import R_B_V, scenario
from uw_dataset.core.dataset import synthesize_vehicle
from uw_dataset.base.rotations import body_rates, euler_xyz_matrix
from uw_dataset.core.simulate import simulate


def _imu(sc):
    traj = simulate(sc)
    return traj, synthesize_vehicle(sc, sc.vehicles[0], traj).imus[0]


def test_at_rest_level_accelerometer_reads_plus_g_up():
    sc = scenario([[0, 0, 0, 0, 0, 0], [1e-9, 0, 0, 0, 0, 0]], duration_s=1.0)
    _, imu = _imu(sc)
    np.testing.assert_allclose(imu.accel_clean[0], [0, 0, 9.81], atol=1e-12)
    np.testing.assert_allclose(imu.gyro_clean[0], 0.0, atol=1e-12)


@pytest.mark.parametrize('axis_v', [2, 1, 0], ids=['vehicle_Z', 'vehicle_Y', 'vehicle_X'])
def test_thesis_fig_3_5_translation_along_vehicle_axes(axis_v):
    """1 m along a thesis-vehicle axis: the IMU sees exactly that acceleration plus g."""
    r_b_v = np.array(R_B_V)
    move_b = r_b_v[:, axis_v]                 # the vehicle axis in base_link = world here
    t_v = np.array([0.0, 0.0, -0.5])
    imu_cfg = {'name': 'imu0', 'noise': 'none',
               'mount': {'translation_m': (r_b_v @ t_v).tolist(),
                         'rotation': {'matrix': R_B_V}}}
    sc = scenario([[0] * 6, list(move_b) + [0, 0, 0]], imu=imu_cfg, duration_s=40.0)
    traj, imu = _imu(sc)
    accel_w = traj.accel[::5, :3]
    expected_v = (accel_w - [0.0, 0.0, -9.81]) @ r_b_v      # R_BV^T (a - g), no rotation
    np.testing.assert_allclose(imu.accel_clean, expected_v, atol=1e-12)
    np.testing.assert_allclose(imu.gyro_clean, 0.0, atol=1e-15)
    # the motion is along the vehicle axis only, and it does arrive
    assert abs(traj.pose[-1, :3] @ move_b - 1.0) < 0.02


def test_thesis_fig_3_6_minus_180_about_vehicle_y_is_centripetal_and_tangential():
    """IMU at [0, 0, -0.5] in the thesis vehicle frame, -180 deg about vehicle Y."""
    r_b_v = np.array(R_B_V)
    t_b = r_b_v @ np.array([0.0, 0.0, -0.5])         # = [-0.5, 0, 0] in base_link
    imu_cfg = {'name': 'imu0', 'noise': 'none',
               'mount': {'translation_m': t_b.tolist(), 'rotation': {'matrix': R_B_V}}}
    # vehicle Y is base_link -z: -180 deg about it is +pi of yaw
    sc = scenario([[0] * 6, [0, 0, 0, 0, 0, np.pi]], imu=imu_cfg, duration_s=30.0)
    traj, imu = _imu(sc)
    rate = traj.rate[::5, 5]
    accel = traj.accel[::5, 5]
    # in base_link: w x (w x t) = 0.5 rate^2 x_B, dw x t = -0.5 accel y_B, plus g on z_B
    expected_b = np.column_stack([0.5 * rate ** 2, -0.5 * accel, np.full_like(rate, 9.81)])
    np.testing.assert_allclose(imu.accel_clean, expected_b @ r_b_v, atol=1e-9, rtol=0)
    np.testing.assert_allclose(imu.gyro_clean, np.column_stack(
        [np.zeros_like(rate), np.zeros_like(rate), rate]) @ r_b_v, atol=1e-12)
    assert abs(traj.pose[-1, 5] - np.pi) < 1e-3
    assert np.max(np.abs(traj.pose[:, :3])) == 0.0   # no translation at all


def test_body_rates_are_the_derivative_of_the_rotation_matrix():
    t = np.linspace(0.0, 3.0, 7)
    theta = np.column_stack([0.7 * np.sin(1.3 * t) + 2 * t, -0.5 * np.cos(0.7 * t), 1.1 * t ** 2])
    dtheta = np.column_stack([0.91 * np.cos(1.3 * t) + 2, 0.35 * np.sin(0.7 * t), 2.2 * t])
    ddtheta = np.column_stack([-1.183 * np.sin(1.3 * t), 0.245 * np.cos(0.7 * t),
                               np.full_like(t, 2.2)])
    omega, domega = body_rates(theta, dtheta, ddtheta)
    h = 1e-6
    r_plus = euler_xyz_matrix(theta + h * dtheta)
    r_minus = euler_xyz_matrix(theta - h * dtheta)
    rot = euler_xyz_matrix(theta)
    for i in range(t.size):
        w = rot[i].T @ (r_plus[i] - r_minus[i]) / (2 * h)
        np.testing.assert_allclose([w[2, 1], w[0, 2], w[1, 0]], omega[i], atol=1e-8)
    # the Euler rates are not the body rate except about a single axis
    assert np.max(np.abs(omega - dtheta)) > 0.5
    om_p, _ = body_rates(theta + h * dtheta, dtheta + h * ddtheta, ddtheta)
    om_m, _ = body_rates(theta - h * dtheta, dtheta - h * ddtheta, ddtheta)
    np.testing.assert_allclose((om_p - om_m) / (2 * h), domega, atol=1e-6)
