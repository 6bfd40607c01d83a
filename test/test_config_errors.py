# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Bad scenario input: one-line error naming the field, exit code 2, no output left.

Each case writes a broken scenario, runs ``uw-dataset simulate`` in-process and
checks the contract the README promises.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from uw_dataset.cli.main import main

GOOD = {
    'sequence': {'id': '01', 'duration_s': 2},
    'rates': {'sim_hz': 1000, 'imu_hz': 200, 'camera_hz': 10},
    'vehicle': {'preset': 'thesis'},
    'controller': {'preset': 'thesis'},
    'waypoints': {'handover': 'soft', 'degree': 4, 'threshold': 0.3,
                  'poses': [[0, 0, 0, 0, 0, 0], {'pose': [1, 0, 0, 0, 0, 0], 'threshold': 0.1}]},
    'seed': 1,
}


def _with(path: str, value):
    data = yaml.safe_load(yaml.safe_dump(GOOD))
    node = data
    keys = path.split('.')
    for key in keys[:-1]:
        node = node[int(key)] if isinstance(node, list) else node[key]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return data


MIRROR = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]     # orthonormal, det = -1

# (case id, scenario text, expected substring of the error line)
CASES = [
    ('malformed_yaml', 'sequence: {id: "01", duration_s: 2\nrates: [', 'malformed YAML: line'),
    ('unknown_top_key', {**GOOD, 'sede': 1}, 'sede: unknown key'),
    ('unknown_nested_key', _with('vehicle.mas_kg', 20), 'vehicle.mas_kg: unknown key'),
    ('unknown_key_suggests_closest', _with('sequence.end_at_last_waypont', True),
     'sequence.end_at_last_waypont: unknown key; did you mean end_at_last_waypoint?'),
    ('misspelt_required_key_is_named',
     {**GOOD, 'sequence': {'id': '01', 'duraton_s': 2}},
     "sequence.duration_s: missing required field (found unknown key 'duraton_s'"),
    ('wrong_vector_length', _with('waypoints.poses.0', [0, 0, 0, 0, 0]),
     'waypoints.poses[0]: expected 6 values, got 5'),
    ('wrong_q_length', _with('controller.Q', [1.0] * 11), 'controller.Q: expected 12 values'),
    ('nan_value', _with('vehicle.mass_kg', float('nan')), 'vehicle.mass_kg: must be finite'),
    ('inf_value', _with('waypoints.poses.1.pose', [1, 0, float('inf'), 0, 0, 0]),
     'waypoints.poses[1].pose[2]: must be finite'),
    ('imu_rate_not_divisor', _with('rates.imu_hz', 300),
     'rates.imu_hz: sim_hz (1000) must be an integer multiple of imu_hz (300)'),
    ('camera_rate_not_divisor', _with('rates.camera_hz', 3),
     'rates.camera_hz: sim_hz (1000) must be an integer multiple of camera_hz (3)'),
    ('empty_waypoints', _with('waypoints.poses', []), 'waypoints.poses: needs at least 2'),
    ('single_waypoint', _with('waypoints.poses', [[0] * 6]), 'waypoints.poses: needs at least 2'),
    ('identical_consecutive_waypoints',
     _with('waypoints.poses', [[0] * 6, [1, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]]),
     'waypoints.poses[2]: identical to poses[1]'),
    ('zero_mass', _with('vehicle.mass_kg', 0), 'vehicle.mass_kg: must be > 0'),
    ('negative_radius', _with('vehicle.radius_m', -1.0), 'vehicle.radius_m: must be > 0'),
    ('non_negative_input_pole', _with('controller.input_poles', [-8, -8, 0, -7, -7, -7]),
     'controller.input_poles[2]: must be < 0'),
    ('sequence_id_too_long', _with('sequence.id', '001'),
     'sequence.id: must be two characters of [0-9a-zA-Z]'),
    ('sequence_id_bad_symbol', _with('sequence.id', 'a_'),
     'sequence.id: must be two characters of [0-9a-zA-Z]'),
    ('sequence_id_unquoted_number', _with('sequence.id', 12), 'sequence.id: write the id as a'),
    ('string_for_number', _with('sequence.duration_s', 'long'),
     'sequence.duration_s: expected a number'),
    ('unknown_handover', _with('waypoints.handover', 'smooth'),
     'waypoints.handover: must be one of hard, soft'),
    ('duplicate_key', 'seed: 1\nseed: 2\n', "duplicate key 'seed'"),
    ('mount_not_a_rotation',
     {**GOOD, 'sensors': {'imu': [{'mount': {'rotation': {'matrix': MIRROR}}}]}},
     'sensors.imu[0].mount.rotation.matrix: not a rotation'),
    ('mount_not_orthonormal',
     {**GOOD, 'sensors': {'cameras': [{'mount': {'rotation': {'matrix': [[0.7071, -0.7071, 0],
                                                                         [0.7071, 0.7071, 0],
                                                                         [0, 0, 1]]}}}]}},
     'sensors.cameras[0].mount.rotation.matrix: not a rotation'),
    ('quaternion_not_unit',
     {**GOOD, 'sensors': {'imu': [{'mount': {'rotation': {'quaternion_wxyz': [1, 1, 0, 0]}}}]}},
     'sensors.imu[0].mount.rotation.quaternion_wxyz: not a unit quaternion'),
    ('negative_noise',
     {**GOOD, 'sensors': {'imu': [{'noise': {'profile': 'adis16448',
                                             'gyroscope_noise_density': -1e-4}}]}},
     'sensors.imu[0].noise.gyroscope_noise_density: must be >= 0'),
    ('unknown_noise_profile', {**GOOD, 'sensors': {'imu': [{'noise': 'adis'}]}},
     "sensors.imu[0].noise: unknown noise profile 'adis'"),
    ('imu_rate_not_dividing_sim', {**GOOD, 'sensors': {'imu': [{'rate_hz': 300}]}},
     'sensors.imu[0].rate_hz: sim_hz (1000) must be an integer multiple of rate_hz (300)'),
    ('camera_rate_not_dividing_sim', {**GOOD, 'sensors': {'cameras': [{'rate_hz': 7}]}},
     'sensors.cameras[0].rate_hz: sim_hz (1000) must be an integer multiple of rate_hz (7)'),
    ('unknown_camera_type', {**GOOD, 'sensors': {'cameras': [{'type': 'X'}]}},
     "sensors.cameras[0].type: unknown camera type 'X'"),
    ('duplicate_sensor_names',
     {**GOOD, 'sensors': {'imu': [{'name': 'imu0'}], 'cameras': [{'name': 'imu0'}]}},
     "sensors.cameras[0].name: duplicate sensor name 'imu0'"),
    ('duplicate_camera_slot', {**GOOD, 'sensors': {'cameras': [{}, {'name': 'cam1'}]}},
     'sensors.cameras[1].number: a camera M0 already exists'),
    ('two_vehicles_same_id',
     {k: v for k, v in GOOD.items() if k not in ('vehicle', 'controller', 'waypoints')}
     | {'vehicles': [{'id': 'a', 'waypoints': GOOD['waypoints']},
                     {'id': 'a', 'waypoints': GOOD['waypoints']}]},
     "vehicles[1].id: duplicate vehicle id 'a'"),
    ('vehicles_and_top_level_mixed', {**GOOD, 'vehicles': [{'waypoints': GOOD['waypoints']}]},
     'vehicle: give vehicle settings inside vehicles:'),
    ('no_imu', {**GOOD, 'sensors': {'imu': []}}, 'sensors.imu: needs at least one IMU'),
    ('unknown_water_preset', {**GOOD, 'scene': {'water': {'preset': 'baltic'}}},
     "scene.water.preset: unknown water preset 'baltic' (known: thesis, clear, coastal, "
     'turbid)'),
    ('unknown_marker_dictionary', {**GOOD, 'scene': {'markers': [{'pose': [0] * 6,
                                                                  'dictionary': 'DICT_9X9'}]}},
     'scene.markers[0].dictionary: must be one of DICT_4X4_50'),
    ('marker_id_outside_dictionary',
     {**GOOD, 'scene': {'markers': [{'pose': [0] * 6, 'ids': [0, 1, 2, 50]}]}},
     'scene.markers[0].ids: DICT_4X4_50 has ids 0..49, got 50'),
    ('negative_spotlight_power', {**GOOD, 'sensors': {'lights': [{'power_w': -5}]}},
     'sensors.lights[0].power_w: must be >= 0'),
    ('beam_angle_and_cone', {**GOOD, 'sensors': {'lights': [{'beam_angle_deg': 60,
                                                             'blend': 1}]}},
     'sensors.lights[0].blend: give beam_angle_deg (a smooth profile) or spot_angle_rad and '
     'blend (a cone), not both'),
    ('beam_angle_flat', {**GOOD, 'sensors': {'lights': [{'beam_angle_deg': 180}]}},
     'sensors.lights[0].beam_angle_deg: must be <= 179'),
    ('mesh_file_missing', {**GOOD, 'scene': {'terrain': {'mesh': {'path': 'nowhere.obj'}}}},
     'nowhere.obj: no such mesh file'),
    ('mesh_file_unreadable', {**GOOD, 'scene': {'terrain': {'mesh': {'path': 'folder.obj'}}}},
     'folder.obj: cannot read'),
    ('mesh_format_unknown', {**GOOD, 'scene': {'terrain': {'mesh': {'path': 'terrain.stl'}}}},
     'terrain.stl: unsupported mesh format'),
    ('terrain_size_not_whole_cells',
     {**GOOD, 'scene': {'terrain': {'size_m': [10.3, 10], 'resolution_m': 0.5}}},
     'scene.terrain.size_m: must be a whole multiple of resolution_m'),
    ('pipeline_turns_mismatch', {**GOOD, 'scene': {'pipeline': {'runs': [2, 3], 'turns': []}}},
     'scene.pipeline.turns: 2 runs need 1 turns, got 0'),
    ('thrusters_rank_deficient',
     {**GOOD, 'vehicle': {'model': 'fossen', 'thrusters': [
         {'position_m': [0.2, y, 0], 'direction': [1, 0, 0]} for y in (-0.1, 0.1)]
         + [{'position_m': [0, 0, 0], 'direction': [0, 1, 0]}]}, 'controller': {}},
     'vehicle.thrusters: the allocation matrix has rank 3 of 6: the thrusters cannot produce '
     'force in'),
    ('mass_matrix_not_positive_definite',
     {**GOOD, 'vehicle': {'model': 'fossen', 'added_mass': [
         [6, 0, 0, 0, 0, 0], [0, 7, 0, 0, 0, 0], [0, 0, 18, 0, 0, 40], [0, 0, 0, 0.2, 0, 0],
         [0, 0, 0, 0, 0.1, 0], [0, 0, 40, 0, 0, 0.2]]}, 'controller': {}},
     'vehicle.added_mass: the mass matrix M_RB + M_A is not positive definite'),
    ('added_mass_not_symmetric',
     {**GOOD, 'vehicle': {'model': 'fossen', 'added_mass': [
         [6, 1, 0, 0, 0, 0], [0, 7, 0, 0, 0, 0], [0, 0, 18, 0, 0, 0], [0, 0, 0, 0.2, 0, 0],
         [0, 0, 0, 0, 0.1, 0], [0, 0, 0, 0, 0, 0.2]]}, 'controller': {}},
     'vehicle.added_mass: matrix is not symmetric'),
    ('thesis_controller_on_fossen',
     {**GOOD, 'vehicle': {'model': 'fossen'}},
     "controller.preset: must be one of bluerov2_heavy; got 'thesis'"),
    ('current_with_thesis_model', {**GOOD, 'environment': {'current_m_s': [0.1, 0, 0]}},
     'environment.current_m_s: the thesis vehicle model has no current'),
    ('pilot_file_missing', {**GOOD, 'reference': {'kind': 'velocity', 'file': 'pilot.csv'}},
     'reference.file: '),
    ('dvl_beam_angle_90', {**GOOD, 'sensors': {'dvl': [{'beam_angle_deg': 90}]}},
     'sensors.dvl[0].beam_angle_deg: must be inside (0, 90) degrees, got 90'),
    ('dvl_beam_angle_0', {**GOOD, 'sensors': {'dvl': [{'beam_angle_deg': 0}]}},
     'sensors.dvl[0].beam_angle_deg: must be > 0'),
    ('dvl_max_not_above_min',
     {**GOOD, 'sensors': {'dvl': [{'min_altitude_m': 5, 'max_altitude_m': 5}]}},
     'sensors.dvl[0].max_altitude_m: max_altitude_m (5) must exceed min_altitude_m (5)'),
    ('dvl_three_beams', {**GOOD, 'sensors': {'dvl': [{'beam_azimuths_deg': [0, 120, 240]}]}},
     'sensors.dvl[0].beam_azimuths_deg: a Janus DVL has 4 beams'),
    ('altimeter_max_below_min',
     {**GOOD, 'sensors': {'altimeter': [{'min_range_m': 2, 'max_range_m': 1}]}},
     'sensors.altimeter[0].max_range_m: max_range_m (1) must exceed min_range_m (2)'),
    ('dvl_without_a_scene',
     {**GOOD, 'sensors': {'dvl': [{}]},
      'scene': {'terrain': {'kind': 'none'}, 'pipeline': {'enabled': False}}},
     'sensors.dvl[0]: there is no scene to cast against'),
    ('sonar_zero_beams', {**GOOD, 'sensors': {'sonar': [{'beams': 0}]}},
     'sensors.sonar[0].beams: a sonar with zero beams has no image'),
    ('sonar_zero_bins', {**GOOD, 'sensors': {'sonar': [{'bins': 0}]}},
     'sensors.sonar[0].bins: a sonar with zero bins has no image'),
    ('sonar_max_not_above_min',
     {**GOOD, 'sensors': {'sonar': [{'min_range_m': 3, 'max_range_m': 2}]}},
     'sensors.sonar[0].max_range_m: max_range_m (2) must exceed min_range_m (3)'),
    ('current_field_with_thesis_model',
     {**GOOD, 'environment': {'current_field': {'amplitude_m_s': 0.1}}},
     'environment.current_field: the thesis vehicle model has no current'),
]


