# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Benchmark ``uw-dataset evaluate``: a 10-minute, 200 Hz trajectory scored end to end.

    python tools/bench_evaluate.py [--duration-s 600]

Simulates the demo survey held for ``--duration-s`` (ground truth at 200 Hz), writes a
noisy, moved copy of it as a TUM estimate and times ``uw-dataset evaluate`` in a fresh
process (SE(3) alignment, ATE, RPE per metre and per second, the plot). The issue's
target: at most 5 s on the 2-core development machine.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration-s', type=float, default=600.0)
    args = parser.parse_args()
    from uw_dataset.base.rotations import quaternions_wxyz_matrices
    from uw_dataset.io.euroc import GROUND_TRUTH_FOLDER, GT_HEADER, read_stamped_table
    from uw_dataset.io.tum import write_tum
    from uw_dataset.pipeline.layout import DatasetLayout
    with tempfile.TemporaryDirectory(prefix='uw_bench_evaluate_') as tmp:
        doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
        doc['sequence'].update(duration_s=args.duration_s, end_at_last_waypoint=False)
        doc['sensors']['cameras'] = []
        scenario = Path(tmp) / 'long.yaml'
        scenario.write_text(yaml.safe_dump(doc))
        out = Path(tmp) / 'out'
        subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'simulate',
                        str(scenario), '-o', str(out), '--no-progress'], check=True)
        stamps, gt = read_stamped_table(
            DatasetLayout(out).mav('0') / GROUND_TRUTH_FOLDER / 'data.csv', GT_HEADER)
        noise = np.random.default_rng(1).normal(0.0, 0.05, (len(gt), 3))
        estimate = Path(tmp) / 'estimate.tum'
        write_tum(estimate, stamps, quaternions_wxyz_matrices(gt[:, 4:8]),
                  gt[:, 1:4] + noise + [1.0, 2.0, 0.5])
        start = time.perf_counter()
        subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'evaluate', str(out),
                        '--estimate', str(estimate)], check=True)
        wall = time.perf_counter() - start
        record = yaml.safe_load(DatasetLayout(out).evaluation('estimate').read_text())
    print(f'{len(gt)} poses ({args.duration_s:g} s at 200 Hz): evaluate in {wall:.2f} s '
          f'(fresh process, imports included); ATE rmse {record["ate"]["rmse_m"]:.4f} m '
          f'(injected 0.05 m per axis = {0.05 * np.sqrt(3):.4f} m)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
