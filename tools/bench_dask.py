# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Overhead of rendering through Dask against the serial worker, per frame.

``python tools/bench_dask.py [--frames 20] [--width 160]``: simulates a short
sequence, builds the default world, and renders it three times: serially
(``uw-dataset render``), on a local Dask cluster of 1 worker and of 2 workers
(``--workers``). Prints wall seconds per frame for each and the Dask overhead
(1 worker against serial, cluster start-up included and excluded).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from uw_dataset.pipeline.layout import DatasetLayout

ROOT = Path(__file__).resolve().parents[1]


def _cli(*args: str) -> float:
    start = time.monotonic()
    subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', *args], check=True)
    return time.monotonic() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--frames', type=int, default=20)
    parser.add_argument('--width', type=int, default=160)
    args = parser.parse_args()
    import yaml
    scenario = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    scenario['sequence'] = {'id': '01', 'duration_s': (args.frames - 1) * 2.0,   # 0.5 Hz
                            'end_at_last_waypoint': False}
    scenario['sensors']['cameras'][0]['resolution'] = [args.width, args.width * 9 // 16]
    with tempfile.TemporaryDirectory(prefix='uw_bench_dask_') as tmp:
        root = Path(tmp)
        (root / 's.yaml').write_text(yaml.safe_dump(scenario))
        _cli('scene', str(root / 's.yaml'), '-o', str(root / 'world'))
        rows = {}
        for name, extra in (('serial', []), ('dask, 1 worker', ['--workers', '1']),
                            ('dask, 2 workers', ['--workers', '2'])):
            out = root / name.replace(' ', '').replace(',', '_')
            _cli('simulate', str(root / 's.yaml'), '-o', str(out))
            layout = DatasetLayout(out)
            layout.scene.symlink_to(DatasetLayout(root / 'world').scene)
            wall = _cli('render', str(out), '--preset', 'fast', '--samples', '8', *extra)
            manifest = layout.manifest
            inner = json.loads(manifest.read_text())['wall_s'] if manifest.exists() else None
            frames = len(list(layout.frames_raw.rglob('*.done.json')))
            rows[name] = (wall, inner, frames)
            print(f'{name}: {wall:.1f} s for {frames} frames', flush=True)
    base = rows['serial'][0] / rows['serial'][2]
    print('\n| run | s / frame (whole command) | s / frame (render loop) |')
    print('|---|---|---|')
    for name, (wall, inner, frames) in rows.items():
        loop = f'{inner / frames:.2f}' if inner else '–'
        print(f'| {name} | {wall / frames:.2f} | {loop} |')
    one = rows['dask, 1 worker']
    print(f'\nDask overhead, 1 worker vs serial: {100 * (one[0] / one[2] / base - 1):+.1f} % of '
          f'the per-frame time (cluster start-up included), '
          f'{100 * (one[1] / one[2] / base - 1):+.1f} % (render loop only)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
