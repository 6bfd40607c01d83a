# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset evaluate``: known injected errors come back, evo's own command line agrees."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.cli.main import main
from uw_dataset.io.euroc import GROUND_TRUTH_FOLDER, GT_HEADER, read_table
from uw_dataset.io.opencv_yaml import node_matrix, read_opencv_yaml
from uw_dataset.io.tum import write_tum
from uw_dataset.base.rotations import quaternions_wxyz_matrices
from uw_dataset.pipeline.evaluate import EvaluationOptions, evaluate

pytest.importorskip('evo')
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope='module')
def demo(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp('evaluate') / 'demo'
    assert main(['-q', 'simulate', str(ROOT / 'config' / 'demo.yaml'), '-o', str(out)]) == 0
    return out


def _ground_truth(demo: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    gt = read_table(demo / 'mav0' / GROUND_TRUTH_FOLDER / 'data.csv', GT_HEADER)
    return gt[:, 0].astype(np.int64), quaternions_wxyz_matrices(gt[:, 4:8]), gt[:, 1:4]


def _estimate(demo: Path, path: Path, *, scale: float = 1.0, noise_m: float = 0.02,
              rpy=(0.1, -0.05, 0.7), frame: str = 'body', every: int = 5) -> float:
    """A distorted copy of the ground truth; returns the injected position error's RMSE."""
    stamps, rot, pos = _ground_truth(demo)
    stamps, rot, pos = stamps[::every], rot[::every], pos[::every]
    noise = np.random.default_rng(7).normal(0.0, noise_m, pos.shape)
    if frame != 'body':                 # the same motion, given as the sensor's pose
        t_bs = node_matrix(read_opencv_yaml(demo / 'mav0' / frame / 'sensor.yaml')['T_BS'])
        pos = pos + rot @ t_bs[:3, 3]
        rot = rot @ t_bs[:3, :3]
    r = euler_xyz_matrix(np.array(rpy))
    t = np.array([3.0, -2.0, 1.5])
    write_tum(path, stamps, r @ rot, scale * ((pos + noise) @ r.T) + t)
    return float(np.sqrt(np.mean(np.sum(noise ** 2, axis=1))))


def test_se3_sim3_and_posyaw_recover_the_injected_error(demo, tmp_path):
    est = tmp_path / 'est.tum'
    injected = _estimate(demo, est)
    record = evaluate(demo, est, EvaluationOptions(align='se3'))
    assert record['ate']['rmse_m'] == pytest.approx(injected, rel=0.01)
    assert record['associated_poses'] > 2000
    saved = json.loads((demo / 'evaluation' / 'est.json').read_text())
    assert saved['ate'] == record['ate'] and (demo / 'evaluation' / 'est.png').exists()
    assert record['rpe']['per_1m']['translation']['rmse_m'] > 0
    assert record['ate_rotation']['max_deg'] < 0.1   # positions disturbed: the alignment's tilt
    injected = _estimate(demo, est, scale=2.5)
    sim3 = evaluate(demo, est, EvaluationOptions(align='sim3'))
    assert sim3['alignment']['scale'] == pytest.approx(1 / 2.5, rel=1e-3)
    assert sim3['ate']['rmse_m'] == pytest.approx(injected, rel=0.01)
    assert evaluate(demo, est, EvaluationOptions(align='se3'))['ate']['rmse_m'] > 10 * injected
    injected = _estimate(demo, est, rpy=(0.0, 0.0, 1.2))
    posyaw = evaluate(demo, est, EvaluationOptions(align='posyaw'))
    assert posyaw['ate']['rmse_m'] == pytest.approx(injected, rel=0.01)
    _estimate(demo, est, rpy=(0.0, 0.0, 0.0), noise_m=0.01)
    none = evaluate(demo, est, EvaluationOptions(align='none'))
    assert none['ate']['rmse_m'] > 1.0           # the 4 m offset stays without alignment


def test_our_ate_is_evo_apes_own(demo, tmp_path):
    evo_ape = shutil.which('evo_ape') or str(Path(__import__('sys').executable).parent
                                             / 'evo_ape')
    est = tmp_path / 'est.tum'
    _estimate(demo, est)
    ours = evaluate(demo, est, EvaluationOptions(align='se3'))['ate']['rmse_m']
    gt = tmp_path / 'gt.tum'
    stamps, rot, pos = _ground_truth(demo)
    write_tum(gt, stamps, rot, pos)
    results = tmp_path / 'evo.zip'
    proc = subprocess.run([evo_ape, 'tum', str(gt), str(est), '--align', '--save_results',
                           str(results), '--no_warnings'], capture_output=True, text=True,
                          timeout=300, check=True)
    printed = float(re.search(r'rmse\s+([\d.eE+-]+)', proc.stdout)[1])
    with zipfile.ZipFile(results) as archive:
        theirs = json.loads(archive.read('stats.json'))['rmse']
    assert ours == pytest.approx(theirs, rel=1e-9)
    assert ours == pytest.approx(printed, rel=1e-5)          # what it prints, 6 digits


def test_rotation_error_statistics_are_evos(demo, tmp_path):
    from evo.core import metrics, sync
    from evo.tools import file_interface
    from uw_dataset.pipeline.evaluate import rotation_errors_deg
    est, gt = tmp_path / 'est.tum', tmp_path / 'gt.tum'
    stamps, rot, pos = _ground_truth(demo)
    wobble = np.random.default_rng(3).normal(0.0, 0.02, (len(stamps), 3))
    write_tum(gt, stamps, rot, pos)
    write_tum(est, stamps, rot @ euler_xyz_matrix(wobble), pos)
    ref, traj = sync.associate_trajectories(file_interface.read_tum_trajectory_file(str(gt)),
                                            file_interface.read_tum_trajectory_file(str(est)))
    ape = metrics.APE(metrics.PoseRelation.rotation_angle_deg)
    ape.process_data((ref, traj))
    ours = rotation_errors_deg(ref, traj)
    for key in ('rmse', 'mean', 'median', 'max'):
        assert ours[f'{key}_deg'] == pytest.approx(ape.get_all_statistics()[key], rel=1e-9)


def test_relative_errors_are_evos_rpe(demo, tmp_path):
    from evo.core import metrics
    from evo.core.units import Unit
    from uw_dataset.pipeline.evaluate import EvaluationOptions, _associate, relative_errors
    from uw_dataset.pipeline.layout import DatasetLayout
    est = tmp_path / 'est.tum'
    _estimate(demo, est)
    ref, traj = _associate(DatasetLayout(demo), est, EvaluationOptions())
    traj.align(ref)
    pairs = metrics.id_pairs_from_delta(traj.poses_se3, 1.0, Unit.meters)
    translation, rotation = relative_errors(ref, traj, pairs)
    for relation, ours in ((metrics.PoseRelation.translation_part, translation),
                           (metrics.PoseRelation.rotation_angle_deg, rotation)):
        rpe = metrics.RPE(relation, delta=1.0, delta_unit=Unit.meters)
        rpe.process_data((ref, traj))
        assert np.allclose(ours, rpe.error, rtol=1e-9, atol=1e-12)


def test_a_camera_frame_estimate_scores_as_the_same_motion_in_the_body_frame(demo, tmp_path):
    body, cam = tmp_path / 'body.tum', tmp_path / 'cam.tum'
    _estimate(demo, body)
    _estimate(demo, cam, frame='cam0')
    a = evaluate(demo, body, EvaluationOptions(align='se3'))
    b = evaluate(demo, cam, EvaluationOptions(align='se3', frame='cam0'))
    assert b['ate']['rmse_m'] == pytest.approx(a['ate']['rmse_m'], rel=1e-9, abs=1e-12)
    wrong = evaluate(demo, cam, EvaluationOptions(align='se3', name='wrong'))
    assert wrong['ate']['rmse_m'] > a['ate']['rmse_m'] + 0.01    # the mount matters


def test_kitti_poses_are_the_cameras_images_in_order(demo, tmp_path):
    stamps = np.array([int(line.split(',')[0]) for line in
                       (demo / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()[1:]])
    gt_stamps, rot, pos = _ground_truth(demo)
    index = np.searchsorted(gt_stamps, stamps)
    t_bs = node_matrix(read_opencv_yaml(demo / 'mav0' / 'cam0' / 'sensor.yaml')['T_BS'])
    r_wc = rot[index] @ t_bs[:3, :3]
    p_wc = pos[index] + rot[index] @ t_bs[:3, 3]
    rows = np.concatenate([r_wc, p_wc[:, :, None]], axis=2).reshape(len(stamps), 12)
    path = tmp_path / 'poses.txt'
    np.savetxt(path, rows)
    record = evaluate(demo, path, EvaluationOptions(fmt='kitti', frame='cam0', align='none'))
    assert record['associated_poses'] == len(stamps)
    assert record['ate']['max_m'] < 1e-9


@pytest.mark.parametrize('case, expect', [
    ('late', 'at least 3 are needed'),
    ('two', '2 of its 2 poses'),
    ('format', '--format g2o: unknown'),
    ('frame', '--frame cam7: no such sensor'),
    ('kitti', 'KITTI poses carry no stamps'),
])
def test_bad_input_is_one_line_and_exit_2(demo, tmp_path, capsys, case, expect):
    est = tmp_path / 'est.tum'
    _estimate(demo, est)
    lines = est.read_text().splitlines()
    args = ['evaluate', str(demo), '--estimate', str(est)]
    if case == 'late':
        est.write_text('\n'.join(f'{float(x.split()[0]) + 1e6:.9f} ' + ' '.join(x.split()[1:])
                                 for x in lines) + '\n')
    elif case == 'two':
        est.write_text('\n'.join(lines[:2]) + '\n')
    elif case == 'format':
        args += ['--format', 'g2o']
    elif case == 'frame':
        args += ['--frame', 'cam7']
    else:
        args += ['--format', 'kitti']
    capsys.readouterr()
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expect in err[0], err


def test_variants_give_one_robustness_table(demo, tmp_path, capsys):
    """Each variant folder scored with its own estimate; a variant without one is listed."""
    import os
    variant = demo / 'variants' / 'water-turbid'
    (variant / 'mav0').mkdir(parents=True, exist_ok=True)
    for src in (demo / 'mav0').rglob('*'):
        dst = variant / src.relative_to(demo)
        if src.is_dir():
            dst.mkdir(parents=True, exist_ok=True)
        elif not dst.exists():
            os.link(src, dst)
    (demo / 'variants' / 'water-clear').mkdir(exist_ok=True)
    good = _estimate(demo, tmp_path / 'base.tum', noise_m=0.01)
    worse = _estimate(demo, tmp_path / 'water-turbid.tum', noise_m=0.05)
    capsys.readouterr()
    assert main(['evaluate', str(demo), '--estimate', str(tmp_path / '{variant}.tum'),
                 '--variants']) == 0
    table = capsys.readouterr().out.splitlines()
    rows = {line.split('|')[1].strip(): line for line in table[2:]}
    assert set(rows) == {'base', 'water-clear', 'water-turbid'}
    assert 'no estimate' in rows['water-clear']
    ate = {k: float(rows[k].split('|')[3]) for k in ('base', 'water-turbid')}
    assert ate['base'] == pytest.approx(good, rel=0.01, abs=1e-4)
    assert ate['water-turbid'] == pytest.approx(worse, rel=0.01, abs=1e-4)
    assert json.loads((demo / 'evaluation' / 'variants.json').read_text())['water-clear'] is None
    assert main(['evaluate', str(demo), '--estimate', str(tmp_path / 'x.tum'),
                 '--variants']) == 2
