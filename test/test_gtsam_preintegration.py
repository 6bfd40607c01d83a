# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Independent check: GTSAM's IMU preintegration against our ground truth.

Started from the ground-truth state of the IMU frame, GTSAM integrates 1 s of
``imu0_clean`` (as written to disk) and must land on the ground truth at the
window's end within 2 mm and 0.05 degrees.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers import scenario
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml

gtsam = pytest.importorskip('gtsam', reason='gtsam not installed (pip install gtsam)')

CONFIG = Path(__file__).resolve().parents[1] / 'config'
WINDOW_S = 1.0


def _read(path: Path) -> np.ndarray:
    return np.loadtxt(path, delimiter=',', comments='#', ndmin=2)


def _worst_window_errors(out: Path, gravity: float = 9.81) -> tuple[float, float, int]:
    imu = _read(out / 'mav0' / 'imu0_clean' / 'data.csv')
    gt = _read(out / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv')
    np.testing.assert_array_equal(imu[:, 0], gt[:, 0])
    dt = np.diff(imu[:, 0]) * 1e-9
    n = int(round(WINDOW_S / dt[0]))
    params = gtsam.PreintegrationParams.MakeSharedU(gravity)
    for setter in (params.setAccelerometerCovariance, params.setGyroscopeCovariance,
                   params.setIntegrationCovariance):
        setter(np.eye(3) * 1e-8)
    zero = gtsam.imuBias.ConstantBias()
    worst_p = worst_r = 0.0
    windows = 0
    for k0 in range(0, len(imu) - n, n):
        pim = gtsam.PreintegratedImuMeasurements(params, zero)
        for k in range(k0, k0 + n):
            pim.integrateMeasurement(imu[k, 4:7], imu[k, 1:4], dt[k])
        q0 = gt[k0, 4:8]
        start = gtsam.NavState(gtsam.Rot3.Quaternion(*q0), gt[k0, 1:4], gt[k0, 8:11])
        end = pim.predict(start, zero)
        k1 = k0 + n
        worst_p = max(worst_p, float(np.linalg.norm(end.position() - gt[k1, 1:4])))
        rel = end.attitude().between(gtsam.Rot3.Quaternion(*gt[k1, 4:8]))
        worst_r = max(worst_r, float(np.degrees(np.linalg.norm(gtsam.Rot3.Logmap(rel)))))
        windows += 1
    return worst_p, worst_r, windows


@pytest.mark.parametrize('name', ['demo.yaml', 'bluerov2.yaml', 'waypoints_single.yaml',
                                  'waypoints_double.yaml',
                                  'unit_step.yaml'])
def test_gtsam_reproduces_ground_truth_on_bundled_scenarios(tmp_path, name):
    out = tmp_path / 'out'
    assert main(['-q', 'simulate', str(CONFIG / name), '-o', str(out)]) == 0
    pos, rot, windows = _worst_window_errors(out)
    assert windows >= 20
    assert pos < 2e-3, pos
    assert rot < 0.05, rot


def test_gtsam_large_rotations_all_axes_with_lever_arm(tmp_path):
    imu = {'name': 'imu0', 'noise': 'none',
           'mount': {'translation_m': [0.3, 0.4, 0.0],            # 0.5 m lever arm
                     'rotation': {'rpy_rad': [0.3, -0.2, 1.0]}}}
    sc = scenario([[0, 0, 0, 0, 0, 0], [1, -1, 0.5, 2.0, -1.5, 3.0],
                   [-0.5, 0.5, 1.0, -1.0, 1.2, -2.0], [0, 0, 0, 3.0, 0.5, 1.0]],
                  handover='soft', threshold=0.3, imu=imu, duration_s=60.0)
    path = tmp_path / 'tumble.yaml'
    path.write_text(dump_scenario_yaml(sc))
    out = tmp_path / 'out'
    assert main(['-q', 'simulate', str(path), '-o', str(out)]) == 0
    gyro = _read(out / 'mav0' / 'imu0_clean' / 'data.csv')[:, 1:4]
    assert np.max(np.linalg.norm(gyro, axis=1)) > 0.4        # it really tumbles
    pos, rot, windows = _worst_window_errors(out)
    assert windows >= 50
    assert pos < 2e-3, pos
    assert rot < 0.05, rot
