# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The magnetometer (sensors.magnetometer) against things we did not write.

The default world field is NOAA's WMM2025 at the thesis's Trondheim fjord (pygeomag);
the clean stream is the field turned by the ground-truth attitude (SciPy rotations of
the EuRoC quaternions and the T_BS of sensor.yaml); the noise has the configured
white density and hard iron; the bag decodes with rosbags and with mcap's own reader,
and converts back to the same numbers.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from uw_dataset.cli.main import main
from uw_dataset.config.nav_sensors import DEFAULT_FIELD
from uw_dataset.io.opencv_yaml import node_matrix, read_opencv_yaml

NOISE_T = 2.0e-8                        # T/sqrt(Hz): 0.28 uT per sample at 200 Hz
HARD_IRON_T = [2.0e-6, -1.0e-6, 5.0e-7]
SCENARIO = {
    'sequence': {'id': '05', 'duration_s': 30, 'end_at_last_waypoint': False},
    'vehicle': {'model': 'fossen'},
    'waypoints': {'handover': 'hard', 'threshold': 0.2,
                  'poses': [[0, 0, 2, 0, 0, 0], [2, 1, 1.5, 0.2, -0.15, 2.0],
                            [0, 2, 2, -0.1, 0.1, -1.0]]},
    'sensors': {'magnetometer': [
        {'noise_density_t': NOISE_T, 'hard_iron_t': HARD_IRON_T,
         'mount': {'translation_m': [0.1, 0.0, 0.05], 'rotation': {'rpy_rad': [3.0, 0.2, -0.4]}}},
        {'name': 'mag_aft', 'rate_hz': 50, 'mount': {'translation_m': [-0.2, 0, 0]}}]},
}


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('mag')
    path = root / 'mag.yaml'
    path.write_text(yaml.safe_dump(SCENARIO))
    out = root / 'out'
    assert main(['-q', 'simulate', str(path), '-o', str(out)]) == 0
    assert main(['-q', 'bag', str(out)]) == 0
    return out


def _csv(path: Path) -> np.ndarray:
    return np.loadtxt(path, delimiter=',', comments='#', ndmin=2)


def test_default_field_is_wmm2025_at_the_trondheim_fjord():
    pygeomag = pytest.importorskip('pygeomag')
    result = pygeomag.GeoMag(coefficients_file='wmm/WMM_2025.COF').calculate(
        glat=63.43, glon=10.40, alt=-0.09, time=2025.0)
    assert DEFAULT_FIELD.strength_nt == pytest.approx(result.f, abs=0.5)
    assert DEFAULT_FIELD.inclination_deg == pytest.approx(result.i, abs=1e-3)
    assert DEFAULT_FIELD.declination_deg == pytest.approx(result.d, abs=1e-3)
    # ENU world: x east, y north, z up; WMM's X north, Y east, Z down
    east, north, up = DEFAULT_FIELD.vector_t
    np.testing.assert_allclose([north, east, -up], np.array([result.x, result.y, result.z]) * 1e-9,
                               rtol=1e-4)


