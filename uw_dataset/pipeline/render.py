# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``render``: every camera frame of a simulated dataset, then the image folders.

The frames are rendered by the Blender-side worker (render/worker.py) from a
:class:`~uw_dataset.render.job.RenderJob` written to ``OUT/render/job.json``; its
fingerprint (frames, optics, lamps, settings, scene) keeps outputs of different
inputs apart: a later run with other inputs refuses to mix its frames with the old
ones unless told to discard them (``overwrite``). Where the frames are rendered is
an :class:`Executor`: this process's worker, one shard of a job array, or a Dask
cluster (render/dask_render.py). The last one to finish exports (pipeline/export.py).
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import logging
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from uw_dataset.base.untrusted import JOB_LIMITS, load_json_file
from uw_dataset.config.scenario import Scenario, VehicleSpec
from uw_dataset.config.sensors import CameraConfig
from uw_dataset.core.camera_sensor import CameraSensor
from uw_dataset.errors import ConfigError, OutputError, UwDatasetError
from uw_dataset.pipeline.layout import DatasetLayout, render_key
from uw_dataset.pipeline.scene import check_blender, ensure_scene, run_blender_stage
from uw_dataset.render.job import (Camera, Frame, ImagePlane, Light, MarineSnow, PortGlass,
                                   RenderJob, Settings, fingerprint, parse_line,
                                   pending_frames)

__all__ = ['RenderOptions', 'Executor', 'render', 'build_job', 'snow_of', 'port_glass']

LOG = logging.getLogger(__name__)
Progress = Callable[[int, int], None]


@dataclass
class RenderOptions:
    """What to render with: quality settings, Blender, the scene."""

    preset: str = 'balanced'
    samples: int | None = None
    device: str = 'CPU'
    deterministic: bool = False
    extra: dict[str, Any] = field(default_factory=dict)   # further Settings fields by name
    blender: Path | None = None
    scene_blend: Path | None = None     # a user's .blend instead of the scenario's world
    overwrite: bool = False
    force: bool = False                 # run past the pre-flight disk check

    def settings(self, seed: int) -> Settings:
        """Return the job's settings; ConfigError for a bad value."""
        for option, value in (('--samples', self.samples),
                              ('--uniform-samples', self.extra.get('uniform_samples'))):
            if value is not None and value < 1:
                raise ConfigError(f'{option}: must be at least 1 sample per pixel, got {value}')
        known = {f.name for f in dataclasses.fields(Settings)}
        for name in self.extra:
            if name not in known:
                raise ConfigError(f'render setting {name}: unknown')
        return Settings(preset=self.preset, samples=self.samples, device=self.device,
                        seed=seed, deterministic=self.deterministic, **self.extra)


MAX_SCENE_BLEND_BYTES = 8 * 2 ** 30     # a user's --scene-blend (docs/reliability.md)


@dataclass
class Executor:
    """Where the frames are rendered: here, one shard (K, N), or a Dask cluster."""

    shard: tuple[int, int] | None = None
    workers: int | None = None          # a local Dask cluster of N processes
    scheduler: str | None = None        # an existing Dask scheduler
    slurm: Path | None = None           # dask-jobqueue options file
    tls: tuple[str, str, str] | None = None     # CA, certificate, key for a tls:// scheduler
    insecure: bool = False              # plain TCP to a scheduler on another host

    @property
    def dask(self) -> bool:
        """Whether the frames go to a Dask cluster."""
        return self.workers is not None or self.scheduler is not None or self.slurm is not None


@dataclass
class _CameraPoses:
    spec: VehicleSpec
    camera: CameraConfig
    stamps: np.ndarray
    rotation: np.ndarray         # world <- optical, (N, 3, 3)
    position: np.ndarray         # (N, 3)


