# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``scene`` and ``render``: build the Blender world, render every camera frame.

Both run Blender in its own process (design.md section 7): ``python -m
uw_dataset.render.<module> JOB`` where ``bpy`` is importable, or the user's
``blender --background --python <module>.py -- JOB``.

Fingerprints keep outputs of different inputs apart: ``OUT/scene/scene.json``
records the SHA-256 of what the scene was built from (scene section, seed,
vehicle paths), ``OUT/render/job.json`` that of the frames, optics, lamps,
settings and scene; a later run with other inputs refuses to mix its output
with the old one unless told to replace it (``--overwrite``).
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import logging
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable

import numpy as np

from uw_dataset.errors import ConfigError, DatasetError, OutputError, UwDatasetError
from uw_dataset.render.launch import blender_module_command

__all__ = ['run_scene', 'run_render', 'ensure_scene', 'scene_fingerprint']

LOG = logging.getLogger(__name__)
RESOLVED_FILE = 'scenario.resolved.yaml'


def _sha256(data: Any) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _check_blender(blender: Path | None) -> None:
    if blender is None and importlib.util.find_spec('bpy') is None:
        raise ConfigError('no bpy and no Blender binary: pip install "uw_dataset[render]" '
                          '(the bpy 5.0.1 wheel, Python 3.11) or pass --blender PATH '
                          '(a Blender 4.2+ from https://www.blender.org/download/)')
    if blender is not None and not (Path(blender).is_file() and os.access(blender, os.X_OK)):
        raise ConfigError(f'--blender {blender}: not an executable file')


def run_blender(module: str, job_path: Path, blender: Path | None,
                on_line: Callable[[str], None] = lambda line: None) -> None:
    """Run ``uw_dataset.render.<module>`` on a job; raise with its last error line."""
    cmd, env = blender_module_command(module, [str(job_path)], blender)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)
    for line in proc.stdout:
        on_line(line)
    err = proc.stderr.read()
    code = proc.wait()
    if code != 0:
        ours = [x for x in err.splitlines() if x.startswith('uw_dataset')]
        last = (ours or [x for x in err.splitlines() if x.strip()] or [f'exit code {code}'])[-1]
        raise (ConfigError if code == 2 else UwDatasetError)(last)


# -- scene --------------------------------------------------------------------------
def _scene_inputs(scenario: Any) -> dict[str, Any]:
    from uw_dataset.config.scene import scene_to_dict
    seed = scenario.scene.seed if scenario.scene.seed is not None else scenario.seed
    paths = [[list(w.pose[:3]) for w in spec.waypoints.poses] for spec in scenario.vehicles]
    return {'scene': scene_to_dict(scenario.scene), 'seed': int(seed), 'paths': paths}


def scene_fingerprint(scenario: Any) -> str:
    """SHA-256 of everything the scene is built from."""
    return _sha256(_scene_inputs(scenario))


def _build_scene(scenario: Any, scene_dir: Path, blender: Path | None) -> dict[str, Any]:
    from uw_dataset.io.markers import write_markers_csv, write_platform_texture
    from uw_dataset.io.output import atomic_write_text

    scene_dir.mkdir(parents=True, exist_ok=True)
    inputs = _scene_inputs(scenario)
    textures = {p.name: str(write_platform_texture(scene_dir / f'{p.name}.png', p).resolve())
                for p in scenario.scene.markers}
    write_markers_csv(scene_dir / 'markers.csv', scenario.scene.markers)
    job = {**inputs, 'textures': textures, 'output_dir': str(scene_dir.resolve())}
    job_path = scene_dir / 'scene_job.json'
    atomic_write_text(job_path, json.dumps(job, indent=1))
    stats: dict[str, Any] = {}

    def on_line(line: str) -> None:
        if line.startswith('uw_dataset: scene '):
            stats.update(json.loads(line[len('uw_dataset: scene '):]))

    _check_blender(blender)
    try:
        run_blender('scene_builder', job_path, blender, on_line)
    except UwDatasetError as exc:
        raise type(exc)(f'scene builder: {exc}') from None
    record = {'fingerprint': _sha256(inputs), 'seed': inputs['seed'], **stats}
    atomic_write_text(scene_dir / 'scene.json', json.dumps(record, indent=1) + '\n')
    return record


