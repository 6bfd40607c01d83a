# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset calibration-sequence``: a checkerboard OpenCV finds where the truth says.

A short sequence (5 frames, one every 40 s of the ~160 s path) of the scenario's own
camera in thesis water with its lamps:
OpenCV's ``findChessboardCornersSB`` finds the 9 x 6 board in every frame, its corners
lie within 0.3 px (rms) of the board corners of ``scene/checkerboard_board.csv``
projected through ``cam0/groundtruth.csv`` and the exported intrinsics, and Kalibr's
target file describes the board. (How well the planned views fix the focal length:
test/test_calibration_views.py; the full calibration, ``calibrateCamera`` over the
rendered frames against the exported intrinsics, is ``tools/calibration_check.py``:
docs/camera.md.)
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from uw_dataset.cli.main import main

cv2 = pytest.importorskip('cv2')
pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

SCENARIO = {'sequence': {'id': '03', 'duration_s': 5},
            'waypoints': {'poses': [[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]]},
            'sensors': {'cameras': [{'resolution': [320, 180], 'exposure_s': 0.002}]}}


@pytest.fixture(scope='module')
def sequence(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('calibration')
    (root / 's.yaml').write_text(yaml.safe_dump(SCENARIO))
    out = root / 'out'
    assert main(['-q', 'calibration-sequence', str(root / 's.yaml'), '-o', str(out),
                 '--rate-hz', '0.025', '--samples', '4']) == 0
    return out


def test_the_board_is_found_where_the_ground_truth_puts_it(sequence):
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tools'))
    from calibration_check import detections, ground_truth_residuals
    objects, images, size, stamps = detections(sequence)
    frames = len((sequence / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()) - 1
    assert size == (320, 180) and frames == 5 and len(images) == frames
    from uw_dataset.config.scenario import load_scenario
    cam = load_scenario(sequence / 'scenario.resolved.yaml').vehicles[0].sensors.cameras[0]
    assert cam.timing.exposure_s == 0.002            # the user's camera, as configured
    residuals = ground_truth_residuals(sequence, images, stamps, cam.camera_matrix)
    assert float(np.sqrt((residuals ** 2).sum(axis=1).mean())) < 0.3
    assert np.all(np.abs(residuals.mean(axis=0)) < 0.1)


def test_kalibr_target_and_the_euroc_folder(sequence):
    target = yaml.safe_load((sequence / 'mav0' / 'kalibr' / 'checkerboard.yaml').read_text())
    assert target['target_type'] == 'checkerboard'
    assert (target['targetCols'], target['targetRows']) == (9, 6)
    corners = np.loadtxt(sequence / 'scene' / 'checkerboard_board.csv', delimiter=',',
                         skiprows=1)
    spacing = np.linalg.norm(np.diff(corners[:2, 4:6], axis=0))
    assert spacing == pytest.approx(target['rowSpacingMeters'])
    for folder in ('cam0', 'imu0', 'state_groundtruth_estimate0'):
        assert (sequence / 'mav0' / folder / 'data.csv').exists(), folder
    assert cv2.FileStorage(str(sequence / 'mav0' / 'cam0' / 'sensor.yaml'),
                           cv2.FILE_STORAGE_READ).getNode('intrinsics').size() == 4


def test_a_scenario_without_cameras_is_one_line(tmp_path, capsys):
    doc = {**SCENARIO, 'sensors': {'cameras': []}}
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['calibration-sequence', str(tmp_path / 's.yaml'), '-o',
                 str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].endswith(
        'sensors.cameras: the calibration sequence needs a camera'), err
    assert not (tmp_path / 'out').exists()