def _camera_poses(layout: DatasetLayout, scenario: Scenario) -> dict[str, _CameraPoses]:
    """Every camera's poses at its stamps in sim time (the render works in sim time)."""
    from uw_dataset.io.euroc import read_camera_ground_truth
    poses = {}
    for spec in scenario.vehicles:
        for cam in spec.sensors.cameras:
            stamps, rot, pos = read_camera_ground_truth(layout.mav(spec.id) / cam.name)
            poses[render_key(spec.id, cam.name)] = _CameraPoses(
                spec, cam, stamps - scenario.sequence.start_time_ns, rot, pos)
    return poses


def _light_matrices(scenario: Scenario,
                    poses: dict[str, _CameraPoses]) -> dict[str, dict[int, list]]:
    """World poses (Blender matrices) of the vehicle lamps at their vehicle's camera stamps."""
    from uw_dataset.render.camera import blender_camera_matrix
    out: dict[str, dict[int, list]] = {}
    for spec in scenario.vehicles:
        bodies: dict[int, np.ndarray] = {}
        for p in poses.values():
            if p.spec.id != spec.id:
                continue
            inv = np.linalg.inv(p.camera.mount.matrix)
            for s, r, t in zip(p.stamps, p.rotation, p.position):
                t_world_opt = np.eye(4)
                t_world_opt[:3, :3], t_world_opt[:3, 3] = r, t
                bodies.setdefault(int(s), t_world_opt @ inv)
        for light in spec.sensors.lights:
            name = render_key(spec.id, light.name)
            out[name] = {}
            for s, t_world_body in bodies.items():
                m = t_world_body @ light.mount.matrix
                out[name][s] = blender_camera_matrix(m[:3, :3], m[:3, 3]).tolist()
    return out


def _frames(layout: DatasetLayout, scenario: Scenario,
            poses: dict[str, _CameraPoses]) -> list[Frame]:
    from uw_dataset.pipeline.exposure import motion_keys
    lamps = _light_matrices(scenario, poses)
    moving = motion_keys(layout, scenario, render_key,
                         {key: p.stamps for key, p in poses.items()})
    frames = []
    for key, p in poses.items():
        for s, r, t in zip(p.stamps, p.rotation, p.position):
            stamp = int(s)
            frames.append(Frame(camera=key, stamp_ns=stamp, rotation_world_optical=r.tolist(),
                                position_m=t.tolist(),
                                lights={name: m[stamp] for name, m in lamps.items()
                                        if stamp in m},
                                motion=moving[key][stamp] if key in moving else None))
    return frames


def _user_scene_objects(layout: DatasetLayout, scenario: Scenario) -> list[ImagePlane]:
    """Return a user's scene gets the scenario's marker platforms as textured planes."""
    from uw_dataset.core.markers import platform_matrix
    from uw_dataset.io.markers import write_markers_csv, write_platform_texture
    write_markers_csv(layout.markers, scenario.scene.markers)
    objects = []
    for platform in scenario.scene.markers:
        texture = write_platform_texture(layout.platform_texture(platform.name), platform)
        objects.append(ImagePlane(kind='image_plane', name=platform.name,
                                  image=str(texture.resolve()), size_m=platform.size_m,
                                  matrix_world=platform_matrix(platform).tolist()))
    return objects


def port_glass(camera: CameraConfig) -> PortGlass | None:
    """Return the render job's port of a camera (None: the camera is in the water)."""
    p = camera.port
    if p is None:
        return None
    return PortGlass(type=p.type, thickness_m=p.thickness_m, glass_ior=p.glass_ior,
                     water_ior=p.water_ior, air_gap_m=p.air_gap_m, tilt_rad=list(p.tilt_rad),
                     radius_m=p.radius_m, decentring_m=list(p.decentring_m))


