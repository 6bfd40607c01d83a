# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset estimator-config`` (issue 33 item 2): each VIO stack's files, read with the
parser the stack uses (OpenCV FileStorage, JSON), hold the keys of the example the stack
ships for EuRoC and the values of our dataset in the stack's conventions.

The key lists below are those of the shipped examples, read with cv2.FileStorage:
OpenVINS v2.7 ``config/euroc_mav/*.yaml``, ORB-SLAM3 ``Examples/Monocular-Inertial/
EuRoC.yaml``, VINS-Fusion ``config/euroc/euroc_stereo_imu_config.yaml`` and
``cam0_pinhole.yaml``, Basalt ``data/euroc_ds_calib.json``
(``tools/estimator_config_check.py`` compares against the files themselves).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from uw_dataset.cli.main import main
from uw_dataset.io.estimators import basalt, orbslam3, vins
from uw_dataset.io.estimators.rig import Rig, RigCamera, RigImu

cv2 = pytest.importorskip('cv2')

OPENVINS_ESTIMATOR = (
    'verbosity use_fej integration use_stereo max_cameras calib_cam_extrinsics '
    'calib_cam_intrinsics calib_cam_timeoffset calib_imu_intrinsics calib_imu_g_sensitivity '
    'max_clones max_slam max_slam_in_update max_msckf_in_update dt_slam_delay gravity_mag '
    'feat_rep_msckf feat_rep_slam feat_rep_aruco try_zupt zupt_chi2_multipler '
    'zupt_max_velocity zupt_noise_multiplier zupt_max_disparity zupt_only_at_beginning '
    'init_window_time init_imu_thresh init_max_disparity init_max_features init_dyn_use '
    'init_dyn_mle_opt_calib init_dyn_mle_max_iter init_dyn_mle_max_time '
    'init_dyn_mle_max_threads init_dyn_num_pose init_dyn_min_deg init_dyn_inflation_ori '
    'init_dyn_inflation_vel init_dyn_inflation_bg init_dyn_inflation_ba init_dyn_min_rec_cond '
    'init_dyn_bias_g init_dyn_bias_a record_timing_information record_timing_filepath '
    'save_total_state filepath_est filepath_std filepath_gt use_klt num_pts fast_threshold '
    'grid_x grid_y min_px_dist knn_ratio track_frequency downsample_cameras num_opencv_threads '
    'histogram_method use_aruco num_aruco downsize_aruco up_msckf_sigma_px '
    'up_msckf_chi2_multipler up_slam_sigma_px up_slam_chi2_multipler up_aruco_sigma_px '
    'up_aruco_chi2_multipler use_mask relative_config_imu relative_config_imucam').split()
OPENVINS_IMU = ('T_i_b accelerometer_noise_density accelerometer_random_walk '
                'gyroscope_noise_density gyroscope_random_walk rostopic time_offset update_rate '
                'model Tw R_IMUtoGYRO Ta R_IMUtoACC Tg').split()
# the example's camera keys, plus timeshift_cam_imu (VioManagerOptions.h reads it)
OPENVINS_CAMERA = ('T_imu_cam cam_overlaps camera_model distortion_coeffs distortion_model '
                   'intrinsics resolution rostopic timeshift_cam_imu').split()
ORBSLAM3_MONO = (
    'File.version Camera.type Camera1.fx Camera1.fy Camera1.cx Camera1.cy Camera1.k1 '
    'Camera1.k2 Camera1.p1 Camera1.p2 Camera.width Camera.height Camera.fps Camera.RGB '
    'IMU.T_b_c1 IMU.NoiseGyro IMU.NoiseAcc IMU.GyroWalk IMU.AccWalk IMU.Frequency '
    'ORBextractor.nFeatures ORBextractor.scaleFactor ORBextractor.nLevels '
    'ORBextractor.iniThFAST ORBextractor.minThFAST Viewer.KeyFrameSize '
    'Viewer.KeyFrameLineWidth Viewer.GraphLineWidth Viewer.PointSize Viewer.CameraSize '
    'Viewer.CameraLineWidth Viewer.ViewpointX Viewer.ViewpointY Viewer.ViewpointZ '
    'Viewer.ViewpointF').split()
# the v1.0 stereo keys (src/Settings.cc): the second camera and the pair
ORBSLAM3_STEREO = ('Camera2.fx Camera2.fy Camera2.cx Camera2.cy Camera2.k1 Camera2.k2 '
                   'Camera2.p1 Camera2.p2 Stereo.T_c1_c2 Stereo.ThDepth').split()
VINS_STEREO = (
    'imu num_of_cam imu_topic image0_topic image1_topic output_path cam0_calib cam1_calib '
    'image_width image_height estimate_extrinsic body_T_cam0 body_T_cam1 multiple_thread '
    'max_cnt min_dist freq F_threshold show_track flow_back max_solver_time max_num_iterations '
    'keyframe_parallax acc_n gyr_n acc_w gyr_w g_norm estimate_td td load_previous_pose_graph '
    'pose_graph_save_path save_image').split()
VINS_CAMERA = 'model_type camera_name image_width image_height distortion_parameters ' \
              'projection_parameters'.split()
BASALT = ('T_imu_cam T_imu_marker T_mocap_world accel_bias_std accel_noise_std '
          'calib_accel_bias calib_gyro_bias cam_time_offset_ns gyro_bias_std gyro_noise_std '
          'imu_update_rate intrinsics mocap_time_offset_ns mocap_to_imu_offset_ns resolution '
          'vignette').split()

# two cameras: cam0 with radtan distortion and a 4 ms clock offset, cam1 beside it behind a
# flat port (its published model: the underwater best fit)
SCENARIO = {
    'sequence': {'id': '01', 'duration_s': 2, 'end_at_last_waypoint': False},
    'rates': {'sim_hz': 1000, 'imu_hz': 200, 'camera_hz': 10},
    'vehicle': {'preset': 'seawater'}, 'controller': {'preset': 'seawater'},
    'waypoints': {'poses': [[0, 0, 2, 0, 0, 0], [2, 0, 2, 0, 0, 0.5]]},
    'sensors': {'cameras': [
        {'name': 'cam0', 'resolution': [64, 48], 'rate_hz': 10, 'time_offset_s': 0.004,
         'distortion': {'model': 'radtan', 'coefficients': [-0.1, 0.01, 0.0, 0.0]}},
        {'name': 'cam1', 'number': 1, 'resolution': [64, 48], 'rate_hz': 10,
         'mount': {'translation_m': [0.3, -0.12, 0]}, 'port': {'type': 'flat'}}]}}


@pytest.fixture(scope='module')
def dataset(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('est')
    (root / 's.yaml').write_text(yaml.safe_dump(SCENARIO))
    assert main(['-q', 'simulate', str(root / 's.yaml'), '-o', str(root / 'ds')]) == 0
    return root / 'ds'


def _write(dataset: Path, stack: str, tmp_path: Path, *extra: str) -> Path:
    out = tmp_path / stack
    assert main(['-q', 'estimator-config', str(dataset), '--for', stack, '-o', str(out),
                 *extra]) == 0
    return out


def _storage(path: Path):
    # FileStorage reads a ':' in a trailing comment as a mapping: none may hold one
    assert [line for line in path.read_text().splitlines()
            if ':' in line.partition('#')[2]] == [], path
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    assert fs.isOpened(), path
    return fs


def _rows(node) -> np.ndarray:
    return np.array([[node.at(i).at(j).real() for j in range(node.at(i).size())]
                     for i in range(node.size())])


def _vector(node) -> list[float]:
    return [node.at(i).real() for i in range(node.size())]


def _camchain(dataset: Path) -> dict:
    return yaml.safe_load((dataset / 'mav0' / 'kalibr' / 'camchain.yaml').read_text())


def _t_bs(dataset: Path, cam: str) -> np.ndarray:
    doc = yaml.safe_load((dataset / 'mav0' / cam / 'sensor.yaml').read_text().split('\n', 1)[1])
    return np.array(doc['T_BS']['data']).reshape(4, 4)


def test_openvins_files_read_as_openvins_reads_them(dataset, tmp_path):
    out = _write(dataset, 'openvins', tmp_path)
    est = _storage(out / 'estimator_config.yaml')
    assert list(est.root().keys()) == OPENVINS_ESTIMATOR
    assert est.getNode('max_cameras').real() == 2
    # OpenVINS cuts a string value at '#' (FileStorage keeps the comment)
    assert est.getNode('use_stereo').string().split('#')[0].strip() == 'true'
    assert est.getNode('calib_cam_extrinsics').string().split('#')[0].strip() == 'false'
    assert est.getNode('relative_config_imucam').string() == 'kalibr_imucam_chain.yaml'
    imu_fs = _storage(out / 'kalibr_imu_chain.yaml')     # a node lives as long as its file
    imu = imu_fs.getNode('imu0')
    assert list(imu.keys()) == OPENVINS_IMU
    assert imu.getNode('gyroscope_noise_density').real() == 0.00016968     # adis16448
    assert imu.getNode('accelerometer_random_walk').real() == 0.003
    assert imu.getNode('update_rate').real() == 200 and imu.getNode('rostopic').string() == \
        '/imu0'
    chain, kalibr = _storage(out / 'kalibr_imucam_chain.yaml'), _camchain(dataset)
    assert list(chain.root().keys()) == ['cam0', 'cam1']
    for name in ('cam0', 'cam1'):
        cam = chain.getNode(name)
        assert list(cam.keys()) == OPENVINS_CAMERA
        # T_imu_cam (R_CtoI, p_CinI) is the inverse of Kalibr's T_cam_imu
        np.testing.assert_allclose(_rows(cam.getNode('T_imu_cam')),
                                   np.linalg.inv(kalibr[name]['T_cam_imu']), atol=1e-12)
        np.testing.assert_allclose(_vector(cam.getNode('intrinsics')),
                                   kalibr[name]['intrinsics'], rtol=1e-15)
        np.testing.assert_allclose(_vector(cam.getNode('distortion_coeffs')),
                                   kalibr[name]['distortion_coeffs'], rtol=1e-15)
        assert cam.getNode('timeshift_cam_imu').real() == kalibr[name]['timeshift_cam_imu']
    assert chain.getNode('cam0').getNode('timeshift_cam_imu').real() == 0.004
    underwater = yaml.safe_load((dataset / 'mav0' / 'cam1' / 'sensor.yaml').read_text()
                                .split('\n', 1)[1])['underwater_intrinsics']
    assert _vector(chain.getNode('cam1').getNode('intrinsics')) == underwater   # the port's fit


def test_orbslam3_settings_carry_the_pair_and_the_continuous_noise(dataset, tmp_path):
    out = _write(dataset, 'orbslam3', tmp_path)
    fs = _storage(out / 'orbslam3.yaml')
    assert set(fs.root().keys()) == set(ORBSLAM3_MONO) | set(ORBSLAM3_STEREO)
    assert fs.getNode('File.version').string() == '1.0'
    assert fs.getNode('Camera.type').string() == 'PinHole'
    np.testing.assert_allclose(fs.getNode('IMU.T_b_c1').mat(), _t_bs(dataset, 'cam0'),
                               atol=1e-7)                                # dt: f, as shipped
    np.testing.assert_allclose(fs.getNode('Stereo.T_c1_c2').mat(),
                               np.linalg.inv(_t_bs(dataset, 'cam0')) @ _t_bs(dataset, 'cam1'),
                               atol=1e-7)
    assert fs.getNode('IMU.NoiseAcc').real() == 0.002 and fs.getNode('IMU.Frequency').real() \
        == 200
    assert fs.getNode('Camera1.k1').real() == -0.1 and fs.getNode('Camera.fps').real() == 10
    assert 'WARNING - the cameras lag the IMU by 0.004 s' in (out / 'orbslam3.yaml').read_text()


def test_vins_fusion_noise_is_discrete_and_the_pair_has_camodocal_files(dataset, tmp_path):
    out = _write(dataset, 'vins-fusion', tmp_path, '--noise-scale', '2')
    fs = _storage(out / 'vins_config.yaml')
    assert list(fs.root().keys()) == VINS_STEREO
    assert math.isclose(fs.getNode('acc_n').real(), 2 * 0.002 * math.sqrt(200), rel_tol=1e-15)
    assert math.isclose(fs.getNode('gyr_w').real(), 2 * 1.9393e-05 * math.sqrt(200),
                        rel_tol=1e-15)
    np.testing.assert_allclose(fs.getNode('body_T_cam1').mat(), _t_bs(dataset, 'cam1'),
                               atol=1e-15)
    assert fs.getNode('td').real() == 0.004 and fs.getNode('estimate_td').real() == 1
    for i, name in enumerate(('cam0', 'cam1')):
        assert fs.getNode(f'cam{i}_calib').string() == f'cam{i}_pinhole.yaml'
        cam = _storage(out / f'cam{i}_pinhole.yaml')
        assert list(cam.root().keys()) == VINS_CAMERA
        assert cam.getNode('model_type').string() == 'PINHOLE'
        projection = cam.getNode('projection_parameters')
        assert list(projection.keys()) == ['fx', 'fy', 'cx', 'cy']
        assert [projection.getNode(k).real() for k in ('fx', 'fy', 'cx', 'cy')] == \
            _camchain(dataset)[name]['intrinsics']


def test_basalt_calibration_is_its_json(dataset, tmp_path):
    from scipy.spatial.transform import Rotation
    out = _write(dataset, 'basalt', tmp_path)
    doc = json.loads((out / 'basalt_calib.json').read_text())['value0']
    assert sorted(doc) == sorted(BASALT)
    for pose, cam in zip(doc['T_imu_cam'], ('cam0', 'cam1')):
        t_bs = _t_bs(dataset, cam)
        rotation = Rotation.from_quat([pose['qx'], pose['qy'], pose['qz'], pose['qw']])
        np.testing.assert_allclose(rotation.as_matrix(), t_bs[:3, :3], atol=1e-12)
        assert [pose['px'], pose['py'], pose['pz']] == list(t_bs[:3, 3])
    assert [i['camera_type'] for i in doc['intrinsics']] == ['pinhole-radtan8'] * 2
    assert doc['intrinsics'][0]['intrinsics']['k1'] == -0.1
    assert doc['cam_time_offset_ns'] == 4_000_000 and doc['imu_update_rate'] == 200
    assert doc['accel_noise_std'] == [0.002] * 3 and doc['resolution'] == [[64, 48]] * 2


def _fisheye_rig() -> Rig:
    imu = RigImu('imu0', '/imu0', 400.0, 1e-4, 1e-5, 1e-3, 1e-4)
    cam = RigCamera('cam0', '/cam0/image_raw', 20.0, (640, 480), (300.0, 301.0, 320.5, 240.5),
                    'equidistant', (0.1, -0.02, 0.003, -0.0004), np.eye(4), 0.0, False)
    return Rig(imu, (cam,))


def test_equidistant_lenses_get_each_stacks_fisheye_model(tmp_path):
    rig = _fisheye_rig()
    orb = _storage(orbslam3.write(rig, tmp_path)[0])
    assert orb.getNode('Camera.type').string() == 'KannalaBrandt8'
    assert [orb.getNode(f'Camera1.k{i}').real() for i in range(1, 5)] == \
        [0.1, -0.02, 0.003, -0.0004]
    assert not orb.getNode('Camera2.fx').isReal() and not orb.getNode('Stereo.T_c1_c2').isMap()
    paths = vins.write(rig, tmp_path)
    assert paths[1].name == 'cam0_kannala_brandt.yaml'
    cam = _storage(paths[1])
    assert cam.getNode('model_type').string() == 'KANNALA_BRANDT'
    projection = cam.getNode('projection_parameters')
    assert list(projection.keys()) == ['k2', 'k3', 'k4', 'k5', 'mu', 'mv', 'u0', 'v0']
    assert projection.getNode('k2').real() == 0.1 and projection.getNode('u0').real() == 320.5
    assert list(_storage(paths[0]).root().keys()) == [
        k for k in VINS_STEREO if k not in ('image1_topic', 'cam1_calib', 'body_T_cam1')]
    intrinsics = basalt.camera_intrinsics(rig.cameras[0])
    assert intrinsics['camera_type'] == 'kb4' and intrinsics['intrinsics']['k4'] == -0.0004


def test_bad_requests_are_one_line(dataset, tmp_path, capsys):
    capsys.readouterr()
    assert main(['estimator-config', str(tmp_path / 'none'), '--for', 'basalt']) == 1
    assert main(['estimator-config', str(dataset), '--for', 'basalt', '--noise-scale',
                 '0']) == 2
    (tmp_path / 'busy').mkdir()
    (tmp_path / 'busy' / 'mine.txt').write_text('x')
    assert main(['estimator-config', str(dataset), '--for', 'basalt', '-o',
                 str(tmp_path / 'busy')]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith('uw-dataset: error: ') for line in lines)
    assert 'no such vehicle folder' in lines[0] and '--noise-scale' in lines[1]
    assert 'exists; pass --overwrite' in lines[2]
    assert (tmp_path / 'busy' / 'mine.txt').read_text() == 'x'           # never lost
