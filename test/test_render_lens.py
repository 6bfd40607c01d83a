# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Lens distortion rendered: the image follows OpenCV's models, the ground truth stays exact.

A vehicle at rest looks at a large ArUco platform 1.6 m ahead that fills most of the
view; cam0 has a radtan lens (barrel, with tangential terms), cam1 an equidistant
(fisheye) one, both at 320x240. Checked against OpenCV's own projection
(``cv2.projectPoints``, ``cv2.fisheye.projectPoints``) of the markers' true corners with
the exported sensor.yaml: the detected corners (on the linear image) agree within
0.35 px rms (the detector's own error; no bias). The remapped depth is exact: every
pixel on the platform back-projects (OpenCV's undistortPoints) onto the platform's plane
within 1 mm, and holds a value of the render (nearest, no blend).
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

PLATFORM = {'name': 'aruco0', 'ids': [3, 7, 11, 19], 'size_m': 1.6, 'marker_size_m': 0.55,
            'pose': [1.6, 0.0, 0.0, 0.0, -math.pi / 2, 0.0]}
RADTAN = [-0.28, 0.07, 0.002, -0.0015]
FISHEYE = [-0.02, 0.004, 0.0, 0.0]
CAMERAS = [{'name': 'cam0', 'number': 0, 'resolution': [320, 240], 'rate_hz': 2.0,
            'distortion': {'model': 'radtan', 'coefficients': RADTAN}},
           {'name': 'cam1', 'number': 1, 'resolution': [320, 240], 'rate_hz': 2.0, 'lens_mm': 4.5,
            'distortion': {'model': 'equidistant', 'coefficients': FISHEYE}}]


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], duration_s=0.4,
                  extra={'sensors': {'cameras': CAMERAS}, 'scene': {'markers': [PLATFORM]}})
    return render_dataset(tmp_path_factory.mktemp('lens'), sc, BUILD_SCENE, samples=4)


def _camera(out: Path, camera: str) -> tuple[np.ndarray, np.ndarray, str, np.ndarray,
                                             np.ndarray, np.ndarray]:
    """Return K, the coefficients, the model name and the frame-0 pose of sensor.yaml."""
    from uw_dataset.io.euroc import read_camera_ground_truth
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    doc = read_opencv_yaml(out / 'mav0' / camera / 'sensor.yaml')
    fu, fv, cu, cv = doc['intrinsics']
    k = np.array([[fu, 0, cu], [0, fv, cv], [0, 0, 1.0]])
    coefficients = np.array(doc['distortion_coefficients'], dtype=np.float64)
    model = doc['distortion_model']
    stamps, rotations, positions = read_camera_ground_truth(out / 'mav0' / camera)
    return k, coefficients, model, rotations[0], positions[0], stamps


def _opencv_projection(out: Path, camera: str, world: np.ndarray, lens: bool = True
                       ) -> np.ndarray:
    """Return OpenCV's projection of world points (``lens=False``: the pinhole alone)."""
    world = np.ascontiguousarray(world, dtype=np.float64)
    k, coefficients, model, r_wc, p_wc, _ = _camera(out, camera)
    rvec, _ = cv2.Rodrigues(r_wc.T)
    tvec = -r_wc.T @ p_wc
    if not lens:
        pixels, _ = cv2.projectPoints(world, rvec, tvec, k, None)
    elif model == 'equidistant':
        pixels, _ = cv2.fisheye.projectPoints(world.reshape(-1, 1, 3), rvec, tvec, k,
                                              coefficients)
    else:
        assert model == 'radial-tangential'
        pixels, _ = cv2.projectPoints(world, rvec, tvec, k, coefficients)
    return pixels.reshape(-1, 2)


def _image(out: Path, camera: str, folder: str = '_uniform_raw') -> np.ndarray:
    name = sorted((out / 'mav0' / f'{camera}{folder}' / 'data').iterdir())[0]
    return cv2.imread(str(name), cv2.IMREAD_UNCHANGED)


