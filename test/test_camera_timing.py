# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Camera clocks and exposure instants (no rendering): what simulate exports.

With a clock offset, trigger jitter and drift, each frame's ground-truth pose is the
motion at the instant its stamp marks, recomputed here from trajectory.csv with SciPy's
Hermite spline and rotations; the jitter is a pure function of seed and frame; Kalibr's
camchain states the offset; bad timing keys are one line naming the key.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial.transform import Rotation

from uw_dataset.cli.main import main

OFFSET_S, JITTER_S, DRIFT_PPM = 0.0042, 0.0004, 80.0
SCENARIO = {
    # stamps from 0: this file does float arithmetic on them (test_timebase.py: the offset)
    'sequence': {'id': '01', 'duration_s': 6.0, 'end_at_last_waypoint': False, 'start_time': 0},
    'waypoints': {'poses': [[0, 0, 0, 0, 0, 0], [1.0, 0.5, 0.2, 0.1, 0.0, 2.0]]},
    'sensors': {'cameras': [{'resolution': [64, 36], 'rate_hz': 20, 'exposure_s': 0.01,
                             'exposure_stamp': 'start', 'time_offset_s': OFFSET_S,
                             'jitter_s': JITTER_S, 'clock_drift_ppm': DRIFT_PPM,
                             'mount': {'translation_m': [0.3, 0.05, -0.1]}},
                            {'name': 'cam1', 'number': 1, 'resolution': [64, 36],
                             'rate_hz': 20}]},
    'seed': 11,
}


def _simulate(root: Path, doc: dict) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    (root / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(root / 'out')]) == 0
    return root / 'out'


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    return _simulate(tmp_path_factory.mktemp('timing'), SCENARIO)


def _csv(path: Path) -> np.ndarray:
    return np.loadtxt(path, delimiter=',', comments='#', ndmin=2)


def test_ground_truth_is_the_motion_at_the_true_instant(dataset):
    traj = np.loadtxt(dataset / 'trajectory.csv', delimiter=',', skiprows=1)
    t = traj[:, 0] * 1e-9
    exposure = _csv(dataset / 'mav0' / 'cam0' / 'exposure.csv')
    gt = _csv(dataset / 'mav0' / 'cam0' / 'groundtruth.csv')
    stamps = gt[:, 0] * 1e-9
    marks = exposure[:, 1] * 1e-9
    jitter = marks - (stamps * (1 + DRIFT_PPM * 1e-6) + OFFSET_S)
    assert np.std(jitter) == pytest.approx(JITTER_S, rel=0.25)     # 121 frames
    assert np.abs(np.mean(jitter)) < 3 * JITTER_S / np.sqrt(len(jitter))
    inside = marks < t[-1]
    p = CubicHermiteSpline(t, traj[:, 1:4], traj[:, 7:10])(marks[inside])
    theta = CubicHermiteSpline(t, traj[:, 4:7], traj[:, 10:13])(marks[inside])
    r_wb = Rotation.from_euler('xyz', theta)
    lever = r_wb.apply([0.3, 0.05, -0.1])
    np.testing.assert_allclose(gt[inside, 1:4], p + lever, atol=1e-10)
    # the optical frame's z (its third column) is the body's x: looking forward
    r_wc = Rotation.from_quat(gt[inside][:, [5, 6, 7, 4]])
    np.testing.assert_allclose(r_wc.apply([0, 0, 1]), r_wb.apply([1, 0, 0]), atol=1e-10)
    # stamp marks the exposure start: it runs from the mark for 10 ms
    np.testing.assert_allclose(exposure[:, 2], exposure[:, 1], atol=1e-3)
    np.testing.assert_allclose(exposure[:, 3] - exposure[:, 2], 1e7, atol=1e-3)


def test_an_untimed_camera_is_as_before(dataset):
    cam1 = dataset / 'mav0' / 'cam1'
    assert not (cam1 / 'exposure.csv').exists()
    assert 'exposure_s' not in (cam1 / 'sensor.yaml').read_text()
    gt = _csv(cam1 / 'groundtruth.csv')
    traj = np.loadtxt(dataset / 'trajectory.csv', delimiter=',', skiprows=1)
    on_grid = traj[np.isin(traj[:, 0], gt[:, 0])]
    np.testing.assert_allclose(gt[:, 1:4], on_grid[:, 1:4] + Rotation.from_euler(
        'xyz', on_grid[:, 4:7]).apply([0.3, 0.0, 0.0]), atol=1e-12)


def test_jitter_is_a_function_of_seed_and_frame(tmp_path, dataset):
    from uw_dataset.config.camera_timing import CameraTiming
    from uw_dataset.core.camera_timing import stamp_instants_s
    timing = CameraTiming(jitter_s=JITTER_S)
    stamps = np.arange(0, 10) * 50_000_000
    again = stamp_instants_s(timing, 11, '0', 'cam0', stamps)
    assert np.array_equal(again, stamp_instants_s(timing, 11, '0', 'cam0', stamps))
    assert not np.allclose(again, stamp_instants_s(timing, 12, '0', 'cam0', stamps))
    exposure = _csv(dataset / 'mav0' / 'cam0' / 'exposure.csv')
    ours = stamp_instants_s(CameraTiming(time_offset_s=OFFSET_S, jitter_s=JITTER_S,
                                         clock_drift_ppm=DRIFT_PPM), 11, '0', 'cam0',
                            exposure[:, 0].astype(np.int64))
    np.testing.assert_allclose(exposure[:, 1], ours * 1e9, rtol=1e-15, atol=1e-6)


