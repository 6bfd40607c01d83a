# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Turbidity fields (issue 18): the numpy formula, the Cycles node group that renders it, the
exported water.json and the scenario's errors."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from uw_dataset.cli.main import main
from uw_dataset.world.water_field import density_and_color, field_record, plume_waves

ROOT = Path(__file__).resolve().parents[1]
WATER = {'preset': 'thesis', 'color': [0.014061, 0.146473, 0.34509], 'density': 0.125,
         'anisotropy': 0.8, 'absorption_color': [0.0, 0.394458, 1.0],
         'field': {'plumes': {'amplitude': 0.6, 'scale_m': 3.0, 'waves': 12},
                   'layer': {'density': 0.4, 'height_m': 1.5, 'floor_z_m': -1.0,
                             'color': [0.3, 0.25, 0.15]},
                   'clouds': [{'center_m': [6.0, 0.5, 0.3], 'radius_m': 0.8, 'density': 2.0,
                               'color': [0.4, 0.3, 0.2]}]}}


def test_the_formula_parts_and_statistics():
    rng = np.random.default_rng(1)
    points = rng.uniform(-50, 50, (20000, 3))
    plain = {k: v for k, v in WATER.items() if k != 'field'}
    density, color = density_and_color(plain, 4, points)
    assert np.all(density == 0.125) and np.allclose(color, WATER['color'])
    only_plumes = {**plain, 'field': {'plumes': WATER['field']['plumes']}}
    density, _ = density_and_color(only_plumes, 4, points)
    factor = density / 0.125 - 1.0
    assert abs(factor.mean()) < 0.03 and 0.5 < factor.std() < 0.7    # amplitude 0.6, clipped
    assert density.min() >= 0.0
    vectors, phases = plume_waves(WATER['field']['plumes'], 4)
    assert vectors.shape == (12, 3) and np.all((np.linalg.norm(vectors, axis=1) >= np.pi / 3)
                                               & (np.linalg.norm(vectors, axis=1) <= np.pi))
    # at the cloud's centre its density and colour dominate; far above the floor, no layer
    density, color = density_and_color(WATER, 4, [[6.0, 0.5, 0.3], [0.0, 0.0, 40.0]])
    assert density[0] > 2.0 and np.allclose(color[0], [0.4, 0.3, 0.2], atol=0.06)
    layer_part = 0.4 * np.exp(-41.0 / 1.5)
    assert density[1] == pytest.approx(density_and_color(only_plumes, 4, [[0, 0, 40.0]])[0][0]
                                       + layer_part, rel=1e-9)


def test_water_json_recomputes_the_medium_without_our_code():
    record = json.loads(json.dumps(field_record(WATER, 4)))
    points = np.random.default_rng(2).uniform(-10, 10, (500, 3))
    k, phi = np.array(record['plumes']['wave_vectors_rad_m']), np.array(
        record['plumes']['phases_rad'])
    water = record['water']
    plume = np.cos(points @ k.T + phi).sum(axis=1) / np.sqrt(len(phi) / 2)
    d = water['density'] * np.maximum(0, 1 + record['plumes']['amplitude'] * plume)
    layer = record['layer']
    d = d + layer['density'] * np.exp(-np.maximum(0, points[:, 2] - layer['floor_z_m'])
                                      / layer['height_m'])
    for cloud in record['clouds']:
        d = d + cloud['density'] * np.exp(-np.sum((points - cloud['center_m']) ** 2, axis=1)
                                          / (2 * cloud['radius_m'] ** 2))
    assert np.allclose(d, density_and_color(WATER, 4, points)[0], rtol=1e-12)


_RENDER = r'''
import json, sys, numpy as np, bpy
from uw_dataset.render.camera import add_camera, blender_camera_matrix
from uw_dataset.render.ground_truth import (_ground_truth_settings, _render_emission,
                                            render_ground_truth)
from uw_dataset.render.materials import use_nodes
from uw_dataset.render.water_nodes import water_field_group
import mathutils, tempfile
water, out = json.loads(sys.argv[1]), sys.argv[2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.mesh.primitive_plane_add(size=20, location=(6, 0, 0), rotation=(0, 1.5708, 0))
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(4, 0.5, 0))
scene = bpy.context.scene
scene.render.engine = 'CYCLES'
cam = add_camera(scene, 'cam', lens_mm=3.4, sensor_width_mm=6.624, width_px=64, height_px=36)
front = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
cam.matrix_world = mathutils.Matrix(blender_camera_matrix(front, np.zeros(3)).tolist())
group = water_field_group(water, 4)
images = {}
for output in ('Density', 'Color'):
    material = bpy.data.materials.new(output)
    use_nodes(material)
    tree = material.node_tree
    tree.nodes.clear()
    node = tree.nodes.new('ShaderNodeGroup'); node.node_tree = group
    emission = tree.nodes.new('ShaderNodeEmission')
    sink = tree.nodes.new('ShaderNodeOutputMaterial')
    tree.links.new(node.outputs[output], emission.inputs['Color'])
    tree.links.new(emission.outputs[0], sink.inputs['Surface'])
    with tempfile.TemporaryDirectory() as folder, _ground_truth_settings(scene):
        images[output] = _render_emission(scene, material, folder, output)
positions, _ = render_ground_truth(scene)
np.savez(out, positions=positions, **images)
'''


