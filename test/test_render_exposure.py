# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Exposure and rolling shutter rendered with the true motion (Cycles motion blur).

The vehicle yaws at ~0.41 rad/s in front of an ArUco platform; three cameras on the
same mount render the frame at 2 s: cam0 with an 80 ms exposure, cam1 an instant
(the sharp reference), cam2 a rolling shutter (90 ms readout, no exposure time).

- Blur: the sharp image, box-blurred along x by L pixels, best matches the blurred one
  at an L within 10 % of the platform centre's projected motion over the exposure
  (from trajectory.csv, our interpolation); cam3's triangular shutter curve blurs with
  a triangle of that base.
- Rolling shutter: ArUco corners (detected on the linear image: sRGB shrinks dark
  squares by ~0.4 px) reproject within 0.5 px on average through the pose of the row
  each lies on (row r exposed (r - (H - 1) / 2) readout / (H - 1) after the middle
  row), and by ~2 px through the frame-centre pose.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from helpers import detect_aruco, render_dataset, scenario
from test_render_worker import BUILD_SCENE

os.environ.setdefault('OPENCV_IO_ENABLE_OPENEXR', '1')
cv2 = pytest.importorskip('cv2')
pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

STAMP = 2_000_000_000
PSI = 0.416                          # the camera's heading at 2 s: the platform ahead
PLATFORM = {'name': 'aruco0', 'ids': [3, 7, 11, 19], 'size_m': 1.2, 'marker_size_m': 0.3,
            'pose': [2.5 * math.cos(PSI), 2.5 * math.sin(PSI), 0.0, 0.0, -math.pi / 2, PSI]}
CAMERAS = [{'name': 'cam0', 'number': 0, 'resolution': [320, 180], 'rate_hz': 0.5,
            'exposure_s': 0.08},
           {'name': 'cam1', 'number': 1, 'resolution': [320, 180], 'rate_hz': 0.5},
           {'name': 'cam2', 'number': 2, 'resolution': [640, 360], 'rate_hz': 0.5,
            'readout_s': 0.09},
           {'name': 'cam3', 'number': 3, 'resolution': [320, 180], 'rate_hz': 0.5,
            'exposure_s': 0.08, 'shutter_curve': [0.0, 1.0, 0.0]}]


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    sc = scenario([[0] * 6, [0, 0, 0, 0, 0, 3.0]], duration_s=2.5,
                  extra={'sensors': {'cameras': CAMERAS}, 'scene': {'markers': [PLATFORM]}})
    return render_dataset(tmp_path_factory.mktemp('exposure'), sc, BUILD_SCENE, samples=8)


def _linear(out: Path, camera: str) -> np.ndarray:
    raw = cv2.imread(str(out / 'mav0' / f'{camera}_uniform_raw' / 'data' / f'{STAMP}.exr'),
                     cv2.IMREAD_UNCHANGED)
    return raw[:, :, :3].mean(axis=2)


def _camera_pose_at(out: Path, camera: int, t_s: float) -> tuple[np.ndarray, np.ndarray]:
    """World <- optical rotation and position from trajectory.csv (SciPy interpolation)."""
    from scipy.interpolate import CubicHermiteSpline
    from scipy.spatial.transform import Rotation
    from uw_dataset.config.scenario import load_scenario
    cam = load_scenario(out / 'scenario.resolved.yaml').vehicles[0].sensors.cameras[camera]
    traj = np.loadtxt(out / 'trajectory.csv', delimiter=',', skiprows=1)
    t = traj[:, 0] * 1e-9
    p = CubicHermiteSpline(t, traj[:, 1:4], traj[:, 7:10])(t_s)
    theta = CubicHermiteSpline(t, traj[:, 4:7], traj[:, 10:13])(t_s)
    r_wb = Rotation.from_euler('xyz', theta).as_matrix()          # Rz Ry Rx
    mount = cam.mount.matrix
    return r_wb @ mount[:3, :3], p + r_wb @ mount[:3, 3]


def _project(out: Path, camera: int, point: np.ndarray, t_s: float) -> np.ndarray:
    from uw_dataset.config.scenario import load_scenario
    k = load_scenario(out / 'scenario.resolved.yaml').vehicles[0].sensors.cameras[
        camera].camera_matrix
    r, p = _camera_pose_at(out, camera, t_s)
    optical = r.T @ (point - p)
    return (k @ (optical / optical[2]))[:2]


