# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render worker's scene set-up: the job's objects, lamps, vegetation; a frame's poses."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.render.job import Frame, ImagePlane, JobError, Light
from uw_dataset.render.lamp_beam import beam_exponent

__all__ = ['add_objects', 'add_lights', 'beam_profile', 'vegetation', 'place']


def add_objects(scene, objects: list[ImagePlane]) -> None:
    """Add the job's extra objects (so far ``image_plane``: a textured square)."""
    from uw_dataset.render.scene_builder import add_image_plane
    for obj in objects:
        add_image_plane(scene, obj.name, obj.image, float(obj.size_m), obj.matrix_world)


def add_lights(scene, lights: dict[str, Light]) -> dict[str, Any]:
    """Create the vehicle spotlights (posed per frame); Blender spots shine along local -z."""
    import bpy
    made = {}
    for name, spec in lights.items():
        data = bpy.data.lights.new(name, 'SPOT')
        data.energy = float(spec.power_w)
        data.spot_size = float(spec.spot_angle_rad)
        data.spot_blend = float(spec.blend)
        data.shadow_soft_size = float(spec.radius_m)
        data.color = tuple(spec.color)
        if spec.beam_angle_rad is not None:
            beam_profile(data, beam_exponent(spec.beam_angle_rad))
        obj = bpy.data.objects.new(name, data)
        scene.collection.objects.link(obj)
        made[name] = obj
    return made


def beam_profile(data: Any, exponent: float) -> None:
    """Shape a spot lamp's emission to cos^exponent off its axis (local -z), no cone edge.

    The lamp's strength is multiplied by max(-n_z, 0) ** exponent, n the direction of
    the emitted ray in the lamp's own frame (the texture coordinate Normal of a light
    shader); the spot's cone opens to the whole front half-space.
    """
    data.spot_size, data.spot_blend = math.pi, 0.0
    data.use_nodes = True
    nodes, links = data.node_tree.nodes, data.node_tree.links
    axis = nodes.new('ShaderNodeSeparateXYZ')
    links.new(nodes.new('ShaderNodeTexCoord').outputs['Normal'], axis.inputs[0])
    value = axis.outputs['Z']
    for operation, operand in (('MULTIPLY', -1.0), ('MAXIMUM', 0.0), ('POWER', exponent)):
        node = nodes.new('ShaderNodeMath')
        node.operation = operation
        node.inputs[1].default_value = operand
        links.new(value, node.inputs[0])
        value = node.outputs[0]
    links.new(value, nodes['Emission'].inputs['Strength'])


def place(loaded: Any, frame: Frame) -> None:
    """Pose the frame's camera and lamps; show only its own port's glass."""
    import mathutils

    from uw_dataset.render.camera import blender_camera_matrix
    cam_obj = loaded.cams[frame.camera]
    cam_obj.matrix_world = mathutils.Matrix(
        blender_camera_matrix(np.array(frame.rotation_world_optical),
                              np.array(frame.position_m)).tolist())
    loaded.scene.camera = cam_obj
    placed = frame.lights
    for name, lamp in loaded.lamps.items():   # lamps of vehicles without a pose here: dark
        lamp.hide_render = name not in placed
        if name in placed:
            lamp.matrix_world = mathutils.Matrix(placed[name])
    for name, glass in loaded.ports.items():    # a camera sees through its own port only
        for obj in glass:
            obj.hide_render = obj.hide_viewport = name != frame.camera


def vegetation(scene: Any, blend: Path) -> list[tuple[Any, Any]]:
    """Return the scene's vegetation objects and their blades (``vegetation.csv`` beside it)."""
    from uw_dataset.pipeline.layout import SCENE_VEGETATION
    from uw_dataset.render.vegetation_scene import vegetation_objects
    from uw_dataset.world.vegetation import read_blades
    objects = vegetation_objects(scene)
    if not objects:
        return []
    csv = blend.with_name(SCENE_VEGETATION)
    if not csv.is_file():
        raise JobError(f'{csv}: missing (the scene has vegetation: rebuild it with `scene`)')
    blades = read_blades(csv)
    missing = sorted(set(objects) - set(blades))
    if missing:
        raise JobError(f'{csv}: no blades of vegetation entry {missing[0]}')
    return [(objects[entry], blades[entry]) for entry in sorted(objects)]
