# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""ArUco platforms: OpenCV finds the rendered markers where markers.csv says they are."""
from __future__ import annotations

import numpy as np
import pytest

from helpers import detect_aruco, render_dataset, scenario
from test_render_worker import BUILD_SCENE
from uw_dataset.base.rotations import quaternion_wxyz_matrix
from uw_dataset.errors import ConfigError

cv2 = pytest.importorskip('cv2')
pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

# a platform standing upright 2.2 m ahead of the camera, facing it, turned a little
PLATFORM = {'name': 'aruco0', 'ids': [3, 7, 11, 19], 'size_m': 2.0, 'marker_size_m': 0.5,
            'pose': [2.5, 0.1, 0.0, 0.0, -1.5707963267948966 + 0.25, 0.3]}


def test_markers_csv_corners_match_opencv_detection(tmp_path):
    sc = scenario([[0] * 6, [1e-6, 0, 0, 0, 0, 0]], duration_s=0.1,
                  extra={'sensors': {'cameras': [{'resolution': [640, 360]}]},
                         'scene': {'markers': [PLATFORM]}})
    out = render_dataset(tmp_path, sc, BUILD_SCENE, samples=4)
    rows = np.loadtxt(out / 'scene' / 'markers.csv', delimiter=',', skiprows=1)
    assert rows.shape == (16, 5)
    world = {int(m): rows[rows[:, 0] == m][:, 2:5] for m in PLATFORM['ids']}
    image = cv2.imread(str(out / 'mav0' / 'cam0_uniform' / 'data' / '0.png'))
    corners, ids = detect_aruco(image)
    assert ids is not None and sorted(ids.ravel().tolist()) == sorted(PLATFORM['ids'])
    gt = np.loadtxt(out / 'mav0' / 'cam0' / 'groundtruth.csv', delimiter=',', comments='#')
    r_wc = quaternion_wxyz_matrix(gt[0, 4:8])
    p_wc = gt[0, 1:4]
    k = sc.vehicles[0].sensors.cameras[0].camera_matrix
    errors = []
    for marker_id, detected in zip(ids.ravel(), corners):
        optical = (world[int(marker_id)] - p_wc) @ r_wc
        projected = (optical / optical[:, 2:3]) @ k.T
        errors.append(projected[:, :2] - detected[0])
    errors = np.vstack(errors)
    # the detector's sub-pixel corners scatter by a fraction of a pixel around the truth
    # (antialiased edges); a frame or half-pixel mistake would shift them all alike
    assert np.max(np.linalg.norm(errors, axis=1)) < 1.0
    assert np.all(np.abs(errors.mean(axis=0)) < 0.15), errors.mean(axis=0)


def test_bad_platform_config():
    for bad, message in (({'ids': [1, 1, 2, 3]}, 'marker ids must differ'),
                         ({'marker_size_m': 1.5}, 'do not fit'),
                         ({'dictionary': 'DICT_9X9'}, 'must be one of')):
        with pytest.raises(ConfigError, match=message):
            scenario([[0] * 6, [1, 0, 0, 0, 0, 0]],
                     extra={'scene': {'markers': [{**PLATFORM, **bad}]}})
