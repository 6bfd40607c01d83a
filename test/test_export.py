# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Dataset folder contracts, read back with tools we did not write (evo, OpenCV)."""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest
import yaml

from uw_dataset.cli.main import main
from uw_dataset.config.scenario import load_scenario, scenario_to_dict
from uw_dataset.base.rotations import quaternion_wxyz_matrix
from uw_dataset.io.euroc import GT_HEADER, IMU_HEADER

CONFIG = Path(__file__).resolve().parents[1] / 'config'


@pytest.fixture(scope='module')
def demo(tmp_path_factory) -> Path:
    """The demo survey with the default sensor set (EELY500 at 1280 x 720, 10 Hz)."""
    root = tmp_path_factory.mktemp('demo')
    data = yaml.safe_load((CONFIG / 'demo.yaml').read_text())
    del data['sensors']                      # the demo's own camera is shrunk for rendering
    (root / 'demo.yaml').write_text(yaml.safe_dump(data))
    out = root / 'out'
    assert main(['-q', 'simulate', str(root / 'demo.yaml'), '-o', str(out)]) == 0
    return out


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_euroc_headers_and_stamps(demo):
    mav = demo / 'mav0'
    for folder in ('imu0', 'imu0_clean'):
        assert (mav / folder / 'data.csv').read_text().split('\n', 1)[0] == IMU_HEADER
    assert (mav / 'state_groundtruth_estimate0' / 'data.csv').read_text().split('\n')[0] \
        == GT_HEADER
    assert (mav / 'pressure0' / 'data.csv').read_text().split('\n')[0] \
        == '#timestamp [ns],p [Pa],depth [m]'
    cam = (mav / 'cam0' / 'data.csv').read_text().splitlines()
    assert cam[0] == '#timestamp [ns],filename'
    # the demo starts at the default start time, 2025-01-01T00:00:00Z: no stamp is 0
    assert cam[1:3] == ['1735689600000000000,1735689600000000000.png',
                        '1735689600100000000,1735689600100000000.png']
    imu = np.loadtxt(mav / 'imu0' / 'data.csv', delimiter=',', comments='#', dtype=np.int64,
                     usecols=0)
    gt = np.loadtxt(mav / 'state_groundtruth_estimate0' / 'data.csv', delimiter=',',
                    comments='#', dtype=np.int64, usecols=0)
    np.testing.assert_array_equal(imu, gt)
    assert np.all(np.diff(imu) == 5_000_000)


def test_opencv_filestorage_reads_every_sensor_yaml(demo):
    cv2 = pytest.importorskip('cv2')
    files = sorted(demo.glob('mav0/*/sensor.yaml'))
    assert len(files) == 6
    for path in files:
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
        assert fs.isOpened(), path
        t_bs = fs.getNode('T_BS')
        assert int(t_bs.getNode('rows').real()) == 4 and int(t_bs.getNode('cols').real()) == 4
        data = [t_bs.getNode('data').at(i).real() for i in range(16)]
        assert data[12:] == [0.0, 0.0, 0.0, 1.0]
        fs.release()
    cam = cv2.FileStorage(str(demo / 'mav0' / 'cam0' / 'sensor.yaml'), cv2.FILE_STORAGE_READ)
    intr = [cam.getNode('intrinsics').at(i).real() for i in range(4)]
    # EELY500: f = 3.4 mm / 6.624 mm * 1280 px, principal point at the image centre
    assert intr == pytest.approx([657.0048309178744, 657.0048309178744, 639.5, 359.5])
    assert cam.getNode('camera_model').string() == 'pinhole'
    imu = cv2.FileStorage(str(demo / 'mav0' / 'imu0' / 'sensor.yaml'), cv2.FILE_STORAGE_READ)
    assert imu.getNode('gyroscope_noise_density').real() == 1.6968e-04
    assert imu.getNode('accelerometer_random_walk').real() == 3.0e-3


