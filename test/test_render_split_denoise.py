# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Split denoising: the water's light (F, G) denoised apart from the surfaces', summed into A."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')

FRONT = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
# a textured wall and a sphere in scattering water, lit by a spot beside the camera
BUILD_SCENE = '''
import bpy, sys
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.mesh.primitive_plane_add(size=20, location=(6, 0, 0), rotation=(0, 1.5708, 0))
wall = bpy.context.object
material = bpy.data.materials.new('checker')
tree = material.node_tree
checker = tree.nodes.new('ShaderNodeTexChecker')
checker.inputs['Scale'].default_value = 8.0
tree.links.new(checker.outputs['Color'], tree.nodes['Principled BSDF'].inputs['Base Color'])
wall.data.materials.append(material)
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(3, 0.5, 0))
world = bpy.data.worlds.new('water')
bpy.context.scene.world = world
scatter = world.node_tree.nodes.new('ShaderNodeVolumeScatter')
scatter.inputs['Density'].default_value = 0.15
output = world.node_tree.nodes['World Output']
world.node_tree.links.new(scatter.outputs[0], output.inputs['Volume'])
world.node_tree.nodes['Background'].inputs['Strength'].default_value = 0.0
spot = bpy.data.lights.new('spot', 'SPOT'); spot.energy = 400; spot.spot_size = 1.2
lamp = bpy.data.objects.new('spot', spot)
lamp.location = (0, -0.3, 0.2); lamp.rotation_euler = (0, -1.5708, 0)   # -z to +x
bpy.context.scene.collection.objects.link(lamp)
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[-1])
'''
W, H = 64, 36


@pytest.fixture(scope='module')
def renders(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp('split')
    blend = root / 'scene.blend'
    subprocess.run([sys.executable, '-c', BUILD_SCENE, str(blend)], check=True,
                   capture_output=True)
    out = {}
    for name, split in (('split', True), ('whole', False)):
        job = {'scene_blend': str(blend), 'output_dir': str(root / name),
               'settings': {'preset': 'quick', 'samples': 8, 'device': 'CPU',
                            'denoise_split': split},
               'cameras': {'cam0': {'lens_mm': 3.4, 'sensor_width_mm': 6.624, 'width': W,
                                    'height': H}},
               'frames': [{'camera': 'cam0', 'stamp_ns': 0, 'rotation_world_optical': FRONT,
                           'position_m': [0.0, 0.0, 0.0]}]}
        path = root / f'{name}.json'
        path.write_text(json.dumps(job))
        proc = subprocess.run([sys.executable, '-m', 'uw_dataset.render.worker', str(path)],
                              capture_output=True, text=True, check=False)
        assert proc.returncode == 0, proc.stderr
        out[name] = root / name / 'cam0'
    return out


def _passes(folder: Path) -> dict[str, np.ndarray]:
    from uw_dataset.io.images import read_passes
    return {k: v[:, :, :3].astype(np.float64) for k, v in
            read_passes(folder / '0.passes.exr').items()}


def _fine(image: np.ndarray) -> float:
    """Energy of the finest scale (pixel noise): image minus its 1 px blur."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tools'))
    from image_quality import band_pass
    return float(np.mean(band_pass(image, 1.0) ** 2))


def test_passes_hold_raw_and_denoised_volume_light_and_a_is_the_composite(renders):
    from uw_dataset.io.images import read_passes
    split, whole = _passes(renders['split']), _passes(renders['whole'])
    assert set(split) == {'Combined', 'Noisy Image', 'Volume Direct', 'Volume Indirect',
                          'Volume Direct Denoised', 'Volume Indirect Denoised'}
    assert set(whole) == {'Combined', 'Noisy Image', 'Volume Direct', 'Volume Indirect'}
    # the same samples: Cycles' noisy image and raw passes do not depend on the denoising
    for name in ('Noisy Image', 'Volume Direct', 'Volume Indirect'):
        assert np.array_equal(split[name], whole[name]), name
    a = read_passes(renders['split'] / '0.A.exr')['RGB'].astype(np.float64)
    assert np.allclose(a, split['Combined'], rtol=2e-3, atol=1e-6)     # half-float passes
    assert not np.allclose(a, split['Noisy Image'], rtol=0.05)           # denoised
    assert abs(a.mean() / split['Noisy Image'].mean() - 1.0) < 0.05     # energy kept
    assert a.min() >= 0.0


def test_the_volume_light_is_denoised_and_keeps_its_level(renders):
    p = _passes(renders['split'])
    for raw in ('Volume Direct', 'Volume Indirect'):
        denoised = p[f'{raw} Denoised']
        assert p[raw].mean() > 1e-4, raw                           # the water scatters light
        assert _fine(denoised) < 0.3 * _fine(p[raw]), raw          # the pixel noise is gone
        assert abs(denoised.mean() / p[raw].mean() - 1.0) < 0.05, raw
        assert denoised.min() >= 0.0
    # G: scaled per channel to the raw pass's image mean (OIDN alone loses 5-8 % of it)
    assert np.allclose(p['Volume Indirect Denoised'].mean(axis=(0, 1)),
                       p['Volume Indirect'].mean(axis=(0, 1)), rtol=2e-3)


def test_the_other_image_types_do_not_see_the_compositor(renders):
    for kind in ('B.exr', 'B.png', 'positions.npy', 'normals.npy', 'shadow.npy'):
        assert (renders['split'] / f'0.{kind}').read_bytes() == \
            (renders['whole'] / f'0.{kind}').read_bytes(), kind


def test_split_denoised_reruns_are_bit_identical(renders, tmp_path):
    job = json.loads((renders['split'].parents[1] / 'split.json').read_text())
    job['output_dir'] = str(tmp_path / 'again')
    path = tmp_path / 'again.json'
    path.write_text(json.dumps(job))
    proc = subprocess.run([sys.executable, '-m', 'uw_dataset.render.worker', str(path)],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    for kind in ('A.exr', 'A.png', 'passes.exr'):
        assert (tmp_path / 'again' / 'cam0' / f'0.{kind}').read_bytes() == \
            (renders['split'] / f'0.{kind}').read_bytes(), kind


def test_a_frame_does_not_depend_on_what_the_process_rendered_before(renders, tmp_path):
    job = json.loads((renders['split'].parents[1] / 'split.json').read_text())
    moved = dict(job['frames'][0], stamp_ns=1, position_m=[0.0, 0.4, 0.1])
    for name, frames in (('two', [job['frames'][0], moved]), ('alone', [moved])):
        path = tmp_path / f'{name}.json'
        path.write_text(json.dumps({**job, 'output_dir': str(tmp_path / name),
                                    'frames': frames}))
        proc = subprocess.run([sys.executable, '-m', 'uw_dataset.render.worker', str(path)],
                              capture_output=True, text=True, check=False)
        assert proc.returncode == 0, proc.stderr
    for kind in ('A.exr', 'passes.exr', 'B.exr'):    # measured: the guides once leaked
        assert (tmp_path / 'two' / 'cam0' / f'1.{kind}').read_bytes() == \
            (tmp_path / 'alone' / 'cam0' / f'1.{kind}').read_bytes(), kind
