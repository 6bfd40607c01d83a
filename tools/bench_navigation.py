#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark the DVL and the altimeter: casting and writing a 10-minute sequence.

The demo lap flown five times (600 s at 1 kHz, tools/bench_simulate.py's scenario) with
a DVL at 8 Hz and an altimeter at 10 Hz over the default world. Simulates once (the scene
is built with Blender, not timed), then times the acoustic step alone: every beam of every
ping cast with Embree against OUT/scene/scene.ply, the clean and the noisy streams, all
folders written.

Usage: python tools/bench_navigation.py [--duration-s 600] [--dvl-hz 8] [--altimeter-hz 10]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_simulate import bench_scenario  # noqa: E402 (a sibling tool)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration-s', type=float, default=600.0)
    parser.add_argument('--dvl-hz', type=float, default=8.0)
    parser.add_argument('--altimeter-hz', type=float, default=10.0)
    args = parser.parse_args()

    from uw_dataset.cli.main import main as cli
    from uw_dataset.config.scenario import load_resolved_scenario
    from uw_dataset.core.dataset import synthesize_vehicle
    from uw_dataset.core.simulate import simulate_all
    from uw_dataset.pipeline.layout import DatasetLayout
    from uw_dataset.pipeline.navigation import write_acoustic

    data = bench_scenario(args.duration_s, 1000)
    data['sensors']['dvl'] = [{'rate_hz': args.dvl_hz, 'velocity_noise_fraction': 0.005,
                               'velocity_noise_m_s': 0.001}]
    data['sensors']['altimeter'] = [{'rate_hz': args.altimeter_hz}]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / 'bench.yaml'
        path.write_text(yaml.safe_dump(data))
        out = Path(tmp) / 'out'
        t0 = time.perf_counter()
        assert cli(['-q', 'simulate', str(path), '-o', str(out)]) == 0
        t_all = time.perf_counter() - t0
        scenario = load_resolved_scenario(DatasetLayout(out).resolved)
        traj = simulate_all(scenario)[0]              # the same trajectory, in memory
        vehicles = [synthesize_vehicle(scenario, scenario.vehicles[0], traj)]
        t0 = time.perf_counter()
        folders = write_acoustic(out, scenario, vehicles)
        t_nav = time.perf_counter() - t0
    pings = int(args.duration_s * args.dvl_hz) + 1
    echoes = int(args.duration_s * args.altimeter_hz) + 1
    print(f'{args.duration_s:g} s: DVL {pings} pings x 4 beams, altimeter {echoes} echoes, '
          f'clean + noisy ({len(folders)} folders)')
    print(f'  acoustic step (cast + write)  {t_nav:7.2f} s')
    print(f'  whole simulate (incl. the scene build) {t_all:7.2f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
