# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The sensor model on a rendered grey target: photon transfer, RAW files, bag topic.

A vehicle at rest looks at an ArUco platform (grey board, black and white squares) lit
by its lamps. The photon-transfer measurement (test_camera_sensor.photon_transfer, EMVA
1288) exposes the same rendered light (``cam0_raw``) in pairs at ten exposure times from
0.1 to 10 ms (what a static camera sweeping its exposure records; the 10 ms pair
includes the exported ``cam0_bayer`` frame, checked to be the model's) and recovers
the configured conversion gain and read noise within 5 %.
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from helpers import render_dataset, scenario
from test_camera_sensor import photon_transfer
from test_render_worker import BUILD_SCENE
from uw_dataset.config.camera_sensor import SensorNoise

os.environ.setdefault('OPENCV_IO_ENABLE_OPENEXR', '1')
cv2 = pytest.importorskip('cv2')
pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

PLATFORM = {'name': 'aruco0', 'ids': [3, 7, 11, 19], 'size_m': 1.6, 'marker_size_m': 0.5,
            'pose': [1.6, 0.0, 0.0, 0.0, -math.pi / 2, 0.0]}
NOISE = {'gain': 4.0, 'read_noise_e': 4.0, 'sensitivity_e_per_s': 1e5, 'bit_depth': 12}
CAMERA = {'name': 'cam0', 'resolution': [160, 120], 'rate_hz': 2.0, 'exposure_s': 0.01,
          'noise': NOISE}


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]], duration_s=0.4,
                  extra={'sensors': {'cameras': [CAMERA]}, 'scene': {'markers': [PLATFORM]}})
    return render_dataset(tmp_path_factory.mktemp('sensor'), sc, BUILD_SCENE, samples=4)


def _frames(out: Path, folder: str) -> list[np.ndarray]:
    names = sorted((out / 'mav0' / folder / 'data').iterdir())
    return [cv2.imread(str(p), cv2.IMREAD_UNCHANGED) for p in names]


def test_photon_transfer_of_the_rendered_target_recovers_gain_and_read_noise(dataset):
    from uw_dataset.core.camera_sensor import CameraSensor, SensorSettings
    light = cv2.cvtColor(_frames(dataset, 'cam0_raw')[0][:, :, :3], cv2.COLOR_BGR2RGB)
    a = _frames(dataset, 'cam0_bayer')[0]
    assert a.dtype == np.uint16 and a.shape == (120, 160)
    noise = SensorNoise(**NOISE)
    sensor = CameraSensor(noise, 0.01, 3, '0', 'cam0')          # the scenario's seed 3
    settings = SensorSettings(0.01, noise.gain)
    assert np.array_equal(sensor.expose(light, 0, settings), a)   # the export is the model
    pairs = [(a, sensor.expose(light, 1, settings))]
    for j, t_s in enumerate(np.geomspace(1e-4, 1e-2, 10)[:-1]):
        s = SensorSettings(float(t_s), noise.gain)
        pairs.append((sensor.expose(light, 2 + 2 * j, s), sensor.expose(light, 3 + 2 * j, s)))
    gain, read = photon_transfer(pairs, noise.black_level_dn, patch=4)
    assert gain == pytest.approx(noise.conversion_gain_dn_per_e(), rel=0.05)
    assert read == pytest.approx(noise.read_noise_e, rel=0.05)


def test_the_demosaiced_image_and_its_settings_are_exported(dataset):
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    rgb = _frames(dataset, 'cam0_sensor')[0]
    assert rgb.dtype == np.uint8 and rgb.shape == (120, 160, 3)
    rows = (dataset / 'mav0' / 'cam0_sensor' / 'exposure_gain.csv').read_text().splitlines()
    assert rows[0].startswith('#timestamp [ns],exposure [s],gain') and len(rows) == 2
    assert [float(v) for v in rows[1].split(',')[1:3]] == [0.01, 4.0]
    doc = read_opencv_yaml(dataset / 'mav0' / 'cam0_bayer' / 'sensor.yaml')
    assert doc['bayer_pattern'] == 'rggb' and doc['bit_depth'] == 12
    assert doc['conversion_gain_dn_per_e'] == pytest.approx(4 * 4095 / 10000)
    assert not list((dataset / 'frames').glob('*_bayer*'))


def test_the_bag_carries_the_raw_as_bayer_rggb16_and_converts_back(dataset, tmp_path):
    from rosbags.highlevel import AnyReader

    from uw_dataset.cli.main import main
    assert main(['-q', 'bag', str(dataset)]) == 0
    with AnyReader([dataset / 'bag']) as reader:
        conns = [c for c in reader.connections if c.topic == '/cam0/bayer']
        assert conns and conns[0].msgtype == 'sensor_msgs/msg/Image'
        _, _, data = next(reader.messages(connections=conns))
        msg = reader.deserialize(data, conns[0].msgtype)
    assert msg.encoding == 'bayer_rggb16' and msg.step == 320
    raw = np.frombuffer(msg.data.tobytes(), np.uint16).reshape(120, 160)
    assert np.array_equal(raw, _frames(dataset, 'cam0_bayer')[0])
    assert main(['-q', 'convert', str(dataset / 'bag'), str(tmp_path / 'euroc')]) == 0
    assert np.array_equal(_frames(tmp_path / 'euroc', 'cam0_bayer')[0], raw)
