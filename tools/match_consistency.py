# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The share of SIFT matches between two frames that follow the scene (by the ground truth).

    python tools/match_consistency.py OUT [--images A|B] [--gap 2] [--tolerance-px 2]
                                          [--camera cam0] [--vehicle 0]

For frames i and i + gap of a rendered dataset: OpenCV SIFT on both images (the A
images ``mav<id>/<cam>/data``, or the uniformly lit B ``<cam>_uniform/data``), ratio-test
matches (0.8, mutual), and for each match the point of frame i's keypoint lifted with its
ground-truth z-depth (``<cam>_depth``, KITTI uint16) and moved by the true camera poses
(``<cam>/groundtruth.csv``) into frame i + gap. A match *follows the scene* when the
matched keypoint lies within ``--tolerance-px`` of where the scene point went; what does
not is a lamp-cast shadow edge, a highlight or backscatter that moved with the vehicle, or
a plain mismatch. A pinhole camera without distortion is assumed (the survey's).

Prints one line per pair and the median share, keypoints and matches; ``--json`` one record.
Reads only files (no COLMAP), so it runs anywhere the dataset is.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

from uw_dataset.io.euroc import read_camera_ground_truth
from uw_dataset.io.opencv_yaml import read_opencv_yaml
from uw_dataset.pipeline.layout import DatasetLayout

_RATIO = 0.8


def _intrinsics(folder: Path) -> np.ndarray:
    doc = read_opencv_yaml(folder / 'sensor.yaml')
    if any(abs(float(c)) > 0 for c in doc.get('distortion_coefficients', [])):
        raise SystemExit(f'{folder}: a distorted lens; this check assumes a pinhole')
    fu, fv, cu, cv = (float(v) for v in doc['intrinsics'])
    return np.array([[fu, 0.0, cu], [0.0, fv, cv], [0.0, 0.0, 1.0]])


def _features(path: Path, sift) -> tuple[np.ndarray, np.ndarray]:
    gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if gray is None:
        raise SystemExit(f'{path}: cannot read image')
    keypoints, descriptors = sift.detectAndCompute(gray, None)
    points = np.array([k.pt for k in keypoints], dtype=float).reshape(-1, 2)
    return points, descriptors if descriptors is not None else np.zeros((0, 128), np.float32)


def _matches(d1: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """Mutual ratio-test matches as (index in 1, index in 2) rows."""
    if len(d1) < 2 or len(d2) < 2:
        return np.zeros((0, 2), int)
    matcher = cv2.BFMatcher(cv2.NORM_L2)
    forward = {m.queryIdx: m.trainIdx for m, n in matcher.knnMatch(d1, d2, k=2)
               if m.distance < _RATIO * n.distance}
    backward = {m.queryIdx: m.trainIdx for m, n in matcher.knnMatch(d2, d1, k=2)
                if m.distance < _RATIO * n.distance}
    pairs = [(a, b) for a, b in forward.items() if backward.get(b) == a]
    return np.array(pairs, dtype=int).reshape(-1, 2)


def _moved(points: np.ndarray, depth_m: np.ndarray, k: np.ndarray, pose_1: tuple,
           pose_2: tuple) -> np.ndarray:
    """Pixel in frame 2 of frame 1's pixels lifted by their depth (NaN where no depth)."""
    (r1, t1), (r2, t2) = pose_1, pose_2
    cols = np.clip(np.round(points[:, 0]).astype(int), 0, depth_m.shape[1] - 1)
    rows = np.clip(np.round(points[:, 1]).astype(int), 0, depth_m.shape[0] - 1)
    z = depth_m[rows, cols]
    rays = np.linalg.solve(k, np.vstack([points.T, np.ones(len(points))]))
    world = r1 @ (rays * z) + t1[:, None]
    camera = r2.T @ (world - t2[:, None])
    ahead = (z > 0) & (camera[2] > 0)
    pixels = np.full((2, len(points)), np.nan)
    pixels[:, ahead] = (k @ camera[:, ahead])[:2] / camera[2, ahead]
    return pixels.T


def pair_share(root: Path, cam: str, images: str, i: int, j: int, sift, tolerance_px: float,
               frames: dict) -> dict:
    """Return keypoints, matches and the share that follows the scene for frames i and j."""
    stamps, rotations, positions, k = frames['stamps'], frames['r'], frames['p'], frames['k']
    image_dir = root / (cam if images == 'A' else f'{cam}_uniform') / 'data'
    p1, d1 = _features(image_dir / f'{stamps[i]}.png', sift)
    p2, d2 = _features(image_dir / f'{stamps[j]}.png', sift)
    pairs = _matches(d1, d2)
    depth = cv2.imread(str(root / f'{cam}_depth' / 'data' / f'{stamps[i]}.png'),
                       cv2.IMREAD_UNCHANGED).astype(float) / 256.0
    predicted = _moved(p1[pairs[:, 0]], depth, k, (rotations[i], positions[i]),
                       (rotations[j], positions[j]))
    error = np.linalg.norm(predicted - p2[pairs[:, 1]], axis=1)
    known = np.isfinite(error)
    follows = int(np.sum(error[known] <= tolerance_px))
    return {'frames': [i, j], 'keypoints': [len(p1), len(p2)], 'matches': int(len(pairs)),
            'with_depth': int(known.sum()), 'follow_scene': follows,
            'share': follows / known.sum() if known.any() else float('nan')}


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('out', type=Path, help='a rendered dataset (uw-dataset generate OUT)')
    parser.add_argument('--images', choices=('A', 'B'), default='A')
    parser.add_argument('--gap', type=int, default=2, help='frames apart (default 2)')
    parser.add_argument('--tolerance-px', type=float, default=2.0)
    parser.add_argument('--camera', default='cam0')
    parser.add_argument('--vehicle', default='0')
    parser.add_argument('--json', action='store_true', help='print one JSON record')
    args = parser.parse_args(argv)
    root = DatasetLayout(args.out).mav(args.vehicle)
    folder = root / args.camera
    stamps, rotations, positions = read_camera_ground_truth(folder)
    frames = {'stamps': [int(s) for s in stamps], 'r': rotations, 'p': positions,
              'k': _intrinsics(folder)}
    sift = cv2.SIFT_create()
    rows = [pair_share(root, args.camera, args.images, i, i + args.gap, sift,
                       args.tolerance_px, frames)
            for i in range(len(stamps) - args.gap)]
    shares = np.array([r['share'] for r in rows], dtype=float)
    summary = {'images': args.images, 'gap': args.gap, 'tolerance_px': args.tolerance_px,
               'pairs': len(rows), 'median_share': float(np.nanmedian(shares)),
               'median_keypoints': float(np.median([r['keypoints'][0] for r in rows])),
               'median_matches': float(np.median([r['matches'] for r in rows]))}
    if args.json:
        print(json.dumps({**summary, 'rows': rows}))
        return 0
    for r in rows:
        print(f'{r["frames"][0]:4d}-{r["frames"][1]:<4d} keypoints {r["keypoints"][0]:5d} '
              f'matches {r["matches"]:5d} follow the scene {r["follow_scene"]:5d} '
              f'({100 * r["share"]:.1f} %)')
    print(f'{args.images}: median share {100 * summary["median_share"]:.1f} % over '
          f'{len(rows)} pairs {args.gap} apart (median {summary["median_keypoints"]:.0f} '
          f'keypoints, {summary["median_matches"]:.0f} matches)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
