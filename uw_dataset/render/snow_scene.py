# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Marine snow in the Cycles scene: the particles of render/snow.py as instanced geometry.

One mesh object, ``uw_marine_snow``, holds one vertex per particle near the camera
(rewritten every frame) with the particle's radius, shape and orientation as
attributes; a geometry-nodes modifier instances a 320-face ico sphere scaled to the
shape's semi-axes (render/snow.py ``SHAPES``) on every vertex. The material is a
translucent scatterer (diffuse and translucent mixed), so the vehicle's lamps light
the near particles bright against the dark water. Its pass index is
:data:`SNOW_PASS_INDEX`: the snow mask (type H) is the render of that index through
every pixel centre (render/ground_truth.py ``render_object_mask``).
"""
from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

import numpy as np

from uw_dataset.render.job import Camera, Frame, MarineSnow
from uw_dataset.render.snow import SHAPES, Particles, camera_frustum, particles_in_frustum

__all__ = ['SNOW_PASS_INDEX', 'add_snow', 'named_attribute', 'place_snow', 'snow_hidden']

SNOW_PASS_INDEX = 7
_NAME = 'uw_marine_snow'


def _material(spec: MarineSnow):
    from uw_dataset.render.materials import translucent_material
    return translucent_material(f'{_NAME}_material', spec.color, spec.translucency)


def named_attribute(tree, name: str, data_type: str):
    """Return a new Named Attribute node's output in a geometry-nodes tree."""
    node = tree.nodes.new('GeometryNodeInputNamedAttribute')
    node.data_type = data_type
    node.inputs['Name'].default_value = name
    return node.outputs['Attribute']


def _node_group(material):
    """Instance the shape ``uw_kind`` on every vertex, scaled and turned per particle."""
    import bpy
    tree = bpy.data.node_groups.new(f'{_NAME}_instances', 'GeometryNodeTree')
    tree.interface.new_socket('Geometry', in_out='INPUT', socket_type='NodeSocketGeometry')
    tree.interface.new_socket('Geometry', in_out='OUTPUT', socket_type='NodeSocketGeometry')
    source, sink = tree.nodes.new('NodeGroupInput'), tree.nodes.new('NodeGroupOutput')
    shapes = tree.nodes.new('GeometryNodeGeometryToInstance')
    for kind in sorted(SHAPES):                      # instance index = the kind
        sphere = tree.nodes.new('GeometryNodeMeshIcoSphere')
        sphere.inputs['Radius'].default_value = 1.0
        sphere.inputs['Subdivisions'].default_value = 3
        scale = tree.nodes.new('GeometryNodeTransform')
        scale.inputs['Scale'].default_value = SHAPES[kind]
        paint = tree.nodes.new('GeometryNodeSetMaterial')
        paint.inputs['Material'].default_value = material
        tree.links.new(sphere.outputs['Mesh'], scale.inputs['Geometry'])
        tree.links.new(scale.outputs['Geometry'], paint.inputs['Geometry'])
        tree.links.new(paint.outputs['Geometry'], shapes.inputs['Geometry'])
    instance = tree.nodes.new('GeometryNodeInstanceOnPoints')
    instance.inputs['Pick Instance'].default_value = True
    euler = tree.nodes.new('FunctionNodeEulerToRotation')
    tree.links.new(named_attribute(tree, 'uw_rotation', 'FLOAT_VECTOR'), euler.inputs['Euler'])
    tree.links.new(source.outputs[0], instance.inputs['Points'])
    tree.links.new(shapes.outputs['Instances'], instance.inputs['Instance'])
    tree.links.new(named_attribute(tree, 'uw_kind', 'INT'), instance.inputs['Instance Index'])
    tree.links.new(euler.outputs['Rotation'], instance.inputs['Rotation'])
    tree.links.new(named_attribute(tree, 'uw_radius', 'FLOAT'), instance.inputs['Scale'])
    tree.links.new(instance.outputs['Instances'], sink.inputs[0])
    return tree


def add_snow(scene, spec: MarineSnow):
    """Create the (empty) snow object in ``scene``; :func:`place_snow` fills it per frame."""
    import bpy
    mesh = bpy.data.meshes.new(_NAME)
    obj = bpy.data.objects.new(_NAME, mesh)
    scene.collection.objects.link(obj)
    obj.pass_index = SNOW_PASS_INDEX
    material = _material(spec)
    mesh.materials.append(material)
    modifier = obj.modifiers.new('instances', 'NODES')
    modifier.node_group = _node_group(material)
    return obj


def place_snow(obj, spec: MarineSnow, frame: Frame, camera: Camera,
               water: tuple[tuple[float, float], float] | None = None) -> Particles:
    """Rewrite the snow object with the particles near this frame's camera; returns them.

    ``water``: a camera behind a port, its water field (render/snow.py ``camera_frustum``).
    """
    focal_px = camera.focal_px
    tan_half, near_m = camera_frustum(focal_px, (camera.width, camera.height), water)
    particles = particles_in_frustum(spec, frame.stamp_ns * 1e-9, frame.position_m,
                                     frame.rotation_world_optical, tan_half, near_m=near_m,
                                     focal_px=focal_px)
    mesh = obj.data
    mesh.clear_geometry()
    count = len(particles.ids)
    mesh.vertices.add(count)
    mesh.vertices.foreach_set('co', particles.position_m.astype(np.float32).ravel())
    for name, kind, values in (('uw_radius', 'FLOAT', particles.radius_m),
                               ('uw_kind', 'INT', particles.kind),
                               ('uw_rotation', 'FLOAT_VECTOR', particles.rotation_rad)):
        attribute = mesh.attributes.get(name) or mesh.attributes.new(name, kind, 'POINT')
        field = 'vector' if kind == 'FLOAT_VECTOR' else 'value'
        dtype = np.int32 if kind == 'INT' else np.float32
        attribute.data.foreach_set(field, np.asarray(values, dtype=dtype).ravel())
    mesh.update()
    return particles


@contextmanager
def snow_hidden(obj: Any) -> Iterator[None]:
    """Render without the snow (B, E and the surface ground truth C, D are snow-free)."""
    if obj is None:
        yield
        return
    obj.hide_render = True
    try:
        yield
    finally:
        obj.hide_render = False
