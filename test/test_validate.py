# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset validate``: passes on our output, catches the errors it exists for."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from helpers import scenario
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml
from uw_dataset.io.euroc import IMU_HEADER
from uw_dataset.io.fast_csv import format_table


@pytest.fixture(scope='module')
def tumble(tmp_path_factory) -> Path:
    imu = {'name': 'imu0', 'noise': 'adis16448',
           'mount': {'translation_m': [0.3, 0.4, 0.0], 'rotation': {'rpy_rad': [0.3, -0.2, 1.0]}}}
    sc = scenario([[0, 0, 0, 0, 0, 0], [1, -1, 0.5, 2.0, -1.5, 3.0],
                   [0, 0, 0, 3.0, 0.5, 1.0]], handover='soft', threshold=0.3, imu=imu,
                  duration_s=25.0)
    root = tmp_path_factory.mktemp('tumble')
    (root / 's.yaml').write_text(dump_scenario_yaml(sc))
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(root / 'out')]) == 0
    return root / 'out'


def _copy(src: Path, tmp_path: Path) -> Path:
    dst = tmp_path / 'copy'
    shutil.copytree(src, dst)
    return dst


def _validate(out: Path, capsys) -> tuple[int, str]:
    code = main(['validate', str(out)])
    return code, capsys.readouterr().out


def test_validate_passes_on_generated_dataset(tumble, capsys):
    code, report = _validate(tumble, capsys)
    assert code == 0, report
    assert 'FAIL' not in report
    assert 'imu0_clean integrated over 25 windows' in report


def test_validate_catches_gyro_from_euler_rates(tumble, tmp_path, capsys):
    """The classic mistake: gyro = dtheta instead of the body rate."""
    out = _copy(tumble, tmp_path)
    path = out / 'mav0' / 'imu0_clean' / 'data.csv'
    rows = np.loadtxt(path, delimiter=',', comments='#')
    traj = np.loadtxt(out / 'trajectory.csv', delimiter=',', skiprows=1)[::5]
    rows[:, 1:4] = traj[:, 10:13]          # dtheta_x, dtheta_y, dtheta_z as if body rates
    path.write_bytes((IMU_HEADER + '\n').encode()
                     + format_table(rows[:, 0].astype(np.int64), rows[:, 1:]))
    code, report = _validate(out, capsys)
    assert code == 1
    assert 'FAIL mav0: imu0_clean integrated' in report


def test_validate_catches_missing_lever_arm(tumble, tmp_path, capsys):
    out = _copy(tumble, tmp_path)
    resolved = out / 'scenario.resolved.yaml'
    text = resolved.read_text().replace('translation_m: [0.3, 0.4, 0.0]',
                                        'translation_m: [0.0, 0.0, 0.0]', 1)
    resolved.write_text(text)
    code, report = _validate(out, capsys)
    assert code == 1
    assert 'FAIL mav0: ground truth = trajectory.csv pose x imu0 mount' in report


def test_validate_catches_missing_file_header_and_row(tumble, tmp_path, capsys):
    out = _copy(tumble, tmp_path)
    (out / 'mav0' / 'pressure0' / 'data.csv').unlink()
    code, report = _validate(out, capsys)
    assert code == 1 and 'pressure0/data.csv: missing' in report

    out = _copy(tumble, tmp_path / 'b')
    path = out / 'mav0' / 'imu0' / 'data.csv'
    lines = path.read_text().splitlines()
    path.write_text('\n'.join(lines[:100] + lines[101:]) + '\n')   # drop one sample
    code, report = _validate(out, capsys)
    assert code == 1 and 'FAIL mav0/imu0: sample count' in report

    out = _copy(tumble, tmp_path / 'c')
    path = out / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv'
    path.write_text(path.read_text().replace('q_RS_w []', 'qw', 1))
    code, report = _validate(out, capsys)
    assert code == 1 and 'header differs' in report


def test_validate_on_a_folder_without_dataset(tmp_path, capsys):
    code, report = _validate(tmp_path, capsys)
    assert code == 1 and 'missing (not a finished dataset)' in report


def test_report_states_the_simulated_duration_not_the_limit(tmp_path):
    """A run that ends at its last waypoint reports how long it ran, not duration_s."""
    import yaml

    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.pipeline.report import write_report
    out = tmp_path / 'out'
    config = Path(__file__).resolve().parents[1] / 'config' / 'waypoints_single.yaml'
    assert main(['-q', 'simulate', str(config), '-o', str(out)]) == 0
    ran = yaml.safe_load((out / 'simulation_summary.yaml').read_text())['duration_s']
    assert ran < 89.0
    text = write_report(out, load_scenario(out / 'scenario.resolved.yaml')).read_text()
    assert f'; {ran:g} s simulated (ended at the last waypoint; sequence.duration_s 90) at ' \
        '1000 Hz' in text
    assert 'at most' not in text
