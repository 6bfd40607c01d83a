# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The turbidity field (world/water_field.py) as a Cycles shader node group.

:func:`water_field_group` returns a node group with the outputs ``Density`` and
``Color``: world/water_field.py's formula, node by node, of the shading point's
world position (Geometry > Position; in the world volume, the point sampled along
the ray). The scene builder feeds them to the water's Principled Volume; the test
feeds them to an emission on surfaces and compares the render with the numpy
formula at the exact ground-truth positions.
"""
from __future__ import annotations

from typing import Any

from uw_dataset.world.water_field import plume_waves

__all__ = ['water_field_group']


class _Builder:
    """Small helpers for wiring math nodes."""

    def __init__(self, tree) -> None:
        self.tree = tree

    def math(self, operation: str, a: Any, b: Any = None):
        node = self.tree.nodes.new('ShaderNodeMath')
        node.operation = operation
        for index, value in enumerate((a, b)):
            if value is None:
                continue
            if isinstance(value, (int, float)):
                node.inputs[index].default_value = float(value)
            else:
                self.tree.links.new(value, node.inputs[index])
        return node.outputs[0]

    def vector(self, operation: str, a: Any, b: Any):
        node = self.tree.nodes.new('ShaderNodeVectorMath')
        node.operation = operation
        for index, value in enumerate((a, b)):
            if isinstance(value, (list, tuple)):
                node.inputs[index].default_value = tuple(float(v) for v in value)
            else:
                self.tree.links.new(value, node.inputs[index])
        return node.outputs['Value' if operation in ('DOT_PRODUCT', 'LENGTH') else 'Vector']


def _scale_vector(build: _Builder, colour, factor):
    """Return a colour (3 floats) times a float socket, as a vector."""
    node = build.tree.nodes.new('ShaderNodeVectorMath')
    node.operation = 'SCALE'
    node.inputs[0].default_value = tuple(float(v) for v in colour)
    build.tree.links.new(factor, node.inputs['Scale'])
    return node.outputs['Vector']


def _plume(build: _Builder, position, plumes: dict[str, Any], seed: int):
    vectors, phases = plume_waves(plumes, seed)
    total = None
    for k, phase in zip(vectors, phases):
        along = build.vector('DOT_PRODUCT', position, list(k))
        wave = build.math('COSINE', build.math('ADD', along, float(phase)))
        total = wave if total is None else build.math('ADD', total, wave)
    norm = build.math('MULTIPLY', total, 1.0 / (len(phases) / 2.0) ** 0.5)
    return build.math('MAXIMUM', build.math('ADD', build.math(
        'MULTIPLY', norm, float(plumes['amplitude'])), 1.0), 0.0)


def water_field_group(water: dict[str, Any], seed: int, name: str = 'uw_water_field'):
    """Build the node group of ``water`` (the resolved ``scene.water`` with its ``field``)."""
    import bpy
    tree = bpy.data.node_groups.new(name, 'ShaderNodeTree')
    tree.interface.new_socket('Density', in_out='OUTPUT', socket_type='NodeSocketFloat')
    tree.interface.new_socket('Color', in_out='OUTPUT', socket_type='NodeSocketColor')
    build = _Builder(tree)
    position = tree.nodes.new('ShaderNodeNewGeometry').outputs['Position']
    field = water.get('field') or {}
    base = build.math('ADD', float(water['density']), 0.0)
    if field.get('plumes'):
        base = build.math('MULTIPLY', _plume(build, position, field['plumes'], seed),
                          float(water['density']))
    parts = [(base, water['color'])]
    layer = field.get('layer')
    if layer:
        z = tree.nodes.new('ShaderNodeSeparateXYZ')
        tree.links.new(position, z.inputs[0])
        height = build.math('MAXIMUM', build.math('SUBTRACT', z.outputs['Z'],
                                                  float(layer['floor_z_m'])), 0.0)
        decay = build.math('EXPONENT', build.math('MULTIPLY', height,
                                                  -1.0 / float(layer['height_m'])))
        parts.append((build.math('MULTIPLY', decay, float(layer['density'])), layer['color']))
    for cloud in field.get('clouds', []):
        offset = build.vector('SUBTRACT', position, list(cloud['center_m']))
        squared = build.vector('DOT_PRODUCT', offset, offset)
        decay = build.math('EXPONENT', build.math(
            'MULTIPLY', squared, -1.0 / (2.0 * float(cloud['radius_m']) ** 2)))
        parts.append((build.math('MULTIPLY', decay, float(cloud['density'])), cloud['color']))
    density, weighted = None, None
    for part, colour in parts:
        density = part if density is None else build.math('ADD', density, part)
        term = _scale_vector(build, colour, part)
        weighted = term if weighted is None else build.vector('ADD', weighted, term)
    # colour = weighted / density, the water's own where the density is 0
    safe = build.math('MAXIMUM', density, 1e-12)
    colour = build.vector('DIVIDE', weighted, _broadcast(build, safe))
    sink = tree.nodes.new('NodeGroupOutput')
    tree.links.new(density, sink.inputs['Density'])
    tree.links.new(colour, sink.inputs['Color'])
    return tree


def _broadcast(build: _Builder, value):
    """Return a float socket as the vector (v, v, v)."""
    node = build.tree.nodes.new('ShaderNodeCombineXYZ')
    for axis in range(3):
        build.tree.links.new(value, node.inputs[axis])
    return node.outputs[0]
