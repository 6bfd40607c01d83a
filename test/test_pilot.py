# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Velocity reference (reference: {kind: velocity, file: pilot.csv}) without ROS.

A held surge setpoint moves the vehicle by its integral; a piloted live run (setpoints
changed between chunks, as the vehicle node does) recorded as pilot.csv replays
offline bit for bit, for the thesis and the Fossen model.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers import scenario
from uw_dataset.cli.main import main
from uw_dataset.core.pilot import PILOT_HEADER, format_pilot_row
from uw_dataset.core.simulate import make_stepper, simulate
from uw_dataset.pipeline.layout import DatasetLayout

MODELS = {
    'seawater': {'vehicle': {'preset': 'seawater'}, 'controller': {'preset': 'seawater'}},
    'fossen': {'vehicle': {'model': 'fossen', 'preset': 'bluerov2_heavy'},
               'controller': {'preset': 'bluerov2_heavy'}},
}


def _write_pilot(path: Path, rows: list[tuple[int, list[float]]]) -> Path:
    path.write_text('\n'.join([PILOT_HEADER] + [format_pilot_row(t, np.array(v))
                                                for t, v in rows]) + '\n')
    return path


def _piloted(tmp_path: Path, model: str, rows, duration_s: float, start=(0, 0, 2, 0, 0, 0.5)):
    pilot = _write_pilot(tmp_path / 'pilot.csv', rows)
    extra = {**MODELS[model], 'reference': {'kind': 'velocity', 'file': str(pilot)}}
    return scenario([list(start)], duration_s=duration_s, extra=extra)


@pytest.mark.parametrize('model', ['seawater', 'fossen'])
def test_held_surge_moves_the_vehicle_by_its_integral(tmp_path, model):
    # 0.2 m/s surge for 5 s (heading 0.5 rad), then zero: the reference moves 1 m;
    # the vehicle follows and settles there (thesis loop ~13 s, Fossen LQR ~3 s)
    sc = _piloted(tmp_path, model, [(0, [0.2, 0, 0, 0, 0, 0]),
                                    (5_000_000_000, [0, 0, 0, 0, 0, 0])], duration_s=40.0)
    traj = simulate(sc)
    moved = traj.pose[-1, :3] - traj.pose[0, :3]
    expected = np.array([np.cos(0.5), np.sin(0.5), 0.0])
    assert traj.end_reason == 'duration'
    assert abs(np.linalg.norm(moved) - 1.0) < 0.05, moved
    assert np.linalg.norm(moved - expected) < 0.05, moved
    # mid-run the vehicle really moves at the commanded speed (after the transient)
    if model == 'fossen':
        speed = np.linalg.norm(traj.rate[3000:5000, :2], axis=1)
        assert abs(np.median(speed) - 0.2) < 0.01


def test_yaw_rate_and_heave_setpoints_turn_and_dive(tmp_path):
    sc = _piloted(tmp_path, 'fossen', [(0, [0.0, 0, -0.1, 0, 0, 0.2]),
                                       (5_000_000_000, [0, 0, 0, 0, 0, 0])], duration_s=20.0)
    traj = simulate(sc)
    assert abs(traj.pose[-1, 5] - (0.5 + 1.0)) < 0.02
    assert abs(traj.pose[-1, 2] - (2.0 - 0.5)) < 0.02


@pytest.mark.parametrize('model', ['seawater', 'fossen'])
def test_live_piloted_run_replays_offline_bit_for_bit(tmp_path, model):
    sc = _piloted(tmp_path, model, [], duration_s=8.0)
    stepper = make_stepper(sc, live=True)
    rng = np.random.default_rng(5)
    out = np.zeros((stepper.n_max + 1, 24))
    recorded = []
    while not stepper.done:
        if rng.random() < 0.3:                   # the pilot moves the stick between chunks
            stepper.setpoint = rng.uniform(-0.3, 0.3, 6) * [1, 1, 1, 0.2, 0.2, 1]
            recorded.append((int(round(stepper.k * 1e6)), stepper.setpoint.copy()))
        stepper.advance(out[stepper.k:stepper.k + int(rng.integers(20, 400))])
    assert len(recorded) > 5
    replay = _piloted(tmp_path, model, recorded, duration_s=8.0)
    traj = simulate(replay)
    assert traj.data.shape == out.shape
    assert np.array_equal(traj.data, out)


def _cli_error(tmp_path: Path, capsys, pilot_text: str) -> str:
    (tmp_path / 'pilot.csv').write_text(pilot_text)
    path = tmp_path / 'scenario.yaml'
    doc = {'sequence': {'id': '01', 'duration_s': 2}, 'vehicle': {'model': 'fossen'},
           'reference': {'kind': 'velocity', 'file': 'pilot.csv'},
           'waypoints': {'poses': [[0, 0, 0, 0, 0, 0]]}}
    path.write_text(yaml.safe_dump(doc))
    out = tmp_path / 'out'
    assert main(['simulate', str(path), '-o', str(out), '--no-progress']) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('uw-dataset: error: ')
    assert not out.exists()
    return lines[0]


@pytest.mark.parametrize('rows, expected', [
    (['0,0.1,0,0,0,0,0', '5000000,0,0,0,0,0,0', '5000000,0.2,0,0,0,0,0'],
     'line 4: stamp 5000000 ns is not after the previous row'),
    (['0,0.1,0,0,0,0,0', '4000000,0,0,0,0,0,0', '3000000,0.2,0,0,0,0,0'],
     'line 4: stamp 3000000 ns is not after'),
    (['1500,0.1,0,0,0,0,0'], 'line 2: stamp 1500 ns is not on the 1000 Hz sim grid'),
    (['0,0.1,0,0,0'], 'line 2: expected 7 columns, got 5'),
    (['0,0.1,0,nan,0,0,0'], 'line 2: setpoint not finite'),
])
def test_bad_pilot_file_is_one_line_naming_file_and_line(tmp_path, capsys, rows, expected):
    line = _cli_error(tmp_path, capsys, '\n'.join([PILOT_HEADER] + rows) + '\n')
    assert str(tmp_path / 'pilot.csv') in line
    assert expected in line, line


def test_pilot_without_header_is_refused(tmp_path, capsys):
    line = _cli_error(tmp_path, capsys, '0,0.1,0,0,0,0,0\n')
    assert 'line 1: expected the header #t_ns,surge_m_s' in line


def test_changed_pilot_file_is_noticed_by_the_resolved_scenario(tmp_path, capsys):
    _write_pilot(tmp_path / 'pilot.csv', [(0, [0.1, 0, 0, 0, 0, 0])])
    path = tmp_path / 'scenario.yaml'
    path.write_text(yaml.safe_dump({'sequence': {'id': '01', 'duration_s': 1},
                                    'vehicle': {'model': 'fossen'},
                                    'reference': {'kind': 'velocity', 'file': 'pilot.csv'},
                                    'waypoints': {'poses': [[0, 0, 0, 0, 0, 0]]}}))
    out = tmp_path / 'out'
    assert main(['-q', 'simulate', str(path), '-o', str(out)]) == 0
    resolved = DatasetLayout(out).resolved
    assert 'sha256' in resolved.read_text()
    _write_pilot(tmp_path / 'pilot.csv', [(0, [0.2, 0, 0, 0, 0, 0])])
    assert main(['check', str(resolved)]) == 2
    assert 'changed since this scenario was resolved' in capsys.readouterr().err