def _box_blur(profile: np.ndarray, length_px: float, up: int = 20,
              triangle: bool = False) -> np.ndarray:
    fine = np.interp(np.arange(profile.size * up) / up, np.arange(profile.size), profile)
    n = max(1, int(round(length_px * up)))
    kernel = 1.0 - np.abs(np.linspace(-1, 1, n)) if triangle and n > 2 else np.ones(n)
    return np.convolve(fine, kernel / kernel.sum(), mode='same')[::up]


def _blur_length(blurred: np.ndarray, sharp: np.ndarray, triangle: bool = False) -> float:
    """Return the kernel length along x that best turns ``sharp`` into ``blurred``."""
    edges = np.abs(np.diff(sharp, axis=1)).sum(axis=1)
    rows = np.where(edges > 0.3 * edges.max())[0]
    assert rows.size > 20
    lengths = np.arange(0.0, 15.0, 0.05)
    misfit = [sum(np.sum((_box_blur(sharp[r], length, triangle=triangle) - blurred[r])
                         [15:-15] ** 2) for r in rows) for length in lengths]
    return float(lengths[int(np.argmin(misfit))])


def test_blur_length_is_the_projected_motion_over_the_exposure(dataset):
    measured = _blur_length(_linear(dataset, 'cam0'), _linear(dataset, 'cam1'))
    triangle = _blur_length(_linear(dataset, 'cam3'), _linear(dataset, 'cam1'), True)
    box_fit_of_triangle = _blur_length(_linear(dataset, 'cam3'), _linear(dataset, 'cam1'))
    centre = np.loadtxt(dataset / 'scene' / 'markers.csv', delimiter=',',
                        skiprows=1)[:, 2:5].mean(axis=0)
    half = 0.04
    predicted = np.linalg.norm(_project(dataset, 0, centre, 2.0 + half)
                               - _project(dataset, 0, centre, 2.0 - half))
    assert predicted > 4.0                      # a blur worth measuring
    assert measured == pytest.approx(predicted, rel=0.10), (measured, predicted)
    assert triangle == pytest.approx(predicted, rel=0.10), (triangle, predicted)
    assert box_fit_of_triangle < 0.8 * predicted          # the curve changes the blur


def test_rolling_shutter_rows_follow_the_per_row_poses(dataset):
    raw = cv2.imread(str(dataset / 'mav0' / 'cam2_uniform_raw' / 'data' / f'{STAMP}.exr'),
                     cv2.IMREAD_UNCHANGED)[:, :, :3]
    image = np.clip(raw / np.percentile(raw, 99) * 255, 0, 255).astype(np.uint8)
    corners, ids = detect_aruco(image)
    assert ids is not None and sorted(ids.ravel().tolist()) == sorted(PLATFORM['ids'])
    world = np.loadtxt(dataset / 'scene' / 'markers.csv', delimiter=',', skiprows=1)
    doc = cv2.FileStorage(str(dataset / 'mav0' / 'cam2' / 'sensor.yaml'),
                          cv2.FILE_STORAGE_READ)
    line_delay = doc.getNode('line_delay_s').real()
    height = 360
    assert line_delay == pytest.approx(0.09 / (height - 1))
    per_row, centre = [], []
    for marker, found in zip(ids.ravel(), corners):
        for point, detected in zip(world[world[:, 0] == marker][:, 2:5], found[0]):
            at_centre = _project(dataset, 2, point, 2.0)
            uv = at_centre
            for _ in range(4):                  # the row a corner lies on fixes its instant
                uv = _project(dataset, 2, point, 2.0 + (uv[1] - (height - 1) / 2) * line_delay)
            per_row.append(np.linalg.norm(uv - detected))
            centre.append(np.linalg.norm(at_centre - detected))
    assert np.mean(per_row) < 0.5 and np.max(per_row) < 0.8, per_row
    assert np.mean(centre) > 1.5, centre         # the effect is real: 4x larger


def test_exposure_csv_holds_the_rows_instants_and_poses(dataset):
    rows = np.loadtxt(dataset / 'mav0' / 'cam2' / 'exposure.csv', delimiter=',', comments='#',
                      ndmin=2)
    at_two = rows[rows[:, 0] == STAMP][0]
    assert at_two[1] == pytest.approx(2e9)                        # no clock offset
    assert at_two[2] == pytest.approx(2e9 - 0.045e9) and at_two[3] == pytest.approx(2e9 + 0.045e9)
    r, p = _camera_pose_at(dataset, 2, 2.0 - 0.045)
    np.testing.assert_allclose(at_two[4:7], p, atol=1e-9)
    from uw_dataset.base.rotations import quaternion_wxyz_matrix
    np.testing.assert_allclose(quaternion_wxyz_matrix(at_two[7:11]), r, atol=1e-9)
