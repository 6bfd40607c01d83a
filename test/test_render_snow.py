# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Marine snow rendered (issue 18): the mask holds the particles, the ground truth is untouched,
and a frame is the same bytes alone, in sequence, after a kill and on two Dask workers."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from helpers import scenario
from test_render_resume import _files
from test_render_worker import BUILD_SCENE
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml

pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

SNOW = {'density_per_m3': 150, 'radius_m': [0.003, 0.03], 'size_exponent': 1.5,
        'first_hit_depth': True}
_POSES = [[0, 0, 0, 0, 0, 0], [0.3, 0.1, 0.0, 0.0, 0.0, 0.2]]
_SENSORS = {'cameras': [{'resolution': [96, 54]}],
            'lights': [{'power_w': 60, 'mount': {'translation_m': [0.2, 0.3, 0.0]}}]}
# the files a frame's bytes are compared on (bookkeeping and timings left out)
_SKIP = ('job.', 'lock', 'manifest.json', 'attempts.log')


def _simulated(root: Path, name: str, snow: dict | None) -> Path:
    extra = {'sensors': _SENSORS} | ({'scene': {'marine_snow': snow}} if snow else {})
    path = root / f'{name}.yaml'
    path.write_text(dump_scenario_yaml(scenario(_POSES, duration_s=0.25, extra=extra)))
    assert main(['-q', 'simulate', str(path), '-o', str(root / name)]) == 0
    return root / name


def _render_args(root: Path) -> list[str]:
    return ['--scene-blend', str(root / 'scene.blend'), '--samples', '2']


@pytest.fixture(scope='module')
def rendered(tmp_path_factory) -> Path:
    """Three frames of 96x54 with and without snow, in the test world (plane, sphere, sun)."""
    root = tmp_path_factory.mktemp('snow')
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(root / 'scene.blend')],
                   check=True, capture_output=True)
    for name, snow in (('snowy', SNOW), ('plain', None)):
        out = _simulated(root, name, snow)
        assert main(['-q', 'render', str(out), *_render_args(root)]) == 0
    return root


def _outputs(out: Path) -> dict[str, str]:
    return {k: v for k, v in _files(out).items() if not any(s in k for s in _SKIP)}


def test_ground_truth_and_b_images_are_untouched_by_the_snow(rendered):
    snowy, plain = _outputs(rendered / 'snowy'), _outputs(rendered / 'plain')
    truth = [k for k in plain if k.startswith('render/worker/') and
             k.rsplit('.', 2)[-2] in ('positions', 'normals', 'shadow', 'B')]
    assert len(truth) == 3 * 5
    assert [k for k in truth if snowy[k] != plain[k]] == []
    for folder in ('cam0_depth', 'cam0_normal', 'cam0_uniform', 'cam0_shadow'):
        keys = [k for k in plain if k.startswith(f'mav0/{folder}/data/')]
        assert keys and all(snowy[k] == plain[k] for k in keys), folder
    a_images = [k for k in plain if k.startswith('mav0/cam0/data/')]
    assert all(snowy[k] != plain[k] for k in a_images)          # the snow is in A
    assert not [k for k in plain if 'snow' in k]


def _particles(out: Path) -> dict[int, np.ndarray]:
    rows = np.loadtxt(out / 'mav0' / 'cam0_snow' / 'particles.csv', delimiter=',',
                      usecols=(0, 3, 4, 5, 6, 7), comments='#', ndmin=2)
    return {int(s): rows[rows[:, 0] == s, 1:] for s in np.unique(rows[:, 0])}


def test_the_mask_holds_the_exported_particles_projected_with_opencv(rendered):
    import cv2

    from uw_dataset.io.euroc import read_camera_ground_truth
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    out = rendered / 'snowy'
    cam = out / 'mav0' / 'cam0'
    fu, fv, cu, cv = read_opencv_yaml(cam / 'sensor.yaml')['intrinsics']
    k_matrix = np.array([[fu, 0, cu], [0, fv, cv], [0, 0, 1.0]])
    stamps, rotations, positions = read_camera_ground_truth(cam)
    particles = _particles(out)
    inner_hits, inner_total, outer_hits, outer_total = 0, 0, 0, 0
    for stamp, r_wc, p_wc in zip(stamps, rotations, positions):
        mask = cv2.imread(str(out / 'mav0' / 'cam0_snow' / 'data' / f'{int(stamp)}.png'),
                          cv2.IMREAD_UNCHANGED) > 0
        rows = particles[int(stamp)]
        rvec, _ = cv2.Rodrigues(r_wc.T)
        uv = cv2.projectPoints(np.ascontiguousarray(rows[:, :3]), rvec, -r_wc.T @ p_wc,
                               k_matrix, None)[0][:, 0]
        z = (rows[:, :3] - p_wc) @ r_wc[:, 2]
        inner_px, outer_px = fu * rows[:, 4] / z, fu * rows[:, 3] / z
        cols, lines = np.round(uv[:, 0]).astype(int), np.round(uv[:, 1]).astype(int)
        big = inner_px > np.sqrt(0.5)          # its disc covers the nearest pixel centre
        inner_total += int(big.sum())
        inner_hits += int(mask[lines[big], cols[big]].sum())
        assert mask.mean() < 0.3                   # a mask, not the whole image
        ys, xs = np.nonzero(mask)
        # "larger than 1 px": its smallest width (flakes are thin) is over a pixel; some
        # pixel centre within its outline is then in the mask. (Thin flakes 1 px long but
        # narrower can fall between pixel centres: the mask is exact per pixel centre.)
        for i in np.nonzero(2 * inner_px > 1.0)[0]:
            outer_total += 1
            outer_hits += bool(np.any(np.hypot(xs - uv[i, 0], ys - uv[i, 1]) <= outer_px[i]))
    assert inner_total >= 20 and outer_total >= 50, (inner_total, outer_total)
    assert inner_hits / inner_total >= 0.99, (inner_hits, inner_total)
    assert outer_hits / outer_total >= 0.99, (outer_hits, outer_total)


