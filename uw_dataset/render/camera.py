# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Blender cameras that project exactly like the exported pinhole intrinsics.

A Blender camera looks along its local -Z with +Y up; the OpenCV optical frame
(z forward, x right, y down) is that frame turned 180 degrees about x:
R_world_blendercam = R_world_optical diag(1, -1, -1). With sensor_fit
'HORIZONTAL', no shift, square pixels, f = lens / sensor_width * width and the
principal point ((W - 1) / 2, (H - 1) / 2) in OpenCV's pixel-centre convention --
measured, not assumed: test/test_render_camera.py renders world positions and
projects them back to within a thousandth of a pixel.
"""
from __future__ import annotations

import numpy as np

__all__ = ['OPTICAL_TO_BLENDER', 'blender_camera_matrix', 'add_camera']

OPTICAL_TO_BLENDER = np.diag([1.0, -1.0, -1.0])


def blender_camera_matrix(rotation_world_optical: np.ndarray,
                          position_world_m: np.ndarray) -> np.ndarray:
    """4x4 matrix_world of the Blender camera whose optical frame has this pose."""
    out = np.eye(4)
    out[:3, :3] = np.asarray(rotation_world_optical, dtype=float) @ OPTICAL_TO_BLENDER
    out[:3, 3] = position_world_m
    return out


def add_camera(scene, name: str, *, lens_mm: float, sensor_width_mm: float, width_px: int,
               height_px: int, f_stop: float | None = None,
               focus_distance_m: float | None = None):
    """Create a camera object in ``scene`` (made the scene camera) with these optics.

    Depth of field is enabled when ``f_stop`` and ``focus_distance_m`` are given.
    Sets the scene resolution (cameras of one scene share it).
    """
    import bpy

    data = bpy.data.cameras.new(name)
    data.type = 'PERSP'
    data.lens_unit = 'MILLIMETERS'
    data.lens = lens_mm
    data.sensor_fit = 'HORIZONTAL'
    data.sensor_width = sensor_width_mm
    data.shift_x = 0.0
    data.shift_y = 0.0
    data.clip_start = 0.01
    data.clip_end = 1000.0
    data.dof.use_dof = f_stop is not None and focus_distance_m is not None
    if data.dof.use_dof:
        data.dof.aperture_fstop = f_stop
        data.dof.focus_distance = focus_distance_m
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    scene.camera = obj
    scene.render.resolution_x = int(width_px)
    scene.render.resolution_y = int(height_px)
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = 1.0
    scene.render.pixel_aspect_y = 1.0
    return obj
