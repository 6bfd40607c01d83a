# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Exact depth and normals from Cycles, unaffected by water volume, DoF and filtering."""
from __future__ import annotations

import numpy as np
import pytest

bpy = pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
mathutils = pytest.importorskip('mathutils')

W, H = 48, 27
FRONT = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])   # optical in world


def _scene(tilt_rad: float):
    from uw_dataset.render.camera import add_camera, blender_camera_matrix
    from uw_dataset.render.materials import use_nodes

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 8
    scene.cycles.filter_width = 1.5
    # a wall 4 m ahead, tilted about the vertical axis, and a murky world volume
    bpy.ops.mesh.primitive_plane_add(size=30, location=(4.0, 0.0, 0.0),
                                     rotation=(0.0, np.pi / 2, tilt_rad))
    world = bpy.data.worlds.new('water')
    use_nodes(world)
    volume = world.node_tree.nodes.new('ShaderNodeVolumePrincipled')
    volume.inputs['Density'].default_value = 0.5
    world.node_tree.links.new(volume.outputs[0],
                              world.node_tree.nodes['World Output'].inputs['Volume'])
    scene.world = world
    cam = add_camera(scene, 'cam0', lens_mm=3.4, sensor_width_mm=6.624, width_px=W,
                     height_px=H, f_stop=1.7, focus_distance_m=0.5)       # strong DoF
    cam.matrix_world = mathutils.Matrix(blender_camera_matrix(FRONT, np.zeros(3)).tolist())
    return scene


@pytest.mark.parametrize('tilt', [0.0, 0.4])
def test_depth_and_normals_are_exact(tilt):
    from uw_dataset.render.ground_truth import depth_from_positions, render_ground_truth

    scene = _scene(tilt)
    positions, normals = render_ground_truth(scene)
    assert positions.shape == (H, W, 3)
    # analytic: plane through (4, 0, 0) with normal n; the ray through each pixel centre
    n = np.array([np.cos(tilt), np.sin(tilt), 0.0])
    f = 3.4 / 6.624 * W
    cols, rows = np.meshgrid(np.arange(W), np.arange(H))
    rays_optical = np.stack([(cols - (W - 1) / 2) / f, (rows - (H - 1) / 2) / f,
                             np.ones_like(cols, dtype=float)], axis=2)
    rays_world = rays_optical @ FRONT.T
    scale = 4.0 * n[0] / (rays_world @ n)
    expected = depth_from_positions(rays_world * scale[:, :, None], FRONT, np.zeros(3))
    depth = depth_from_positions(positions, FRONT, np.zeros(3))
    err = np.abs(depth - expected)
    assert np.max(err) < 2e-5                   # float32 EXR resolution at 64 m offset
    assert np.all(np.abs(np.abs(normals @ n) - 1.0) < 1e-5)
    # the scene's own settings are restored afterwards
    assert scene.world.name == 'water' and scene.camera.data.dof.use_dof
    assert scene.cycles.samples == 8 and bpy.context.view_layer.material_override is None


def test_pixels_without_a_surface_are_nan():
    from uw_dataset.render.ground_truth import render_ground_truth

    scene = _scene(1.2)          # steep wall: part of the view sees nothing
    positions, normals = render_ground_truth(scene)
    missing = np.isnan(positions[:, :, 0])
    assert 0 < missing.sum() < missing.size
    assert np.all(np.isnan(normals[missing]))
