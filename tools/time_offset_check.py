#!/usr/bin/env python3
# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Recover a camera's clock offset from our images and gyro, as Kalibr-style tools would.

Renders (Blender, CPU) a yawing and pitching vehicle in a textured room whose camera
clock is ``--offset-ms`` behind the IMU's (``time_offset_s``), tracks corners between
consecutive frames (OpenCV LK), takes each pair's rotation from the essential matrix
(``findEssentialMat`` + ``recoverPose``), and finds the shift of the gyro (imu0, the
configured noisy stream, rotated into the camera) whose mean rate over each frame
interval best matches the image-derived rates. Prints the configured and the recovered
offset and exits 1 if they differ by more than ``--tolerance-ms``.

    python tools/time_offset_check.py [--offset-ms 12.5] [--seconds 8] [--rate 20]
"""
from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# a room of noise-textured walls and floor around the origin, open above, lit by a sun
ROOM = '''
import bpy, sys
bpy.ops.wm.read_factory_settings(use_empty=True)
mat = bpy.data.materials.new('noise'); mat.use_nodes = True
nodes, links = mat.node_tree.nodes, mat.node_tree.links
tex = nodes.new('ShaderNodeTexNoise'); tex.inputs['Scale'].default_value = 12.0
tex.inputs['Detail'].default_value = 8.0
ramp = nodes.new('ShaderNodeValToRGB')
ramp.color_ramp.elements[0].position = 0.45; ramp.color_ramp.elements[1].position = 0.55
links.new(tex.outputs['Fac'], ramp.inputs['Fac'])
links.new(ramp.outputs['Color'], nodes['Principled BSDF'].inputs['Base Color'])
for loc, rot in (((4, 0, 0), (0, 1.5708, 0)), ((-4, 0, 0), (0, 1.5708, 0)),
                 ((0, 4, 0), (1.5708, 0, 0)), ((0, -4, 0), (1.5708, 0, 0)),
                 ((0, 0, -3), (0, 0, 0))):          # open above: the world light enters
    bpy.ops.mesh.primitive_plane_add(size=8, location=loc, rotation=rot)
    bpy.context.object.data.materials.append(mat)
sun = bpy.data.lights.new('sun', 'SUN'); sun.energy = 3
bpy.context.scene.collection.objects.link(bpy.data.objects.new('sun', sun))
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[-1])
'''


def _scenario(offset_s: float, seconds: float, rate_hz: float, pilot: Path) -> dict:
    """Return a scenario piloted to yaw and pitch back and forth (two sines) in place."""
    from uw_dataset.core.pilot import PILOT_HEADER
    rows = [PILOT_HEADER]
    for k in range(int(seconds * 10) + 1):                  # setpoints at 10 Hz
        t = k / 10
        rows.append(f'{k * 100_000_000},0,0,0,0,{0.25 * math.sin(2 * math.pi * 0.65 * t):.6f},'
                    f'{0.4 * math.sin(2 * math.pi * 0.4 * t):.6f}')
    pilot.write_text('\n'.join(rows) + '\n')
    return {'sequence': {'id': '01', 'duration_s': seconds, 'end_at_last_waypoint': False},
            'waypoints': {'poses': [[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]]},
            'reference': {'kind': 'velocity', 'file': str(pilot)},
            'vehicle': {'model': 'fossen', 'preset': 'bluerov2_heavy'},
            'sensors': {'imu': [{'noise': 'adis16448'}],
                        'cameras': [{'resolution': [160, 120], 'rate_hz': rate_hz,
                                     'time_offset_s': offset_s}]},
            'seed': 3}


def _kabsch(b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
    """Rotation R with b1 ~ R b0 (least squares over unit bearings)."""
    u, _, vt = np.linalg.svd(b1.T @ b0)
    return u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt


def _rotation_between(p0: np.ndarray, p1: np.ndarray, k: np.ndarray,
                      rng: np.random.Generator) -> np.ndarray | None:
    """Return a frame pair's rotation from tracked corners (RANSAC over bearing pairs)."""
    kinv = np.linalg.inv(k)
    b0 = np.column_stack([p0, np.ones(len(p0))]) @ kinv.T
    b1 = np.column_stack([p1, np.ones(len(p1))]) @ kinv.T
    b0 /= np.linalg.norm(b0, axis=1, keepdims=True)
    b1 /= np.linalg.norm(b1, axis=1, keepdims=True)
    threshold = 0.5 / k[0, 0]                       # half a pixel, as an angle
    best = np.zeros(len(b0), bool)
    for _ in range(200):
        pick = rng.choice(len(b0), 2, replace=False)
        r = _kabsch(b0[pick], b1[pick])
        inliers = np.linalg.norm(b0 @ r.T - b1, axis=1) < threshold
        if inliers.sum() > best.sum():
            best = inliers
    if best.sum() < max(20, len(b0) // 2):
        return None
    return _kabsch(b0[best], b1[best])


def _image_rates(folder: Path, k: np.ndarray, stamps: np.ndarray, essential: bool
                 ) -> np.ndarray:
    """Per consecutive frame pair: the camera's mean rotation rate (camera frame) over it.

    ``essential``: from the essential matrix (findEssentialMat + recoverPose) instead of
    the rotation-only fit of the bearings; with this slow vehicle's baselines (a few mm
    a frame, walls 2 m away: parallax well under a pixel) the essential matrix is
    degenerate and recoverPose's cheirality test rejects most pairs.
    """
    import cv2
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(0)
    images = [cv2.imread(str(folder / f'{s}.png'), cv2.IMREAD_GRAYSCALE) for s in stamps]
    rates = np.full((len(stamps) - 1, 3), np.nan)
    for i in range(len(stamps) - 1):
        a, b = images[i], images[i + 1]
        points = cv2.goodFeaturesToTrack(a, 400, 0.01, 5)
        if points is None or len(points) < 20:
            continue
        moved, ok, _ = cv2.calcOpticalFlowPyrLK(a, b, points, None, winSize=(15, 15))
        p0, p1 = points[ok.ravel() == 1][:, 0], moved[ok.ravel() == 1][:, 0]
        if len(p0) < 20:
            continue
        if essential:
            e, inliers = cv2.findEssentialMat(p0, p1, k, cv2.RANSAC, 0.999, 0.5)
            if e is None or e.shape != (3, 3):
                continue
            used, r, _, _ = cv2.recoverPose(e, p0, p1, k, mask=inliers)
            if used < 0.5 * len(p0):
                continue
        else:
            r = _rotation_between(p0, p1, k, rng)
            if r is None:
                continue
        # x_b = R x_a: the camera turned by R^T; its rate in the camera frame
        rates[i] = Rotation.from_matrix(r.T).as_rotvec() / ((stamps[i + 1] - stamps[i]) * 1e-9)
    return rates


def _gyro_rates(out: Path, stamps: np.ndarray, shift_s: float, r_cam_imu: np.ndarray
                ) -> np.ndarray:
    from uw_dataset.io.euroc import IMU_HEADER, read_stamped_table
    imu_stamps, imu = read_stamped_table(out / 'mav0' / 'imu0' / 'data.csv', IMU_HEADER)
    t = (imu_stamps - stamps[0]) * 1e-9             # seconds since the first frame: exact
    gyro = imu[:, 1:4] @ r_cam_imu.T
    cumulative = np.vstack([np.zeros(3), np.cumsum(0.5 * (gyro[1:] + gyro[:-1])
                                                   * np.diff(t)[:, None], axis=0)])
    ends = (stamps - stamps[0]) * 1e-9 + shift_s
    at = np.column_stack([np.interp(ends, t, cumulative[:, j]) for j in range(3)])
    return np.diff(at, axis=0) / (np.diff(stamps) * 1e-9)[:, None]


def _misfit(gyro: np.ndarray, image: np.ndarray) -> float:
    """Return the squared residual after the best scale per axis.

    Image rates from a rotation-only fit run a little high where the camera also
    translates.
    """
    scale = np.sum(gyro * image, axis=0) / np.maximum(np.sum(gyro * gyro, axis=0), 1e-12)
    return float(np.sum((gyro * scale - image) ** 2))


def recover_offset(out: Path, essential: bool = False) -> tuple[float, int]:
    """Return the recovered time offset (s) and the frame pairs used."""
    from uw_dataset.config.scenario import load_resolved_scenario
    from uw_dataset.io.euroc import T_b_s
    from uw_dataset.pipeline.layout import DatasetLayout
    scenario = load_resolved_scenario(DatasetLayout(out).resolved)
    sensors = scenario.vehicles[0].sensors
    cam = sensors.cameras[0]
    stamps = np.array([int(line.split(',')[0]) for line in
                       (out / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()[1:]])
    rates = _image_rates(out / 'mav0' / 'cam0_uniform' / 'data', cam.camera_matrix, stamps,
                         essential)
    r_cam_imu = np.linalg.inv(T_b_s(sensors.imus[0].mount, cam.mount))[:3, :3]
    good = np.all(np.isfinite(rates), axis=1)
    if good.sum() < 10:
        return float('nan'), int(good.sum())
    shifts = np.arange(-0.06, 0.06, 0.0002)
    misfit = [_misfit(_gyro_rates(out, stamps, s, r_cam_imu)[good], rates[good])
              for s in shifts]
    best = int(np.argmin(misfit))
    if 0 < best < len(shifts) - 1:                  # parabola through the minimum
        y0, y1, y2 = misfit[best - 1:best + 2]
        step = (y0 - y2) / (2 * (y0 - 2 * y1 + y2)) if y0 - 2 * y1 + y2 > 0 else 0.0
        return float(shifts[best] + step * (shifts[1] - shifts[0])), int(good.sum())
    return float(shifts[best]), int(good.sum())


def main() -> int:
    """Render, recover and compare; exit 1 beyond the tolerance."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--offset-ms', type=float, default=12.5)
    parser.add_argument('--seconds', type=float, default=8.0)
    parser.add_argument('--rate', type=float, default=20.0)
    parser.add_argument('--samples', type=int, default=4)
    parser.add_argument('--tolerance-ms', type=float, default=2.0)
    parser.add_argument('--keep', type=Path, help='work in this folder (kept)')
    args = parser.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix='uw_time_offset_'))
    work.mkdir(parents=True, exist_ok=True)
    from uw_dataset.cli.main import main as cli
    (work / 's.yaml').write_text(yaml.safe_dump(_scenario(args.offset_ms * 1e-3, args.seconds,
                                                          args.rate, work / 'pilot.csv')))
    out = work / 'out'
    start = time.monotonic()
    if not (out / 'mav0' / 'cam0_uniform').is_dir():
        subprocess.run([sys.executable, '-c', ROOM, str(work / 'room.blend')], check=True,
                       capture_output=True)
        assert cli(['-q', 'simulate', str(work / 's.yaml'), '-o', str(out), '--overwrite']) == 0
        assert cli(['-q', 'render', str(out), '--scene-blend', str(work / 'room.blend'),
                    '--samples', str(args.samples), '--preset', 'fast']) == 0
    rendered = time.monotonic() - start
    error_ms = 0.0
    for essential in (False, True):
        recovered, pairs = recover_offset(out, essential)
        what = 'essential matrix' if essential else 'rotation fit of the bearings'
        print(f'{what}: configured {args.offset_ms:.2f} ms, recovered {recovered * 1e3:.2f} ms '
              f'from {pairs} frame pairs (error {recovered * 1e3 - args.offset_ms:+.2f} ms)')
        if not essential:
            error_ms = recovered * 1e3 - args.offset_ms
    print(f'render {rendered:.0f} s, {work}')
    return 0 if math.fabs(error_ms) <= args.tolerance_ms else 1


if __name__ == '__main__':
    sys.exit(main())
