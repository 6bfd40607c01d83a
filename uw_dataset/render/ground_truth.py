# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Exact per-pixel ground truth from Cycles: world position, depth and normals.

docs/design.md, section 3: depth and normals rendered with the world volume, depth of
field and the pixel filter are sampled, filtered values at edges. Here every
surface is overridden (view-layer material override) by an emission of its own
world position or shading normal, the world volume and DoF are switched off,
and one sample per pixel is shot through the pixel centre (box filter 0.01 px):
each pixel holds the exact first hit of its centre ray. Depth is then z along
the optical axis (KITTI / REP-118 convention), computed from the position;
pixels that see no surface are NaN.

Only bpy, numpy and the standard library are used (render worker contract).
"""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from typing import Iterator

import numpy as np

from uw_dataset.render.materials import use_nodes

__all__ = ['render_ground_truth', 'render_shadow_mask', 'render_object_mask',
           'depth_from_positions', 'cast_ground_truth', 'cast_first_hits']

SHADOW_SAMPLES = 16

# Emitted colour = (position - camera position) + OFFSET: every hit within OFFSET
# metres of the camera (per axis) is > 0, "no hit" (black world) is 0, and the
# float32 EXR keeps ~8e-6 m resolution. Hits farther away than OFFSET are NaN.
OFFSET = 64.0


def _emission_tree(name: str):
    """Return an (emptied) emission-only material by name, its node tree and emission node."""
    import bpy
    material = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    use_nodes(material)
    # not a light source: else Cycles builds a light tree over every emissive triangle
    # (measured 4.6 s instead of 0.7 s per render in the 1.2 M-triangle default world)
    material.cycles.emission_sampling = 'NONE'
    tree = material.node_tree
    tree.nodes.clear()
    emission = tree.nodes.new('ShaderNodeEmission')
    output = tree.nodes.new('ShaderNodeOutputMaterial')
    tree.links.new(emission.outputs[0], output.inputs['Surface'])
    return material, tree, emission


def _emission_material(name: str, socket: str, offset):
    material, tree, emission = _emission_tree(name)
    geometry = tree.nodes.new('ShaderNodeNewGeometry')
    add = tree.nodes.new('ShaderNodeVectorMath')
    add.operation = 'ADD'
    add.inputs[1].default_value = tuple(offset)
    tree.links.new(geometry.outputs[socket], add.inputs[0])
    tree.links.new(add.outputs[0], emission.inputs['Color'])
    return material


@contextmanager
def _ground_truth_settings(scene) -> Iterator[None]:
    """Temporarily switch a scene to exact, unfiltered, volume-free rendering."""
    import bpy
    cycles = scene.cycles
    camera = scene.camera.data
    saved = {
        'samples': cycles.samples, 'adaptive': cycles.use_adaptive_sampling,
        'denoise': cycles.use_denoising, 'filter_type': cycles.pixel_filter_type,
        'filter_width': cycles.filter_width, 'world': scene.world,
        'view': scene.view_settings.view_transform, 'look': scene.view_settings.look,
        'exposure': scene.view_settings.exposure, 'gamma': scene.view_settings.gamma,
        'dof': camera.dof.use_dof, 'override': bpy.context.view_layer.material_override,
        'format': scene.render.image_settings.file_format,
        'depth': scene.render.image_settings.color_depth,
        'media': getattr(scene.render.image_settings, 'media_type', None),
        'path': scene.render.filepath,
    }
    black = bpy.data.worlds.get('uw_ground_truth_world') or \
        bpy.data.worlds.new('uw_ground_truth_world')
    use_nodes(black)
    background = black.node_tree.nodes.get('Background')
    if background is not None:
        background.inputs['Color'].default_value = (0.0, 0.0, 0.0, 1.0)
        background.inputs['Strength'].default_value = 0.0
    try:
        cycles.samples = 1
        cycles.use_adaptive_sampling = False
        cycles.use_denoising = False
        cycles.pixel_filter_type = 'BOX'
        cycles.filter_width = 0.01
        scene.world = black            # no world volume, no background light
        scene.view_settings.view_transform = 'Standard'
        scene.view_settings.look = 'None'
        scene.view_settings.exposure = 0.0
        scene.view_settings.gamma = 1.0
        camera.dof.use_dof = False
        if saved['media'] is not None:
            scene.render.image_settings.media_type = 'IMAGE'
        scene.render.image_settings.file_format = 'OPEN_EXR'
        scene.render.image_settings.color_depth = '32'
        yield
    finally:
        cycles.samples = saved['samples']
        cycles.use_adaptive_sampling = saved['adaptive']
        cycles.use_denoising = saved['denoise']
        cycles.pixel_filter_type = saved['filter_type']
        cycles.filter_width = saved['filter_width']
        scene.world = saved['world']
        scene.view_settings.view_transform = saved['view']
        scene.view_settings.look = saved['look']
        scene.view_settings.exposure = saved['exposure']
        scene.view_settings.gamma = saved['gamma']
        camera.dof.use_dof = saved['dof']
        bpy.context.view_layer.material_override = saved['override']
        if saved['media'] is not None:
            scene.render.image_settings.media_type = saved['media']
        scene.render.image_settings.file_format = saved['format']
        scene.render.image_settings.color_depth = saved['depth']
        scene.render.filepath = saved['path']


def _render_emission(scene, material, folder: str, name: str) -> np.ndarray:
    import bpy
    bpy.context.view_layer.material_override = material
    path = os.path.join(folder, f'{name}.exr')
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(path)
    try:
        width, height = image.size
        rgba = np.array(image.pixels[:], dtype=np.float64).reshape(height, width, 4)
    finally:
        bpy.data.images.remove(image)
    return rgba[::-1, :, :3]        # Blender rows run bottom-up


def _pixel_centre_rays(scene) -> tuple[np.ndarray, np.ndarray]:
    """Camera centre and world directions of the rays through every pixel centre."""
    from uw_dataset.render.camera import OPTICAL_TO_BLENDER
    cam = scene.camera
    width, height = scene.render.resolution_x, scene.render.resolution_y
    focal = cam.data.lens / cam.data.sensor_width * width
    matrix = np.array(cam.matrix_world)
    r_world_optical = matrix[:3, :3] @ OPTICAL_TO_BLENDER
    cols, rows = np.meshgrid(np.arange(width), np.arange(height))
    rays = np.stack([(cols - (width - 1) / 2.0) / focal, (rows - (height - 1) / 2.0) / focal,
                     np.ones((height, width))], axis=2)
    return matrix[:3, 3], rays @ r_world_optical.T


def render_ground_truth(scene) -> tuple[np.ndarray, np.ndarray]:
    """Render the exact world position and world normal of every pixel of the scene camera.

    Cycles' smallest pixel filter (0.01 px) still jitters the ray a little inside
    the pixel; each rendered hit is therefore moved along its tangent plane onto
    the ray through the exact pixel centre (exact for planar surfaces, error of
    order curvature x (jitter distance)^2 otherwise).

    Returns:
        (positions (H, W, 3) m, normals (H, W, 3) unit vectors), NaN where no surface.
    """
    origin = np.array(scene.camera.matrix_world.translation)
    position_mat = _emission_material('uw_ground_truth_position', 'Position',
                                      OFFSET - origin)
    normal_mat = _emission_material('uw_ground_truth_normal', 'Normal', (2.0, 2.0, 2.0))
    with tempfile.TemporaryDirectory() as folder, _ground_truth_settings(scene):
        raw_p = _render_emission(scene, position_mat, folder, 'position')
        raw_n = _render_emission(scene, normal_mat, folder, 'normal')
    hit = np.all((raw_p > 0.0) & (raw_p < 2.0 * OFFSET), axis=2)
    positions = np.where(hit[:, :, None], raw_p - OFFSET + origin, np.nan)
    normals = raw_n - 2.0
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    normals[~hit] = np.nan
    centre, rays = _pixel_centre_rays(scene)
    with np.errstate(invalid='ignore', divide='ignore'):
        t = np.sum(normals * (positions - centre), axis=2) / np.sum(normals * rays, axis=2)
    return centre + rays * t[:, :, None], normals


def _world_triangles(depsgraph) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return every rendered mesh triangle of the evaluated scene, instances included.

    (vertices, triangles, each triangle's object pass index: an instance's is its
    instancer's, as Cycles' Object Info gives it.)
    """
    vertices, triangles, indices, offset = [], [], [], 0
    for instance in depsgraph.object_instances:
        obj = instance.object
        if obj.type != 'MESH' or obj.original.hide_render:
            continue
        mesh = obj.to_mesh()
        try:
            mesh.calc_loop_triangles()
            co = np.empty(len(mesh.vertices) * 3)
            mesh.vertices.foreach_get('co', co)
            tris = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
            mesh.loop_triangles.foreach_get('vertices', tris)
        finally:
            obj.to_mesh_clear()
        matrix = np.array(instance.matrix_world)
        vertices.append(co.reshape(-1, 3) @ matrix[:3, :3].T + matrix[:3, 3])
        triangles.append(tris.reshape(-1, 3) + offset)
        indices.append(np.full(len(tris) // 3, obj.original.pass_index, dtype=np.int32))
        offset += len(co) // 3
    if not vertices:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), np.zeros(0, np.int32)
    return np.vstack(vertices), np.vstack(triangles), np.concatenate(indices)


def cast_ground_truth(scene, origins: np.ndarray, directions: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Return the first hits of given world rays (H, W, 3 each): positions and normals.

    See :func:`cast_first_hits`.
    """
    return cast_first_hits(scene, origins, directions)[:2]


def cast_first_hits(scene, origins: np.ndarray, directions: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the first hits of given world rays: positions, normals (H, W, 3), pass indices.

    For cameras whose pixels' rays are not a pinhole's (a housing port, core/port.py):
    one BVH (mathutils) over every rendered triangle of the evaluated scene (instances
    included, objects hidden from the render left out), cast along each ray from just
    past its origin; the normal is the hit face's (geometric, not smooth-shaded),
    turned towards the ray; the pass index is the hit object's (H, W int32). NaN and
    -1 where a ray has no hit.
    """
    import bpy
    from mathutils import Vector
    from mathutils.bvhtree import BVHTree
    vertices, triangles, pass_index = _world_triangles(bpy.context.evaluated_depsgraph_get())
    height, width = origins.shape[:2]
    positions = np.full((height * width, 3), np.nan)
    normals = np.full((height * width, 3), np.nan)
    hit_index = np.full(height * width, -1, dtype=np.int32)
    if len(triangles):
        tree = BVHTree.FromPolygons(vertices.tolist(), triangles.tolist(), all_triangles=True)
        rays = zip(origins.reshape(-1, 3), directions.reshape(-1, 3))
        for k, (origin, direction) in enumerate(rays):
            if not np.all(np.isfinite(origin)) or not np.all(np.isfinite(direction)):
                continue
            location, normal, face, _ = tree.ray_cast(Vector(origin + 1e-5 * direction),
                                                      Vector(direction), OFFSET)
            if location is not None:
                positions[k], normals[k] = tuple(location), tuple(normal)
                hit_index[k] = pass_index[face]
        flip = np.sum(normals * directions.reshape(-1, 3), axis=1) > 0.0   # facing the ray,
        normals[flip] *= -1.0                                              # as Cycles shades
    return (positions.reshape(height, width, 3), normals.reshape(height, width, 3),
            hit_index.reshape(height, width))


def _index_material(pass_index: int):
    """Emission 1 on objects of this pass index, 0 elsewhere (Object Info's Object Index)."""
    material, tree, emission = _emission_tree(f'uw_ground_truth_index_{pass_index}')
    info = tree.nodes.new('ShaderNodeObjectInfo')
    compare = tree.nodes.new('ShaderNodeMath')
    compare.operation = 'COMPARE'
    compare.inputs[1].default_value = float(pass_index)
    compare.inputs[2].default_value = 0.5
    tree.links.new(info.outputs['Object Index'], compare.inputs[0])
    tree.links.new(compare.outputs[0], emission.inputs['Strength'])
    return material


def render_object_mask(scene, pass_index: int) -> np.ndarray:
    """Where the first hit of each pixel-centre ray is an object of ``pass_index`` (bool H x W).

    The ground truth's settings (one sample through the pixel centre, no water): a
    pixel is in the mask exactly when its centre sees that object first.
    """
    with tempfile.TemporaryDirectory() as folder, _ground_truth_settings(scene):
        raw = _render_emission(scene, _index_material(pass_index), folder, 'index')
    return raw[:, :, 0] > 0.5


def _white_diffuse():
    import bpy
    material = bpy.data.materials.get('uw_shadow_white') or bpy.data.materials.new(
        'uw_shadow_white')
    use_nodes(material)
    tree = material.node_tree
    tree.nodes.clear()
    diffuse = tree.nodes.new('ShaderNodeBsdfDiffuse')
    diffuse.inputs['Color'].default_value = (1.0, 1.0, 1.0, 1.0)
    output = tree.nodes.new('ShaderNodeOutputMaterial')
    tree.links.new(diffuse.outputs[0], output.inputs['Surface'])
    return material


def render_shadow_mask(scene) -> np.ndarray:
    """Thesis image type E: the fraction of the lamps' direct light that is not shadowed.

    Cycles has no shadow pass any more (docs/design.md, section 8), so the mask is
    derived: two renders of direct light only (no bounces, no water, no world
    light, every surface white diffuse, the pixel-centre rays of D), with the
    lamps casting shadows and without; E = lit / unshadowed in [0, 1] (1 = fully
    lit, 0 = in shadow), NaN where no lamp light arrives or no surface is hit.
    Both renders share the seed, so their noise cancels in the ratio.
    """
    lamps = [o for o in scene.objects if o.type == 'LIGHT' and not o.hide_render]
    height, width = scene.render.resolution_y, scene.render.resolution_x
    if not lamps:
        return np.full((height, width), np.nan, dtype=np.float32)
    material = _white_diffuse()
    cycles = scene.cycles
    bounces = {k: getattr(cycles, k) for k in ('max_bounces', 'diffuse_bounces',
                                               'glossy_bounces', 'transmission_bounces',
                                               'volume_bounces', 'transparent_max_bounces')}
    shadows = {lamp.name: lamp.data.use_shadow for lamp in lamps}
    with tempfile.TemporaryDirectory() as folder, _ground_truth_settings(scene):
        try:
            for key in bounces:
                setattr(cycles, key, 0)
            cycles.samples = SHADOW_SAMPLES
            lit = _render_emission(scene, material, folder, 'lit')
            for lamp in lamps:
                lamp.data.use_shadow = False
            free = _render_emission(scene, material, folder, 'free')
        finally:
            for key, value in bounces.items():
                setattr(cycles, key, value)
            for lamp in lamps:
                lamp.data.use_shadow = shadows[lamp.name]
    lit_y, free_y = lit.mean(axis=2), free.mean(axis=2)
    with np.errstate(invalid='ignore', divide='ignore'):
        mask = np.where(free_y > 1e-6, np.clip(lit_y / free_y, 0.0, 1.0), np.nan)
    return mask.astype(np.float32)


def depth_from_positions(positions: np.ndarray, rotation_world_optical: np.ndarray,
                         position_world_m: np.ndarray) -> np.ndarray:
    """Z-depth along the optical axis (m) of world positions seen by a camera."""
    optical = (positions - np.asarray(position_world_m)) @ np.asarray(rotation_world_optical)
    return optical[:, :, 2]
