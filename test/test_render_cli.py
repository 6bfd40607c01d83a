# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset render``: a simulated dataset rendered in a .blend, exported EuRoC-style."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers import assert_same_bags, render_dataset, scenario
from test_render_worker import BUILD_SCENE
from uw_dataset.cli.main import main

pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
cv2 = pytest.importorskip('cv2')


@pytest.fixture(scope='module')
def rendered(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('rcli')
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=0.3,
                  extra={'sensors': {'cameras': [{'resolution': [32, 18]}]}})
    return render_dataset(root, sc, BUILD_SCENE, samples=2)


def test_euroc_image_folders_and_thesis_names(rendered):
    mav = rendered / 'mav0'
    stamps = [0, 100000000, 200000000, 300000000]
    for folder, ext in (('cam0', 'png'), ('cam0_raw', 'exr'), ('cam0_exposed', 'png'),
                        ('cam0_uniform', 'png'), ('cam0_uniform_raw', 'exr'),
                        ('cam0_depth', 'png'),
                        ('cam0_depth_exr', 'exr'), ('cam0_normal', 'png'),
                        ('cam0_normal_exr', 'exr')):
        for s in stamps:
            assert (mav / folder / 'data' / f'{s}.{ext}').exists(), (folder, s)
        lines = (mav / folder / 'data.csv').read_text().splitlines()
        assert lines[1:] == [f'{s},{s}.{ext}' for s in stamps]
        assert (mav / folder / 'sensor.yaml').exists()
    a = rendered / 'frames' / 'seqt1_veh0_camM0_A-00000002.png'
    assert a.stat().st_ino == (mav / 'cam0' / 'data' / '200000000.png').stat().st_ino
    assert (rendered / 'frames' / 'seqt1_veh0_camM0_D-00000003.png').exists()
    assert (rendered / 'frames' / 'seqt1_veh0_camM0_C-00000000.exr').exists()
    assert (rendered / 'frames' / 'seqt1_veh0_camM0_B-00000001.png').exists()


def test_uniform_light_image_differs_from_the_lit_one(rendered):
    a = cv2.imread(str(rendered / 'mav0' / 'cam0_raw' / 'data' / '0.exr'), cv2.IMREAD_UNCHANGED)
    b = cv2.imread(str(rendered / 'mav0' / 'cam0_uniform_raw' / 'data' / '0.exr'),
                   cv2.IMREAD_UNCHANGED)
    assert a.shape == b.shape == (18, 32, 3)
    # white world light: grey diffuse surfaces, nearly equal channels, brighter than the sun
    assert float(np.median(b)) > 0.05
    assert not np.allclose(a, b)


def test_depth_png_and_exr_agree_and_match_the_wall(rendered):
    mav = rendered / 'mav0'
    kitti = cv2.imread(str(mav / 'cam0_depth' / 'data' / '0.png'), cv2.IMREAD_UNCHANGED)
    exr = cv2.imread(str(mav / 'cam0_depth_exr' / 'data' / '0.exr'), cv2.IMREAD_UNCHANGED)
    assert kitti.dtype == np.uint16 and exr.dtype == np.float32
    valid = kitti > 0
    assert valid.mean() > 0.5
    np.testing.assert_allclose(kitti[valid] / 256.0, exr[valid], atol=1 / 512 + 1e-6)
    # the wall is at x = 6 m and the camera 0.3 m ahead of the vehicle at the origin
    assert abs(float(exr[9, 0]) - 5.7) < 1e-3
    normals = cv2.imread(str(mav / 'cam0_normal_exr' / 'data' / '0.exr'), cv2.IMREAD_UNCHANGED)
    assert np.allclose(np.linalg.norm(normals[valid], axis=1), 1.0, atol=1e-5)


def test_the_bag_carries_the_rendered_images(rendered):
    assert main(['-q', 'bag', str(rendered)]) == 0
    from rosbags.highlevel import AnyReader
    with AnyReader([rendered / 'bag']) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts['/cam0/image_raw'] == 4 and counts['/cam0/depth'] == 4
    assert counts['/cam0/normal'] == 4 and counts['/cam0/uniform'] == 4
    assert counts['/cam0/exposed'] == 4


