# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Kalibr noise model, quantisation (thesis algorithm 1) and seeding."""
from __future__ import annotations

import dataclasses

import numpy as np

from helpers import scenario
from uw_dataset.core.noise import imu_noise, quantise, sensor_rng


def _imu_cfg(**noise):
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], imu={'name': 'imu0', 'noise': {
        'profile': 'adis16448', **noise}})
    return sc.vehicles[0].sensors.imus[0]


def test_white_noise_and_bias_walk_have_the_kalibr_discrete_sigmas():
    cfg = _imu_cfg()
    n = 400_000
    zeros = np.zeros((n, 3))
    gyro, accel, bias_g, bias_a = imu_noise(zeros, zeros, cfg, sensor_rng(1, '0', 'imu0'))
    dt = 1.0 / cfg.rate_hz
    white_g = gyro - bias_g
    white_a = accel - bias_a
    np.testing.assert_allclose(white_g.std(axis=0), 1.6968e-04 / np.sqrt(dt), rtol=0.01)
    np.testing.assert_allclose(white_a.std(axis=0), 2.0e-3 / np.sqrt(dt), rtol=0.01)
    np.testing.assert_allclose(np.diff(bias_g, axis=0).std(axis=0), 1.9393e-05 * np.sqrt(dt),
                               rtol=0.01)
    np.testing.assert_allclose(np.diff(bias_a, axis=0).std(axis=0), 3.0e-3 * np.sqrt(dt),
                               rtol=0.01)
    assert np.all(bias_g[0] == 0.0) and np.all(bias_a[0] == 0.0)
    # the three axes are independent
    assert abs(np.corrcoef(white_g[:, 0], white_g[:, 1])[0, 1]) < 0.01


def test_initial_bias_and_profile_none():
    cfg = dataclasses.replace(_imu_cfg(gyroscope_random_walk=0.0, accelerometer_random_walk=0.0,
                                       gyroscope_noise_density=0.0,
                                       accelerometer_noise_density=0.0),
                              initial_gyroscope_bias_rad_s=(0.01, -0.02, 0.03))
    clean = np.ones((10, 3))
    gyro, accel, bias_g, _ = imu_noise(clean, clean, cfg, sensor_rng(1, '0', 'imu0'))
    np.testing.assert_array_equal(gyro, clean + [0.01, -0.02, 0.03])
    np.testing.assert_array_equal(accel, clean)
    np.testing.assert_array_equal(bias_g, np.tile([0.01, -0.02, 0.03], (10, 1)))


def test_quantise_rounds_to_nearest_step():
    values = np.array([0.0, 0.24, 0.25, 0.26, -0.24, -0.26, 1.0, -1.37])
    np.testing.assert_allclose(quantise(values, 0.5),
                               [0.0, 0.0, 0.5, 0.5, 0.0, -0.5, 1.0, -1.5])
    np.testing.assert_array_equal(quantise(values, 0.0), values)


def test_resolution_applies_to_the_configured_stream():
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], imu={'name': 'imu0', 'noise': 'none',
                  'resolution': {'gyroscope_rad_s': 1e-3, 'accelerometer_m_s2': 0.01}})
    from uw_dataset.core.dataset import synthesize_vehicle
    from uw_dataset.core.simulate import simulate
    imu = synthesize_vehicle(sc, sc.vehicles[0], simulate(sc)).imus[0]
    steps = imu.accel / 0.01
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    assert np.max(np.abs(imu.accel - imu.accel_clean)) <= 0.005 + 1e-12
    assert np.max(np.abs(imu.accel - imu.accel_clean)) > 0.0


def test_streams_are_independent_per_sensor_and_reproducible():
    a = sensor_rng(5, '0', 'imu0').standard_normal(4)
    assert np.array_equal(a, sensor_rng(5, '0', 'imu0').standard_normal(4))
    assert not np.array_equal(a, sensor_rng(5, '0', 'imu1').standard_normal(4))
    assert not np.array_equal(a, sensor_rng(5, '1', 'imu0').standard_normal(4))
    assert not np.array_equal(a, sensor_rng(6, '0', 'imu0').standard_normal(4))


def test_streaming_noise_equals_batch_noise():
    from uw_dataset.core.noise import ImuNoiseStream
    cfg = _imu_cfg()
    rng = np.random.default_rng(0)
    gyro = rng.standard_normal((50, 3))
    accel = rng.standard_normal((50, 3))
    batch = imu_noise(gyro, accel, cfg, sensor_rng(9, '0', 'imu0'))
    stream = ImuNoiseStream(cfg, sensor_rng(9, '0', 'imu0'))
    parts = [stream.apply(gyro[k:k + 1], accel[k:k + 1]) for k in range(50)]
    for i in range(4):
        np.testing.assert_allclose(np.vstack([p[i] for p in parts]), batch[i], rtol=1e-14,
                                   atol=1e-18)