def snow_of(scenario: Scenario) -> MarineSnow | None:
    """Return the render job's marine snow from the scenario's ``scene.marine_snow`` (or None)."""
    snow = scenario.scene.marine_snow
    if snow is None:
        return None
    layout_seed = scenario.scene.seed if scenario.scene.seed is not None else scenario.seed
    drift = [c + (-snow.sinking_m_s if axis == 2 else 0.0)
             for axis, c in enumerate(snow.current_m_s)]
    return MarineSnow(density_per_m3=snow.density_per_m3, radius_m=list(snow.radius_m),
                      size_exponent=snow.size_exponent, flake_fraction=snow.flake_fraction,
                      drift_m_s=drift, turbulence_m=snow.turbulence_m,
                      turbulence_period_s=snow.turbulence_period_s, range_m=snow.range_m,
                      seed=int(snow.seed if snow.seed is not None else layout_seed),
                      color=list(snow.color), translucency=snow.translucency,
                      first_hit_depth=snow.first_hit_depth)


def build_job(layout: DatasetLayout, scenario: Scenario, options: RenderOptions
              ) -> tuple[RenderJob, dict[str, _CameraPoses]]:
    """Return the render job of a simulated dataset (its world built if needed), fingerprinted."""
    from uw_dataset.render.presets import PRESET_REVISION
    poses = _camera_poses(layout, scenario)
    from uw_dataset.pipeline.exposure import shutter_of
    cameras = {key: Camera(lens_mm=p.camera.lens_mm,
                           sensor_width_mm=p.camera.render_sensor_width_mm,
                           width=p.camera.render_resolution[0],
                           height=p.camera.render_resolution[1],
                           f_stop=p.camera.f_stop, focus_distance_m=p.camera.focus_distance_m,
                           shutter=shutter_of(p.camera), port=port_glass(p.camera))
               for key, p in poses.items()}
    lights = {render_key(spec.id, li.name): Light(
        power_w=li.power_w, spot_angle_rad=li.spot_angle_rad, blend=li.blend,
        radius_m=li.radius_m, color=list(li.color),
        beam_angle_rad=None if li.beam_angle_deg is None else math.radians(li.beam_angle_deg))
        for spec in scenario.vehicles for li in spec.sensors.lights}
    settings = options.settings(scenario.seed)
    if options.scene_blend is None:
        scene_id = ensure_scene(scenario, layout.root, options.blender,
                                overwrite=options.overwrite)['fingerprint']
        scene_blend, objects = layout.scene_blend, []
    else:
        scene_blend = Path(options.scene_blend)
        objects = _user_scene_objects(layout, scenario)
        scene_id = hashlib.sha256(scene_blend.read_bytes()).hexdigest()
    job = RenderJob(scene_blend=str(scene_blend.resolve()), objects=objects,
                    output_dir=str(layout.frames_raw.resolve()), settings=settings,
                    cameras=cameras, lights=lights, frames=_frames(layout, scenario, poses),
                    snow=snow_of(scenario))
    job.fingerprint = fingerprint(job.identity(scene_id, PRESET_REVISION.get(settings.preset)))
    return job, poses


def _claim_render_dir(layout: DatasetLayout, job: RenderJob, *, overwrite: bool,
                      shard: tuple[int, int] | None) -> None:
    """Keep the frames of this job, discard (overwrite) or refuse those of another."""
    if layout.render_job.exists():
        try:
            data = load_json_file(layout.render_job, JOB_LIMITS)
        except (OSError, ValueError):          # damaged: not this job's, as any other
            data = None
        old = data.get('fingerprint') if isinstance(data, dict) else None
        if old != job.fingerprint:
            if not overwrite:
                raise OutputError(f'{layout.render}: holds frames rendered for another '
                                  'scenario, scene or settings; pass --overwrite to discard '
                                  'them')
            if shard is not None:
                raise OutputError(f'{layout.render}: --overwrite with --shard would let one '
                                  'task delete the frames of the others; clear it once '
                                  'beforehand')
            shutil.rmtree(layout.render)
    layout.render.mkdir(exist_ok=True)


def frames_pending(layout: DatasetLayout, job: RenderJob,
                   indices: list[int] | None = None) -> list[int]:
    """Return the indices of the job's frames (or of ``indices``) not complete yet."""
    return pending_frames(layout.frames_raw, job, indices)


