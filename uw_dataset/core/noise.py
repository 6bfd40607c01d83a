# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Sensor noise: the Kalibr IMU model, white pressure noise, and quantisation.

Kalibr / EuRoC model per axis (docs/design.md, section 5), with continuous-time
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
from numpy.typing import NDArray

from uw_dataset.config.sensors import ImuConfig

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['sensor_rng', 'quantise', 'imu_noise', 'ImuNoiseStream', 'white_noise',
           'vector_noise', 'VectorNoiseStream']


def sensor_rng(seed: int, vehicle_id: str, sensor_name: str, *stream: int
               ) -> np.random.Generator:
    """Return an independent, reproducible random stream per (seed, vehicle, sensor).

    ``stream`` (e.g. a ping index) splits a sensor into independent sub-streams.
    """
    key = zlib.crc32(f'{vehicle_id}/{sensor_name}'.encode())
    return np.random.default_rng(np.random.SeedSequence([seed, key, *stream]))


def quantise(values: FloatArray, resolution: float) -> FloatArray:
    """Round to the nearest multiple of ``resolution`` (no-op for 0)."""
    if resolution <= 0.0:
        return values
    return np.asarray(np.floor(values / resolution + 0.5) * resolution, dtype=np.float64)


def imu_noise(gyro: FloatArray, accel: FloatArray, cfg: ImuConfig,
              rng: np.random.Generator) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Apply biases, white noise and quantisation to a clean IMU stream.

    The normal draws are taken 12 per sample (white gyro, white accel, gyro walk,
    accel walk), so :class:`ImuNoiseStream` fed one sample at a time produces
    exactly the same values.

    Returns:
        (gyro, accel, gyro_bias, accel_bias), each (N, 3); the biases are the
        simulated b[k] of every sample (ground truth for the benchmark).
    """
    stream = ImuNoiseStream(cfg, rng)
    return stream.apply(gyro, accel)


class ImuNoiseStream:
    """The Kalibr noise of one IMU, applied batch by batch (offline) or sample by sample (live).

    Consecutive calls continue the same random sequence and bias walk, so any
    split of a stream into batches gives identical output.
    """

    def __init__(self, cfg: ImuConfig, rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.rng = rng
        self._bias_g: FloatArray | None = None
        self._bias_a: FloatArray | None = None

    def apply(self, gyro: FloatArray, accel: FloatArray
              ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Noisy (gyro, accel) and the biases for (N, 3) clean samples."""
        gyro = np.atleast_2d(gyro)
        accel = np.atleast_2d(accel)
        n = gyro.shape[0]
        dt = 1.0 / self.cfg.rate_hz
        noise = self.cfg.noise
        draws = self.rng.standard_normal((n, 12))
        walk_g = noise.gyroscope_random_walk * np.sqrt(dt) * draws[:, 6:9]
        walk_a = noise.accelerometer_random_walk * np.sqrt(dt) * draws[:, 9:12]
        if self._bias_g is None:           # b[0] is the initial bias: no step before it
            walk_g[0] = 0.0
            walk_a[0] = 0.0
            start_g = np.asarray(self.cfg.initial_gyroscope_bias_rad_s, dtype=float)
            start_a = np.asarray(self.cfg.initial_accelerometer_bias_m_s2, dtype=float)
        else:
            assert self._bias_a is not None
            start_g, start_a = self._bias_g, self._bias_a
        bias_g = start_g + np.cumsum(walk_g, axis=0)
        bias_a = start_a + np.cumsum(walk_a, axis=0)
        if n:
            self._bias_g, self._bias_a = bias_g[-1].copy(), bias_a[-1].copy()
        noisy_g = gyro + bias_g + noise.gyroscope_noise_density / np.sqrt(dt) * draws[:, 0:3]
        noisy_a = accel + bias_a + noise.accelerometer_noise_density / np.sqrt(dt) * draws[:, 3:6]
        return (quantise(noisy_g, self.cfg.gyroscope_resolution_rad_s),
                quantise(noisy_a, self.cfg.accelerometer_resolution_m_s2), bias_g, bias_a)


def white_noise(values: FloatArray, sigma: float, rng: np.random.Generator) -> FloatArray:
    """Add zero-mean Gaussian noise of standard deviation ``sigma``."""
    if sigma <= 0.0:
        return values
    return values + sigma * rng.standard_normal(values.shape)


def vector_noise(clean: FloatArray, rate_hz: float, noise_density: float, random_walk: float,
                 initial_bias: FloatArray, rng: np.random.Generator
                 ) -> tuple[FloatArray, FloatArray]:
    """Kalibr's model on a 3-axis stream: white noise and a random-walk bias.

    sigma_white = density sqrt(rate), bias b[k] = b[k-1] + walk sqrt(dt) n[k] from
    ``initial_bias``; six normal draws per sample (white, walk).

    Returns:
        (noisy, bias), each (N, 3).
    """
    return VectorNoiseStream(rate_hz, noise_density, random_walk, initial_bias, rng).apply(clean)


class VectorNoiseStream:
    """:func:`vector_noise` batch by batch (the live nodes): same draws, same bias walk."""

    def __init__(self, rate_hz: float, noise_density: float, random_walk: float,
                 initial_bias: FloatArray, rng: np.random.Generator) -> None:
        self.rate_hz = rate_hz
        self.noise_density = noise_density
        self.random_walk = random_walk
        self.rng = rng
        self._bias = np.asarray(initial_bias, dtype=float)
        self._started = False

    def apply(self, clean: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Return (noisy, bias) of the next (N, 3) clean samples."""
        n = clean.shape[0]
        draws = self.rng.standard_normal((n, 6))
        steps = self.random_walk * np.sqrt(1.0 / self.rate_hz) * draws[:, 3:6]
        if n and not self._started:         # b[0] is the initial bias: no step before it
            steps[0] = 0.0
            self._started = True
        bias = self._bias + np.cumsum(steps, axis=0)
        if n:
            self._bias = bias[-1].copy()
        return clean + bias + self.noise_density * np.sqrt(self.rate_hz) * draws[:, 0:3], bias
