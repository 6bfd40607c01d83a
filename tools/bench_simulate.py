#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark ``uw-dataset simulate``: real-time factor and peak memory.

A 600 s scenario at sim_hz 1000 (600 001 samples): the demo lap flown five
times, the vehicle never stopping early. Prints the time of each phase measured
in-process (with the numba cache warm): simulation, sensor synthesis, writing
every file; then the whole command line in a fresh subprocess (imports, JIT
cache load, everything written) with its peak RSS.

Usage: python tools/bench_simulate.py [--duration-s 600] [--sim-hz 1000] [--model fossen]
(--model fossen: the BlueROV2 Heavy Fossen vehicle instead of the demo's seawater sphere)
"""
from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from uw_dataset.pipeline.layout import DatasetLayout

ROOT = Path(__file__).resolve().parents[1]


def bench_scenario(duration_s: float, sim_hz: int, model: str = 'thesis') -> dict:
    """Return the demo lap repeated five times, ending only at ``duration_s``."""
    demo = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    if model == 'fossen':
        demo['vehicle'] = {'model': 'fossen', 'preset': 'bluerov2_heavy'}
        demo['controller'] = {'preset': 'bluerov2_heavy'}
    lap = demo['waypoints']['poses']
    poses = [lap[0]]
    for n in range(5):
        for item in lap[1:]:
            pose = list(item['pose'] if isinstance(item, dict) else item)
            pose[5] += 2 * 3.141592653589793 * n       # total CCW yaw keeps growing
            poses.append({'pose': pose, 'threshold': 0.5})
    demo['waypoints']['poses'] = poses
    demo['sequence'] = {'id': 'bm', 'duration_s': duration_s, 'end_at_last_waypoint': False}
    demo['rates']['sim_hz'] = sim_hz
    return demo


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration-s', type=float, default=600.0)
    parser.add_argument('--sim-hz', type=int, default=1000)
    parser.add_argument('--model', choices=('thesis', 'fossen'), default='thesis')
    args = parser.parse_args()

    from uw_dataset.config.scenario import parse_scenario
    from uw_dataset.core.dataset import synthesize_vehicle
    from uw_dataset.core.simulate import build_system, simulate, simulate_all
    from uw_dataset.pipeline.dataset_writer import write_dataset

    data = bench_scenario(args.duration_s, args.sim_hz, args.model)
    t0 = time.perf_counter()
    scenario = parse_scenario(data, 'bench')
    system = build_system(scenario)
    t_build = time.perf_counter() - t0
    warm = parse_scenario({**data, 'sequence': {'id': 'bm', 'duration_s': 1.0}})
    with tempfile.TemporaryDirectory() as tmp:   # compile / load every numba kernel once
        write_dataset(Path(tmp), warm, [synthesize_vehicle(warm, warm.vehicles[0],
                                                           simulate_all(warm)[0])])
    t0 = time.perf_counter()
    traj = simulate(scenario, system=system)
    t_sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    vehicle = synthesize_vehicle(scenario, scenario.vehicles[0], traj)
    t_sensors = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        write_dataset(Path(tmp), scenario, [vehicle])
        t_write = time.perf_counter() - t0
        sizes = {p.name: p.stat().st_size for p in Path(tmp).rglob('*') if p.is_file()}
        total_mb = sum(sizes.values()) / 1e6
        traj_mb = sizes[DatasetLayout(Path(tmp)).trajectory('0').name] / 1e6
    n = traj.stamps_ns.size
    print(f'scenario ({args.model} model): {args.duration_s:g} s at {args.sim_hz} Hz, '
          f'{n} samples, '
          f'{len(traj.events)} handovers')
    print(f'  build plant + LQR      {t_build * 1e3:8.1f} ms')
    print(f'  closed-loop simulation {t_sim * 1e3:8.1f} ms  '
          f'({t_sim / n * 1e9:.0f} ns/step, {args.duration_s / t_sim:.0f}x real time)')
    print(f'  sensor synthesis       {t_sensors * 1e3:8.1f} ms  (IMU clean + noisy, pressure, '
          'camera poses)')
    print(f'  write all files        {t_write * 1e3:8.1f} ms  ({total_mb:.0f} MB, of which '
          f'trajectory.csv {traj_mb:.0f} MB)')
    core = t_sim + t_sensors
    print(f'  simulation + sensors   {core * 1e3:8.1f} ms  ({args.duration_s / core:.0f}x real '
          'time)')
    rss_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f'  in-process peak RSS    {rss_mib:8.0f} MiB')

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / 'bench.yaml'
        path.write_text(yaml.safe_dump(data))
        t0 = time.perf_counter()
        subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'simulate',
                        str(path), '-o', str(Path(tmp) / 'out')], check=True)
        wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f'command line (fresh process, end to end): {wall:.2f} s, '
          f'{args.duration_s / wall:.0f}x real time, peak RSS {peak:.0f} MiB')
    return 0


if __name__ == '__main__':
    sys.exit(main())