def test_render_without_a_scene_file_is_one_line_error(rendered, capsys):
    assert main(['render', str(rendered), '--scene-blend', '/nope.blend']) == 2
    assert capsys.readouterr().err.strip().endswith('/nope.blend: no such scene file')


def test_render_refuses_frames_of_another_scenario(tmp_path, capsys):
    from uw_dataset.config.scenario import dump_scenario_yaml
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=0.1,
                  extra={'sensors': {'cameras': [{'resolution': [32, 18]}]}})
    out = render_dataset(tmp_path, sc, BUILD_SCENE, samples=2)
    before = sorted(p.name for p in (out / 'render' / 'worker').rglob('*.done.json'))
    other = scenario([[0, 0, 0, 0, 0, 0], [0.0, 0.3, 0.0, 0.0, 0.0, -0.2]], duration_s=0.1,
                     extra={'sensors': {'cameras': [{'resolution': [32, 18]}]}})
    (tmp_path / 'other.yaml').write_text(dump_scenario_yaml(other))
    assert main(['-q', 'simulate', str(tmp_path / 'other.yaml'), '-o', str(out),
                 '--overwrite']) == 0
    capsys.readouterr()
    args = ['render', str(out), '--scene-blend', str(tmp_path / 'scene.blend'), '--samples', '2']
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'holds frames rendered for another scenario' in err[0], err
    assert sorted(p.name for p in (out / 'render' / 'worker').rglob('*.done.json')) == before
    assert main([*args, '--overwrite']) == 0                   # told to: re-rendered


def test_b_samples_denoise_guiding_and_split_reach_the_job_as_settings_of_their_own(
        tmp_path, capsys, monkeypatch):
    import json
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=0.1,
                  extra={'sensors': {'cameras': [{'resolution': [32, 18]}]}})
    out = render_dataset(tmp_path, sc, BUILD_SCENE, samples=2)
    job = out / 'render' / 'job.json'
    assert not {'uniform_samples', 'denoise_guiding', 'denoise_split'} & set(
        json.loads(job.read_text())['settings'])
    capsys.readouterr()
    args = ['-q', 'render', str(out), '--scene-blend', str(tmp_path / 'scene.blend'),
            '--samples', '2', '--uniform-samples', '1', '--denoise-guiding', 'none',
            '--denoise-split', 'off']
    assert main(args) == 2                    # frames of other settings are not mixed in
    assert 'another scenario, scene or settings' in capsys.readouterr().err
    assert main([*args, '--overwrite']) == 0
    settings = json.loads(job.read_text())['settings']
    assert settings['uniform_samples'] == 1 and settings['denoise_guiding'] == 'none'
    assert settings['denoise_split'] is False
    # the preset's settings changed (a new revision): its old frames are not resumed
    from uw_dataset.render import presets
    monkeypatch.setitem(presets.PRESET_REVISION, 'balanced', 99)
    capsys.readouterr()
    assert main(args) == 2
    assert 'another scenario, scene or settings' in capsys.readouterr().err


def test_progress_in_a_log_file_is_a_line_per_frame_and_counts_kept_frames(tmp_path):
    """Without a terminal: one line per frame with done/total and an ETA, right after a resume."""
    import re
    import subprocess
    import sys

    from uw_dataset.config.scenario import dump_scenario_yaml
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=0.3,
                  extra={'sensors': {'cameras': [{'resolution': [32, 18]}]}})
    (tmp_path / 's.yaml').write_text(dump_scenario_yaml(sc))
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(tmp_path / 'scene.blend')],
                   check=True, capture_output=True)
    out = tmp_path / 'out'
    assert main(['-q', 'simulate', str(tmp_path / 's.yaml'), '-o', str(out)]) == 0
    opts = ['render', str(out), '--scene-blend', str(tmp_path / 'scene.blend'), '--samples', '1']
    assert main(['-q', *opts, '--shard', '0/2']) == 0        # frames 0 and 2 of 4: kept
    with open(tmp_path / 'render.log', 'w') as log:
        subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', *opts], stderr=log,
                       check=True, timeout=300)
    lines = (tmp_path / 'render.log').read_text().splitlines()
    progress = [x for x in lines if x.startswith('render: ')]
    assert progress[0] == 'render: 2/4 frames already done'
    assert re.fullmatch(r'render: 3/4 frames \(75\.0%\), \d+s elapsed, ETA \d+s', progress[1])
    assert re.fullmatch(r'render: 4/4 frames \(100\.0%\), \d+s elapsed', progress[2])
    assert len(progress) == 3
    assert any(x.endswith('(2 kept from an earlier run)') and x.startswith('rendered 2 frames')
               for x in lines), lines


