# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The forward-looking sonar (sensors.sonar, ``uw-dataset sonar``) against plain geometry.

A world with nothing but one 0.8 m plate standing 5 m ahead, its face towards the
sonar: the beams that see it are those whose azimuth falls on the plate, and along each
the first range bin with a return is the bin of the face plane's distance x / cos(phi),
within one bin. The pings are reproducible to the byte.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from uw_dataset.base.timebase import DEFAULT_START_TIME_NS
from uw_dataset.cli.main import main

pytest.importorskip('bpy', reason='the scene (OUT/scene/scene.ply) is built with Blender')
pytest.importorskip('trimesh')
cv2 = pytest.importorskip('cv2')

PLATE_X, PLATE_Y, SIZE = 5.0, 1.0, 0.8
FACE_X = PLATE_X - 0.05 - 0.0005           # the plate's near face (thickness 5 cm, 0.5 mm gap)
SCENARIO = {
    'sequence': {'id': '07', 'duration_s': 0.4, 'end_at_last_waypoint': False},
    'waypoints': {'handover': 'hard', 'poses': [[0, 0, 1.0, 0, 0, 0], [0.2, 0, 1.0, 0, 0, 0]]},
    'sensors': {'cameras': [{'resolution': [32, 18], 'rate_hz': 5}],
                'sonar': [{'rate_hz': 5, 'max_range_m': 10, 'speckle': False,
                           'noise_floor': 0, 'mount': {'rotation': {'rpy_rad': [0, 0, 0]}}}]},
    'scene': {'terrain': {'kind': 'none'}, 'pipeline': {'enabled': False},
              'markers': [{'name': 'wall', 'pose': [PLATE_X, PLATE_Y, 1.0, 0, math.pi / 2, 0],
                           'size_m': SIZE, 'marker_size_m': 0.3}]},
}


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('sonar')
    (root / 's.yaml').write_text(yaml.safe_dump(SCENARIO))
    out = root / 'out'
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(out)]) == 0
    assert main(['-q', 'sonar', str(out)]) == 0
    return out


def _pings(out: Path) -> list[str]:
    """The pings' stamps as data.csv names them (sim time + the default start time)."""
    lines = (out / 'mav0' / 'sonar0' / 'data.csv').read_text().splitlines()[1:]
    return [line.split(',')[0] for line in lines]


def _first_ping(out: Path) -> tuple[np.ndarray, dict]:
    first = _pings(out)[0]
    polar = cv2.imread(str(out / 'mav0' / 'sonar0' / 'data' / f'{first}.png'),
                       cv2.IMREAD_UNCHANGED)
    truth = dict(np.load(out / 'mav0' / 'sonar0_truth' / 'data' / f'{first}.npz'))
    return polar, truth


def test_the_plate_appears_at_the_bearings_and_ranges_its_geometry_predicts(dataset):
    polar, _ = _first_ping(dataset)
    assert polar.dtype == np.uint16 and polar.shape == (1000, 512)
    azimuths = np.linspace(math.radians(65), -math.radians(65), 512)
    bin_m = (10.0 - 0.5) / 1000
    lit = np.flatnonzero(polar.max(axis=0) > 0)
    # the plate spans y in [0.6, 1.4] at x = FACE_X: these bearings, within one beam
    low = math.atan2(PLATE_Y - SIZE / 2, FACE_X)
    high = math.atan2(PLATE_Y + SIZE / 2, FACE_X)
    expected = np.flatnonzero((azimuths >= low) & (azimuths <= high))
    assert abs(lit.min() - expected.min()) <= 1 and abs(lit.max() - expected.max()) <= 1
    for j in expected[1:-1]:
        first = int(np.flatnonzero(polar[:, j] > 0)[0])
        predicted = int((FACE_X / math.cos(azimuths[j]) - 0.5) / bin_m)
        assert abs(first - predicted) <= 1, (j, first, predicted)


def test_truth_holds_the_exact_range_and_elevation_of_each_pixel(dataset):
    polar, truth = _first_ping(dataset)
    has = np.isfinite(truth['range_m'])
    assert np.array_equal(has, polar > 0) or np.all(polar[has] > 0)
    rows = np.nonzero(has)[0]
    bin_m = (10.0 - 0.5) / 1000
    lower = 0.5 + rows * bin_m
    r = truth['range_m'][has]
    assert np.all((r >= lower - 1e-4) & (r < lower + bin_m + 1e-4))
    elevation = truth['elevation_rad'][has]
    assert np.all(np.abs(elevation) <= math.radians(10.0))
    # (range, elevation, the pixel's beam azimuth) is a point on the plate's face
    phi = np.linspace(math.radians(65), -math.radians(65), 512)[np.nonzero(has)[1]]
    x = r * np.cos(elevation) * np.cos(phi)
    y = r * np.cos(elevation) * np.sin(phi)
    z = r * np.sin(elevation)
    assert np.max(np.abs(x - FACE_X)) < 1e-3
    assert np.all(np.abs(y - PLATE_Y) <= SIZE / 2 + 1e-3)
    assert np.all(np.abs(z) <= SIZE / 2 + 1e-3)
    assert np.ptp(z) > 0.3                     # many elevations share the polar pixels