def _field_by_ground_truth(out: Path, name: str, rate_hz: float) -> np.ndarray:
    """R_WS^T B_W from the EuRoC ground truth (pose of B) and the sensor's T_BS."""
    gt = _csv(out / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv')
    step = int(round(200 / rate_hz))
    gt = gt[::step]
    r_wb = Rotation.from_quat(gt[:, [5, 6, 7, 4]])             # scipy wants x, y, z, w
    t_bs = node_matrix(read_opencv_yaml(out / 'mav0' / name / 'sensor.yaml')['T_BS'])
    r_ws = r_wb * Rotation.from_matrix(t_bs[:3, :3])
    return r_ws.inv().apply(np.array(DEFAULT_FIELD.vector_t))


@pytest.mark.parametrize('name, rate_hz', [('mag0', 200.0), ('mag_aft', 50.0)])
def test_clean_field_is_the_world_field_seen_through_the_ground_truth(dataset, name, rate_hz):
    clean = _csv(dataset / 'mav0' / f'{name}_clean' / 'data.csv')
    expected = _field_by_ground_truth(dataset, name, rate_hz)
    assert clean.shape == (expected.shape[0], 4)
    np.testing.assert_allclose(clean[:, 1:4], expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(clean[:, 1:4], axis=1),
                               DEFAULT_FIELD.strength_nt * 1e-9, rtol=1e-12)
    assert np.ptp(clean[:, 1:4], axis=0).max() > 2e-5          # the attitude really turns


def test_noise_and_hard_iron_are_as_configured_and_seeded(dataset, tmp_path):
    noisy = _csv(dataset / 'mav0' / 'mag0' / 'data.csv')[:, 1:4]
    clean = _csv(dataset / 'mav0' / 'mag0_clean' / 'data.csv')[:, 1:4]
    error = noisy - clean
    np.testing.assert_allclose(error.mean(axis=0), HARD_IRON_T, atol=4 * NOISE_T * math.sqrt(200)
                               / math.sqrt(len(error)))
    sigma = NOISE_T * math.sqrt(200.0)
    np.testing.assert_allclose(error.std(axis=0), sigma, rtol=0.05)
    # the heading a user computes from a level, hard-iron-corrected sample: yaw - declination
    again = tmp_path / 'again'
    path = tmp_path / 'mag.yaml'
    path.write_text(yaml.safe_dump(SCENARIO))
    assert main(['-q', 'simulate', str(path), '-o', str(again)]) == 0
    assert (again / 'mav0' / 'mag0' / 'data.csv').read_bytes() == \
        (dataset / 'mav0' / 'mag0' / 'data.csv').read_bytes()


def test_bag_holds_magnetic_field_messages_readable_by_rosbags_and_mcap(dataset):
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader
    clean = _csv(dataset / 'mav0' / 'mag0_clean' / 'data.csv')
    with AnyReader([dataset / 'bag']) as reader:
        conns = [c for c in reader.connections if c.topic == '/mag0_clean']
        assert conns and conns[0].msgtype == 'sensor_msgs/msg/MagneticField'
        values = []
        for conn, stamp, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            values.append([stamp, msg.magnetic_field.x, msg.magnetic_field.y,
                           msg.magnetic_field.z])
            assert msg.header.frame_id == 'mag0'
    np.testing.assert_array_equal(np.array(values), clean)
    mcap_file = next((dataset / 'bag').glob('*.mcap'))
    with open(mcap_file, 'rb') as stream:
        reader = make_reader(stream)
        schemas = {s.name for s in reader.get_summary().schemas.values()}
        counts = {c.topic: reader.get_summary().statistics.channel_message_counts[i]
                  for i, c in reader.get_summary().channels.items()}
    assert 'sensor_msgs/msg/MagneticField' in schemas
    assert counts['/mag0'] == counts['/mag0_clean'] == len(clean)
    assert counts['/mag_aft'] == len(_csv(dataset / 'mav0' / 'mag_aft' / 'data.csv'))


def test_bag_converts_back_to_the_same_magnetometer_folders(dataset, tmp_path):
    euroc = tmp_path / 'euroc'
    assert main(['-q', 'convert', str(dataset / 'bag'), str(euroc)]) == 0
    for name in ('mag0', 'mag0_clean', 'mag_aft'):
        np.testing.assert_allclose(_csv(euroc / 'mav0' / name / 'data.csv'),   # CSV digits
                                   _csv(dataset / 'mav0' / name / 'data.csv'), rtol=1e-15,
                                   atol=0)
    back = read_opencv_yaml(euroc / 'mav0' / 'mag0' / 'sensor.yaml')
    assert back['noise_density'] == pytest.approx(NOISE_T, rel=1e-9)
    np.testing.assert_allclose(node_matrix(back['T_BS']),
                               node_matrix(read_opencv_yaml(dataset / 'mav0' / 'mag0' /
                                                            'sensor.yaml')['T_BS']), atol=1e-12)


def test_no_magnetometer_by_default(tmp_path):
    path = tmp_path / 'plain.yaml'
    plain = {k: v for k, v in SCENARIO.items() if k != 'sensors'}
    path.write_text(yaml.safe_dump(plain))
    assert main(['-q', 'simulate', str(path), '-o', str(tmp_path / 'out')]) == 0
    assert not list((tmp_path / 'out' / 'mav0').glob('mag*'))
    assert 'magnetic' not in (tmp_path / 'out' / 'scenario.resolved.yaml').read_text()
