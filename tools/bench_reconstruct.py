# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark ``uw-dataset reconstruct``: time, memory and the spread over COLMAP seeds.

    python tools/bench_reconstruct.py OUT [--seeds 5] [--images B]
    python tools/bench_reconstruct.py OUT --render [--resolution 640 360] [--duration-s 10]

With ``--render`` OUT is first generated from the bundled survey (config/survey.yaml)
at the given resolution, its pass stretched to ``--duration-s`` at 0.8 m/s (10 s:
51 frames at 5 Hz), with ``--preset fast --samples 4``. Each seed runs in a fresh
process; the table gives its wall time, peak memory and the scores. The issue's
target: 50 frames of 640x360 in at most 2 minutes on the 2-core development machine.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def _render(out: Path, resolution: list[int], duration_s: float) -> None:
    doc = yaml.safe_load((ROOT / 'config' / 'survey.yaml').read_text())
    doc['sequence']['duration_s'] = duration_s
    half = 0.4 * duration_s                       # 0.8 m/s over the pass
    for pose, y in zip(doc['waypoints']['poses'], (-half, half)):
        pose[1] = y
    doc['sensors']['cameras'][0]['resolution'] = resolution
    with tempfile.TemporaryDirectory(prefix='uw_bench_reconstruct_') as tmp:
        scenario = Path(tmp) / 'survey.yaml'
        scenario.write_text(yaml.safe_dump(doc))
        started = time.perf_counter()
        subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'generate',
                        str(scenario), '-o', str(out), '--overwrite', '--preset', 'fast',
                        '--samples', '4'], check=True)
        print(f'rendered {out} in {time.perf_counter() - started:.0f} s')


def _row(seed: int, seconds: float, peak_mib: float, r: dict) -> str:
    cells = [str(seed), f'{seconds:.1f}', f'{peak_mib:.0f}', f'{r["registered"]}/{r["images"]}']
    if 'camera_ate' in r:
        surface = r.get('surface') or {}
        cells += [f'{100 * r["camera_ate"]["rmse_of_extent"]:.2f}',
                  f'{r["rotation_error_deg"]["median"]:.3f}', str(r['points']),
                  f'{100 * surface.get("point_to_mesh_median_m", float("nan")):.2f}']
    return '| ' + ' | '.join(cells) + ' |'


def main() -> int:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('out', type=Path)
    parser.add_argument('--seeds', type=int, default=5)
    parser.add_argument('--images', default='B')
    parser.add_argument('--render', action='store_true')
    parser.add_argument('--resolution', type=int, nargs=2, default=[640, 360])
    parser.add_argument('--duration-s', type=float, default=10.0)
    args = parser.parse_args()
    if args.render:
        _render(args.out, args.resolution, args.duration_s)
    from uw_dataset.pipeline.layout import DatasetLayout
    record_path = DatasetLayout(args.out).reconstruction(f'cam0_{args.images}')
    print('| seed | wall s | peak MiB | registered | ATE % of path | rotation median deg '
          '| points | point-to-mesh median cm |\n|---|---|---|---|---|---|---|---|')
    for seed in range(args.seeds):
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        started = time.perf_counter()
        subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'reconstruct',
                        str(args.out), '--images', args.images, '--seed', str(seed)],
                       check=True)
        seconds = time.perf_counter() - started
        peak = max(before, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss) / 1024
        record = json.loads(record_path.with_suffix('.json').read_text())
        print(_row(seed, seconds, peak, record), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
