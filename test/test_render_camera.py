# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Blender renders what the exported intrinsics say, to a thousandth of a pixel.

Cycles renders a scene whose surfaces emit their own world position (one sample
per pixel through the pixel centre: box filter 0.01 px wide); projecting each
pixel's position with our K and the exported camera pose must land on that
pixel. This measures Blender's projection and the half-pixel convention of the
principal point instead of assuming them.
"""
from __future__ import annotations

import numpy as np
import pytest

from helpers import scenario
from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.render.materials import use_nodes

bpy = pytest.importorskip('bpy', reason='bpy (Blender 5.0 as a module) not installed')
mathutils = pytest.importorskip('mathutils')

OFFSET = 100.0       # keeps the emitted colour (= position + offset) positive


def _position_scene(tmp_path, width, height, lens, sensor_width, r_world_optical, t_world):
    from uw_dataset.render.camera import add_camera, blender_camera_matrix

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 1
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = 'BOX'
    scene.cycles.filter_width = 0.01
    scene.view_settings.view_transform = 'Standard'
    material = bpy.data.materials.new('position')
    use_nodes(material)
    nodes = material.node_tree.nodes
    nodes.clear()
    geometry = nodes.new('ShaderNodeNewGeometry')
    add = nodes.new('ShaderNodeVectorMath')
    add.operation = 'ADD'
    add.inputs[1].default_value = (OFFSET, OFFSET, OFFSET)
    emission = nodes.new('ShaderNodeEmission')
    output = nodes.new('ShaderNodeOutputMaterial')
    links = material.node_tree.links
    links.new(geometry.outputs['Position'], add.inputs[0])
    links.new(add.outputs[0], emission.inputs['Color'])
    links.new(emission.outputs[0], output.inputs['Surface'])
    # a box of walls around the camera: every pixel sees a surface
    for loc, rot in (((6, 0, 0), (0, np.pi / 2, 0)), ((-6, 0, 0), (0, np.pi / 2, 0)),
                     ((0, 6, 0), (np.pi / 2, 0, 0)), ((0, -6, 0), (np.pi / 2, 0, 0)),
                     ((0, 0, 6), (0, 0, 0)), ((0, 0, -6), (0, 0, 0))):
        bpy.ops.mesh.primitive_plane_add(size=14, location=loc, rotation=rot)
        bpy.context.object.data.materials.append(material)
    centre = t_world + r_world_optical @ [0.3, -0.2, 2.5]      # in front of the camera
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.7, location=tuple(centre))
    bpy.context.object.data.materials.append(material)
    cam = add_camera(scene, 'cam0', lens_mm=lens, sensor_width_mm=sensor_width,
                     width_px=width, height_px=height)
    cam.matrix_world = mathutils.Matrix(blender_camera_matrix(r_world_optical,
                                                              t_world).tolist())
    scene.render.image_settings.file_format = 'OPEN_EXR'
    scene.render.image_settings.color_depth = '32'
    scene.render.filepath = str(tmp_path / 'position.exr')
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(tmp_path / 'position.exr'))
    rgba = np.array(image.pixels[:], dtype=np.float64).reshape(height, width, 4)[::-1]
    return rgba[:, :, :3] - OFFSET


@pytest.mark.parametrize('width, height, yaw', [(64, 36, 0.0), (96, 54, 0.7)])
def test_rendered_positions_project_onto_their_pixels(tmp_path, width, height, yaw):
    sc = scenario([[0] * 6, [1, 0, 0, 0, 0, 0]],
                  extra={'sensors': {'cameras': [{'resolution': [width, height]}]}})
    cam = sc.vehicles[0].sensors.cameras[0]
    fu, fv, cu, cv = cam.intrinsics
    r_wb = euler_xyz_matrix(np.array([0.2, -0.3, yaw]))        # a tilted vehicle
    t_wb = np.array([0.4, -0.5, 0.3])
    mount = cam.mount.matrix
    r_wo = r_wb @ mount[:3, :3]
    t_wo = t_wb + r_wb @ mount[:3, 3]
    positions = _position_scene(tmp_path, width, height, cam.lens_mm, cam.sensor_width_mm,
                                r_wo, t_wo)
    optical = (positions - t_wo) @ r_wo
    u = fu * optical[:, :, 0] / optical[:, :, 2] + cu
    v = fv * optical[:, :, 1] / optical[:, :, 2] + cv
    cols, rows = np.meshgrid(np.arange(width), np.arange(height))
    assert np.all(optical[:, :, 2] > 0)
    assert np.max(np.abs(u - cols)) < 2e-3
    assert np.max(np.abs(v - rows)) < 2e-3
    # half a pixel off would be caught: the convention really is (W - 1) / 2
    assert abs(cu - (width - 1) / 2) < 1e-12 and abs(cv - (height - 1) / 2) < 1e-12
