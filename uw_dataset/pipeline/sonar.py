# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Step ``uw-dataset sonar OUT``: the forward-looking sonars of a simulated dataset.

For every ``sensors.sonar`` of every vehicle, at the sonar's rate: the ping
(core/sonar.py) cast with Embree against OUT/scene/scene.ply (built first if missing),
written EuRoC-style beside the other sensors:

    mav<id>/<sonar>/data/<stamp>.png        16-bit polar image, rows = range bins (near
                                            first), columns = beams (left first)
    mav<id>/<sonar>/data.csv sensor.yaml    stamps and file names; geometry and model
    mav<id>/<sonar>_fan/data/<stamp>.png    the same ping as a Cartesian fan (8-bit, the
                                            sonar at the bottom centre, forward up)
    mav<id>/<sonar>_truth/data/<stamp>.npz  per pixel range_m and elevation_rad of the
                                            strongest return (float32, NaN: none)

The noise of ping k is seeded by (seed, vehicle, sonar, k): any ping can be recomputed
alone and gives the same bytes.
"""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.base.timebase import decimation
from uw_dataset.config.nav_sensors import SonarConfig
from uw_dataset.core.noise import sensor_rng
from uw_dataset.core.sensors import body_kinematics, sensor_motion
from uw_dataset.core.sonar import sonar_image, sonar_rays
from uw_dataset.errors import ConfigError
from uw_dataset.io.euroc import T_b_s, write_image_list, write_sensor_yaml
from uw_dataset.io.opencv_yaml import matrix_node
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['render_sonars', 'fan_image', 'ping_rng', 'polar_png', 'sonar_fields']

LOG = logging.getLogger(__name__)


def ping_rng(seed: int, vehicle_id: str, name: str, index: int) -> np.random.Generator:
    """Return the noise generator of one ping (a function of seed, sensor and ping index)."""
    return sensor_rng(seed, vehicle_id, name, index)


def fan_image(cfg: SonarConfig, polar: np.ndarray, height_px: int = 400) -> np.ndarray:
    """Map a polar ping (bins, beams) into a Cartesian fan, 8-bit, forward up."""
    import cv2
    half = np.radians(cfg.horizontal_fov_deg) / 2
    width = int(np.ceil(2 * height_px * max(np.sin(half), 0.05)))
    xs = (np.arange(width) - (width - 1) / 2) / height_px * cfg.max_range_m
    ys = (height_px - 1 - np.arange(height_px)) / height_px * cfg.max_range_m
    x, y = np.meshgrid(xs, ys)                   # x right, y forward (metres)
    r = np.hypot(x, y)
    azimuth = np.arctan2(-x, y)                  # left positive, as the beams are listed
    az = cfg.beam_azimuths_rad()
    col = np.interp(azimuth, az[::-1], np.arange(len(az))[::-1]) if len(az) > 1 else 0 * r
    row = (r - cfg.min_range_m) / cfg.bin_m
    inside = (np.abs(azimuth) <= half) & (r >= cfg.min_range_m) & (r < cfg.max_range_m)
    out = cv2.remap(polar.astype(np.float32), col.astype(np.float32), row.astype(np.float32),
                    cv2.INTER_LINEAR, borderValue=(0.0,))
    return np.where(inside, np.clip(out * 255.0, 0, 255), 0).astype(np.uint8)


def _write_ping(folders: tuple[Path, ...], stamp: int, cfg: SonarConfig, ping: Any) -> None:
    import cv2
    polar, fan, truth = folders
    cv2.imwrite(str(polar / 'data' / f'{stamp}.png'), polar_png(ping))
    cv2.imwrite(str(fan / 'data' / f'{stamp}.png'), fan_image(cfg, ping.intensity))
    np.savez_compressed(truth / 'data' / f'{stamp}.npz', range_m=ping.truth_range_m,
                        elevation_rad=ping.truth_elevation_rad)


def polar_png(ping: Any) -> np.ndarray:
    """Return the 16-bit polar image of a ping (intensity x 65535, rounded)."""
    return np.round(ping.intensity * 65535.0).astype(np.uint16)


def sonar_fields(cfg: SonarConfig) -> list[tuple[str, Any, str]]:
    """Return the geometry and model fields of a sonar's sensor.yaml."""
    return [('rate_hz', cfg.rate_hz, ''), ('beams', cfg.beams, ''),
            ('bins', cfg.bins, ''),
            ('beam_azimuths_rad', matrix_node(cfg.beam_azimuths_rad()[None]),
             'left positive'),
            ('horizontal_fov_deg', cfg.horizontal_fov_deg, ''),
            ('vertical_fov_deg', cfg.vertical_fov_deg, ''),
            ('min_range_m', cfg.min_range_m, ''),
            ('max_range_m', cfg.max_range_m, ''),
            ('bin_m', cfg.bin_m, 'row r covers min_range_m + [r, r + 1) bin_m'),
            ('elevation_rays', cfg.elevation_rays, ''),
            ('attenuation_db_per_m', cfg.attenuation_db_per_m, ''),
            ('speckle', cfg.speckle, ''), ('noise_floor', cfg.noise_floor, ''),
            ('gain', cfg.gain, ''),
            ('intensity_scale', 65535.0, 'png value = intensity x scale')]