def test_kalibr_and_sensor_yaml_state_the_offset_and_timing(dataset):
    import cv2
    chain = yaml.safe_load((dataset / 'mav0' / 'kalibr' / 'camchain.yaml').read_text())
    assert chain['cam0']['timeshift_cam_imu'] == OFFSET_S
    assert chain['cam1']['timeshift_cam_imu'] == 0.0
    doc = cv2.FileStorage(str(dataset / 'mav0' / 'cam0' / 'sensor.yaml'), cv2.FILE_STORAGE_READ)
    assert doc.getNode('time_offset_s').real() == OFFSET_S
    assert doc.getNode('exposure_stamp').string() == 'start'
    assert doc.getNode('clock_drift_ppm').real() == DRIFT_PPM


@pytest.mark.parametrize('keys, message', [
    ({'exposure_s': 0.05}, 'sensors.cameras[0].exposure_s: 0.05 s is not shorter than the '
                           'frame period 0.05 s (20 Hz)'),
    ({'readout_s': 0.06}, 'sensors.cameras[0].readout_s: 0.06 s is not shorter than the '
                          'frame period 0.05 s (20 Hz)'),
    ({'exposure_s': 0.03, 'readout_s': 0.03},
     'sensors.cameras[0].readout_s: exposure_s + readout_s = 0.06 s: the frame would overlap '
     'the next (0.05 s apart)'),
    ({'exposure_s': -0.01}, 'sensors.cameras[0].exposure_s: must be >= 0, got -0.01'),
    ({'exposure_s': 0.01, 'shutter_curve': [1]},
     'sensors.cameras[0].shutter_curve: expected a list of 2 to 33 weights, got [1]'),
    ({'exposure_s': 0.01, 'shutter_curve': [0, 1.5]},
     'sensors.cameras[0].shutter_curve[1]: must be <= 1, got 1.5'),
    ({'exposure_s': 0.01, 'shutter_curve': [0, 0]},
     'sensors.cameras[0].shutter_curve: the shutter never opens (every weight is 0)'),
    ({'shutter_curve': [0, 1, 0]}, 'sensors.cameras[0].shutter_curve: needs exposure_s > 0 '
                                   'and a global shutter (readout_s 0)'),
    ({'exposure_s': 0.01, 'readout_s': 0.01, 'shutter_curve': [0, 1, 0]},
     'needs exposure_s > 0 and a global shutter (readout_s 0)'),
])
def test_bad_timing_is_one_line_naming_the_key(tmp_path, capsys, keys, message):
    doc = {'sequence': {'id': '01', 'duration_s': 1},
           'waypoints': {'poses': [[0] * 6, [1, 0, 0, 0, 0, 0]]},
           'sensors': {'cameras': [{'rate_hz': 20, **keys}]}}
    (tmp_path / 's.yaml').write_text(yaml.safe_dump(doc))
    assert main(['simulate', str(tmp_path / 's.yaml'), '-o', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].endswith(message), err
    assert not (tmp_path / 'out').exists()


def test_a_shutter_curve_reaches_the_render_job_sensor_yaml_and_sensor_model():
    from helpers import scenario
    from uw_dataset.pipeline.exposure import shutter_of
    from uw_dataset.render.job import RenderJob
    cams = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], extra={'sensors': {'cameras': [
        {'name': 'cam0', 'exposure_s': 0.02, 'shutter_curve': [0, 1, 1, 0]},
        {'name': 'cam1', 'number': 1, 'exposure_s': 0.02}]}}).vehicles[0].sensors.cameras
    assert cams[0].timing.shutter_efficiency == pytest.approx(2 / 3)
    assert shutter_of(cams[0]).curve == [0.0, 1.0, 1.0, 0.0]
    assert shutter_of(cams[1]).curve is None and cams[1].timing.shutter_efficiency == 1.0
    optics = {'lens_mm': 3.4, 'sensor_width_mm': 6.6, 'width': 32, 'height': 18}
    job = RenderJob.from_dict({'scene_blend': 'x', 'output_dir': 'y', 'frames': [],
                               'cameras': {'a': {**optics, 'shutter': {'interval_s': 0.02}},
                                           'b': {**optics, 'shutter': {
                                               'interval_s': 0.02, 'curve': [0.0, 1.0, 0.0]}}}})
    assert 'curve' not in job.to_dict()['cameras']['a']['shutter']   # the bytes of before
    assert RenderJob.from_dict(job.to_dict()).cameras['b'].shutter.curve == [0.0, 1.0, 0.0]


def test_validate_checks_the_exposure_file(dataset, tmp_path, capsys):
    import shutil
    assert main(['validate', str(dataset)]) == 0
    assert 'ok   mav0/cam0/exposure.csv: instants = stamp (1 + drift) + offset (+ jitter)' \
        in capsys.readouterr().out
    copy = tmp_path / 'copy'
    shutil.copytree(dataset, copy)
    path = copy / 'mav0' / 'cam0' / 'exposure.csv'
    lines = path.read_text().splitlines()
    cells = lines[5].split(',')
    cells[1] = str(float(cells[1]) + 5e6)               # 5 ms off: beyond 6 sigma of jitter
    path.write_text('\n'.join(lines[:5] + [','.join(cells)] + lines[6:]) + '\n')
    assert main(['validate', str(copy)]) == 1
    assert 'FAIL mav0/cam0/exposure.csv: instants' in capsys.readouterr().out