def test_evo_reads_euroc_ground_truth_and_tum_files(demo):
    file_interface = pytest.importorskip('evo.tools.file_interface')
    gt = file_interface.read_euroc_csv_trajectory(
        str(demo / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv'))
    tum = file_interface.read_tum_trajectory_file(str(demo / 'tum' / 'mav0_imu0.txt'))
    assert gt.num_poses == tum.num_poses > 1000
    np.testing.assert_allclose(gt.timestamps, tum.timestamps, atol=1e-9)
    np.testing.assert_allclose(gt.positions_xyz, tum.positions_xyz, atol=1e-12)
    np.testing.assert_allclose(gt.orientations_quat_wxyz, tum.orientations_quat_wxyz,
                               atol=1e-12)
    for name in ('mav0_base_link', 'mav0_cam0', 'mav0_cam0_ref', 'mav0_base_link_ref'):
        traj = file_interface.read_tum_trajectory_file(str(demo / 'tum' / f'{name}.txt'))
        assert traj.num_poses > 100
    ref = file_interface.read_tum_trajectory_file(str(demo / 'tum' / 'mav0_base_link_ref.txt'))
    np.testing.assert_allclose(ref.positions_xyz[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(ref.orientations_quat_wxyz[0], [1, 0, 0, 0], atol=1e-15)


def test_camera_ground_truth_is_the_mounted_optical_frame(demo):
    gt = np.loadtxt(demo / 'mav0' / 'cam0' / 'groundtruth.csv', delimiter=',', comments='#')
    base = np.loadtxt(demo / 'tum' / 'mav0_base_link.txt')
    k = 37   # camera sample 37 = base_link sample 37 * 20 (200 Hz vs 10 Hz)
    row = base[k * 20]
    assert int(round(row[0] * 1e9)) == int(gt[k, 0])
    r_wb = quaternion_wxyz_matrix(np.array([row[7], row[4], row[5], row[6]]))
    r_wc = quaternion_wxyz_matrix(gt[k, 4:8])
    optical_in_b = r_wb.T @ r_wc
    np.testing.assert_allclose(optical_in_b, [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-12)
    np.testing.assert_allclose(gt[k, 1:4], row[1:4] + r_wb @ [0.3, 0.0, 0.0], atol=1e-12)


def test_kalibr_files(demo):
    imu = yaml.safe_load((demo / 'mav0' / 'kalibr' / 'imu.yaml').read_text())['imu0']
    assert imu['update_rate'] == 200.0 and imu['gyroscope_noise_density'] == 1.6968e-04
    cam = yaml.safe_load((demo / 'mav0' / 'kalibr' / 'camchain.yaml').read_text())['cam0']
    t_cam_imu = np.array(cam['T_cam_imu'])
    # a point 1 m ahead of the IMU is 0.7 m ahead of the camera on its optical axis
    np.testing.assert_allclose(t_cam_imu @ [1.0, 0, 0, 1], [0, 0, 0.7, 1], atol=1e-12)
    assert cam['resolution'] == [1280, 720] and cam['timeshift_cam_imu'] == 0.0
    assert cam['distortion_model'] == 'radtan' and cam['rostopic'] == '/cam0/image_raw'


def test_pressure_is_absolute_and_matches_depth(demo):
    rows = np.loadtxt(demo / 'mav0' / 'pressure0_clean' / 'data.csv', delimiter=',',
                      comments='#')
    base = np.loadtxt(demo / 'tum' / 'mav0_base_link.txt')
    np.testing.assert_allclose(rows[:, 2], 90.0 - base[:, 3], atol=1e-12)
    np.testing.assert_allclose(rows[:, 1], 101325.0 + 1025.0 * 9.81 * rows[:, 2], rtol=1e-15)
    thesis = np.loadtxt(demo / 'thesis' / 'seq01_veh0_pressure0.csv', delimiter=',',
                        skiprows=1)
    assert thesis.shape == (rows.shape[0], 2)


def test_thesis_imu_csv_is_accelerometer_first(demo):
    thesis = np.loadtxt(demo / 'thesis' / 'seq01_veh0_imu0_clean.csv', delimiter=',',
                        skiprows=1)
    euroc = np.loadtxt(demo / 'mav0' / 'imu0_clean' / 'data.csv', delimiter=',', comments='#')
    np.testing.assert_array_equal(thesis[:, 1:4], euroc[:, 4:7])
    np.testing.assert_array_equal(thesis[:, 4:7], euroc[:, 1:4])


def _run(tmp_path: Path, name: str, data: dict) -> Path:
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / name
    assert main(['-q', 'simulate', str(path), '-o', str(out)]) == 0
    return out


def test_same_seed_identical_files_other_seed_other_noise_same_clean(tmp_path):
    data = scenario_to_dict(load_scenario(CONFIG / 'waypoints_single.yaml'))
    a = _run(tmp_path, 'a', data)
    b = _run(tmp_path, 'b', data)
    data['seed'] = 2
    c = _run(tmp_path, 'c', data)
    files = sorted(p.relative_to(a) for p in a.rglob('*') if p.is_file())
    assert len(files) > 25
    for rel in files:
        assert _sha(a / rel) == _sha(b / rel), rel
    assert _sha(a / 'mav0/imu0_clean/data.csv') == _sha(c / 'mav0/imu0_clean/data.csv')
    assert _sha(a / 'trajectory.csv') == _sha(c / 'trajectory.csv')
    assert _sha(a / 'mav0/imu0/data.csv') != _sha(c / 'mav0/imu0/data.csv')


def test_two_vehicles_give_mav0_and_mav1(tmp_path):
    base = scenario_to_dict(load_scenario(CONFIG / 'waypoints_single.yaml'))
    second = yaml.safe_load(yaml.safe_dump(base['vehicles'][0]))
    second['id'] = '1'
    second['waypoints']['poses'] = second['waypoints']['poses'][:2]
    base['vehicles'].append(second)
    out = _run(tmp_path, 'two', base)
    for mav in ('mav0', 'mav1'):
        assert (out / mav / 'imu0' / 'data.csv').exists()
    assert (out / 'trajectory_veh1.csv').exists()
    n0 = len((out / 'trajectory.csv').read_text().splitlines())
    n1 = len((out / 'trajectory_veh1.csv').read_text().splitlines())
    assert n0 == n1      # one sequence length for all vehicles
    assert _sha(out / 'mav0' / 'imu0' / 'data.csv') != _sha(out / 'mav1' / 'imu0' / 'data.csv')