def test_convert_round_trips_every_topic_of_a_rendered_bag(rendered, tmp_path):
    """generate's full bag (images, 32FC1 depth, normals) -> EuRoC -> bag: the same messages."""
    assert main(['-q', 'bag', str(rendered), '--overwrite']) == 0
    euroc, again = tmp_path / 'euroc', tmp_path / 'again'
    assert main(['-q', 'convert', str(rendered / 'bag'), str(euroc)]) == 0
    mav = euroc / 'mav0'
    for folder in ('cam0', 'cam0_depth', 'cam0_depth_exr', 'cam0_normal', 'cam0_uniform',
                   'cam0_exposed', 'cam0_shadow'):
        assert len(list((mav / folder / 'data').iterdir())) == 4, folder
    # depth: KITTI PNG as written by the render export, the exact metres beside it
    kitti = cv2.imread(str(mav / 'cam0_depth' / 'data' / '0.png'), cv2.IMREAD_UNCHANGED)
    ours = cv2.imread(str(rendered / 'mav0' / 'cam0_depth' / 'data' / '0.png'),
                      cv2.IMREAD_UNCHANGED)
    assert kitti.dtype == np.uint16 and np.array_equal(kitti, ours)
    exr = cv2.imread(str(mav / 'cam0_depth_exr' / 'data' / '0.exr'), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(np.nan_to_num(exr), ours.astype(np.float32) / 256.0)
    assert main(['-q', 'convert', str(euroc), str(again)]) == 0
    assert_same_bags(rendered / 'bag', again)


def test_validate_checks_every_image_folder(rendered, tmp_path, capsys):
    import shutil
    out = tmp_path / 'copy'
    shutil.copytree(rendered, out, symlinks=True)
    assert main(['validate', str(out)]) == 0
    assert 'mav0/cam0_depth: type D images present -- 4 images' in capsys.readouterr().out
    (out / 'mav0' / 'cam0_depth' / 'data' / '100000000.png').unlink()
    (out / 'mav0' / 'cam0_normal' / 'data' / '0.png').unlink()
    assert main(['validate', str(out)]) == 1
    report = capsys.readouterr().out
    assert 'FAIL mav0/cam0_depth: type D images present -- 1 missing, first 100000000.png' \
        in report
    assert 'FAIL mav0/cam0_normal: type C images present -- 1 missing, first 0.png' in report


def test_a_set_render_setting_reaches_the_worker_and_a_misspelt_one_is_refused(
        tmp_path, capsys):
    """``--set exposure_ev=2``: the 8-bit A brightens by 2 stops' worth; the raw EXR does not."""
    import json
    sc = scenario([[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]], duration_s=0.1,
                  extra={'sensors': {'cameras': [{'resolution': [32, 18]}]}})
    out = render_dataset(tmp_path, sc, BUILD_SCENE, samples=2)
    png0 = cv2.imread(str(out / 'mav0' / 'cam0' / 'data' / '0.png')).astype(float)
    exr0 = cv2.imread(str(out / 'mav0' / 'cam0_raw' / 'data' / '0.exr'), cv2.IMREAD_UNCHANGED)
    args = ['-q', 'render', str(out), '--scene-blend', str(tmp_path / 'scene.blend'),
            '--samples', '2', '--overwrite']
    capsys.readouterr()
    assert main([*args, '--set', 'exposure_evv=2']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'exposure_evv' in err[0] and 'exposure_ev' in err[0]
    assert main([*args, '--set', 'exposure_ev=2']) == 0
    assert json.loads((out / 'render' / 'job.json').read_text())['settings']['exposure_ev'] == 2
    png2 = cv2.imread(str(out / 'mav0' / 'cam0' / 'data' / '0.png')).astype(float)
    exr2 = cv2.imread(str(out / 'mav0' / 'cam0_raw' / 'data' / '0.exr'), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(exr0, exr2)
    assert png2.mean() > 1.3 * png0.mean()
