# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The moving exposures of a render job: shutter intervals and sub-frame poses.

For a camera with ``exposure_s`` or ``readout_s`` (config/camera_timing.py) each frame
gets the camera's and its vehicle's lamps' true poses, from trajectory.csv, at the sim
instants over the whole interval any of its rows is exposed (core/camera_timing.py),
and the worker keys them for Cycles' motion blur (render/motion_blur.py). Cameras
without either render as before.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from uw_dataset.config.scenario import Scenario
from uw_dataset.core.camera_timing import exposure_samples_s, kinematics_at, stamp_instants_s
from uw_dataset.core.sensors import sensor_motion
from uw_dataset.pipeline.layout import DatasetLayout
from uw_dataset.render.job import MotionKey, Shutter

__all__ = ['shutter_of', 'motion_keys']


def shutter_of(cam: Any) -> Shutter | None:
    """Return the render job's shutter of a camera config (None: an instant exposure)."""
    timing = cam.timing
    if not timing.moves:
        return None
    interval = timing.interval_s(cam.resolution[1])
    curve = None if timing.shutter_curve == (1.0, 1.0) else list(timing.shutter_curve)
    return Shutter(interval_s=interval, rolling=timing.readout_s > 0.0,
                   rolling_duration=timing.exposure_s / interval, curve=curve)


def _blender(rotation: np.ndarray, position: np.ndarray) -> list[list[float]]:
    from uw_dataset.render.camera import blender_camera_matrix
    return blender_camera_matrix(rotation, position).tolist()


def motion_keys(layout: DatasetLayout, scenario: Scenario, render_key: Any,
                stamps_of: dict[str, np.ndarray]) -> dict[str, dict[int, list[MotionKey]]]:
    """Per render camera key and stamp, the keyed poses of its moving exposure.

    ``stamps_of``: each render camera key's frame stamps (its groundtruth.csv, as read).
    """
    from uw_dataset.io.trajectory_csv import read_trajectory
    out: dict[str, dict[int, list[MotionKey]]] = {}
    for index, spec in enumerate(scenario.vehicles):
        moving = [c for c in spec.sensors.cameras if c.timing.moves]
        if not moving:
            continue
        traj_stamps, traj = read_trajectory(layout.trajectory(spec.id, index))
        for cam in moving:
            stamps = stamps_of[render_key(spec.id, cam.name)]
            marks = stamp_instants_s(cam.timing, scenario.seed, spec.id, cam.name, stamps)
            offsets = exposure_samples_s(cam.timing, cam.resolution[1],
                                         scenario.rates.sim_hz)
            instants = (marks + cam.timing.centre_offset_s)[:, None] + offsets[None, :]
            body = kinematics_at(traj_stamps, traj, instants.ravel())
            optical = sensor_motion(body, cam.mount)
            lamps = {render_key(spec.id, li.name): sensor_motion(body, li.mount)
                     for li in spec.sensors.lights}
            keys: dict[int, list[MotionKey]] = {}
            for k, stamp in enumerate(stamps):
                rows = range(k * offsets.size, (k + 1) * offsets.size)
                keys[int(stamp)] = [MotionKey(
                    t_s=float(offsets[j]), camera=_blender(optical.rotation[i],
                                                           optical.position_m[i]),
                    lights={name: _blender(m.rotation[i], m.position_m[i])
                            for name, m in lamps.items()})
                    for j, i in enumerate(rows)]
            out[render_key(spec.id, cam.name)] = keys
    return out
