# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Seagrass and kelp in the Cycles scene: the blades of world/vegetation.py as instances.

Each vegetation entry with blades is one mesh object ``uw_vegetation_<entry>``: one
vertex per blade at its base, a ``uw_scale`` (height, width, height) and a
``uw_rotation`` (XYZ Euler of R(t)) attribute, and a geometry-nodes modifier that
instances the entry's unit blade (world/vegetation.py ``blade_prototype``, an object
hidden from the render) on every vertex. The scene builder places the blades at
rest; the render worker turns them to each frame's stamp (:func:`sway`) before any
image of the frame, so A, B and the ground truth C, D all see the same blades. The
material is diffuse and translucent (lamp light comes through the leaves) with a
per-blade tone; the pass index is :data:`VEGETATION_PASS_INDEX`.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from uw_dataset.base.rotations import matrix_euler_xyz
from uw_dataset.world.vegetation import Blades, blade_prototype, blade_rotations

__all__ = ['VEGETATION_PASS_INDEX', 'PREFIX', 'add_vegetation', 'sway', 'vegetation_objects']

VEGETATION_PASS_INDEX = 8
PREFIX = 'uw_vegetation_'
_COLORS = {'seagrass': (0.10, 0.24, 0.05), 'kelp': (0.30, 0.20, 0.05)}


def _node_group(name: str, blade: Any, material: Any):
    """Instance ``blade`` on every vertex, scaled by ``uw_scale``, turned by ``uw_rotation``."""
    import bpy

    from uw_dataset.render.snow_scene import named_attribute
    tree = bpy.data.node_groups.new(f'{name}_instances', 'GeometryNodeTree')
    tree.interface.new_socket('Geometry', in_out='INPUT', socket_type='NodeSocketGeometry')
    tree.interface.new_socket('Geometry', in_out='OUTPUT', socket_type='NodeSocketGeometry')
    source, sink = tree.nodes.new('NodeGroupInput'), tree.nodes.new('NodeGroupOutput')
    info = tree.nodes.new('GeometryNodeObjectInfo')
    info.inputs['Object'].default_value = blade
    paint = tree.nodes.new('GeometryNodeSetMaterial')
    paint.inputs['Material'].default_value = material
    tree.links.new(info.outputs['Geometry'], paint.inputs['Geometry'])
    instance = tree.nodes.new('GeometryNodeInstanceOnPoints')
    euler = tree.nodes.new('FunctionNodeEulerToRotation')
    tree.links.new(named_attribute(tree, 'uw_rotation', 'FLOAT_VECTOR'), euler.inputs['Euler'])
    tree.links.new(source.outputs[0], instance.inputs['Points'])
    tree.links.new(paint.outputs['Geometry'], instance.inputs['Instance'])
    tree.links.new(euler.outputs['Rotation'], instance.inputs['Rotation'])
    tree.links.new(named_attribute(tree, 'uw_scale', 'FLOAT_VECTOR'), instance.inputs['Scale'])
    tree.links.new(instance.outputs['Instances'], sink.inputs[0])
    return tree


def _set_vector(mesh: Any, name: str, values: np.ndarray) -> None:
    attribute = mesh.attributes.get(name) or mesh.attributes.new(name, 'FLOAT_VECTOR', 'POINT')
    attribute.data.foreach_set('vector', np.asarray(values, dtype=np.float32).ravel())


def sway(obj: Any, blades: Blades, stamp_s: float | None) -> None:
    """Turn the blades of ``obj`` to their pose at ``stamp_s`` (None: at rest)."""
    _set_vector(obj.data, 'uw_rotation', matrix_euler_xyz(blade_rotations(blades, stamp_s)))
    obj.data.update()


def add_vegetation(collection: Any, entry: int, blades: Blades) -> Any:
    """Create ``uw_vegetation_<entry>`` (blades at rest) and its hidden unit blade."""
    import bpy

    from uw_dataset.render.materials import translucent_material
    from uw_dataset.render.blender_mesh import new_mesh
    name = f'{PREFIX}{entry}'
    blade = bpy.data.objects.new(f'{name}_blade',
                                 new_mesh(f'{name}_blade', *blade_prototype(blades.kind)))
    blade.hide_render = True
    blade.hide_viewport = True
    collection.objects.link(blade)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(blades))
    mesh.vertices.foreach_set('co', blades.base_m.astype(np.float32).ravel())
    scale = np.column_stack([blades.height_m, blades.width_m, blades.height_m])
    _set_vector(mesh, 'uw_scale', scale)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    obj.pass_index = VEGETATION_PASS_INDEX
    material = translucent_material(f'{name}_material', _COLORS[blades.kind], 0.35,
                                    variation=0.25)
    mesh.materials.append(material)
    obj.modifiers.new('instances', 'NODES').node_group = _node_group(name, blade, material)
    sway(obj, blades, None)
    return obj


def vegetation_objects(scene: Any) -> dict[int, Any]:
    """Return the vegetation objects of a loaded scene by entry."""
    return {int(o.name[len(PREFIX):]): o for o in scene.objects
            if o.name.startswith(PREFIX) and o.name[len(PREFIX):].isdigit()}
