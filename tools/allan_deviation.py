#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Allan deviation of the simulated IMU at rest: recover the configured noise.

Simulates a vehicle holding still for --hours (default 8 h) with the ADIS16448
profile through the normal pipeline (simulate, then sensor synthesis with the
scenario seed), subtracts the clean stream, computes the overlapping Allan
deviation per axis and fits sigma^2(tau) = N^2 / tau + K^2 tau / 3 to recover
the noise density N and the random walk K. Prints configured vs recovered
values and the relative errors.

Usage: python tools/allan_deviation.py [--hours 8] [--seed 1]
"""
from __future__ import annotations

import argparse
import sys

import numpy as np


def allan_deviation(values: np.ndarray, dt: float,
                    taus_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Overlapping Allan deviation of a rate signal at the given cluster times."""
    theta = np.concatenate([[0.0], np.cumsum(values) * dt])
    n = values.size
    out_tau, out_dev = [], []
    for m in np.unique(np.round(taus_s / dt).astype(int)):
        if m < 1 or 2 * m >= n:
            continue
        diff = theta[2 * m:] - 2.0 * theta[m:-m] + theta[:-2 * m]
        tau = m * dt
        out_tau.append(tau)
        out_dev.append(np.sqrt(np.mean(diff ** 2) / (2.0 * tau ** 2)))
    return np.array(out_tau), np.array(out_dev)


def fit_white_and_walk(tau: np.ndarray, dev: np.ndarray) -> tuple[float, float]:
    """Weighted least-squares fit of sigma^2 = N^2 / tau + K^2 tau / 3.

    Each point is weighted by the inverse of its expected standard error: the
    relative error of an overlapping Allan variance grows like sqrt(tau / T).
    """
    var = dev ** 2
    weight = 1.0 / (var * np.sqrt(tau))
    design = np.column_stack([1.0 / tau, tau / 3.0]) * weight[:, None]
    coef, *_ = np.linalg.lstsq(design, var * weight, rcond=None)
    return float(np.sqrt(max(coef[0], 0.0))), float(np.sqrt(max(coef[1], 0.0)))


def main() -> int:
    """Run the experiment and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--hours', type=float, default=8.0)
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args()

    from uw_dataset.config.scenario import parse_scenario
    from uw_dataset.core.dataset import synthesize_vehicle
    from uw_dataset.core.simulate import simulate_all

    duration = args.hours * 3600.0
    scenario = parse_scenario({
        'sequence': {'id': 'al', 'duration_s': duration, 'end_at_last_waypoint': False},
        'rates': {'sim_hz': 200, 'imu_hz': 200, 'camera_hz': 1},
        'waypoints': {'handover': 'hard', 'threshold': 0.0,
                      'poses': [[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1e-12]]},
        'sensors': {'imu': [{'noise': 'adis16448'}]},
        'seed': args.seed,
    }, 'allan')
    traj = simulate_all(scenario)[0]
    imu = synthesize_vehicle(scenario, scenario.vehicles[0], traj).imus[0]
    dt = 1.0 / imu.config.rate_hz
    taus = np.logspace(np.log10(dt), np.log10(duration / 10.0), 60)
    noise = imu.config.noise
    print(f'{duration / 3600:g} h at rest, {imu.gyro.shape[0]} samples at '
          f'{imu.config.rate_hz:g} Hz, seed {args.seed}, profile {noise.profile}')
    print('| sensor | axis | N configured | N recovered | error | K configured | K recovered '
          '| error |')
    print('|---|---|---|---|---|---|---|---|')
    worst = 0.0
    for label, noisy, clean, n_cfg, k_cfg in (
            ('gyro', imu.gyro, imu.gyro_clean, noise.gyroscope_noise_density,
             noise.gyroscope_random_walk),
            ('accel', imu.accel, imu.accel_clean, noise.accelerometer_noise_density,
             noise.accelerometer_random_walk)):
        for axis in range(3):
            tau, dev = allan_deviation(noisy[:, axis] - clean[:, axis], dt, taus)
            n_fit, k_fit = fit_white_and_walk(tau, dev)
            e_n = n_fit / n_cfg - 1.0
            e_k = k_fit / k_cfg - 1.0
            worst = max(worst, abs(e_n), abs(e_k))
            print(f'| {label} | {"xyz"[axis]} | {n_cfg:.4e} | {n_fit:.4e} | {e_n:+.1%} '
                  f'| {k_cfg:.4e} | {k_fit:.4e} | {e_k:+.1%} |')
    print(f'largest relative error: {worst:.1%}')
    return 0 if worst <= 0.10 else 1


if __name__ == '__main__':
    sys.exit(main())