def test_the_cycles_node_group_renders_the_formula(tmp_path):
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    out = tmp_path / 'field.npz'
    subprocess.run([sys.executable, '-c', _RENDER, json.dumps(WATER), str(out)], check=True,
                   capture_output=True)
    data = np.load(out)
    hit = np.all(np.isfinite(data['positions']), axis=2)
    assert hit.sum() > 1000
    density, color = density_and_color(WATER, 4, data['positions'][hit])
    assert density.max() > 1.0 and density.min() < 0.3            # the cloud and the plumes
    # rendered at the jittered pixel-centre ray (0.01 px): the field varies by < 1e-3 there
    assert np.allclose(data['Density'][hit][:, 0], density, rtol=2e-3, atol=1e-4)
    assert np.allclose(data['Color'][hit], color, rtol=2e-3, atol=1e-4)


_VOLUME = r'''
import json, sys, numpy as np, bpy, mathutils
from uw_dataset.render.camera import add_camera, blender_camera_matrix
from uw_dataset.render.scene_builder import _world
water, out = json.loads(sys.argv[1]), sys.argv[2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.mesh.primitive_plane_add(size=40, location=(8, 0, 0), rotation=(0, 1.5708, 0))
scene = bpy.context.scene
scene.render.engine = 'CYCLES'
scene.cycles.samples = 16
scene.cycles.seed = 1
cam = add_camera(scene, 'cam', lens_mm=3.4, sensor_width_mm=6.624, width_px=64, height_px=36)
front = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
cam.matrix_world = mathutils.Matrix(blender_camera_matrix(front, np.zeros(3)).tolist())
light = bpy.data.objects.new('lamp', bpy.data.lights.new('lamp', 'POINT'))
light.data.energy = 2000.0
light.location = (0.5, 0.0, 0.5)
scene.collection.objects.link(light)
images = []
for field in (None, water['field']):
    scene.world = _world({**water, 'field': field}, 1.0, 4)
    scene.render.filepath = f'{out}.exr'
    scene.render.image_settings.file_format = 'OPEN_EXR'
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(f'{out}.exr')
    images.append(np.array(image.pixels[:]).reshape(36, 64, 4)[::-1, :, :3])
    bpy.data.images.remove(image)
np.save(out, np.array(images))
'''


def test_the_world_volume_follows_the_field(tmp_path):
    """A dense cloud in front of the camera darkens the wall where it stands, not elsewhere."""
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    cloud = {'center_m': [4.0, 1.5, 0.0], 'radius_m': 0.5, 'density': 20.0,
             'color': [0.3, 0.25, 0.15]}
    water = {**WATER, 'density': 0.02, 'field': {'clouds': [cloud]}}
    out = tmp_path / 'volume.npy'
    subprocess.run([sys.executable, '-c', _VOLUME, json.dumps(water), str(out)], check=True,
                   capture_output=True)
    plain, clouded = np.load(out)
    focal = 3.4 / 6.624 * 64
    u, v = 31.5 - focal * 1.5 / 4.0, 17.5                 # the cloud's centre in the image
    rows, cols = np.mgrid[0:36, 0:64]
    radius = np.hypot(cols - u, rows - v)
    change = np.abs(clouded - plain).mean(axis=2)
    # measured 0.11 inside against 0.013 (the two renders' noise) elsewhere
    assert change[radius < 3].mean() > 4 * change[radius > 12].mean(), \
        (change[radius < 3].mean(), change[radius > 12].mean())


def _demo_with_water(tmp_path: Path, water: dict) -> Path:
    import yaml
    doc = yaml.safe_load((ROOT / 'config' / 'demo.yaml').read_text())
    doc['scene'] = {'terrain': {'kind': 'none'}, 'pipeline': {'start': [0, 0, 0], 'runs': [1]},
                    'water': water}
    path = tmp_path / 's.yaml'
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize('field, message', [
    ({'plumes': {'amplitude': 0.5, 'scale_m': 0}}, 'plumes.scale_m: a field needs an extent'),
    ({'layer': {'density': 0.2, 'height_m': 0}}, 'layer.height_m: a field needs an extent'),
    ({'clouds': [{'center_m': [0, 0, 0], 'radius_m': 0, 'density': 1}]},
     'clouds[0].radius_m: a field needs an extent'),
    ({'clouds': [{'center_m': [0, 0, 0], 'radius_m': 1, 'density': -1}]},
     'clouds[0].density: must be >= 0'),
    ({'layer': {'density': 0.2, 'heigth_m': 1}}, 'layer.heigth_m: unknown key'),
])
def test_bad_fields_are_one_line_and_exit_2(tmp_path, capsys, field, message):
    path = _demo_with_water(tmp_path, {'field': field})
    assert main(['simulate', str(path), '-o', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f'scene.water.field.{message}' in err[0], err


def test_the_scene_exports_water_json_only_with_a_field(tmp_path):
    pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
    from uw_dataset.pipeline.layout import DatasetLayout
    path = _demo_with_water(tmp_path, {'field': WATER['field']})
    assert main(['-q', 'scene', str(path), '-o', str(tmp_path / 'out')]) == 0
    record = json.loads(DatasetLayout(tmp_path / 'out').water.read_text())
    water = {k: v for k, v in WATER.items()}
    assert record == json.loads(json.dumps(field_record(water, 1)))     # demo seed 1
    plain = _demo_with_water(tmp_path, {})
    assert main(['-q', 'scene', str(plain), '-o', str(tmp_path / 'out'), '--overwrite']) == 0
    assert not DatasetLayout(tmp_path / 'out').water.exists()
