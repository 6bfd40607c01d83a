# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Housing ports rendered as glass: the image and the ground truth follow the exact rays.

A vehicle at rest looks at a 9 x 6 checkerboard 1.9 m ahead through a flat port (cam0)
and a decentred dome port (cam1), 320x240. OpenCV's ``findChessboardCornersSB`` finds
the board where the ports' rays (core/port.py, also exported per pixel in
``rays_origin.npy`` / ``rays_direction.npy``) put its true corners, within 0.3 px rms;
the flat port magnifies by about the water/air index ratio (the pinhole is tens of
pixels off); the ground-truth depth lies on the board along those rays; Kalibr gets
the underwater best fit.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from helpers import render_dataset, scenario
from test_render_worker import BUILD_SCENE

os.environ.setdefault('OPENCV_IO_ENABLE_OPENEXR', '1')
cv2 = pytest.importorskip('cv2')
pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

BOARD = {'name': 'board', 'pattern': 'checkerboard', 'inner_corners': [9, 6],
         'square_m': 0.1, 'pose': [2.2, 0.0, 0.0, math.pi / 2, 0.0, -math.pi / 2]}
CAMERAS = [{'name': 'cam0', 'number': 0, 'resolution': [320, 240], 'rate_hz': 2.0,
            'port': {'type': 'flat', 'thickness_m': 0.012, 'air_gap_m': 0.015}},
           {'name': 'cam1', 'number': 1, 'resolution': [320, 240], 'rate_hz': 2.0,
            'port': {'type': 'dome', 'radius_m': 0.05, 'thickness_m': 0.008,
                     'decentring_m': [0.0, 0.0, 0.01]}}]


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], duration_s=0.4,
                  extra={'sensors': {'cameras': CAMERAS}, 'scene': {'markers': [BOARD]}})
    return render_dataset(tmp_path_factory.mktemp('port'), sc, BUILD_SCENE, 4)


def _camera(out: Path, index: int):
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.io.euroc import read_camera_ground_truth
    cam = load_scenario(out / 'scenario.resolved.yaml').vehicles[0].sensors.cameras[index]
    _, rotations, positions = read_camera_ground_truth(out / 'mav0' / cam.name)
    return cam, rotations[0], positions[0]


def _first(out: Path, folder: str) -> np.ndarray:
    return cv2.imread(str(sorted((out / 'mav0' / folder / 'data').iterdir())[0]),
                      cv2.IMREAD_UNCHANGED)


@pytest.mark.parametrize('index', [0, 1])
def test_board_corners_lie_where_the_ports_rays_put_them(dataset, index):
    from uw_dataset.core.port import project
    from uw_dataset.pipeline.layout import DatasetLayout
    cam, r_wc, p_wc = _camera(dataset, index)
    raw = _first(dataset, f'{cam.name}_uniform_raw')[:, :, :3].mean(axis=2)
    grey = np.clip(raw / np.percentile(raw, 99) * 255, 0, 255).astype(np.uint8)
    found, corners = cv2.findChessboardCornersSB(grey, (9, 6), flags=cv2.CALIB_CB_ACCURACY)
    assert found
    world = np.loadtxt(DatasetLayout(dataset).checkerboard('board'), delimiter=',',
                       skiprows=1)[:, 1:4]
    optical = (world - p_wc) @ r_wc
    through_port = project(cam.port, cam.intrinsics, optical)
    pinhole = (optical / optical[:, 2:]) @ cam.camera_matrix.T
    detected = corners[:, 0]
    nearest = [int(np.argmin(np.linalg.norm(through_port - p, axis=1))) for p in detected]
    error = np.linalg.norm(detected - through_port[nearest], axis=1)
    assert np.sqrt(np.mean(error ** 2)) < 0.3 and error.max() < 0.6, error
    offset = np.linalg.norm(detected - pinhole[nearest, :2], axis=1).max()
    assert offset > (10.0 if cam.port.type == 'flat' else 1.0)        # the port is real