def _sensor_yaml(folder: Path, cfg: SonarConfig, body: Any) -> None:
    write_sensor_yaml(folder, 'sonar', f'uw_dataset {cfg.name}: forward-looking imaging sonar, '
                      'polar image rows = range bins (near first), columns = beams (left '
                      'first); frame x along the middle beam, y left, z up',
                      T_b_s(body, cfg.mount), cfg.mount.matrix, sonar_fields(cfg))


def render_sonars(out: Path) -> list[Path]:
    """Compute and write every sonar of a simulated dataset; returns the folders written."""
    from uw_dataset.io.trajectory_csv import read_trajectory
    from uw_dataset.pipeline.navigation import SceneMesh, check_caster
    from uw_dataset.pipeline.scene import ensure_scene
    from uw_dataset.pipeline.simulate import load_simulated
    scenario = load_simulated(out)
    layout = DatasetLayout(out)
    specs = [(i, s) for i, s in enumerate(scenario.vehicles) if s.sensors.sonars]
    if not specs:
        raise ConfigError(f'{layout.resolved}: no vehicle has sensors.sonar')
    check_caster(f'{layout.resolved}: sensors.sonar', out,
                 ', or build it with "uw-dataset scene SCENARIO -o OUT --blender PATH" first')
    ensure_scene(scenario, out, None)
    scene = SceneMesh(layout)
    normals = np.asarray(scene.mesh.face_normals)
    written = []
    for index, spec in specs:
        stamps, data = read_trajectory(layout.trajectory(spec.id, index))
        body = spec.sensors.imus[0].mount
        for cfg in spec.sensors.sonars:
            motion = sensor_motion(body_kinematics(stamps, data, decimation(
                scenario.rates.sim_hz, cfg.rate_hz)), cfg.mount)
            strength = scene.face_strength(dict(cfg.reflectivity))
            folders = tuple(layout.mav(spec.id) / f'{cfg.name}{suffix}'
                            for suffix in ('', '_fan', '_truth'))
            for folder in folders:
                (folder / 'data').mkdir(parents=True, exist_ok=True)
            rays = sonar_rays(cfg)
            stamps_out = motion.stamps_ns + scenario.sequence.start_time_ns
            for k, stamp in enumerate(stamps_out):
                ping = sonar_image(cfg, motion.rotation[k], motion.position_m[k], scene.hits,
                                   normals, strength, ping_rng(scenario.seed, spec.id,
                                                               cfg.name, k), rays)
                _write_ping(folders, int(stamp), cfg, ping)
            for folder, ext in zip(folders, ('png', 'png', 'npz')):
                write_image_list(folder, stamps_out, ext)
            _sensor_yaml(folders[0], cfg, body)
            LOG.info('%s: %d pings of %d beams x %d bins', folders[0], len(motion.stamps_ns),
                     cfg.beams, cfg.bins)
            written += list(folders)
    return written