@pytest.mark.parametrize('case, scenario, expected', CASES, ids=[c[0] for c in CASES])
def test_bad_scenario_is_one_line_error_exit_2_no_output(tmp_path: Path, capsys, case,
                                                         scenario, expected):
    path = tmp_path / 'scenario.yaml'
    (tmp_path / 'folder.obj').mkdir()
    if isinstance(scenario, str):
        path.write_text(scenario)
    else:
        path.write_text(yaml.safe_dump(scenario))
    out = tmp_path / 'out'
    code = main(['simulate', str(path), '-o', str(out), '--no-progress'])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith('uw-dataset: error: ')
    assert str(path) in lines[0]
    assert expected in lines[0], lines[0]
    assert not out.exists()


def test_missing_scenario_file(tmp_path: Path, capsys):
    out = tmp_path / 'out'
    code = main(['simulate', str(tmp_path / 'nope.yaml'), '-o', str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err == f'uw-dataset: error: {tmp_path / "nope.yaml"}: no such file'
    assert not out.exists()


def test_console_script_exit_code_and_no_traceback(tmp_path: Path):
    path = tmp_path / 's.yaml'
    path.write_text(yaml.safe_dump(_with('vehicle.mass_kg', -3)))
    proc = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', 'simulate', str(path),
                           '-o', str(tmp_path / 'out')], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 2
    assert 'Traceback' not in proc.stderr
    assert proc.stderr.strip().endswith('vehicle.mass_kg: must be > 0, got -3')
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('command', ['generate', 'render'])
@pytest.mark.parametrize('option', ['--samples', '--uniform-samples'])
def test_sample_counts_below_one_are_refused_before_any_output(tmp_path: Path, capsys, command,
                                                               option):
    path = tmp_path / 's.yaml'
    path.write_text(yaml.safe_dump(GOOD))
    out = tmp_path / 'out'
    args = ['generate', str(path), '-o', str(out)] if command == 'generate' else \
        ['render', str(out)]
    assert main([*args, option, '0']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f'uw-dataset: error: {option}: must be at least 1 sample per pixel, got 0']
    assert not out.exists()
