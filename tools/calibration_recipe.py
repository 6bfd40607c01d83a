#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The textbook OpenCV recipe on calibration sequences, against the exported intrinsics.

What a new user runs on ``uw-dataset calibration-sequence SCENARIO -o OUT``: plain
``cv2.findChessboardCornersSB(grey, (9, 6))`` (no flags) on every ``mav0/cam0`` frame,
then ``cv2.calibrateCamera(..., flags=cv2.CALIB_FIX_K3)``. One markdown row per dataset:
the views found, rms, fx, fy, cx, cy (and each against ``sensor.yaml``), and the detected
corners against the ground truth (the board's corners projected through
``cam0/groundtruth.csv``, as tools/calibration_check.py does).

    python tools/calibration_recipe.py OUT [OUT ...]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'tools'))


def row(out: Path) -> str:
    """Return the markdown row of one dataset."""
    import cv2
    from calibration_check import detections, ground_truth_residuals
    from uw_dataset.config.scenario import load_resolved_scenario
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    from uw_dataset.pipeline.layout import DatasetLayout
    objects, images, size, stamps = detections(out, accuracy=False)
    frames = len((out / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()) - 1
    if len(images) < 3:
        return f'| {out} | {len(images)} of {frames} | too few views to calibrate |'
    exported = np.array(read_opencv_yaml(out / 'mav0' / 'cam0' / 'sensor.yaml')['intrinsics'])
    rms, k, _, _, _ = cv2.calibrateCamera(objects, images, size, None, None,
                                          flags=cv2.CALIB_FIX_K3)
    est = np.array([k[0, 0], k[1, 1], k[0, 2], k[1, 2]])
    camera = load_resolved_scenario(DatasetLayout(out).resolved).vehicles[0].sensors.cameras[0]
    k_exp = np.array([[exported[0], 0, exported[2]], [0, exported[1], exported[3]], [0, 0, 1]])
    res = ground_truth_residuals(out, images, stamps, k_exp, camera)
    cells = ' | '.join(f'{e:.2f} ({100 * (e - x) / x:+.2f} %)' for e, x in zip(est, exported))
    return (f'| {out} | {len(images)} of {frames} | {rms:.3f} | {cells} | '
            f'{float(np.sqrt((res ** 2).sum(axis=1).mean())):.3f} |')


def main() -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('out', type=Path, nargs='+', help='calibration-sequence folders')
    args = parser.parse_args()
    print('| dataset | views | rms (px) | fx | fy | cx | cy | corners vs truth, rms (px) |\n'
          '|---|---|---|---|---|---|---|---|')
    for out in args.out:
        print(row(out), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