def _scene_record(scene_dir: Path) -> dict[str, Any] | None:
    try:
        record = json.loads((scene_dir / 'scene.json').read_text())
    except (OSError, ValueError):
        return None
    files = ('scene.blend', 'scene.ply', 'objects.csv', 'markers.csv')
    return record if all((scene_dir / f).exists() for f in files) else None


def ensure_scene(scenario: Any, out: Path, blender: Path | None, *,
                 overwrite: bool = False) -> dict[str, Any]:
    """Build ``OUT/scene`` unless it already holds this scenario's scene; returns its record."""
    scene_dir = Path(out) / 'scene'
    record = _scene_record(scene_dir)
    wanted = scene_fingerprint(scenario)
    if record is not None and record.get('fingerprint') == wanted:
        return record
    if record is not None and not overwrite:
        raise OutputError(f'{scene_dir}: holds the scene of another scenario (scene section, '
                          'seed or waypoints differ); pass --overwrite to rebuild it')
    return _build_scene(scenario, scene_dir, blender)


def run_scene(scenario_path: Path, out: Path, *, blender: Path | None, overwrite: bool) -> int:
    """``uw-dataset scene``: build OUT/scene/ from a scenario file."""
    from uw_dataset.config.scenario import load_scenario
    out = Path(out)
    scenario = load_scenario(scenario_path)
    _check_blender(blender)
    if out.exists() and not out.is_dir():
        raise OutputError(f'{out}: exists and is not a folder')
    if out.exists() and any(out.iterdir()) and not (out / RESOLVED_FILE).exists() \
            and not (out / 'scene').exists():
        raise OutputError(f'{out}: folder is not empty and holds no dataset; refusing to '
                          'write into it')
    if (out / RESOLVED_FILE).exists():
        existing = load_scenario(out / RESOLVED_FILE)
        if scene_fingerprint(existing) != scene_fingerprint(scenario) and not overwrite:
            raise OutputError(f'{out}: holds a dataset of another scenario; its scene would '
                              'not match it (pass --overwrite to build it anyway)')
    scene_dir = out / 'scene'
    record = _scene_record(scene_dir)
    if record is not None and record.get('fingerprint') != scene_fingerprint(scenario) \
            and not overwrite:
        raise OutputError(f'{scene_dir}: holds the scene of another scenario; pass '
                          '--overwrite to replace it')
    record = _build_scene(scenario, scene_dir, blender)
    LOG.info('scene: %d objects, %d triangles in %s (%.1f s)', record.get('objects', 0),
             record.get('triangles', 0), scene_dir, record.get('total_s', 0.0))
    return 0


# -- render -------------------------------------------------------------------------
def _light_matrices(scenario: Any, poses: dict[str, Any]) -> dict[str, dict[int, np.ndarray]]:
    """World poses of the vehicle lamps at every camera stamp of their own vehicle."""
    from uw_dataset.render.camera import blender_camera_matrix
    out: dict[str, dict[int, np.ndarray]] = {}
    for spec in scenario.vehicles:
        bodies: dict[int, np.ndarray] = {}
        for key, (vspec, cam, stamps, rot, pos) in poses.items():
            if vspec.id != spec.id:
                continue
            t_body_opt = cam.mount.matrix
            inv = np.linalg.inv(t_body_opt)
            for s, r, p in zip(stamps, rot, pos):
                t_world_opt = np.eye(4)
                t_world_opt[:3, :3], t_world_opt[:3, 3] = r, p
                bodies.setdefault(int(s), t_world_opt @ inv)
        for light in spec.sensors.lights:
            name = f'mav{spec.id}_{light.name}'
            out[name] = {}
            for s, t_world_body in bodies.items():
                t = t_world_body @ light.mount.matrix
                out[name][s] = blender_camera_matrix(t[:3, :3], t[:3, 3])
    return out


