# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset simulate`` / ``plot`` / ``check`` end to end."""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import yaml

from uw_dataset.cli.main import main
from uw_dataset.config.scenario import load_scenario
from uw_dataset.io.trajectory_csv import read_trajectory

HEADER = ('t_ns,s_x,s_y,s_z,theta_x,theta_y,theta_z,ds_x,ds_y,ds_z,dtheta_x,dtheta_y,dtheta_z,'
          'dds_x,dds_y,dds_z,ddtheta_x,ddtheta_y,ddtheta_z,u_x,u_y,u_z,tau_x,tau_y,tau_z')


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_simulate_writes_trajectory_resolved_scenario_and_is_byte_identical(tmp_path, config_dir):
    outs = [tmp_path / 'a', tmp_path / 'b']
    for out in outs:
        assert main(['-q', 'simulate', str(config_dir / 'demo.yaml'), '-o', str(out)]) == 0
    traj = outs[0] / 'trajectory.csv'
    assert traj.read_text().split('\n', 1)[0] == HEADER
    assert _sha(traj) == _sha(outs[1] / 'trajectory.csv')
    assert _sha(outs[0] / 'waypoint_events.csv') == _sha(outs[1] / 'waypoint_events.csv')
    resolved = load_scenario(outs[0] / 'scenario.resolved.yaml')
    assert resolved == load_scenario(config_dir / 'demo.yaml')
    stamps, data = read_trajectory(traj)
    assert stamps[0] == 0 and np.all(np.diff(stamps) == 1_000_000)
    assert data.shape[1] == 24
    # start at rest on the first waypoint
    np.testing.assert_array_equal(data[0, :6], resolved.waypoints.poses[0].pose)
    np.testing.assert_array_equal(data[0, 6:], 0.0)
    summary = yaml.safe_load((outs[0] / 'simulation_summary.yaml').read_text())
    assert summary['samples'] == stamps.size
    assert summary['vehicles'][0]['end_reason'] == 'last_waypoint'


def test_csv_values_are_the_simulated_states(tmp_path, config_dir):
    from conftest import simulated

    _, traj = simulated('demo.yaml')
    out = tmp_path / 'o'
    assert main(['-q', 'simulate', str(config_dir / 'demo.yaml'), '-o', str(out)]) == 0
    stamps, data = read_trajectory(out / 'trajectory.csv')
    np.testing.assert_array_equal(stamps, traj.stamps_ns)
    scale = np.maximum(np.abs(traj.data), 1e-300)
    assert np.max(np.abs(data - traj.data) / scale) < 1e-15


def test_existing_dataset_is_not_overwritten_without_flag(tmp_path, config_dir, capsys):
    out = tmp_path / 'o'
    scenario = str(config_dir / 'waypoints_single.yaml')
    assert main(['-q', 'simulate', scenario, '-o', str(out)]) == 0
    before = _sha(out / 'trajectory.csv')
    assert main(['-q', 'simulate', str(config_dir / 'demo.yaml'), '-o', str(out)]) == 2
    assert 'already holds a dataset' in capsys.readouterr().err
    assert _sha(out / 'trajectory.csv') == before
    assert main(['-q', 'simulate', str(config_dir / 'demo.yaml'), '-o', str(out),
                 '--overwrite']) == 0
    assert _sha(out / 'trajectory.csv') != before
    assert not list(out.glob('.*tmp*'))


def test_foreign_non_empty_folder_is_refused(tmp_path, config_dir, capsys):
    out = tmp_path / 'o'
    out.mkdir()
    (out / 'thesis.pdf').write_text('precious')
    assert main(['-q', 'simulate', str(config_dir / 'demo.yaml'), '-o', str(out)]) == 2
    assert 'not empty' in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ['thesis.pdf']


def test_plot_draws_the_vcs_figures(tmp_path, config_dir):
    out = tmp_path / 'o'
    assert main(['-q', 'simulate', str(config_dir / 'waypoints_single.yaml'), '-o',
                 str(out)]) == 0
    assert main(['-q', 'plot', str(out)]) == 0
    for name in ('states.png', 'derivatives.png', 'inputs.png', 'path_3d.png', 'mav0_imu0.png',
                 'mav0_depth_pressure.png', 'mav0_trajectory_3d.png'):
        png = out / 'plots' / name
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
        assert png.stat().st_size > 10_000


def test_plot_of_a_folder_without_dataset_is_one_line_error(tmp_path, capsys):
    assert main(['plot', str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'run "uw-dataset simulate" first' in err[0]


def test_check_prints_the_resolved_scenario(config_dir, capsys):
    assert main(['check', str(config_dir / 'demo.yaml')]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    expected = load_scenario(config_dir / 'demo.yaml').vehicle.mass_kg
    assert printed['vehicles'][0]['vehicle']['mass_kg'] == expected


def test_overwrite_removes_the_stale_bag(tmp_path, config_dir):
    out = tmp_path / 'o'
    scenario = str(config_dir / 'waypoints_single.yaml')
    assert main(['-q', 'simulate', scenario, '-o', str(out)]) == 0
    assert main(['-q', 'bag', str(out)]) == 0
    assert main(['-q', 'simulate', scenario, '-o', str(out), '--overwrite']) == 0
    assert not (out / 'bag').exists()
    assert main(['-q', 'bag', str(out)]) == 0


def test_every_command_has_one_parser_and_one_runner():
    """cli/main.py keeps one table of commands: each subcommand is parsed and run."""
    from uw_dataset.cli.main import _COMMANDS, build_parser
    subparsers = [a for a in build_parser()._actions if a.__class__.__name__ ==
                  '_SubParsersAction'][0]
    assert sorted(subparsers.choices) == sorted(_COMMANDS)


def test_the_estimator_stacks_of_the_parser_are_the_writers():
    from uw_dataset.cli.main import ESTIMATOR_STACKS
    from uw_dataset.io.estimators import WRITERS
    assert ESTIMATOR_STACKS == tuple(WRITERS)
