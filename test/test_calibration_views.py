# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The calibration sequence's views pin down the focal length (no rendering).

The sequence is simulated (the vehicle flies to the planned views with its own
dynamics); the board's true corners are projected through the camera at its
ground-truth poses (through the exact port model behind a flat port), the frames that
hold the whole board are kept, 0.3 px of noise is added and OpenCV's
``calibrateCamera`` (k1 k2) runs on them. A flat port must come out at the index ratio
(x 1.333 of the in-air focal length), a bare camera at its own, within 0.5 %: the
earlier near face-on views scattered by 2.4 % at this noise. (The rendered sequence,
corners found by OpenCV in Blender's images: tools/calibration_check.py, docs/camera.md.)
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from uw_dataset.cli.main import main

cv2 = pytest.importorskip('cv2')

CAMERA = {'resolution': [320, 180], 'exposure_s': 0.002}


def _calibrate(tmp_path, camera: dict, trials: int = 3) -> tuple[list[float], int, float]:
    """Return calibrated fx / in-air fx per noise trial, frames used and corner reach."""
    from uw_dataset.base.rotations import quaternion_wxyz_matrix
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.core.markers import checkerboard_corners_local, checkerboard_corners_world
    from uw_dataset.core.port import project
    from uw_dataset.pipeline.calibration import calibration_document
    from uw_dataset.pipeline.calibration_views import board_outline_world
    from uw_dataset.pipeline.layout import DatasetLayout
    doc = calibration_document({'sensors': {'cameras': [camera]}}, rate_hz=0.5)
    (tmp_path / 'c.yaml').write_text(yaml.safe_dump(doc))
    out = tmp_path / 'out'
    assert main(['-q', 'simulate', str(tmp_path / 'c.yaml'), '-o', str(out)]) == 0
    scenario = load_scenario(tmp_path / 'c.yaml')
    cam, board = scenario.vehicles[0].sensors.cameras[0], scenario.scene.markers[0]
    width, height = cam.resolution
    fx, fy, cx, cy = cam.intrinsics

    def pixels(optical):
        if cam.port is not None:
            return project(cam.port, cam.intrinsics, optical)
        return np.column_stack([fx * optical[:, 0] / optical[:, 2] + cx,
                                fy * optical[:, 1] / optical[:, 2] + cy])
    corners, outline = checkerboard_corners_world(board), board_outline_world(board)
    truth = np.loadtxt(DatasetLayout(out).mav('0') / 'cam0' / 'groundtruth.csv',
                       delimiter=',', comments='#')
    views = []
    for row in truth:
        rotation = quaternion_wxyz_matrix(row[4:8])
        box = pixels((outline - row[1:4]) @ rotation)
        if box.min() > 0 and np.all(box.max(axis=0) < (width - 1, height - 1)):
            views.append(pixels((corners - row[1:4]) @ rotation).astype(np.float32))
    board_points = np.column_stack([checkerboard_corners_local(board), np.zeros(54)])
    objects = [board_points.astype(np.float32)] * len(views)
    rng = np.random.default_rng(3)
    scales = []
    for _ in range(trials):
        noisy = [(v + rng.normal(0, 0.3, v.shape)).astype(np.float32) for v in views]
        _, k, _, _, _ = cv2.calibrateCamera(
            objects, noisy, (width, height), None, None,
            flags=cv2.CALIB_ZERO_TANGENT_DIST | cv2.CALIB_FIX_K3)
        scales.append(k[0, 0] / fx)
    reach = np.abs(np.vstack(views) - (cx, cy)) / (cx, cy)
    return scales, len(views), float(reach.max(axis=0).min())


def test_a_flat_port_calibrates_at_the_index_ratio(tmp_path):
    scales, frames, reach = _calibrate(tmp_path, {**CAMERA, 'port': {'type': 'flat'}})
    assert frames >= 40                     # of 81: the board whole in most
    assert reach > 0.7                      # the corners reach the image's sides
    assert np.allclose(scales, 1.3333, rtol=0.005), scales


def test_a_bare_camera_calibrates_at_its_own_focal_length(tmp_path):
    scales, frames, reach = _calibrate(tmp_path, CAMERA)
    assert frames >= 40 and reach > 0.7
    assert np.allclose(scales, 1.0, rtol=0.005), scales


def test_the_views_fit_a_narrow_lens_and_go_round_the_image(tmp_path):
    """An 8 mm lens (33 deg): every planned view holds the whole board, round the image twice."""
    from uw_dataset.base.rotations import euler_xyz_matrix
    from uw_dataset.config.scenario import parse_scenario
    from uw_dataset.pipeline.calibration import calibration_document
    from uw_dataset.pipeline.calibration_views import board_outline_world, image_points
    doc = calibration_document({'sensors': {'cameras': [{**CAMERA, 'lens_mm': 8.0}]}})
    scenario = parse_scenario(doc, '<test>')
    cam, board = scenario.vehicles[0].sensors.cameras[0], scenario.scene.markers[0]
    poses = np.array(doc['waypoints']['poses'][1:])
    centres = []
    for pose in poses:
        body = euler_xyz_matrix(pose[3:])
        origin = pose[:3] + body @ np.array(cam.mount.translation_m)
        box = image_points(cam, (board_outline_world(board) - origin)
                           @ (body @ np.array(cam.mount.rotation)))
        assert box.min() > 0.03 * 180 and np.all(box.max(axis=0) < (0.97 * 320, 0.97 * 180))
        centres.append(box.mean(axis=0) - (160, 90))
    # round the image: right (three), top, left (three), bottom (the board is as tall
    # as a 16:9 image at the corners)
    signs = np.sign(np.round(np.array(centres[1:]) / 20)).astype(int)
    assert len(poses) == 18
    assert signs[:8, 0].tolist() == [1, 1, 1, 0, -1, -1, -1, 0]
    assert (signs[3, 1], signs[7, 1]) == (-1, 1)
    # then back the other way, the board less tilted, and face-on again
    assert signs[8:, 0].tolist() == [0, -1, -1, -1, 0, 1, 1, 1, 0]
    assert signs[16].tolist() == [0, 0]
    tilt = np.degrees(np.abs(poses[:, 4:6]).max(axis=1))
    assert np.all(tilt[1:9] > 39) and np.all((tilt[9:17] > 23) & (tilt[9:17] < 30))
    assert np.abs(poses[:, 4:]).max() >= 0.7           # the board 40 deg or more off
    assert np.linalg.norm(np.diff(poses[1:, :3], axis=0), axis=1).max() < 1.5   # round it


def _lamp_ratio(doc: dict) -> float:
    from uw_dataset.config.scenario import parse_scenario
    from uw_dataset.pipeline.calibration_light import corner_irradiance
    scenario = parse_scenario(doc, '<calibration>')
    light = corner_irradiance(scenario.vehicles[0].sensors.lights, doc['waypoints']['poses'][1],
                              scenario.scene.markers[0])
    return float(light.min() / light.max()) if light.max() > 0 else 0.0


def test_lamps_far_beside_the_camera_are_replaced_by_a_pair_that_lights_the_board(caplog):
    """Lamps 1.5 m to either side leave the board's middle dark: replaced, warned.

    Rendered, such lamps gave 0 detections in 48 frames (docs/camera.md).
    """
    from uw_dataset.config.scenario import load_yaml_file
    from uw_dataset.pipeline.calibration import calibration_document
    from uw_dataset.pipeline.calibration_light import EVEN_RATIO
    far = [{'power_w': 400, 'spot_angle_rad': 1.2, 'mount': {'translation_m': [0.3, s, 0.5]}}
           for s in (1.5, -1.5)]
    survey = load_yaml_file(Path(__file__).parents[1] / 'config' / 'survey.yaml')
    survey = {**survey, 'sensors': {**survey['sensors'], 'lights': far}}
    as_given = calibration_document(survey, source='survey.yaml')
    assert 'unevenly' in caplog.text and 'survey.yaml: sensors.lights' in caplog.text
    lamps = as_given['sensors']['lights']
    assert [lamp['mount']['translation_m'] for lamp in lamps] == [[0.3, 0.25, 0.0],
                                                                  [0.3, -0.25, 0.0]]
    assert sum(lamp['power_w'] for lamp in lamps) == 800
    assert _lamp_ratio(as_given) >= EVEN_RATIO
    # one lamp of the same power beside the camera lights it evenly enough: kept
    near = [{**far[0], 'mount': {'translation_m': [0.3, 0.2, 0.0]}}]
    kept = calibration_document({**survey, 'sensors': {**survey['sensors'], 'lights': near}})
    assert kept['sensors']['lights'] == near


def test_the_default_lamps_are_kept(caplog):
    from uw_dataset.pipeline.calibration import calibration_document
    doc = calibration_document({'sensors': {'cameras': [CAMERA]}})
    assert 'lights' not in doc['sensors'] and 'unevenly' not in caplog.text
    assert _lamp_ratio(doc) > 0.5