def test_first_hit_depth_is_the_particles_where_the_mask_is(rendered):
    import cv2
    out = rendered / 'snowy'
    stamp = (out / 'mav0' / 'cam0' / 'data.csv').read_text().splitlines()[1].split(',')[0]
    mask = cv2.imread(str(out / 'mav0' / 'cam0_snow' / 'data' / f'{stamp}.png'), -1) > 0
    first = cv2.imread(str(out / 'mav0' / 'cam0_snow_depth_exr' / 'data' / f'{stamp}.exr'), -1)
    surface = cv2.imread(str(out / 'mav0' / 'cam0_depth_exr' / 'data' / f'{stamp}.exr'), -1)
    assert mask.any() and (~mask).any()
    # off the mask the first hit is the surface (to float32 rounding: measured 1 ulp where
    # the snow's presence changes Cycles' BVH)
    assert np.array_equal(np.isnan(first[~mask]), np.isnan(surface[~mask]))
    assert np.nanmax(np.abs(first[~mask] - surface[~mask])) < 1e-5
    nearer = first[mask] < np.nan_to_num(surface[mask], nan=np.inf)
    assert nearer.all()


def test_the_bag_has_the_mask_and_convert_brings_it_back(rendered, tmp_path):
    from rosbags.highlevel import AnyReader
    out = rendered / 'snowy'
    assert main(['-q', 'bag', str(out), '--overwrite']) == 0
    with AnyReader([out / 'bag']) as reader:
        conns = [c for c in reader.connections if c.topic == '/cam0/snow_mask']
        assert conns and conns[0].msgtype == 'sensor_msgs/msg/Image'
        msgs = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(conns)]
    assert len(msgs) == 3 and msgs[0].encoding == 'mono8'
    assert main(['-q', 'convert', str(out / 'bag'), str(tmp_path / 'back'), '--to', 'euroc']) == 0
    back = sorted(p.name for p in (tmp_path / 'back' / 'mav0' / 'cam0_snow' / 'data').iterdir())
    assert back == sorted(p.name for p in (out / 'mav0' / 'cam0_snow' / 'data').iterdir())


def _frame_bytes(out: Path) -> dict[str, str]:
    return {k: v for k, v in _outputs(out).items() if k.startswith('render/worker/')
            and not k.endswith('.done.json')}


def test_a_frame_is_the_same_alone_after_a_kill_and_on_two_dask_workers(rendered):
    reference = _frame_bytes(rendered / 'snowy')
    assert any(k.endswith('.snow.npy') for k in reference)
    alone = _simulated(rendered, 'alone', SNOW)            # the last frame only, by itself
    assert main(['-q', 'render', str(alone), *_render_args(rendered), '--shard', '2/3']) == 0
    got = _frame_bytes(alone)
    assert len(got) == len(reference) // 3 and all(reference[k] == v for k, v in got.items())
    killed = _simulated(rendered, 'killed', SNOW)
    cmd = [sys.executable, '-m', 'uw_dataset.cli.main', '-q', 'render', str(killed),
           *_render_args(rendered)]
    proc = subprocess.Popen(cmd, start_new_session=True)
    worker = killed / 'render' / 'worker' / 'mav0_cam0'
    deadline = time.monotonic() + 120
    while not list(worker.glob('*.done.json')) and time.monotonic() < deadline:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert 1 <= len(list(worker.glob('*.done.json'))) < 3     # killed mid-sequence
    assert main(cmd[3:]) == 0
    assert _frame_bytes(killed) == reference
    pytest.importorskip('distributed', reason='dask.distributed not installed')
    dask = _simulated(rendered, 'dask', SNOW)
    assert main(['-q', 'render', str(dask), *_render_args(rendered), '--workers', '2']) == 0
    assert _frame_bytes(dask) == reference