@pytest.mark.parametrize('camera', ['cam0', 'cam1'])
def test_corners_follow_opencvs_projection_through_the_exported_model(dataset, camera):
    raw = _image(dataset, camera)[:, :, :3]
    assert raw.shape == (240, 320, 3)
    corners, ids = detect_aruco(np.clip(raw / np.percentile(raw, 99) * 255, 0, 255
                                        ).astype(np.uint8))
    assert ids is not None and sorted(ids.ravel().tolist()) == sorted(PLATFORM['ids'])
    world = np.loadtxt(dataset / 'scene' / 'markers.csv', delimiter=',', skiprows=1)
    errors, pinhole = [], []
    for marker, found in zip(ids.ravel(), corners):
        points = world[world[:, 0] == marker][:, 2:5]
        errors += list(np.linalg.norm(_opencv_projection(dataset, camera, points) - found[0],
                                      axis=1))
        pinhole += list(np.linalg.norm(_opencv_projection(dataset, camera, points, False)
                                       - found[0], axis=1))
    assert np.sqrt(np.mean(np.square(errors))) < 0.35 and max(errors) < 0.6, errors
    assert max(pinhole) > 5.0                     # the distortion is real


@pytest.mark.parametrize('camera', ['cam0', 'cam1'])
def test_remapped_depth_lies_on_the_platform_and_is_never_blended(dataset, camera):
    k, coefficients, model, r_wc, p_wc, _ = _camera(dataset, camera)
    depth = _image(dataset, camera, '_depth_exr')
    assert depth.shape == (240, 320)
    v, u = np.mgrid[0:240, 0:320]
    pixels = np.stack([u.ravel(), v.ravel()], axis=1).astype(np.float64).reshape(-1, 1, 2)
    if model == 'equidistant':
        rays = cv2.fisheye.undistortPoints(pixels, k, coefficients).reshape(-1, 2)
    else:
        rays = cv2.undistortPointsIter(pixels, k, coefficients, None, None,
                                       (cv2.TERM_CRITERIA_COUNT, 100, 0)).reshape(-1, 2)
    z = depth.ravel().astype(np.float64)
    optical = np.column_stack([rays * z[:, None], z])
    world = optical @ r_wc.T + p_wc
    on_board = np.isfinite(z) & (np.abs(world[:, 1]) < 0.7) & (np.abs(world[:, 2]) < 0.7)
    assert on_board.sum() > 20000
    assert np.max(np.abs(world[on_board, 0] - 1.6)) < 1e-3   # the platform plane x = 1.6 m
    key = f'mav0_{camera}'
    render = np.load(next((dataset / 'render' / 'worker' / key).glob('*.positions.npy')))
    render_depth = ((render - p_wc) @ r_wc)[:, :, 2].astype(np.float32)
    assert render.shape[0] > 240 and render.shape[1] > 320          # rendered wider
    assert np.isin(depth[np.isfinite(depth)], render_depth[np.isfinite(render_depth)]).all()


def test_kalibr_and_the_bag_carry_the_model(dataset):
    import yaml
    from rosbags.highlevel import AnyReader

    from uw_dataset.cli.main import main
    chain = yaml.safe_load((dataset / 'mav0' / 'kalibr' / 'camchain.yaml').read_text())
    assert chain['cam0']['distortion_model'] == 'radtan'
    assert chain['cam0']['distortion_coeffs'] == RADTAN
    assert chain['cam1']['distortion_model'] == 'equidistant'
    assert main(['-q', 'bag', str(dataset)]) == 0
    with AnyReader([dataset / 'bag']) as reader:
        infos = {}
        for conn, _, data in reader.messages():
            if conn.topic.endswith('camera_info') and conn.topic not in infos:
                infos[conn.topic] = reader.deserialize(data, conn.msgtype)
    assert infos['/cam0/camera_info'].distortion_model == 'plumb_bob'
    np.testing.assert_array_equal(infos['/cam0/camera_info'].d, RADTAN + [0.0])
    assert infos['/cam1/camera_info'].distortion_model == 'equidistant'
    np.testing.assert_array_equal(infos['/cam1/camera_info'].d, FISHEYE)
