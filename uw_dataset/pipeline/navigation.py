# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""DVLs and altimeters of a simulated dataset: cast against OUT/scene/scene.ply and write.

``simulate`` calls :func:`write_acoustic` after the trajectories are written when any
vehicle has ``sensors.dvl`` or ``sensors.altimeter``: the world is built first (or the
built one reused, ``uw-dataset scene``: Blender), then every beam of every sample is cast
with Embree (trimesh's ``ray_pyembree``) against the same mesh the depth images are
checked against. Folders (EuRoC style, beside imu0): ``dvl<k>/`` and ``dvl<k>_clean/``
(``DVL_HEADER``; a beam that is not locked has range -1, no fix has mode 0 and velocity 0),
``alt<k>/`` and ``alt<k>_clean/`` (range -1 where nothing lies within range).
"""
from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any, cast

import numpy as np

from uw_dataset.config.nav_sensors import AltimeterConfig, DvlConfig
from uw_dataset.config.scenario import Scenario
from uw_dataset.core.acoustic import AltimeterReadings, DvlFix, altimeter_readings, dvl_fixes
from uw_dataset.core.dataset import VehicleData
from uw_dataset.core.fossen import current_field
from uw_dataset.core.fossen_dynamics import current_at
from uw_dataset.core.noise import sensor_rng
from uw_dataset.core.sensors import body_kinematics, sensor_motion
from uw_dataset.base.timebase import decimation
from uw_dataset.errors import ConfigError
from uw_dataset.io.euroc import ALT_HEADER, T_b_s, dvl_header, write_sensor_yaml
from uw_dataset.io.fast_csv import write_table_file
from uw_dataset.io.opencv_yaml import matrix_node
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['needs_scene', 'check_can_cast', 'check_caster', 'SceneMesh', 'write_acoustic',
           'dvl_table', 'dvl_fields', 'altimeter_table', 'altimeter_fields', 'water_current']


def needs_scene(scenario: Scenario) -> bool:
    """Whether any vehicle has a sensor that casts against the world."""
    return any(s.sensors.dvls or s.sensors.altimeters for s in scenario.vehicles)


def _first_caster_field(scenario: Scenario) -> str:
    for i, spec in enumerate(scenario.vehicles):
        prefix = '' if len(scenario.vehicles) == 1 else f'vehicles[{i}].'
        if spec.sensors.dvls:
            return f'{prefix}sensors.dvl[0]'
        if spec.sensors.altimeters:
            return f'{prefix}sensors.altimeter[0]'
    return 'sensors'


def check_can_cast(scenario: Scenario, source: str, out: Path) -> None:
    """Before any output: one line if the acoustic sensors have nothing to cast against."""
    if not needs_scene(scenario):
        return
    where = f'{source}: {_first_caster_field(scenario)}'
    scene = scenario.scene
    no_terrain = scene.terrain is not None and scene.terrain.kind == 'none'
    no_pipeline = scene.pipeline is not None and not scene.pipeline.enabled
    if no_terrain and no_pipeline and not scene.markers:
        raise ConfigError(f'{where}: there is no scene to cast against (scene.terrain.kind: '
                          'none and no objects); give the scene a terrain')
    check_caster(where, out)


def check_caster(where: str, out: Path, hint: str = '') -> None:
    """One line unless trimesh, embreex and a scene (built, or Blender to build it) exist."""
    for module in ('trimesh', 'embreex'):
        if importlib.util.find_spec(module) is None:
            raise ConfigError(f'{where}: casting beams needs {module}: pip install '
                              "'uw_dataset[nav]'")
    built = DatasetLayout(out).scene_mesh.is_file()
    if not built and importlib.util.find_spec('bpy') is None:
        raise ConfigError(f'{where}: casts against OUT/scene/scene.ply, which the scene step '
                          "builds with Blender: pip install 'uw_dataset[render]' (bpy)" + hint)


class SceneMesh:
    """OUT/scene/scene.ply for ray casts (Embree via trimesh), with per-face object kinds."""

    def __init__(self, layout: DatasetLayout) -> None:
        import trimesh
        from trimesh.ray.ray_pyembree import RayMeshIntersector
        # process=False keeps the faces in file order, so the PLY's object column applies
        self.mesh: Any = cast(Any, trimesh.load(layout.scene_mesh, force='mesh', process=False))
        self.rays = RayMeshIntersector(self.mesh)
        raw = self.mesh.metadata.get('_ply_raw', {}).get('face', {}).get('data')
        self.face_object = np.asarray(raw['object'], dtype=np.int64).reshape(-1) \
            if raw is not None and 'object' in (raw.dtype.names or ()) \
            else np.zeros(len(self.mesh.faces), dtype=np.int64)
        self.layout = layout

    def hits(self, origins: np.ndarray, directions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
        """First hit of every ray: distance (inf: none) and face index (-1: none)."""
        dist = np.full(origins.shape[0], np.inf)
        face = np.full(origins.shape[0], -1, dtype=np.int64)
        if not len(self.mesh.faces):
            return dist, face
        points, index, tri = self.rays.intersects_location(origins, directions,
                                                           multiple_hits=False)
        dist[index] = np.linalg.norm(points - origins[index], axis=1)
        face[index] = tri
        return dist, face

    def distances(self, origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """First-hit distance of every ray (inf: none): a core.acoustic Caster."""
        return self.hits(origins, directions)[0]

    def face_strength(self, reflectivity: dict[str, float], default: float = 0.5
                      ) -> np.ndarray:
        """Reflectivity of every face from its object's kind (OUT/scene/objects.csv)."""
        kinds: dict[int, str] = {}
        if self.layout.objects.is_file():
            for line in self.layout.objects.read_text().splitlines()[1:]:
                cells = line.split(',')
                if len(cells) >= 3:
                    kinds[int(cells[0])] = cells[2]
        table = np.array([reflectivity.get(kinds.get(i, ''), default)
                          for i in range(int(self.face_object.max(initial=0)) + 1)])
        return table[self.face_object] if len(table) else np.zeros(0)


def dvl_table(fix: DvlFix) -> np.ndarray:
    """Return the DVL_HEADER columns after the stamp (no fix: velocity 0; no lock: range -1)."""
    velocity = np.where(np.isnan(fix.velocity_m_s), 0.0, fix.velocity_m_s)
    return np.column_stack([velocity, fix.mode, np.nan_to_num(fix.altitude_m, nan=-1.0),
                            np.where(fix.locked, fix.range_m, -1.0), fix.beam_velocity_m_s])


def dvl_fields(cfg: DvlConfig, noise_on: bool) -> list[tuple[str, Any, str]]:
    """Return the model fields of a DVL's sensor.yaml (the bag covariances come from them)."""
    scale = 1.0 if noise_on else 0.0
    return [('rate_hz', cfg.rate_hz, ''),
            ('beam_angle_deg', cfg.beam_angle_deg, 'off the z axis'),
            ('beam_unit_vectors', matrix_node(cfg.beam_directions()),
             'one row per beam, DVL frame'),
            ('min_altitude_m', cfg.min_altitude_m, ''),
            ('max_altitude_m', cfg.max_altitude_m, ''),
            ('velocity_noise_fraction', scale * cfg.velocity_noise_fraction, ''),
            ('velocity_noise_m_s', scale * cfg.velocity_noise_m_s, '[ m/s ]'),
            ('range_noise_m', scale * cfg.range_noise_m, '[ m ]'),
            ('water_track', cfg.water_track, '')]


def _write_dvl(folder: Path, fix: DvlFix, body: Any, cfg: DvlConfig, noise_on: bool,
               start_ns: int) -> None:
    write_table_file(folder / 'data.csv', dvl_header(fix.range_m.shape[1]),
                     fix.stamps_ns + start_ns, dvl_table(fix))
    write_sensor_yaml(folder, 'dvl', f'uw_dataset {cfg.name}: Janus DVL, bottom lock by ray '
                      'casts of OUT/scene/scene.ply (frame: z along the look direction, x '
                      'forward; mode 1 bottom, 2 water track, 0 none)'
                      + ('' if noise_on else ' (clean)'), T_b_s(body, cfg.mount),
                      cfg.mount.matrix, dvl_fields(cfg, noise_on))


def altimeter_table(alt: AltimeterReadings) -> np.ndarray:
    """Return the ALT_HEADER columns after the stamp (range -1 where nothing lies within range)."""
    return np.column_stack([np.where(alt.valid, alt.range_m, -1.0), alt.valid])


def altimeter_fields(cfg: AltimeterConfig, noise_on: bool) -> list[tuple[str, Any, str]]:
    """Return the model fields of an altimeter's sensor.yaml."""
    return [('rate_hz', cfg.rate_hz, ''),
            ('min_range_m', cfg.min_range_m, ''),
            ('max_range_m', cfg.max_range_m, ''),
            ('field_of_view_rad', cfg.field_of_view_rad, ''),
            ('noise_m', cfg.noise_m if noise_on else 0.0, '[ m ]')]


def _write_altimeter(folder: Path, alt: AltimeterReadings, body: Any, cfg: AltimeterConfig,
                     noise_on: bool, start_ns: int) -> None:
    write_table_file(folder / 'data.csv', ALT_HEADER, alt.stamps_ns + start_ns,
                     altimeter_table(alt))
    write_sensor_yaml(folder, 'altimeter', f'uw_dataset {cfg.name}: range along the frame\'s z '
                      'axis to OUT/scene/scene.ply' + ('' if noise_on else ' (clean)'),
                      T_b_s(body, cfg.mount), cfg.mount.matrix, altimeter_fields(cfg, noise_on))


def water_current(field: Any, motion: Any) -> np.ndarray:
    """Return the world current at each sample's place and time (environment)."""
    return np.array([current_at(field, p, t * 1e-9, v)[0] for p, t, v in
                     zip(motion.position_m, motion.stamps_ns, motion.velocity_m_s)])


def write_acoustic(out: Path, scenario: Scenario, vehicles: list[VehicleData]) -> list[Path]:
    """Cast and write every DVL and altimeter folder; returns the folders written."""
    if not needs_scene(scenario):
        return []
    layout = DatasetLayout(out)
    cast = SceneMesh(layout).distances
    field = current_field(scenario.environment)
    folders: list[Path] = []
    for data in vehicles:
        spec, traj = data.spec, data.trajectory
        body = spec.sensors.imus[0].mount

        def both(cfg: Any, compute: Any, write: Any) -> None:
            """Write the noisy and the clean stream of one sensor."""
            motion = sensor_motion(body_kinematics(traj.stamps_ns, traj.data, decimation(
                scenario.rates.sim_hz, cfg.rate_hz)), cfg.mount)
            for suffix, rng in (('', sensor_rng(scenario.seed, spec.id, cfg.name)),
                                ('_clean', None)):
                folder = layout.mav(spec.id) / f'{cfg.name}{suffix}'
                write(folder, compute(motion, rng), body, cfg, rng is not None,
                      scenario.sequence.start_time_ns)
                folders.append(folder)
        for dcfg in spec.sensors.dvls:
            both(dcfg, lambda m, rng, c=dcfg: dvl_fixes(
                c, m, cast, water_current(field, m), rng), _write_dvl)
        for acfg in spec.sensors.altimeters:
            both(acfg, lambda m, rng, c=acfg: altimeter_readings(c, m, cast, rng),
                 _write_altimeter)
    return folders
