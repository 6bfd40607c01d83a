# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render worker process: job file, per-frame atomic outputs, resume, exit codes."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

FRONT = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
BUILD_SCENE = '''
import bpy, sys
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.mesh.primitive_plane_add(size=20, location=(6, 0, 0), rotation=(0, 1.5708, 0))
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(4, 0.5, 0))
light = bpy.data.lights.new('sun', 'SUN'); light.energy = 3
bpy.context.scene.collection.objects.link(bpy.data.objects.new('sun', light))
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[-1])
'''


@pytest.fixture(scope='module')
def job(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp('render')
    blend = root / 'scene.blend'
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(blend)], check=True,
                   capture_output=True)
    frames = [{'camera': 'cam0', 'stamp_ns': k * 100_000_000, 'rotation_world_optical': FRONT,
               'position_m': [0.0, 0.1 * k, 0.0]} for k in range(3)]
    job = {'scene_blend': str(blend), 'output_dir': str(root / 'out'),
           'settings': {'samples': 2, 'denoise': False, 'device': 'CPU'},
           'cameras': {'cam0': {'lens_mm': 3.4, 'sensor_width_mm': 6.624, 'width': 32,
                                'height': 18}},
           'frames': frames}
    path = root / 'job.json'
    path.write_text(json.dumps(job))
    return path


def _run(job: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'uw_dataset.render.worker', str(job)],
                          capture_output=True, text=True, check=False)


def test_worker_renders_every_frame_then_resumes_only_missing_ones(job):
    proc = _run(job)
    assert proc.returncode == 0, proc.stderr
    lines = [x for x in proc.stdout.splitlines() if x.startswith('uw_dataset: frame')]
    assert len(lines) == 3 and lines[-1].startswith('uw_dataset: frame 3/3 cam0')
    out = Path(json.loads(job.read_text())['output_dir']) / 'cam0'
    for k in range(3):
        stamp = k * 100_000_000
        for kind in ('A.exr', 'A.png', 'B.exr', 'B.png', 'positions.npy', 'normals.npy',
                     'done.json'):
            assert (out / f'{stamp}.{kind}').exists(), (stamp, kind)
        positions = np.load(out / f'{stamp}.positions.npy')
        assert positions.shape == (18, 32, 3) and positions.dtype == np.float32
    assert not list(out.glob('.*tmp*'))
    record = json.loads((out / '0.done.json').read_text())   # where the frame's time went
    assert list(record['stage_seconds']) == ['A_F_G', 'E', 'B', 'C_D']
    assert 0 < sum(record['stage_seconds'].values()) <= record['seconds'] + 0.01
    # the wall at x = 6 is seen at z-depth 6 through the left image edge
    assert abs(float(np.load(out / '0.positions.npy')[9, 0, 0]) - 6.0) < 1e-4
    # second run: nothing to do; after losing one frame's record, only that frame
    assert [x for x in _run(job).stdout.splitlines() if 'frame' in x] == []
    (out / '100000000.done.json').unlink()
    again = [x for x in _run(job).stdout.splitlines() if 'frame' in x]
    assert again == [again[0]] and 'stamp=100000000' in again[0]


def test_bad_job_exit_code_2(tmp_path):
    missing = _run(tmp_path / 'nope.json')
    assert missing.returncode == 2 and 'no such job file' in missing.stderr
    path = tmp_path / 'job.json'
    path.write_text(json.dumps({'scene_blend': str(tmp_path / 'x.blend'), 'output_dir': 'o',
                                'cameras': {}, 'frames': []}))
    proc = _run(path)
    assert proc.returncode == 2 and 'scene_blend' in proc.stderr


WALL_SCENE = '''
import bpy, sys
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.mesh.primitive_plane_add(size=40, location=(3, 0, 0), rotation=(0, 1.5708, 0))
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[-1])
'''


def test_a_lamp_given_by_its_beam_angle_has_half_its_intensity_at_half_that_angle(tmp_path):
    """A data sheet's beam angle, rendered: A over A of a plain lamp is cos^m off the axis.

    The two lamps sit where the camera is and look where it looks; one frame is lit by
    each, so the ratio of their images cancels the wall's distance and incidence and
    leaves the beam profile, read at each pixel's angle off the optical axis.
    """
    from uw_dataset.io.images import read_passes
    from uw_dataset.render.camera import blender_camera_matrix
    blend = tmp_path / 'wall.blend'
    subprocess.run([sys.executable, '-c', WALL_SCENE, str(blend)], check=True,
                   capture_output=True)
    pose = blender_camera_matrix(np.array(FRONT), np.zeros(3)).tolist()
    beam_deg = 40.0
    lamp = {'power_w': 200.0, 'spot_angle_rad': 3.14159, 'blend': 0.0, 'radius_m': 0.0,
            'color': [1.0, 1.0, 1.0]}
    job = {'scene_blend': str(blend), 'output_dir': str(tmp_path / 'out'),
           'settings': {'samples': 16, 'denoise': False, 'device': 'CPU'},
           'cameras': {'cam0': {'lens_mm': 3.4, 'sensor_width_mm': 6.624, 'width': 48,
                                'height': 27}},
           'lights': {'beam': {**lamp, 'beam_angle_rad': np.radians(beam_deg)}, 'plain': lamp},
           'frames': [{'camera': 'cam0', 'stamp_ns': k, 'rotation_world_optical': FRONT,
                       'position_m': [0.0, 0.0, 0.0], 'lights': {name: pose}}
                      for k, name in enumerate(('beam', 'plain'))]}
    path = tmp_path / 'job.json'
    path.write_text(json.dumps(job))
    proc = _run(path)
    assert proc.returncode == 0, proc.stderr
    beam, plain = (read_passes(tmp_path / 'out' / 'cam0' / f'{k}.A.exr')['RGB'][..., 1]
                   for k in (0, 1))
    focal = 3.4 / 6.624 * 48
    u, v = np.meshgrid(np.arange(48) + 0.5 - 24, np.arange(27) + 0.5 - 13.5)
    off_axis_deg = np.degrees(np.arctan(np.hypot(u, v) / focal))
    ratio = beam / plain
    assert abs(float(np.median(ratio[off_axis_deg < 3])) - 1.0) < 0.05    # the same on axis
    half = np.abs(off_axis_deg - beam_deg / 2) < 1.5
    assert abs(float(np.median(ratio[half])) - 0.5) < 0.05               # half at half the beam
    m = np.log(0.5) / np.log(np.cos(np.radians(beam_deg / 2)))
    expected = np.cos(np.radians(off_axis_deg)) ** m
    assert float(np.median(np.abs(ratio - expected)[expected > 0.05])) < 0.03
