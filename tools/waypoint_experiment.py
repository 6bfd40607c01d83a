#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Thesis eq. (2.24) / fig. 2.11: single against double waypoints, and hard vs soft.

Prints, for config/waypoints_single.yaml and config/waypoints_double.yaml, how
close the vehicle comes to eta_1 ... eta_3 and the peak s_z (the state the
thesis quotes: 0.85 single, 0.95 double); then, on config/demo.yaml, the largest
sample-to-sample change of the accelerations for soft and hard handover.

Usage: python tools/waypoint_experiment.py
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TARGETS = np.array([[1, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 1], [0, 1, 1, 1, 0, 1]], dtype=float)


def main() -> int:
    """Run the experiments and print a Markdown table."""
    from uw_dataset.config.scenario import load_scenario, parse_scenario, scenario_to_dict
    from uw_dataset.core.metrics import closest_approach, max_step_change
    from uw_dataset.core.simulate import simulate

    print('| variant | closest to eta_1 | eta_2 | eta_3 | peak s_z | sequence length |')
    print('|---|---|---|---|---|---|')
    for name in ('single', 'double'):
        traj = simulate(load_scenario(ROOT / 'config' / f'waypoints_{name}.yaml'))
        dists = [closest_approach(traj.pose, t) for t in TARGETS]
        print(f'| {name} | ' + ' | '.join(f'{d:.3f}' for d in dists)
              + f' | {traj.pose[:, 2].max():.3f} m | {traj.stamps_ns[-1] / 1e9:.1f} s |')
    print()
    print('| demo.yaml handover | max step of s_dd (all) | after t = 1 s | max step of theta_dd |')
    print('|---|---|---|---|')
    data = scenario_to_dict(load_scenario(ROOT / 'config' / 'demo.yaml'))
    for mode in ('soft', 'hard'):
        data['vehicles'][0]['waypoints']['handover'] = mode
        data['vehicles'][0]['waypoints']['distance_condition'] = mode == 'soft'
        traj = simulate(parse_scenario(data))
        k1 = traj.sim_hz
        print(f'| {mode} | {max_step_change(traj.accel[:, :3]).max():.2e} m/s^2 '
              f'| {max_step_change(traj.accel[k1:, :3]).max():.2e} m/s^2 '
              f'| {max_step_change(traj.accel[:, 3:]).max():.2e} rad/s^2 |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