def parse_shard(spec: str | None) -> tuple[int, int] | None:
    """``K/N`` -> (K, N) with 0 <= K < N; None stays None."""
    if spec is None:
        return None
    match = re.fullmatch(r'(\d+)/(\d+)', spec.strip())
    if not match or not int(match[1]) < int(match[2]):
        raise ConfigError(f'--shard: expected K/N with 0 <= K < N (e.g. 0/4), got {spec!r}')
    return int(match[1]), int(match[2])


def _check_samples(samples: int | None, uniform_samples: int | None) -> None:
    for option, value in (('--samples', samples), ('--uniform-samples', uniform_samples)):
        if value is not None and value < 1:
            raise ConfigError(f'{option}: must be at least 1 sample per pixel, got {value}')


def run_render(out: Path, *, scene_blend: Path | None, blender: Path | None,
               samples: int | None, device: str, progress: Any, preset: str = 'balanced',
               deterministic: bool = False, overwrite: bool = False,
               shard: tuple[int, int] | None = None, workers: int | None = None,
               scheduler: str | None = None, slurm: Path | None = None,
               dry_run: bool = False, quality: dict[str, Any] | None = None,
               announce: bool = False) -> int:
    """Render every camera frame of a simulated dataset (building OUT/scene if needed).

    ``announce``: before rendering, log the time it will take (measured on one frame).

    ``quality``: the job settings the user gave beyond the preset (``uniform_samples``,
    ``denoise_guiding``, ``denoise_split``; render/worker.py), only those set.

    With ``shard`` = (K, N) only every N-th frame from the K-th on is rendered (a
    job-array task); the export runs once every frame of the job is done. With
    ``workers`` (a local Dask cluster), ``scheduler`` (an existing one) or ``slurm``
    (dask-jobqueue options file) the frames go to a Dask cluster
    (render/dask_render.py). ``dry_run``: print the estimate and stop.
    """
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.base.rotations import quaternions_wxyz_matrices
    from uw_dataset.io.euroc import CAM_GT_HEADER, mav_folder
    from uw_dataset.io.fast_csv import read_table_file
    from uw_dataset.io.output import atomic_write_text
    from uw_dataset.io.render_export import export_camera_frames
    from uw_dataset.render.presets import PRESET_REVISION

    out = Path(out)
    quality = dict(quality or {})
    _check_samples(samples, quality.get('uniform_samples'))
    if not (out / RESOLVED_FILE).exists():
        raise DatasetError(f'{out}: no {RESOLVED_FILE}; run "uw-dataset simulate" first')
    if scene_blend is not None and not Path(scene_blend).exists():
        raise ConfigError(f'{scene_blend}: no such scene file')
    _check_blender(blender)
    scenario = load_scenario(out / RESOLVED_FILE)
    frames, cameras, poses = [], {}, {}
    for spec in scenario.vehicles:
        for cam in spec.sensors.cameras:
            key = f'mav{spec.id}_{cam.name}'
            gt = read_table_file(mav_folder(out, spec.id) / cam.name / 'groundtruth.csv', 8,
                                 header=CAM_GT_HEADER)
            rot = quaternions_wxyz_matrices(gt[:, 4:8])
            stamps = gt[:, 0].astype(np.int64)
            poses[key] = (spec, cam, stamps, rot, gt[:, 1:4])
            cameras[key] = {'lens_mm': cam.lens_mm, 'sensor_width_mm': cam.sensor_width_mm,
                            'width': cam.resolution[0], 'height': cam.resolution[1],
                            'f_stop': cam.f_stop, 'focus_distance_m': cam.focus_distance_m}
            frames += [{'camera': key, 'stamp_ns': int(s), 'rotation_world_optical': r.tolist(),
                        'position_m': p.tolist()} for s, r, p in zip(stamps, rot, gt[:, 1:4])]
    lamps = _light_matrices(scenario, poses)
    for frame in frames:
        frame['lights'] = {name: m[frame['stamp_ns']].tolist() for name, m in lamps.items()
                           if frame['stamp_ns'] in m}
    lights = {f'mav{spec.id}_{li.name}': {
        'power_w': li.power_w, 'spot_angle_rad': li.spot_angle_rad, 'blend': li.blend,
        'radius_m': li.radius_m, 'color': list(li.color)}
        for spec in scenario.vehicles for li in spec.sensors.lights}
    objects = []
    if scene_blend is None:
        record = ensure_scene(scenario, out, blender, overwrite=overwrite)
        scene_blend = out / 'scene' / 'scene.blend'
        scene_id = record['fingerprint']
    else:       # a user's scene: add the scenario's marker platforms to it
        from uw_dataset.core.markers import platform_matrix
        from uw_dataset.io.markers import write_markers_csv, write_platform_texture
        write_markers_csv(out / 'scene' / 'markers.csv', scenario.scene.markers)
        for platform in scenario.scene.markers:
            texture = write_platform_texture(out / 'scene' / f'{platform.name}.png', platform)
            objects.append({'kind': 'image_plane', 'name': platform.name,
                            'image': str(texture.resolve()), 'size_m': platform.size_m,
                            'matrix_world': platform_matrix(platform).tolist()})
        scene_id = hashlib.sha256(Path(scene_blend).read_bytes()).hexdigest()
    settings = {'preset': preset, 'samples': samples, 'device': device, 'seed': scenario.seed,
                'deterministic': deterministic}
    # absent when unset: older jobs keep their fingerprint
    settings.update({k: v for k, v in quality.items() if v is not None})
    identity = {'cameras': cameras, 'frames': frames, 'lights': lights, 'objects': objects,
                'scene': scene_id,
                'settings': {k: v for k, v in settings.items() if k != 'device'}}
    if preset in PRESET_REVISION:       # a changed preset: its old frames are not mixed in
        identity['preset_revision'] = PRESET_REVISION[preset]
    fingerprint = _sha256(identity)
    render_dir = out / 'render'
    job_path = render_dir / 'job.json'
    if job_path.exists():
        try:
            old = json.loads(job_path.read_text()).get('fingerprint')
        except ValueError:
            old = None
        if old != fingerprint:
            if not overwrite:
                raise OutputError(f'{render_dir}: holds frames rendered for another scenario, '
                                  'scene or settings; pass --overwrite to discard them')
            if shard is not None:
                raise OutputError(f'{render_dir}: --overwrite with --shard would let one task '
                                  'delete the frames of the others; clear it once beforehand')
            shutil.rmtree(render_dir)
    render_dir.mkdir(exist_ok=True)
    job = {'scene_blend': str(Path(scene_blend).resolve()), 'objects': objects,
           'output_dir': str((render_dir / 'worker').resolve()), 'settings': settings,
           'cameras': cameras, 'lights': lights, 'frames': frames, 'fingerprint': fingerprint}
    atomic_write_text(job_path, json.dumps(job, indent=1))
    run_path = job_path
    total = len(frames)
    if shard is not None:
        run_path = render_dir / f'job.shard-{shard[0]}-of-{shard[1]}.json'
        atomic_write_text(run_path, json.dumps({**job, 'shard': list(shard)}, indent=1))
        total = len(frames[shard[0]::shard[1]])
    if dry_run:
        return _estimate(render_dir, frames, workers or 1, run_path, blender)
    from uw_dataset.render.worker import frame_files, is_done
    mine = frames if shard is None else frames[shard[0]::shard[1]]

    def done_now() -> int:
        return sum(is_done(frame_files(render_dir / 'worker', f['camera'], f['stamp_ns']))
                   for f in mine)

    kept = done_now()
    if announce and shard is None:
        LOG.info('render: measuring a frame to estimate the render time ...')
        todo, seconds = _measure(render_dir, frames, run_path, blender)
        LOG.info('render: estimate: %s', _estimate_text(todo, frames, seconds, workers or 1))
    done = [done_now()]

    def on_line(line: str) -> None:
        if line.startswith('uw_dataset: frame'):
            done[0] += 1
            progress(done[0], total)

    if workers is not None or scheduler is not None or slurm is not None:
        _render_on_dask(render_dir, job, job_path, blender, progress, workers=workers,
                        scheduler=scheduler, slurm=slurm)
    else:
        progress(done[0], total)
        try:
            run_blender('worker', run_path, blender, on_line)
        except UwDatasetError as exc:
            raise type(exc)(f'render worker: {exc}') from None
    if shard is not None:
        missing = sum(not is_done(frame_files(render_dir / 'worker', f['camera'], f['stamp_ns']))
                      for f in frames)
        if missing:
            LOG.info('shard %d/%d done; %d of %d frames of the job are still to be rendered '
                     'by other shards (the last one to finish exports)', shard[0], shard[1],
                     missing, len(frames))
            return 0
    import fcntl
    with open(render_dir / 'export.lock', 'w') as lock:     # shards finishing together
        fcntl.flock(lock, fcntl.LOCK_EX)
        for key, (spec, cam, stamps, rot, pos) in poses.items():
            export_camera_frames(out, render_dir / 'worker', sequence_id=scenario.sequence.id,
                                 vehicle_id=spec.id, camera=cam.name, camera_type=cam.type,
                                 camera_number=cam.number, stamps=[int(s) for s in stamps],
                                 r_world_optical=rot, p_world_optical=pos, render_key=key)
    LOG.info('rendered %d frames into %s%s', total - kept, out,
             f' ({kept} kept from an earlier run)' if kept else '')
    return 0