def frames_done(layout: DatasetLayout, job: RenderJob, indices: list[int] | None = None) -> int:
    """How many of the job's frames (or of ``indices``) are complete."""
    count = len(job.frames) if indices is None else len(indices)
    return count - len(frames_pending(layout, job, indices))


def _check_fits(layout: DatasetLayout, scenario: Scenario, share: float,
                options: RenderOptions) -> None:
    """Refuse a render whose remaining ``share`` of frames will not fit the disk."""
    from uw_dataset.pipeline.preflight import Estimate, check_fits, estimate_render
    whole = estimate_render(scenario, export=True)
    check_fits(Estimate(whole.disk_bytes * share, 0.0, f'{share:.0%} of {whole.what}'),
               layout.root, 'render', force=options.force)


def render(out: Path, options: RenderOptions, *, executor: Executor | None = None,
           progress: Progress = lambda done, total: None, dry_run: bool = False,
           announce: bool = False) -> int:
    """Render every frame not done yet, export when all are; returns frames rendered now.

    ``announce``: log the render time first (measured on one frame); ``dry_run``: print
    that estimate and stop.
    """
    from uw_dataset.io.output import atomic_write_text
    from uw_dataset.pipeline import estimate
    from uw_dataset.pipeline.simulate import load_simulated

    layout, executor = DatasetLayout(out), executor or Executor()
    options.settings(0)                     # a bad setting fails before anything else
    scenario = load_simulated(out)
    if options.scene_blend is not None and not Path(options.scene_blend).is_file():
        raise ConfigError(f'{options.scene_blend}: no such scene file')
    if options.scene_blend is not None and \
            Path(options.scene_blend).stat().st_size > MAX_SCENE_BLEND_BYTES:
        raise ConfigError(f'{options.scene_blend}: larger than '
                          f'{MAX_SCENE_BLEND_BYTES // 2 ** 30} GiB (the .blend size limit)')
    check_blender(options.blender)
    job, poses = build_job(layout, scenario, options)
    _claim_render_dir(layout, job, overwrite=options.overwrite, shard=executor.shard)
    atomic_write_text(layout.render_job, job.to_json())
    run_path = layout.render_job
    if executor.shard is not None:
        run_path = layout.shard_job(*executor.shard)
        atomic_write_text(run_path, dataclasses.replace(job, shard=list(executor.shard))
                          .to_json())
    if dry_run:
        return estimate.print_estimate(layout, job, executor.workers or 1, options.blender)
    mine = dataclasses.replace(job, shard=list(executor.shard or (0, 1))).mine()
    kept = frames_done(layout, job, mine)
    _check_fits(layout, scenario, (len(mine) - kept) / max(1, len(job.frames)), options)
    if announce and executor.shard is None:
        LOG.info('render: measuring a frame to estimate the render time ...')
        LOG.info('render: estimate: %s', estimate.measure_text(layout, job,
                                                               executor.workers or 1,
                                                               options.blender))
    if executor.dask:
        _render_on_dask(layout, job, options.blender, progress, executor)
    else:
        _render_here(layout, job, mine, run_path, options.blender, progress)
    missing = len(frames_pending(layout, job)) if executor.shard is not None else 0
    if executor.shard is not None and missing:
        LOG.info('shard %d/%d done; %d of %d frames of the job are still to be rendered by '
                 'other shards (the last one to finish exports)', *executor.shard,
                 missing, len(job.frames))
        return len(mine) - kept
    _export(layout, scenario, poses)
    LOG.info('rendered %d frames into %s%s', len(mine) - kept, out,
             f' ({kept} kept from an earlier run)' if kept else '')
    return len(mine) - kept


def _render_here(layout: DatasetLayout, job: RenderJob, mine: list[int], run_path: Path,
                 blender: Path | None, progress: Progress) -> None:
    done = [frames_done(layout, job, mine)]

    def on_line(line: str) -> None:
        parsed = parse_line(line)
        if parsed is not None and parsed.event == 'frame':
            done[0] += 1
            progress(done[0], len(mine))

    progress(done[0], len(mine))
    run_blender_stage('render worker', 'worker', run_path, blender, on_line)