def test_exported_rays_are_the_model_and_depth_lies_on_the_board(dataset):
    from uw_dataset.core.port import camera_rays
    for index in (0, 1):
        cam, r_wc, p_wc = _camera(dataset, index)
        origin = np.load(dataset / 'mav0' / cam.name / 'rays_origin.npy')
        direction = np.load(dataset / 'mav0' / cam.name / 'rays_direction.npy')
        o, d = camera_rays(cam)
        np.testing.assert_allclose(origin, o, atol=1e-7)
        np.testing.assert_allclose(direction, d, atol=1e-6)
        depth = _first(dataset, f'{cam.name}_depth_exr').astype(np.float64)
        points = o + ((depth - o[:, :, 2]) / d[:, :, 2])[:, :, None] * d
        world = points @ r_wc.T + p_wc
        on_board = (np.abs(world[:, :, 1]) < 0.4) & (np.abs(world[:, :, 2]) < 0.25)
        assert on_board.sum() > 2000
        assert np.abs(world[on_board][:, 0] - 2.2).max() < 1e-4
        normals = _first(dataset, f'{cam.name}_normal_exr')[:, :, ::-1]     # BGR -> xyz
        facing = np.tile([-1.0, 0.0, 0.0], (int(on_board.sum()), 1))      # towards the camera
        np.testing.assert_allclose(normals[on_board], facing, atol=1e-5)
        shadow = _first(dataset, f'{cam.name}_shadow_exr')          # E at the hit points
        assert np.all(shadow[on_board] > 0.99)         # the lamps light the board unshadowed


def test_sensor_yaml_and_kalibr_carry_the_port_and_its_best_fit(dataset):
    import yaml

    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    doc = read_opencv_yaml(dataset / 'mav0' / 'cam0' / 'sensor.yaml')
    assert doc['port_type'] == 'flat' and doc['port_thickness_m'] == 0.012
    assert doc['port_air_gap_m'] == 0.015 and doc['port_water_ior'] == 1.333
    ratio = doc['underwater_intrinsics'][0] / doc['intrinsics'][0]
    assert ratio == pytest.approx(1.333, rel=0.01)       # flat-port theory: n_water / n_air
    chain = yaml.safe_load((dataset / 'mav0' / 'kalibr' / 'camchain.yaml').read_text())
    assert chain['cam0']['intrinsics'] == pytest.approx(doc['underwater_intrinsics'])
    assert chain['cam0']['distortion_coeffs'] == \
        pytest.approx(doc['underwater_distortion_coefficients'])
    dome = read_opencv_yaml(dataset / 'mav0' / 'cam1' / 'sensor.yaml')
    assert dome['port_type'] == 'dome' and dome['port_decentring_m'] == [0.0, 0.0, 0.01]


@pytest.mark.parametrize('port, message', [
    ({'type': 'flat', 'thickness_m': 0}, r'port\.thickness_m: must be > 0, got 0'),
    ({'type': 'flat', 'thickness_m': -0.01}, r'port\.thickness_m: must be > 0, got -0\.01'),
    ({'type': 'dome', 'radius_m': 0}, r'port\.radius_m: must be > 0, got 0'),
    ({'type': 'dome', 'radius_m': -0.05}, r'port\.radius_m: must be > 0'),
    ({'type': 'flat', 'air_gap_m': 0.001}, r'port\.air_gap_m: must be > 0\.002 m'),
    ({'type': 'dome', 'decentring_m': [0, 0, 0.04]}, r'port\.decentring_m: .* more than half'),
    ({'type': 'box'}, r'port\.type: must be one of flat, dome'),
    ({'type': 'flat', 'radius_m': 0.05}, r'port\.radius_m'),
])
def test_bad_ports_are_one_line_naming_the_key(tmp_path, capsys, port, message):
    import re

    import yaml

    from uw_dataset.cli.main import main
    doc = {'sequence': {'id': '01', 'duration_s': 1},
           'waypoints': {'poses': [[0] * 6, [1, 0, 0, 0, 0, 0]]},
           'sensors': {'cameras': [{'port': port}]}}
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(message, err[0]), err
    assert not (tmp_path / 'out').exists()
