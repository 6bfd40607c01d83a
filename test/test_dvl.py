# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""DVL and altimeter (sensors.dvl, sensors.altimeter) against independent computations.

We cast with Embree (trimesh's ray_pyembree); the test casts again with trimesh's pure
numpy triangle intersector. Velocities are recomputed from trajectory.csv with SciPy's
rotations and Euler-rate kinematics written here. A Fossen vehicle climbs out of the
DVL's range over the procedural seafloor in a current, so bottom lock, dropouts and
the water-track fallback all occur.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from helpers import csv_stamps, start_ns
from uw_dataset.cli.main import main
from uw_dataset.io.opencv_yaml import node_matrix, read_opencv_yaml
from uw_dataset.pipeline.layout import DatasetLayout

pytest.importorskip('bpy', reason='the scene (OUT/scene/scene.ply) is built with Blender')
trimesh = pytest.importorskip('trimesh')

CURRENT = [0.05, -0.02, 0.0]
MAX_ALT_M = 2.5
SCENARIO = {
    'sequence': {'id': '06', 'duration_s': 30, 'end_at_last_waypoint': False},
    'vehicle': {'model': 'fossen'},
    'environment': {'current_m_s': CURRENT},
    'waypoints': {'handover': 'hard', 'threshold': 0.2,
                  'poses': [[0, 0, 2, 0, 0, 0], [4, 1, 1.0, 0, 0, 1.0], [2, 3, 3.5, 0, 0, 0.5]]},
    'sensors': {'dvl': [{'max_altitude_m': MAX_ALT_M, 'min_altitude_m': 0.3,
                         'velocity_noise_fraction': 0.01, 'velocity_noise_m_s': 0.002,
                         'mount': {'translation_m': [0.1, 0.05, -0.1],
                                   'rotation': {'rpy_rad': [math.pi, 0, 0.3]}}}],
                'altimeter': [{'max_range_m': 3.0}],
                'cameras': [{'resolution': [64, 36], 'rate_hz': 1}]},
    'scene': {'terrain': {'size_m': [20, 20]}},
    'seed': 2,
}


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('dvl')
    (root / 'dvl.yaml').write_text(yaml.safe_dump(SCENARIO))
    out = root / 'out'
    assert main(['-q', 'simulate', str(root / 'dvl.yaml'), '-o', str(out)]) == 0
    return out


def _csv(path: Path) -> np.ndarray:
    return np.loadtxt(path, delimiter=',', comments='#', ndmin=2)


def _sensor_motion(out: Path, folder: str, rate_hz: float):
    """World rotation, position and velocity of a sensor, from trajectory.csv alone."""
    traj = np.loadtxt(DatasetLayout(out).trajectory('0'), delimiter=',', skiprows=1)
    traj = traj[::int(round(1000 / rate_hz))]
    theta, dtheta = traj[:, 4:7], traj[:, 10:13]
    r_wb = Rotation.from_euler('xyz', theta)               # extrinsic x, y, z: Rz Ry Rx
    cx, sx = np.cos(theta[:, 0]), np.sin(theta[:, 0])
    cy, sy = np.cos(theta[:, 1]), np.sin(theta[:, 1])
    omega_b = np.column_stack([dtheta[:, 0] - sy * dtheta[:, 2],
                               cx * dtheta[:, 1] + sx * cy * dtheta[:, 2],
                               -sx * dtheta[:, 1] + cx * cy * dtheta[:, 2]])
    mount = node_matrix(read_opencv_yaml(out / 'mav0' / folder / 'sensor.yaml')['T_base_link_S'])
    lever_w = r_wb.apply(mount[:3, 3])
    position = traj[:, 1:4] + lever_w
    velocity = traj[:, 7:10] + np.cross(r_wb.apply(omega_b), lever_w)
    return r_wb * Rotation.from_matrix(mount[:3, :3]), position, velocity, traj[:, 0]


def _reference_ranges(out: Path, rotation, position, directions_s: np.ndarray) -> np.ndarray:
    from trimesh.ray.ray_triangle import RayMeshIntersector
    mesh = trimesh.load(DatasetLayout(out).scene_mesh, force='mesh')
    caster = RayMeshIntersector(mesh)
    n, m = len(position), len(directions_s)
    dirs = np.stack([rotation.apply(d) for d in directions_s], axis=1).reshape(-1, 3)
    origins = np.repeat(position, m, axis=0)
    hits, index, _ = caster.intersects_location(origins, dirs, multiple_hits=False)
    ranges = np.full(n * m, np.inf)
    ranges[index] = np.linalg.norm(hits - origins[index], axis=1)
    return ranges.reshape(n, m)


@pytest.fixture(scope='module')
def dvl(dataset):
    doc = read_opencv_yaml(dataset / 'mav0' / 'dvl0' / 'sensor.yaml')
    beams = node_matrix(doc['beam_unit_vectors'])
    rotation, position, velocity, stamps = _sensor_motion(dataset, 'dvl0', 5.0)
    ranges = _reference_ranges(dataset, rotation, position, beams)
    return {'clean': _csv(dataset / 'mav0' / 'dvl0_clean' / 'data.csv'),
            'noisy': _csv(dataset / 'mav0' / 'dvl0' / 'data.csv'), 'beams': beams,
            'rotation': rotation, 'velocity': velocity, 'stamps': stamps, 'ranges': ranges,
            'folder': dataset / 'mav0' / 'dvl0_clean', 'out': dataset}


def test_beams_are_the_janus_configuration(dvl):
    beams = dvl['beams']
    assert beams.shape == (4, 3)
    np.testing.assert_allclose(np.degrees(np.arccos(beams[:, 2])), 30.0)
    np.testing.assert_allclose(beams.sum(axis=0)[:2], 0.0, atol=1e-15)


def test_beam_ranges_equal_an_independent_ray_cast_within_1_mm(dvl):
    clean, ranges = dvl['clean'], dvl['ranges']
    stamps = csv_stamps(dvl['folder'] / 'data.csv') - start_ns(dvl['out'])      # sim time
    assert np.array_equal(stamps, dvl['stamps'].astype(np.int64))
    ours = clean[:, 6:10]
    locked = ours >= 0
    assert locked.sum() > 200
    assert np.max(np.abs(ours[locked] - ranges[locked])) < 1e-3


def test_dropouts_exactly_where_the_altitude_leaves_the_range(dvl):
    clean, ranges = dvl['clean'], dvl['ranges']
    vertical = ranges * math.cos(math.radians(30.0))
    expected = (vertical >= 0.3) & (vertical <= MAX_ALT_M)
    near_edge = (np.abs(vertical - MAX_ALT_M) < 1e-3) | (np.abs(vertical - 0.3) < 1e-3)
    locked = clean[:, 6:10] >= 0
    assert np.array_equal(locked[~near_edge], expected[~near_edge])
    assert (~expected).any() and expected.any()          # both happen in this run
    bottom = expected.sum(axis=1) >= 3
    assert np.array_equal((clean[:, 4] == 1)[~near_edge.any(axis=1)],
                          bottom[~near_edge.any(axis=1)])


def test_bottom_velocity_is_the_true_velocity_in_the_dvl_frame_to_1e9(dvl):
    clean = dvl['clean']
    v_s = dvl['rotation'].inv().apply(dvl['velocity'])
    bottom = clean[:, 4] == 1
    assert bottom.sum() > 50 and np.abs(v_s[bottom]).max() > 0.1
    assert np.max(np.abs(clean[bottom, 1:4] - v_s[bottom])) < 1e-9


def test_water_track_reports_the_velocity_through_the_water(dvl):
    clean = dvl['clean']
    water = clean[:, 4] == 2
    assert water.sum() > 5                               # the vehicle climbs out of range
    v_rel = dvl['rotation'].inv().apply(dvl['velocity'] - np.array(CURRENT))
    assert np.max(np.abs(clean[water, 1:4] - v_rel[water])) < 1e-9


def test_noise_is_seeded_and_of_the_configured_size(dvl, dataset):
    noisy, clean = dvl['noisy'], dvl['clean']
    assert np.array_equal(noisy[:, 4], clean[:, 4])       # same locks: geometry decides
    beam_error = noisy[:, 10:14] - clean[:, 10:14]
    sigma = 0.01 * np.abs(clean[:, 10:14]) + 0.002
    z = beam_error / sigma
    assert 0.9 < np.std(z) < 1.1 and abs(np.mean(z)) < 0.1


def test_altimeter_range_equals_an_independent_cast(dataset):
    rotation, position, _, _ = _sensor_motion(dataset, 'alt0', 10.0)
    ranges = _reference_ranges(dataset, rotation, position, np.array([[0.0, 0.0, 1.0]]))[:, 0]
    clean = _csv(dataset / 'mav0' / 'alt0_clean' / 'data.csv')
    valid = clean[:, 2] == 1
    assert valid.any() and (~valid).any()
    assert np.max(np.abs(clean[valid, 1] - ranges[valid])) < 1e-3
    assert np.all(ranges[~valid] > 3.0 - 1e-3)
    assert np.all(clean[~valid, 1] == -1)


def test_bag_decodes_with_rosbags_and_with_mcaps_own_ros2_decoder(dataset, dvl):
    """The Dvl type is not in any store: both readers take it from the bag's schema text."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    assert main(['-q', 'bag', str(dataset)]) == 0
    bag = dataset / 'bag'
    clean = dvl['clean']
    with AnyReader([bag]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns['/dvl0_clean'].msgtype == 'marine_acoustic_msgs/msg/Dvl'
        assert conns['/dvl0_clean/twist'].msgtype == \
            'geometry_msgs/msg/TwistWithCovarianceStamped'
        assert conns['/alt0'].msgtype == 'sensor_msgs/msg/Range'
        got = [reader.deserialize(raw, c.msgtype) for c, _, raw in
               reader.messages(connections=[conns['/dvl0_clean']])]
        twists = [reader.deserialize(raw, c.msgtype) for c, _, raw in
                  reader.messages(connections=[conns['/dvl0_clean/twist']])]
    assert len(got) == len(clean)
    np.testing.assert_array_equal([[m.velocity.x, m.velocity.y, m.velocity.z] for m in got],
                                  clean[:, 1:4])
    np.testing.assert_array_equal([m.velocity_mode for m in got], clean[:, 4])
    np.testing.assert_array_equal([m.range for m in got], clean[:, 6:10])
    np.testing.assert_allclose([[v.x, v.y, v.z] for v in got[0].beam_unit_vec], dvl['beams'])
    assert got[0].header.frame_id == 'dvl0'
    assert len(twists) == int(np.sum(clean[:, 4] != 0))
    with open(next(bag.glob('*.mcap')), 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        decoded = [msg for _, channel, _, msg in reader.iter_decoded_messages(
            topics=['/dvl0_clean'])]
    assert len(decoded) == len(clean)
    np.testing.assert_array_equal([m.altitude for m in decoded], clean[:, 5])
    assert decoded[0].beam_ranges_valid and len(decoded[0].beam_unit_vec) == 4


def test_bag_converts_back_to_dvl_and_altimeter_folders(dataset, tmp_path):
    if not (dataset / 'bag').exists():
        assert main(['-q', 'bag', str(dataset)]) == 0
    euroc = tmp_path / 'euroc'
    assert main(['-q', 'convert', str(dataset / 'bag'), str(euroc)]) == 0
    for name, atol in (('dvl0', 1e-6), ('dvl0_clean', 1e-6), ('alt0', 1e-6)):
        ours = _csv(dataset / 'mav0' / name / 'data.csv')
        back = _csv(euroc / 'mav0' / name / 'data.csv')
        # beam velocities and altimeter ranges travel as float32 in their messages
        np.testing.assert_allclose(back, ours, rtol=1e-6, atol=atol)
    beams = node_matrix(read_opencv_yaml(euroc / 'mav0' / 'dvl0' / 'sensor.yaml')
                        ['beam_unit_vectors'])
    np.testing.assert_allclose(beams, node_matrix(read_opencv_yaml(
        dataset / 'mav0' / 'dvl0' / 'sensor.yaml')['beam_unit_vectors']))