def _measure(render_dir: Path, frames: list, job_path: Path,
             blender: Path | None) -> tuple[list, list[float]]:
    """Frames still to render and the measured seconds per frame of those done.

    With none done yet, the first missing frame is rendered (and kept) to measure.
    """
    from uw_dataset.io.report import done_seconds
    from uw_dataset.render.worker import frame_files, is_done
    todo = [f for f in frames
            if not is_done(frame_files(render_dir / 'worker', f['camera'], f['stamp_ns']))]
    seconds = done_seconds(render_dir)
    if not seconds and todo:
        one = json.loads(job_path.read_text())
        index = frames.index(todo[0])
        one['shard'] = [index, len(frames)]
        probe = render_dir / 'job.probe.json'
        probe.write_text(json.dumps(one))
        run_blender('worker', probe, blender)
        probe.unlink()
        seconds = done_seconds(render_dir)
        todo = todo[1:]
    return todo, seconds


def _estimate_text(todo: list, frames: list, seconds: list[float], workers: int) -> str:
    """'36 of 37 frames to render x 9.10 s per frame (median of 1 measured) / 1 ...'."""
    import statistics

    from uw_dataset.cli.progress import format_duration
    per_frame = statistics.median(seconds) if seconds else 0.0
    total_s = len(todo) * per_frame / max(workers, 1)
    rate = 3600.0 / per_frame if per_frame else 0.0
    return (f'{len(todo)} of {len(frames)} frames to render x {per_frame:.2f} s per frame '
            f'(median of {len(seconds)} measured) / {workers} worker(s) = '
            f'{total_s / 3600.0:.2f} h ({format_duration(total_s)}); {rate:.0f} frames/hour '
            'per worker')