def test_pings_are_reproducible_and_the_fan_is_written(dataset, tmp_path):
    first, _, third = _pings(dataset)
    assert int(first) == DEFAULT_START_TIME_NS              # sim time 0 + the default start
    fan = cv2.imread(str(dataset / 'mav0' / 'sonar0_fan' / 'data' / f'{first}.png'),
                     cv2.IMREAD_UNCHANGED)
    assert fan.dtype == np.uint8 and fan.max() > 0
    lines = (dataset / 'mav0' / 'sonar0' / 'data.csv').read_text().splitlines()
    assert lines[0] == '#timestamp [ns],filename' and len(lines) == 1 + 3
    before = (dataset / 'mav0' / 'sonar0' / 'data' / f'{third}.png').read_bytes()
    assert main(['-q', 'sonar', str(dataset)]) == 0
    assert (dataset / 'mav0' / 'sonar0' / 'data' / f'{third}.png').read_bytes() == before


def test_bag_holds_projected_sonar_images_decoded_by_rosbags_and_mcap(dataset):
    """marine_acoustic_msgs/ProjectedSonarImage, registered from its .msg text, in the
    frame the message declares (z forward, x up: sonar0_acoustic on /tf_static)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    assert main(['-q', 'bag', str(dataset)]) == 0
    bag = dataset / 'bag'
    polar, _ = _first_ping(dataset)
    with AnyReader([bag]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns['/sonar0'].msgtype == 'marine_acoustic_msgs/msg/ProjectedSonarImage'
        msgs = [reader.deserialize(raw, c.msgtype) for c, _, raw in
                reader.messages(connections=[conns['/sonar0']])]
        static = [reader.deserialize(raw, c.msgtype) for c, _, raw in
                  reader.messages(connections=[conns['/tf_static']])]
    first = msgs[0]
    assert len(msgs) == 3 and first.header.frame_id == 'sonar0_acoustic'
    assert first.image.dtype == 2 and first.image.beam_count == 512
    image = np.frombuffer(bytes(first.image.data), dtype='<u2').reshape(1000, 512)
    assert np.array_equal(image, polar)
    directions = np.array([[v.x, v.y, v.z] for v in first.beam_directions])
    azimuths = np.linspace(math.radians(65), -math.radians(65), 512)
    np.testing.assert_allclose(directions, np.column_stack(
        [np.zeros(512), -np.sin(azimuths), np.cos(azimuths)]), atol=1e-12)
    np.testing.assert_allclose(first.ranges[[0, -1]], [0.5 + 0.00475, 10.0 - 0.00475],
                               atol=1e-5)
    children = {t.child_frame_id: t for m in static for t in m.transforms}
    assert children['sonar0_acoustic'].header.frame_id == 'sonar0'
    with open(next(bag.glob('*.mcap')), 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        decoded = [m for _, _, _, m in reader.iter_decoded_messages(topics=['/sonar0'])]
    assert len(decoded) == 3 and decoded[0].image.beam_count == 512
    assert bytes(decoded[0].image.data) == bytes(first.image.data)


def test_convert_turns_the_sonar_topic_back_into_its_folder(dataset, tmp_path):
    """bag -> EuRoC: the 16-bit pings value for value, the geometry and the mount."""
    from uw_dataset.io.opencv_yaml import node_matrix, read_opencv_yaml
    if not (dataset / 'bag').exists():
        assert main(['-q', 'bag', str(dataset)]) == 0
    assert main(['-q', 'convert', str(dataset / 'bag'), str(tmp_path / 'back')]) == 0
    ours, back = dataset / 'mav0' / 'sonar0', tmp_path / 'back' / 'mav0' / 'sonar0'
    assert (back / 'data.csv').read_text() == (ours / 'data.csv').read_text()
    for png in sorted((ours / 'data').glob('*.png')):
        assert np.array_equal(cv2.imread(str(back / 'data' / png.name), cv2.IMREAD_UNCHANGED),
                              cv2.imread(str(png), cv2.IMREAD_UNCHANGED)), png.name
    a, b = read_opencv_yaml(ours / 'sensor.yaml'), read_opencv_yaml(back / 'sensor.yaml')
    assert (b['beams'], b['bins']) == (a['beams'], a['bins'])
    for key in ('min_range_m', 'max_range_m', 'bin_m', 'horizontal_fov_deg',
                'vertical_fov_deg', 'rate_hz'):           # ranges, beam widths: float32
        assert b[key] == pytest.approx(a[key], rel=1e-6, abs=1e-6), key
    np.testing.assert_allclose(node_matrix(b['beam_azimuths_rad']),
                               node_matrix(a['beam_azimuths_rad']), atol=1e-12)
    np.testing.assert_allclose(node_matrix(b['T_base_link_S']), node_matrix(a['T_base_link_S']),
                               atol=1e-12)


def test_validate_checks_the_pings_and_names_a_bad_one(dataset, tmp_path, capsys):
    import shutil
    assert main(['validate', str(dataset)]) == 0
    assert 'ok   mav0/sonar0: 16-bit 1000 x 512 pings and their truth present -- 3 pings' \
        in capsys.readouterr().out
    copy = tmp_path / 'copy'
    shutil.copytree(dataset, copy, ignore=shutil.ignore_patterns('bag', 'scene'))
    third = _pings(dataset)[2]
    cv2.imwrite(str(copy / 'mav0' / 'sonar0' / 'data' / f'{third}.png'),
                np.zeros((1000, 512), np.uint8))
    assert main(['validate', str(copy)]) == 1
    assert ('FAIL mav0/sonar0: 16-bit 1000 x 512 pings and their truth present -- 1 bad, '
            f'first {third}.png') in capsys.readouterr().out
