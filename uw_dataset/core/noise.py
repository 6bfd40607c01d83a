# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Sensor noise: the Kalibr IMU model, white pressure noise, and quantisation.

Kalibr / EuRoC model per axis (design.md section 5), with continuous-time
parameters and sample period dt:

    y[k] = y_true[k] + b[k] + sigma / sqrt(dt) * n[k]
    b[k] = b[k-1] + sigma_b * sqrt(dt) * w[k],   b[0] = initial bias

n, w independent standard normal. Quantisation (thesis algorithm 1) rounds to
the nearest multiple of the resolution (halves away from -inf, as the thesis's
residual test does).
"""
from __future__ import annotations

import zlib

import numpy as np

from uw_dataset.config.sensors import ImuConfig

__all__ = ['sensor_rng', 'quantise', 'imu_noise', 'white_noise']


def sensor_rng(seed: int, vehicle_id: str, sensor_name: str) -> np.random.Generator:
    """Return an independent, reproducible random stream per (seed, vehicle, sensor)."""
    key = zlib.crc32(f'{vehicle_id}/{sensor_name}'.encode())
    return np.random.default_rng(np.random.SeedSequence([seed, key]))


def quantise(values: np.ndarray, resolution: float) -> np.ndarray:
    """Round to the nearest multiple of ``resolution`` (no-op for 0)."""
    if resolution <= 0.0:
        return values
    return np.floor(values / resolution + 0.5) * resolution


def imu_noise(gyro: np.ndarray, accel: np.ndarray, cfg: ImuConfig,
              rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Apply biases, white noise and quantisation to a clean IMU stream.

    Returns:
        (gyro, accel, gyro_bias, accel_bias), each (N, 3); the biases are the
        simulated b[k] of every sample (ground truth for the benchmark).
    """
    n = gyro.shape[0]
    dt = 1.0 / cfg.rate_hz
    noise = cfg.noise
    white_g = rng.standard_normal((n, 3))
    white_a = rng.standard_normal((n, 3))
    walk_g = rng.standard_normal((n, 3))
    walk_a = rng.standard_normal((n, 3))
    walk_g[0] = 0.0
    walk_a[0] = 0.0
    bias_g = np.asarray(cfg.initial_gyroscope_bias_rad_s) + np.cumsum(
        noise.gyroscope_random_walk * np.sqrt(dt) * walk_g, axis=0)
    bias_a = np.asarray(cfg.initial_accelerometer_bias_m_s2) + np.cumsum(
        noise.accelerometer_random_walk * np.sqrt(dt) * walk_a, axis=0)
    noisy_g = gyro + bias_g + noise.gyroscope_noise_density / np.sqrt(dt) * white_g
    noisy_a = accel + bias_a + noise.accelerometer_noise_density / np.sqrt(dt) * white_a
    return (quantise(noisy_g, cfg.gyroscope_resolution_rad_s),
            quantise(noisy_a, cfg.accelerometer_resolution_m_s2), bias_g, bias_a)


def white_noise(values: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Add zero-mean Gaussian noise of standard deviation ``sigma``."""
    if sigma <= 0.0:
        return values
    return values + sigma * rng.standard_normal(values.shape)