def _estimate(render_dir: Path, frames: list, workers: int, job_path: Path,
              blender: Path | None) -> int:
    """``--dry-run``: frames to go x measured seconds per frame / workers."""
    todo, seconds = _measure(render_dir, frames, job_path, blender)
    sys.stdout.write(_estimate_text(todo, frames, seconds, workers) + '\n')
    return 0


def _render_on_dask(render_dir: Path, job: dict, job_path: Path, blender: Path | None,
                    progress: Any, *, workers: int | None, scheduler: str | None,
                    slurm: Path | None) -> None:
    import time

    from uw_dataset.render import dask_render
    from uw_dataset.render.worker import frame_files, is_done
    _check_blender(blender)
    if workers is not None and workers < 1:
        raise ConfigError(f'--workers: must be >= 1, got {workers}')
    frames = job['frames']
    todo = [i for i, f in enumerate(frames)
            if not is_done(frame_files(render_dir / 'worker', f['camera'], f['stamp_ns']))]
    try:
        client, cluster = dask_render.open_cluster(workers=workers, scheduler=scheduler,
                                                   slurm=slurm)
    except dask_render.ClusterError as exc:
        raise ConfigError(str(exc)) from None
    start = time.monotonic()
    count = [len(frames) - len(todo)]
    progress(count[0], len(frames))

    def on_done(result: dict) -> None:
        count[0] += 1
        progress(count[0], len(frames))

    try:
        results = dask_render.render_on_cluster(job_path, todo, client, on_done=on_done,
                                                blender=str(blender) if blender else None)
    except Exception as exc:  # noqa: BLE001 - a task that failed on every retry
        raise UwDatasetError(f'render on Dask: {exc}') from None
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    manifest = dask_render.write_manifest(render_dir, job, results, time.monotonic() - start)
    LOG.info('rendered %d frames on %d Dask worker(s), %.0f frames/hour overall, %d re-run(s)',
             manifest['frames_rendered'], len(manifest['workers']),
             manifest['frames_per_hour'] or 0.0, manifest['reruns'])


