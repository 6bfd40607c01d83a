#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""OpenCV ``calibrateCamera`` on our rendered checkerboard sequence, against our intrinsics.

Runs ``uw-dataset calibration-sequence`` on a one-camera scenario (``--width`` x 9/16,
the default optics, thesis water and lamps), detects the 9 x 6 board in every frame
(``findChessboardCornersSB`` with ``CALIB_CB_ACCURACY``), calibrates with three
distortion models and prints each estimate of fx, fy, cx, cy against the exported
``sensor.yaml`` intrinsics, and the detected corners against the ground truth
(the board corners of ``scene/checkerboard_board.csv`` projected through
``cam0/groundtruth.csv``). With ``--port flat|dome`` the camera looks through a housing
port (config/camera_port.py): the ground truth is then the projection through the port's
exact rays (core/port.py), and the focal lengths are also given as ratios to the
camera's own (in air) and to the exported underwater best fit.

    python tools/calibration_check.py [--width 320] [--rate-hz 0.5] [--samples 8]
                                      [--port flat|dome] [--lens-mm 3.4] [--f-stop 1.7]
                                      [--subpix]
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
sys.path.insert(0, str(ROOT))

MODELS = ('k1 k2 p1 p2 k3', 'k1 k2', 'none (pinhole)')


def _flags(name: str) -> int:
    import cv2
    return {'k1 k2 p1 p2 k3': 0,
            'k1 k2': cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3,
            'none (pinhole)': cv2.CALIB_FIX_K1 | cv2.CALIB_FIX_K2 | cv2.CALIB_FIX_K3
            | cv2.CALIB_ZERO_TANGENT_DIST}[name]


