# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A camera behind a housing port in the worker: its water rays, exact casts and type E.

The rays are core/port.py's maths (traced once per camera and job); here they are cast
into the frame's scene (render/ground_truth.py) and the shadow mask is looked up.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from uw_dataset.render.job import Frame

__all__ = ['PortRays', 'port_rays', 'port_casts', 'port_shadow']


@dataclasses.dataclass(frozen=True)
class PortRays:
    """A port camera's pixel-centre water rays and water field (core/port.py), per job."""

    origins: np.ndarray             # (H, W, 3), optical frame
    directions: np.ndarray
    water: tuple[tuple[float, float], float]    # half-field tangents, reach (m)


def port_rays(optics: Any) -> PortRays:
    """Trace a job camera's pixel centres through its port (once per camera and job)."""
    from uw_dataset.config.sensors import pinhole_intrinsics
    from uw_dataset.core.port import pixel_rays, water_field
    from uw_dataset.render.port_scene import port_of
    port, size = port_of(optics.port), (optics.width, optics.height)
    intrinsics = pinhole_intrinsics(optics.lens_mm, optics.sensor_width_mm, size)
    return PortRays(*pixel_rays(port, intrinsics, size), water_field(port, intrinsics, size))


def port_casts(loaded: Any, frame: Frame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cast the camera's rays through its port (exact): positions, normals, pass indices.

    What the render shows at the time (the snow in or hidden) is what the rays hit.
    """
    from uw_dataset.render.ground_truth import cast_first_hits
    rays = loaded.port_rays[frame.camera]
    rotation, position = np.array(frame.rotation_world_optical), np.array(frame.position_m)
    for obj in loaded.ports.get(frame.camera, []):   # the rays start outside the glass
        obj.hide_viewport = True
    try:
        import bpy
        bpy.context.view_layer.update()
        return cast_first_hits(loaded.scene, rays.origins @ rotation.T + position,
                               rays.directions @ rotation.T)
    finally:
        for obj in loaded.ports.get(frame.camera, []):
            obj.hide_viewport = False


def port_shadow(loaded: Any, frame: Frame, positions: np.ndarray) -> np.ndarray:
    """Return type E through a port: the lit fraction at each pixel's first hit (H, W).

    E belongs to the surface point (white diffuse, lit / unshadowed lamp light), not to
    the ray that sees it: a pinhole of the camera's focal length at its entrance pupil,
    without the glass and widened to the port's water field, renders E
    (ground_truth.render_shadow_mask); each pixel takes the value of the pinhole pixel
    nearest to where its hit point projects. NaN where there is no hit.
    """
    from uw_dataset.render.ground_truth import render_shadow_mask
    optics, scene = loaded.job.cameras[frame.camera], loaded.scene
    camera = loaded.cams[frame.camera].data
    (tx, ty), _ = loaded.port_rays[frame.camera].water
    focal = optics.focal_px
    width = max(optics.width, 2 * math.ceil(focal * tx) + 2)
    height = max(optics.height, 2 * math.ceil(focal * ty) + 2)
    saved = (scene.render.resolution_x, scene.render.resolution_y, camera.sensor_width)
    glass = loaded.ports.get(frame.camera, [])
    try:
        scene.render.resolution_x, scene.render.resolution_y = width, height
        camera.sensor_width = optics.sensor_width_mm * width / optics.width   # same focal
        for obj in glass:
            obj.hide_render = True
        mask = render_shadow_mask(scene)
    finally:
        scene.render.resolution_x, scene.render.resolution_y, camera.sensor_width = saved
        for obj in glass:
            obj.hide_render = False
    optical = (positions - np.array(frame.position_m)) @ np.array(frame.rotation_world_optical)
    with np.errstate(invalid='ignore', divide='ignore'):
        col = np.round(focal * optical[..., 0] / optical[..., 2] + (width - 1) / 2.0)
        row = np.round(focal * optical[..., 1] / optical[..., 2] + (height - 1) / 2.0)
    seen = np.isfinite(col) & np.isfinite(row) & (optical[..., 2] > 0)
    seen &= (col >= 0) & (col < width) & (row >= 0) & (row < height)
    out = np.full(positions.shape[:2], np.nan, dtype=np.float32)
    out[seen] = mask[row[seen].astype(int), col[seen].astype(int)]
    return out
