# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render worker: ``python -m uw_dataset.render.worker JOB.json`` (docs/design.md, section 7).

Runs inside a Python that has ``bpy`` (the bpy wheel, or a user's Blender via
``blender --background --python-exit-code 2 --python worker.py -- JOB.json``) and
needs only bpy, numpy and the standard library.

The job is a :class:`uw_dataset.render.job.RenderJob` (render/job.py: the schema,
the frame file names, the completion record and the stdout protocol).

Per frame it writes into ``output_dir/<camera>/``: ``<stamp>.A.exr`` (raw
linear RGB), ``<stamp>.A.png`` (8-bit, the scene's view transform),
``<stamp>.passes.exr`` (the A render's passes, multi-part half-float EXR: Combined,
Noisy Image, Volume Direct, Volume Indirect -- thesis types F and G -- and, with
split denoising (render/split_denoise.py), Volume Direct / Indirect Denoised), the same
RGB pair for ``B`` (uniformly lit: white world light, no water volume, lamps
off), ``<stamp>.positions.npy`` and ``<stamp>.normals.npy`` (exact float32 ground
truth, NaN where no surface), ``<stamp>.shadow.npy`` (type E, see
ground_truth.render_shadow_mask); with marine snow (render/snow_scene.py, in A only)
also ``<stamp>.snow.npy`` (type H, uint8 1 where a pixel centre sees a particle first)
and, if asked, ``<stamp>.snowdepth.npy`` (type I, float32 first-hit z-depth including
the particles) -- each under a temporary name, then renamed -- and
last ``<stamp>.done.json`` (files, seconds, ``stage_seconds`` per image type). A
rerun skips frames whose record and files exist, so a killed job resumes where it
stopped. Progress: one line per frame on stdout. Exit codes: 0 done, 2 bad job, 3 render failure.

The rooms: cycles_setup (Cycles and the device), scene_setup (objects, lamps,
vegetation, a frame's poses), frame_images (the A render with its passes, B's uniform
light), port_frames (a port camera's rays, casts and shadow mask), frame_files
(temporary names, locks, room on the disk); this module opens the job, renders a
frame's image types in order and speaks the serve protocol.
"""
from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.render.cycles_setup import configure
from uw_dataset.render.frame_files import (abandoned, check_room, claim, save_arrays, tmp_path,
                                           writer_name)
from uw_dataset.render.frame_images import render_rgb, uniform_light
from uw_dataset.render.job import (FRAME_KINDS, READY_LINE, Frame, FrameRecord, JobError,
                                   RenderJob, failed_line, frame_files, frame_line, is_done,
                                   served_line)
from uw_dataset.render.port_frames import PortRays, port_casts, port_rays, port_shadow
from uw_dataset.render.scene_setup import add_lights, add_objects, place, vegetation

__all__ = ['main', 'run_job', 'serve', 'writer_name', 'EXIT_BAD_JOB', 'EXIT_RENDER_FAILED']

EXIT_BAD_JOB = 2
EXIT_RENDER_FAILED = 3


def _load_job(path: Path) -> RenderJob:
    job = RenderJob.load(path)
    if not Path(job.scene_blend).exists():
        raise JobError(f'{path}: scene_blend {job.scene_blend}: no such file')
    return job


@dataclasses.dataclass
class _Loaded:
    """A job's scene as loaded: cameras, lamps and the marine snow object (or None)."""

    job: RenderJob
    scene: Any
    cams: dict[str, Any]
    lamps: dict[str, Any]
    snow: Any = None
    vegetation: list[tuple[Any, Any]] = dataclasses.field(default_factory=list)  # obj, Blades
    ports: dict[str, list[Any]] = dataclasses.field(default_factory=dict)   # camera: glass
    # camera behind a port: its pixels' water rays (optical frame) and water field
    port_rays: dict[str, PortRays] = dataclasses.field(default_factory=dict)


def _render_snow(loaded: _Loaded, frame: Frame, files: dict[str, Path]) -> list[str]:
    """Type H (snow mask) and, if asked, I (first-hit depth with the snow); their kinds."""
    from uw_dataset.render.ground_truth import (depth_from_positions, render_ground_truth,
                                                render_object_mask)
    from uw_dataset.render.snow_scene import SNOW_PASS_INDEX
    spec = loaded.job.snow
    assert spec is not None
    positions: np.ndarray | None = None
    if loaded.job.cameras[frame.camera].port is not None:     # cast through the glass
        positions, _, index = port_casts(loaded, frame)
        arrays = {'snow.npy': (index == SNOW_PASS_INDEX).astype(np.uint8)}
    else:
        arrays = {'snow.npy': render_object_mask(loaded.scene,
                                                 SNOW_PASS_INDEX).astype(np.uint8)}
        positions = render_ground_truth(loaded.scene)[0] if spec.first_hit_depth else None
    if spec.first_hit_depth:
        assert positions is not None
        arrays['snowdepth.npy'] = depth_from_positions(
            positions, np.array(frame.rotation_world_optical),
            np.array(frame.position_m)).astype(np.float32)
    save_arrays(files, arrays)
    return list(arrays)


def _render_frame(loaded: _Loaded, frame: Frame, files: dict[str, Path]) -> float:
    from uw_dataset.render.ground_truth import render_ground_truth, render_shadow_mask
    from uw_dataset.render.motion_blur import moving_exposure
    from uw_dataset.render.snow_scene import place_snow, snow_hidden
    from uw_dataset.render.vegetation_scene import sway
    scene, cam_obj, lamps = loaded.scene, loaded.cams[frame.camera], loaded.lamps

    start = time.monotonic()
    place(loaded, frame)
    files['A.exr'].parent.mkdir(parents=True, exist_ok=True)
    stages = {}                             # seconds per image type: where a frame's time goes
    lap = time.monotonic()

    def timed(name: str) -> None:
        nonlocal lap
        now = time.monotonic()
        stages[name] = round(now - lap, 3)
        lap = now

    for obj, blades in loaded.vegetation:   # every image of the frame sees this stamp's sway
        sway(obj, blades, frame.stamp_ns * 1e-9)
    if loaded.snow is not None and loaded.job.snow is not None:
        rays = loaded.port_rays.get(frame.camera)
        place_snow(loaded.snow, loaded.job.snow, frame, loaded.job.cameras[frame.camera],
                   None if rays is None else rays.water)
        timed('snow')
    shutter = loaded.job.cameras[frame.camera].shutter
    with moving_exposure(scene, frame, shutter, cam_obj, lamps):   # blur: A, F, G and B
        render_rgb(scene, files['A.exr'], files['A.png'], files['passes.exr'])
    timed('A_F_G')
    port = loaded.job.cameras[frame.camera].port
    with snow_hidden(loaded.snow):          # the snow is in A (and H, I) only
        shadow = render_shadow_mask(scene) if port is None else None
        timed('E')
        with uniform_light(scene, samples=scene.get('uw_uniform_samples')), \
                moving_exposure(scene, frame, shutter, cam_obj, lamps):
            render_rgb(scene, files['B.exr'], files['B.png'])
        timed('B')
        positions, normals = render_ground_truth(scene) if port is None else \
            port_casts(loaded, frame)[:2]
        if shadow is None:
            shadow = port_shadow(loaded, frame, positions)
    save_arrays(files, {kind: array.astype(np.float32) for kind, array in (
        ('positions.npy', positions), ('normals.npy', normals), ('shadow.npy', shadow))})
    timed('C_D')
    kinds = list(FRAME_KINDS)
    if loaded.snow is not None:
        kinds += _render_snow(loaded, frame, files)
        timed('H_I')
    seconds = time.monotonic() - start
    record = FrameRecord(stamp_ns=frame.stamp_ns, camera=frame.camera, seconds=seconds,
                         stage_seconds=stages, writer=writer_name(),
                         files=[str(files[k]) for k in kinds])
    tmp_path(files['done']).write_text(record.to_json())
    os.replace(tmp_path(files['done']), files['done'])
    return seconds


def _open_job(job_path: Path) -> _Loaded:
    """Load the job's scene with cameras, lamps and the marine snow."""
    import bpy

    from uw_dataset.render.camera import add_camera
    from uw_dataset.render.snow_scene import add_snow

    job = _load_job(job_path)
    # a user's .blend is untrusted: no registered text blocks, no Python driver expressions
    bpy.context.preferences.filepaths.use_scripts_auto_execute = False
    try:
        bpy.ops.wm.open_mainfile(filepath=str(job.scene_blend), load_ui=False,
                                 use_scripts=False)
    except RuntimeError as exc:                 # not a .blend, or a damaged one
        reason = ' '.join(str(exc).replace('Error: ', '').split())
        raise JobError(f'{job.scene_blend}: cannot open as a Blender scene: {reason}') \
            from None
    scene = bpy.context.scene
    configure(scene, job.settings)
    add_objects(scene, job.objects)
    lamps = add_lights(scene, job.lights)
    cams = {}
    for name, optics in job.cameras.items():
        cams[name] = add_camera(scene, f'uw_{name}', lens_mm=optics.lens_mm,
                                sensor_width_mm=optics.sensor_width_mm,
                                width_px=optics.width, height_px=optics.height,
                                f_stop=optics.f_stop, focus_distance_m=optics.focus_distance_m)
    ports = {}
    for name, optics in job.cameras.items():
        if optics.port is not None:
            from uw_dataset.render.port_scene import add_port
            cams[name].data.clip_start = 0.001          # the glass is centimetres away
            ports[name] = add_port(scene, cams[name], name, optics.port,
                                   math.hypot(optics.width, optics.height) / 2.0
                                   / optics.focal_px)
    output = Path(job.output_dir)
    for name in job.cameras:   # leftovers of killed renders (not of running shards)
        for stale in (output / name).glob('.*.tmp-*'):
            if abandoned(stale):
                stale.unlink(missing_ok=True)
    snow = add_snow(scene, job.snow) if job.snow is not None else None
    return _Loaded(job, scene, cams, lamps, snow, vegetation(scene, Path(job.scene_blend)),
                   ports, {name: port_rays(optics) for name, optics in job.cameras.items()
                           if optics.port is not None})


def _render_index(loaded: _Loaded, index: int) -> float | None:
    """Render frame ``index`` of the job unless it is done; its seconds, or None if done."""
    job, scene = loaded.job, loaded.scene
    frame = job.frames[index]
    files = frame_files(Path(job.output_dir), frame.camera, frame.stamp_ns)
    if is_done(files):
        return None
    with claim(files):
        if is_done(files):                 # rendered by another process while we waited
            return None
        optics = job.cameras[frame.camera]
        check_room(files['done'].parent, optics.width, optics.height)
        scene.render.resolution_x = optics.width
        scene.render.resolution_y = optics.height
        try:
            return _render_frame(loaded, frame, files)
        except BaseException:               # a full disk, a kill: no half-written file left
            for path in files.values():
                tmp_path(path).unlink(missing_ok=True)
            raise


def run_job(job_path: Path) -> int:
    """Render every frame of a job (or of its ``shard``) not done yet; returns the count."""
    loaded = _open_job(job_path)
    job = loaded.job
    mine = job.mine()
    total, done, rendered = len(mine), 0, 0
    for index in mine:
        seconds = _render_index(loaded, index)
        done += 1
        if seconds is None:
            continue
        rendered += 1
        frame = job.frames[index]
        print(frame_line(done, total, frame.camera, frame.stamp_ns, seconds), flush=True)
    return rendered


def serve(job_path: Path, requests=None, replies=None) -> int:
    """Keep the job's scene loaded; render the frame index of every request line.

    Replies one line per request: ``uw_dataset: served INDEX SECONDS`` (SECONDS -1
    when the frame was already done) or ``uw_dataset: failed INDEX ERROR``. Used
    by the Dask executor (render/dask_render.py): one such process per worker.
    """
    requests = requests or sys.stdin
    replies = replies or sys.stdout
    loaded = _open_job(job_path)
    replies.write(READY_LINE + '\n')
    replies.flush()
    count = 0
    for line in requests:
        if not line.strip():
            continue
        index = int(line)
        try:
            seconds = _render_index(loaded, index)
        except Exception as exc:  # noqa: BLE001 - report and keep serving
            reply = failed_line(index, repr(exc)) + '\n'
        else:
            reply = served_line(index, seconds) + '\n'
            count += 1
        try:
            replies.write(reply)
            replies.flush()
        except BrokenPipeError:     # our Dask worker died: the frame is done, stop here
            break
    return count


def main(argv: list[str] | None = None) -> int:
    """Entry point; the job path is the last argument (after ``--`` under Blender)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if '--' in argv:
        argv = argv[argv.index('--') + 1:]
    serving = bool(argv) and argv[0] == '--serve'
    if serving:
        argv = argv[1:]
    if len(argv) != 1:
        sys.stderr.write('usage: python -m uw_dataset.render.worker [--serve] JOB.json\n')
        return EXIT_BAD_JOB
    try:
        if serving:
            serve(Path(argv[0]))
        else:
            run_job(Path(argv[0]))
    except JobError as exc:
        sys.stderr.write(f'uw_dataset render worker: error: {exc}\n')
        return EXIT_BAD_JOB
    except Exception as exc:  # noqa: BLE001 - any Blender failure is a failed render
        sys.stderr.write(f'uw_dataset render worker: render failed: {exc!r}\n')
        return EXIT_RENDER_FAILED
    return 0


if __name__ == '__main__':
    sys.exit(main())
