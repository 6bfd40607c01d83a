# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Whether the scenario's lamps light the calibration board evenly, and a pair that does.

A checkerboard detector needs contrast at every inner corner. Lamps mounted far apart
beside the camera (the survey's, 1.5 m to either side) light two patches of a board 2 m
away and leave its middle dark: the survey's own lamps gave 0 detections in 48 frames.
An operator lights the board evenly, so the sequence then flies with a lamp pair beside
the camera (the default lamps' layout, 0.25 m to either side, aimed along the optical axis,
with the scenario's total power) and says so.

The estimate is geometric: each lamp's cone (Blender's spot: ``spot_angle_rad`` wide, the
``blend`` share of it smoothed, or the cos^m beam of a lamp given by its beam angle) and
inverse-square falloff with the incidence cosine, at
each inner corner of the board in the first (face-on) view; the water's attenuation, the
same along the nearly equal paths, is left out.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.core.markers import checkerboard_corners_world, platform_matrix
from uw_dataset.render.lamp_beam import beam_exponent

__all__ = ['corner_irradiance', 'EVEN_RATIO', 'even_lamps']

EVEN_RATIO = 0.25       # darkest inner corner over the brightest, below which: uneven


def _spot_mask(cos_angle: np.ndarray, light: Any) -> np.ndarray:
    if light.beam_angle_deg is not None:
        exponent = beam_exponent(math.radians(light.beam_angle_deg))
        return np.clip(cos_angle, 0.0, None) ** exponent
    spot_angle_rad, blend = light.spot_angle_rad, light.blend
    edge = math.cos(spot_angle_rad / 2)
    t = np.clip((cos_angle - edge) / max(blend * (1.0 - edge), 1e-9), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def corner_irradiance(lights: Any, vehicle_pose: list[float], board: Any) -> np.ndarray:
    """Relative irradiance of every inner corner of ``board`` by ``lights`` (W / m^2 / sr)."""
    corners, normal = checkerboard_corners_world(board), platform_matrix(board)[:3, 2]
    body = euler_xyz_matrix(np.array(vehicle_pose[3:6]))
    total = np.zeros(len(corners))
    for light in lights:
        origin = np.array(vehicle_pose[:3]) + body @ np.array(light.mount.translation_m)
        axis = body @ np.array(light.mount.rotation) @ np.array([0.0, 0.0, 1.0])
        ray = corners - origin
        dist = np.linalg.norm(ray, axis=1)
        ray /= dist[:, None]
        incidence = np.abs(ray @ normal)
        total += light.power_w * _spot_mask(ray @ axis, light) \
            * incidence / dist ** 2
    return total


def even_lamps(camera: Any, lights: Any) -> list[dict]:
    """Return a lamp pair 0.25 m beside the camera, aimed along its axis, the lamps' power."""
    power = sum(light.power_w for light in lights) or 300.0
    t = np.array(camera.mount.translation_m)
    r = np.array(camera.mount.rotation)
    side = r @ np.array([1.0, 0.0, 0.0])          # the image's x axis in base_link
    return [{'name': f'light{i}', 'power_w': power / 2,
             'spot_angle_rad': 1.2,
             'mount': {'translation_m': [float(v) for v in t + sign * 0.25 * side],
                       'rotation': {'matrix': [[float(v) for v in row] for row in r]}}}
            for i, sign in enumerate((-1.0, 1.0))]