def _export(layout: DatasetLayout, scenario: Scenario, poses: dict[str, _CameraPoses]) -> None:
    import fcntl

    from uw_dataset.pipeline.export import export_camera_frames
    from uw_dataset.pipeline.lens_remap import lens_remap
    snow = snow_of(scenario)
    with open(layout.export_lock, 'w') as lock:     # shards finishing together
        fcntl.flock(lock, fcntl.LOCK_EX)
        for p in poses.values():
            export_camera_frames(layout, sequence_id=scenario.sequence.id,
                                 vehicle_id=p.spec.id, camera=p.camera.name,
                                 camera_type=p.camera.type, camera_number=p.camera.number,
                                 stamps=[int(s) for s in p.stamps], r_world_optical=p.rotation,
                                 p_world_optical=p.position, snow=snow,
                                 focal_px=p.camera.intrinsics[0],
                                 sensor=_sensor_of(scenario, p.spec.id, p.camera),
                                 remap=lens_remap(p.camera),
                                 port_view=_port_view(p.camera) if snow is not None else None,
                                 start_ns=scenario.sequence.start_time_ns)


def _port_view(camera: CameraConfig) -> tuple[Any, ...] | None:
    """Return a port camera's particle projection in its render's pixels (export's port_view)."""
    if camera.port is None:
        return None
    from uw_dataset.config.sensors import pinhole_intrinsics
    from uw_dataset.core.port import project, water_field
    size = camera.render_resolution
    intrinsics = pinhole_intrinsics(camera.lens_mm, camera.render_sensor_width_mm, size)
    return (functools.partial(project, camera.port, intrinsics),
            *water_field(camera.port, intrinsics, size))


def _sensor_of(scenario: Scenario, vehicle_id: str, camera: CameraConfig
               ) -> CameraSensor | None:
    """Return a camera's sensor model for the export (None: no ``noise`` key)."""
    if camera.noise is None:
        return None
    return CameraSensor(camera.noise, camera.timing.exposure_s, scenario.seed, vehicle_id,
                        camera.name, camera.timing.shutter_efficiency)


def _render_on_dask(layout: DatasetLayout, job: RenderJob, blender: Path | None,
                    progress: Progress, executor: Executor) -> None:
    import time

    from uw_dataset.pipeline.cluster_file import read_slurm_options
    from uw_dataset.render import dask_render
    if executor.workers is not None and executor.workers < 1:
        raise ConfigError(f'--workers: must be >= 1, got {executor.workers}')
    todo = frames_pending(layout, job)
    try:
        slurm = None if executor.slurm is None else read_slurm_options(executor.slurm)
        client, cluster = dask_render.open_cluster(workers=executor.workers,
                                                   scheduler=executor.scheduler,
                                                   slurm=slurm, tls=executor.tls,
                                                   insecure=executor.insecure)
    except dask_render.ClusterError as exc:
        raise ConfigError(str(exc)) from None
    start = time.monotonic()
    count = [len(job.frames) - len(todo)]
    progress(count[0], len(job.frames))

    def on_done(result: dict) -> None:
        count[0] += 1
        progress(count[0], len(job.frames))

    try:
        results = dask_render.render_on_cluster(layout.render_job, todo, client,
                                                on_done=on_done,
                                                blender=str(blender) if blender else None)
    except Exception as exc:  # noqa: BLE001 - a task that failed on every retry
        raise UwDatasetError(f'render on Dask: {exc}') from None
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    manifest = dask_render.write_manifest(layout.render, job, results, time.monotonic() - start)
    LOG.info('rendered %d frames on %d Dask worker(s), %.0f frames/hour overall, %d re-run(s)',
             manifest['frames_rendered'], len(manifest['workers']),
             manifest['frames_per_hour'] or 0.0, manifest['reruns'])