def detections(out: Path, subpix: bool = False, accuracy: bool = True
               ) -> tuple[list, list, tuple[int, int], list]:
    """Return object and image points, image size and stamps of the frames with the board.

    ``subpix``: refine the corners with ``cornerSubPix`` (3 x 3 window) as well;
    ``accuracy``: ``findChessboardCornersSB`` with ``CALIB_CB_ACCURACY`` (else no flags).
    """
    import cv2
    from uw_dataset.pipeline.layout import DatasetLayout
    square = yaml.safe_load(DatasetLayout(out).calibration_target('0').read_text())[
        'rowSpacingMeters']
    grid = np.zeros((54, 3), np.float32)
    grid[:, :2] = np.mgrid[0:9, 0:6].T.reshape(-1, 2) * square
    objects, images, stamps, size = [], [], [], (0, 0)
    for line in (out / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()[1:]:
        stamp, name = line.split(',')
        grey = cv2.imread(str(out / 'mav0' / 'cam0' / 'data' / name), cv2.IMREAD_GRAYSCALE)
        size = grey.shape[::-1]
        found, corners = cv2.findChessboardCornersSB(
            grey, (9, 6), flags=cv2.CALIB_CB_ACCURACY if accuracy else 0)
        if found and subpix:
            corners = cv2.cornerSubPix(grey, corners, (3, 3), (-1, -1), (
                cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-4))
        if found:
            objects.append(grid)
            images.append(corners)
            stamps.append(int(stamp))
    return objects, images, size, stamps


def true_corners(out: Path, images: list, stamps: list, k: np.ndarray, camera=None
                 ) -> tuple[list, list]:
    """Return the board points and the ground-truth corners matched to each detection.

    Each detected corner's nearest ground-truth projection (the board corners of
    ``scene/checkerboard_board.csv`` through ``cam0/groundtruth.csv``); ``camera`` (a
    CameraConfig with a port): projected through its port's rays instead of the
    pinhole ``k``.
    """
    from uw_dataset.io.euroc import read_camera_ground_truth
    from uw_dataset.pipeline.layout import DatasetLayout
    gt_stamps, gt_rotation, gt_position = read_camera_ground_truth(out / 'mav0' / 'cam0')
    table = np.loadtxt(DatasetLayout(out).checkerboard('board'), delimiter=',', skiprows=1)
    world, board = table[:, 1:4], np.column_stack([table[:, 4:6], np.zeros(len(table))])
    rows = {int(s): k for k, s in enumerate(gt_stamps)}
    objects, truths = [], []
    for corners, stamp in zip(images, stamps):
        k_row = rows[stamp]
        optical = (world - gt_position[k_row]) @ gt_rotation[k_row]
        if camera is not None and camera.port is not None:
            from uw_dataset.core.port import project
            uv = project(camera.port, camera.intrinsics, optical)
        else:
            uv = ((optical / optical[:, 2:3]) @ k.T)[:, :2]
        nearest = [int(np.argmin(np.linalg.norm(uv - p, axis=1))) for p in corners[:, 0]]
        objects.append(board[nearest].astype(np.float32))
        truths.append(uv[nearest].astype(np.float32))
    return objects, truths


def ground_truth_residuals(out: Path, images: list, stamps: list, k: np.ndarray,
                           camera=None) -> np.ndarray:
    """Return detected minus ground-truth corners (px) of every detected frame."""
    _, truths = true_corners(out, images, stamps, k, camera)
    return np.vstack([found[:, 0] - truth for found, truth in zip(images, truths)])


def _port_ratios(camera, out: Path, fits: list) -> None:
    """Print each calibrated focal length over the camera's own, and the exported best fit."""
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    doc = read_opencv_yaml(out / 'mav0' / 'cam0' / 'sensor.yaml')
    best = doc['underwater_intrinsics']
    ratio = camera.port.water_ior / 1.0
    print(f'\n{camera.port.type} port: water/air index ratio {ratio:.4f}; exported underwater '
          f'best fit fx {best[0]:.2f}, k {doc["underwater_distortion_coefficients"]}')
    print('| model | fx / fx_air | against the index ratio | fx / best fit | k1 k2 |\n'
          '|---|---|---|---|---|')
    for name, est, dist in fits:
        scale = est[0] / camera.intrinsics[0]
        print(f'| {name} | {scale:.4f} | {100 * (scale / ratio - 1):+.2f} % | '
              f'{100 * (est[0] / best[0] - 1):+.2f} % | {dist[0]:.4f} {dist[1]:.4f} |')


def main() -> int:
    """Generate, detect, calibrate, print."""
    import cv2
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--width', type=int, default=320)
    parser.add_argument('--rate-hz', type=float, default=0.5)
    parser.add_argument('--samples', type=int, default=8)
    parser.add_argument('--keep', type=Path, help='work in this folder (kept)')
    parser.add_argument('--port', choices=('flat', 'dome'), help='a housing port of that '
                        'type (the defaults of config/camera_port.py)')
    parser.add_argument('--subpix', action='store_true', help='refine the corners with '
                        'cornerSubPix (3 x 3) after findChessboardCornersSB')
    parser.add_argument('--f-stop', type=float, help='the camera\'s aperture (default: the '
                        'preset\'s f/1.7, focused at 2 m: depth of field)')
    parser.add_argument('--lens-mm', type=float, help='the camera\'s lens (default: the '
                        'eely500 preset\'s 3.4 mm, 88 deg wide)')
    args = parser.parse_args()
    from uw_dataset.cli.main import main as cli
    work = args.keep or Path(tempfile.mkdtemp(prefix='uw_calibration_'))
    work.mkdir(parents=True, exist_ok=True)
    (work / 's.yaml').write_text(yaml.safe_dump({
        'sequence': {'id': '01', 'duration_s': 5},
        'waypoints': {'poses': [[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]]},
        'sensors': {'cameras': [{'resolution': [args.width, args.width * 9 // 16],
                                 **({'port': {'type': args.port}} if args.port else {}),
                                 **({'lens_mm': args.lens_mm} if args.lens_mm else {}),
                                 **({'f_stop': args.f_stop} if args.f_stop else {})}]}}))
    out = work / 'out'
    start = time.monotonic()
    from uw_dataset.pipeline.layout import DatasetLayout
    if not DatasetLayout(out).calibration_target('0').exists():
        assert cli(['-q', 'calibration-sequence', str(work / 's.yaml'), '-o', str(out),
                    '--rate-hz', str(args.rate_hz), '--samples', str(args.samples)]) == 0
    seconds = time.monotonic() - start
    objects, images, size, stamps = detections(out, args.subpix)
    doc = cv2.FileStorage(str(out / 'mav0' / 'cam0' / 'sensor.yaml'), cv2.FILE_STORAGE_READ)
    node = doc.getNode('intrinsics')
    exported = np.array([node.at(i).real() for i in range(4)])
    frames = len((out / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()) - 1
    print(f'{args.width}x{size[1]}: board found in {len(images)} of {frames} frames '
          f'(sequence {seconds:.0f} s, {work})')
    print('| model | rms (px) | fx | fy | cx | cy |\n|---|---|---|---|---|---|')
    print(f'| exported | - | {exported[0]:.2f} | {exported[1]:.2f} | {exported[2]:.2f} | '
          f'{exported[3]:.2f} |')
    from uw_dataset.config.scenario import load_resolved_scenario
    camera = load_resolved_scenario(DatasetLayout(out).resolved).vehicles[0].sensors.cameras[0]
    fits = []
    for name in MODELS:
        rms, k, dist, _, _ = cv2.calibrateCamera(objects, images, size, None, None,
                                                 flags=_flags(name))
        est = np.array([k[0, 0], k[1, 1], k[0, 2], k[1, 2]])
        fits.append((name, est, dist.ravel()))
        rel = 100 * (est - exported) / exported
        print(f'| {name} | {rms:.3f} | ' + ' | '.join(
            f'{e:.2f} ({r:+.2f} %)' for e, r in zip(est, rel)) + ' |')
    if camera.port is not None:
        _port_ratios(camera, out, fits)
    k = np.array([[exported[0], 0, exported[2]], [0, exported[1], exported[3]], [0, 0, 1]])
    res = ground_truth_residuals(out, images, stamps, k, camera)
    mean = ', '.join(f'{m:+.3f}' for m in res.mean(axis=0))
    print(f'detected - ground-truth corners: mean ({mean}) px, '
          f'rms {float(np.sqrt((res ** 2).sum(axis=1).mean())):.3f} px ({len(res)} corners)')
    board, truths = true_corners(out, images, stamps, k, camera)
    _, k_true, _, _, _ = cv2.calibrateCamera(board, truths, size, None, None,
                                             flags=_flags('k1 k2'))
    print(f'the same frames\' ground-truth corners, k1 k2: fx {k_true[0, 0]:.2f} '
          f'({k_true[0, 0] / camera.intrinsics[0]:.4f} x the camera\'s own): what the views '
          'give with perfect corners')
    return 0


if __name__ == '__main__':
    sys.exit(main())
