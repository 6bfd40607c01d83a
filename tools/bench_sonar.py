#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark the forward-looking sonar: pings per second at 512 beams x 1000 bins.

The demo scenario with one sonar (defaults: 130 x 20 degrees, 512 beams, 1000 bins, 24
elevation rays per beam, 20 m) over the default world (procedural terrain, pipeline;
the scene is built with Blender first, not timed). Times the ping computation alone
(cast + image + truth + noise) and the whole step with its files.

Usage: python tools/bench_sonar.py [--pings 100]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--pings', type=int, default=100)
    args = parser.parse_args()

    from uw_dataset.cli.main import main as cli
    from uw_dataset.config.scenario import load_resolved_scenario
    from uw_dataset.core.sensors import body_kinematics, sensor_motion
    from uw_dataset.core.sonar import sonar_image, sonar_rays
    from uw_dataset.io.trajectory_csv import read_trajectory
    from uw_dataset.pipeline.layout import DatasetLayout
    from uw_dataset.pipeline.navigation import SceneMesh
    from uw_dataset.pipeline.scene import ensure_scene
    from uw_dataset.pipeline.sonar import ping_rng

    demo = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    demo['sensors']['sonar'] = [{'rate_hz': 10}]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / 'sonar.yaml'
        path.write_text(yaml.safe_dump(demo))
        out = Path(tmp) / 'out'
        assert cli(['-q', 'simulate', str(path), '-o', str(out)]) == 0
        layout = DatasetLayout(out)
        scenario = load_resolved_scenario(layout.resolved)
        ensure_scene(scenario, out, None)
        cfg = scenario.vehicles[0].sensors.sonars[0]
        stamps, data = read_trajectory(layout.trajectory('0'))
        motion = sensor_motion(body_kinematics(stamps, data, 100), cfg.mount)
        scene = SceneMesh(layout)
        normals = np.asarray(scene.mesh.face_normals)
        strength = scene.face_strength(dict(cfg.reflectivity))
        rays = sonar_rays(cfg)
        n = min(args.pings, len(motion.stamps_ns))
        t0 = time.perf_counter()
        for k in range(n):
            sonar_image(cfg, motion.rotation[k], motion.position_m[k], scene.hits, normals,
                        strength, ping_rng(scenario.seed, '0', cfg.name, k), rays)
        t_ping = (time.perf_counter() - t0) / n
        t0 = time.perf_counter()
        assert cli(['-q', 'sonar', str(out)]) == 0
        t_step = time.perf_counter() - t0
        total = len(motion.stamps_ns)
    print(f'sonar {cfg.beams} beams x {cfg.bins} bins, {cfg.elevation_rays} rays per beam '
          f'({cfg.beams * cfg.elevation_rays} rays per ping), {len(scene.mesh.faces)} faces')
    print(f'  ping computation   {t_ping * 1e3:7.1f} ms  ({1 / t_ping:.1f} pings/s, {n} pings)')
    print(f'  whole step, files  {t_step:7.2f} s for {total} pings '
          f'({total / t_step:.1f} pings/s, incl. loading the mesh)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