# -- generate -----------------------------------------------------------------------
def _holds_simulation_of(out: Path, scenario: Any) -> bool:
    """Whether ``out`` holds a finished simulation of exactly this (resolved) scenario."""
    from uw_dataset.config.scenario import dump_scenario_yaml
    try:
        return (out / RESOLVED_FILE).read_text() == dump_scenario_yaml(scenario)
    except OSError:
        return False


def _rendered_frames(out: Path) -> int:
    """Frames with a completion record under ``out/render/worker``."""
    worker = out / 'render' / 'worker'
    return sum(1 for _ in worker.glob('*/*.done.json')) if worker.is_dir() else 0


def run_generate(scenario_path: Path, out: Path, *, overwrite: bool, blender: Path | None,
                 samples: int | None, device: str, preset: str, deterministic: bool,
                 progress: Any, quality: dict[str, Any] | None = None) -> int:
    """Scenario -> simulate -> scene -> render -> EuRoC -> bag -> plots -> report.

    ``quality``: job settings beyond the preset, as for run_render.
    """
    from uw_dataset.cli import commands
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.io.report import write_report
    from uw_dataset.io.validate import validate_dataset

    out = Path(out)
    _check_samples(samples, (quality or {}).get('uniform_samples'))
    _check_blender(blender)             # before anything is written
    wanted = load_scenario(scenario_path)   # a bad scenario fails here, before any output
    steps = ('simulate', 'scene', 'render', 'bag', 'plots', 'report')

    def step(i: int) -> None:
        LOG.info('generate: step %d/%d: %s', i + 1, len(steps), steps[i])

    step(0)
    if not overwrite and _holds_simulation_of(out, wanted):
        LOG.info('generate: resuming %s: its simulation is of this scenario (kept); %d '
                 'rendered frames are kept', out, _rendered_frames(out))
    else:
        if (out / RESOLVED_FILE).exists() and not overwrite:
            raise OutputError(f'{out}: holds a dataset of another scenario '
                              f'({_rendered_frames(out)} rendered frames); pass --overwrite '
                              'to replace it and discard them, or choose another -o')
        commands.run_simulate(scenario_path, out, overwrite=overwrite, progress=lambda *a: None)
    scenario = load_scenario(out / RESOLVED_FILE)
    step(1)
    ensure_scene(scenario, out, blender, overwrite=overwrite)
    step(2)
    run_render(out, scene_blend=None, blender=blender, samples=samples, device=device,
               progress=progress, preset=preset, deterministic=deterministic,
               overwrite=overwrite, quality=quality, announce=True)
    step(3)
    commands.run_bag(out, compression='zstd', overwrite=True, topics=None)
    step(4)
    commands.run_plot(out)
    step(5)
    checks = validate_dataset(out)
    path = write_report(out, scenario, checks)
    LOG.info('generate: dataset in %s, report %s', out, path)
    failed = [c for c in checks if not c.ok]
    if failed:
        raise DatasetError(f'{out}: {len(failed)} validation checks failed (see {path})')
    return 0
