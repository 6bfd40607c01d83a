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
"""
from __future__ import annotations

import contextlib
import dataclasses
import errno
import fcntl
import math
import os
import socket
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.render.job import (FRAME_KINDS, READY_LINE, Frame, FrameRecord, ImagePlane,
                                   JobError, Light, RenderJob, Settings, failed_line,
                                   frame_files, frame_line, is_done, served_line)
from uw_dataset.render.materials import use_nodes

__all__ = ['main', 'run_job', 'serve', 'writer_name', 'EXIT_BAD_JOB', 'EXIT_RENDER_FAILED']

EXIT_BAD_JOB = 2
EXIT_RENDER_FAILED = 3
_GPU_BACKENDS = ('OPTIX', 'CUDA', 'HIP', 'METAL', 'ONEAPI')   # AUTO takes the first present


_HOST = socket.gethostname().replace('-', '_')


def _tmp(path: Path) -> Path:
    """Temporary name: ``.<name>.tmp-<host>-<pid><suffix>`` (unique per writer)."""
    return path.with_name(f'.{path.name}.tmp-{_HOST}-{os.getpid()}{path.suffix}')


def _abandoned(path: Path) -> bool:
    """Whether a temporary file's writer is gone (same host, no such process)."""
    try:
        host, pid = path.name.rsplit('.tmp-', 1)[1].split('.')[0].rsplit('-', 1)
        pid_number = int(pid)
    except ValueError:
        return True                      # not our naming: an old leftover
    if host != _HOST:
        return False                     # another machine's writer: not ours to judge
    try:
        os.kill(pid_number, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return pid_number == os.getpid()


def _load_job(path: Path) -> RenderJob:
    job = RenderJob.load(path)
    if not Path(job.scene_blend).exists():
        raise JobError(f'{path}: scene_blend {job.scene_blend}: no such file')
    return job


def _configure(scene, settings: Settings) -> None:
    import bpy

    from uw_dataset.render.presets import apply_preset
    scene.render.engine = 'CYCLES'
    cycles = scene.cycles
    try:
        preset = apply_preset(scene, settings.preset, settings.samples,
                              settings.denoise_guiding, settings.denoise_split)
    except ValueError as exc:
        raise JobError(str(exc)) from None
    # samples of the uniformly lit B (no water: converges far sooner than A): the preset's,
    # never more than A's (so --samples 8 renders B with 8 too); kept on the scene for
    # _render_frame
    scene['uw_uniform_samples'] = int(settings.uniform_samples or min(
        preset['uniform_samples'] or preset['samples'], preset['samples']))
    if settings.denoise is not None:
        cycles.use_denoising = settings.denoise
    _override(cycles, 'cycles', settings.cycles)
    if scene.world is not None:
        _override(scene.world.cycles, 'world_cycles', settings.world_cycles)
    if settings.deterministic:
        # measured: OIDN and Cycles' multithreaded light-tree build vary between runs
        cycles.use_denoising = False
        cycles.use_light_tree = False
    # split denoising of A (render/split_denoise.py): the surface part's guides, or '' (off)
    scene['uw_split_guiding'] = preset['guided'] if preset['split'] and cycles.use_denoising \
        else ''
    cycles.seed = settings.seed
    # persistent data (scene kept synced between renders) is off by default: with it, the
    # Dask kill test gave frame bytes that depended on what the process rendered before
    # (2 of 3 runs); off, 3 of 3 identical. Job setting persistent_data turns it on.
    scene.render.use_persistent_data = settings.persistent_data
    # no date, render time or host name in the files: reruns give identical bytes
    for attr in dir(scene.render):
        if attr.startswith('use_stamp'):
            setattr(scene.render, attr, False)
    device = _select_device(cycles, settings.device.upper())
    print(f'uw_dataset: device {device}', flush=True)
    scene.view_settings.view_transform = settings.view_transform
    scene.view_settings.exposure = settings.exposure_ev
    # thesis table 4.5 F and G: the volume light passes of the water image
    layer = bpy.context.view_layer
    layer.cycles.use_pass_volume_direct = True
    layer.cycles.use_pass_volume_indirect = True
    if scene['uw_split_guiding']:
        from uw_dataset.render.split_denoise import store_guides
        store_guides(layer)


def _select_device(cycles, device: str) -> str:
    """Point Cycles at ``device`` (CPU, AUTO or a GPU backend); returns the one used."""
    import bpy
    if device != 'CPU':
        prefs = bpy.context.preferences.addons['cycles'].preferences
        available = []
        for backend in _GPU_BACKENDS:
            try:
                prefs.compute_device_type = backend
            except TypeError:       # backend not compiled into this Blender
                continue
            prefs.get_devices()
            if any(d.type == backend for d in prefs.devices):
                available.append(backend)
        if device == 'AUTO':
            device = available[0] if available else 'CPU'
        elif device not in available:
            raise JobError(f'device {device} not available (available: '
                           f'{", ".join(["CPU", "AUTO"] + available)})')
    if device != 'CPU':
        prefs.compute_device_type = device
        prefs.get_devices()
        for d in prefs.devices:
            d.use = d.type == device
        cycles.device = 'GPU'
    else:
        cycles.device = 'CPU'
    return device


def _override(target, key: str, values: dict[str, Any]) -> None:
    """Set Blender properties by name (job settings ``cycles``, ``world_cycles``)."""
    for name, value in values.items():
        if name.startswith('_') or name not in target.bl_rna.properties:
            raise JobError(f'settings.{key}.{name}: no such Cycles setting')
        try:
            setattr(target, name, value)
        except (TypeError, ValueError, AttributeError) as exc:
            raise JobError(f'settings.{key}.{name}: {exc}') from None


def _add_objects(scene, objects: list[ImagePlane]) -> None:
    """Add the job's extra objects (so far ``image_plane``: a textured square)."""
    from uw_dataset.render.scene_builder import add_image_plane
    for obj in objects:
        add_image_plane(scene, obj.name, obj.image, float(obj.size_m), obj.matrix_world)


def _add_lights(scene, lights: dict[str, Light]) -> dict[str, Any]:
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
        obj = bpy.data.objects.new(name, data)
        scene.collection.objects.link(obj)
        made[name] = obj
    return made


def _render_rgb(scene, exr: Path, png: Path, passes: Path | None = None) -> None:
    """Render the scene once; save raw float EXR and the view-transformed 8-bit PNG.

    With ``passes``, also the multilayer EXR of every enabled pass (Blender 5 writes
    it as a multi-part file: one part per pass).
    """
    import bpy

    from uw_dataset.render.metadata import scrub_render_times
    from uw_dataset.render.split_denoise import split_denoising
    settings = scene.render.image_settings

    def single_exr() -> None:
        settings.media_type = 'IMAGE'
        settings.file_format = 'OPEN_EXR'
        settings.color_depth = '32'
        settings.color_mode = 'RGB'

    split = passes is not None and bool(scene.get('uw_split_guiding'))
    if passes is not None and not split:
        settings.media_type = 'MULTI_LAYER_IMAGE'
        settings.file_format = 'OPEN_EXR_MULTILAYER'
        settings.color_depth = '16'
        scene.render.filepath = str(_tmp(passes))
        bpy.ops.render.render(write_still=True)
        single_exr()
        bpy.data.images['Render Result'].save_render(str(_tmp(exr)), scene=scene)
    else:                               # split: the composite is A, the compositor the passes
        single_exr()
        scene.render.filepath = str(_tmp(exr))
        with split_denoising(scene, scene['uw_split_guiding'], _tmp(passes)) \
                if split and passes is not None else contextlib.nullcontext():
            bpy.ops.render.render(write_still=True)
    settings.file_format = 'PNG'
    settings.color_depth = '8'
    settings.color_mode = 'RGB'
    bpy.data.images['Render Result'].save_render(str(_tmp(png)), scene=scene)
    written = (exr, png) if passes is None else (exr, png, passes)
    for path in written:                  # render timings in the files: load-dependent bytes
        scrub_render_times(_tmp(path))
    os.replace(_tmp(exr), exr)
    os.replace(_tmp(png), png)
    if passes is not None:
        os.replace(_tmp(passes), passes)


@contextlib.contextmanager
def _uniform_light(scene, strength: float = 1.0, samples: int | None = None):
    """Thesis image type B: no water volume, no lamps, a uniform white world light."""
    import bpy
    world = bpy.data.worlds.get('uw_uniform_world')     # the scene builder's, if any
    if world is None:
        world = bpy.data.worlds.new('uw_uniform_world')
        use_nodes(world)
        background = world.node_tree.nodes.get('Background')
        background.inputs['Color'].default_value = (1.0, 1.0, 1.0, 1.0)
        background.inputs['Strength'].default_value = strength
    saved_world, saved_samples = scene.world, scene.cycles.samples
    lamps = [o for o in scene.objects if o.type == 'LIGHT' and not o.hide_render]
    try:
        scene.world = world
        scene.cycles.samples = samples or saved_samples
        for lamp in lamps:
            lamp.hide_render = True
        yield
    finally:
        scene.world = saved_world
        scene.cycles.samples = saved_samples
        for lamp in lamps:
            lamp.hide_render = False


@dataclasses.dataclass(frozen=True)
class _PortRays:
    """A port camera's pixel-centre water rays and water field (core/port.py), per job."""

    origins: np.ndarray             # (H, W, 3), optical frame
    directions: np.ndarray
    water: tuple[tuple[float, float], float]    # half-field tangents, reach (m)


def _port_rays(optics: Any) -> _PortRays:
    """Trace a job camera's pixel centres through its port (once per camera and job)."""
    from uw_dataset.config.sensors import pinhole_intrinsics
    from uw_dataset.core.port import pixel_rays, water_field
    from uw_dataset.render.port_scene import port_of
    port, size = port_of(optics.port), (optics.width, optics.height)
    intrinsics = pinhole_intrinsics(optics.lens_mm, optics.sensor_width_mm, size)
    return _PortRays(*pixel_rays(port, intrinsics, size), water_field(port, intrinsics, size))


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
    port_rays: dict[str, _PortRays] = dataclasses.field(default_factory=dict)


def _render_snow(loaded: _Loaded, frame: Frame, files: dict[str, Path]) -> list[str]:
    """Type H (snow mask) and, if asked, I (first-hit depth with the snow); their kinds."""
    from uw_dataset.render.ground_truth import (depth_from_positions, render_ground_truth,
                                                render_object_mask)
    from uw_dataset.render.snow_scene import SNOW_PASS_INDEX
    spec = loaded.job.snow
    assert spec is not None
    positions: np.ndarray | None = None
    if loaded.job.cameras[frame.camera].port is not None:     # cast through the glass
        positions, _, index = _port_casts(loaded, frame)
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
    _save_arrays(files, arrays)
    return list(arrays)


def _save_arrays(files: dict[str, Path], arrays: dict[str, np.ndarray]) -> None:
    """Write each array to its frame file (``.npy``) under a temporary name, then rename."""
    for kind, array in arrays.items():
        with open(_tmp(files[kind]), 'wb') as stream:
            np.save(stream, array)
        os.replace(_tmp(files[kind]), files[kind])


def _place(loaded: _Loaded, frame: Frame) -> None:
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


def _render_frame(loaded: _Loaded, frame: Frame, files: dict[str, Path]) -> float:
    from uw_dataset.render.ground_truth import render_ground_truth, render_shadow_mask
    from uw_dataset.render.motion_blur import moving_exposure
    from uw_dataset.render.snow_scene import place_snow, snow_hidden
    from uw_dataset.render.vegetation_scene import sway
    scene, cam_obj, lamps = loaded.scene, loaded.cams[frame.camera], loaded.lamps

    start = time.monotonic()
    _place(loaded, frame)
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
        _render_rgb(scene, files['A.exr'], files['A.png'], files['passes.exr'])
    timed('A_F_G')
    port = loaded.job.cameras[frame.camera].port
    with snow_hidden(loaded.snow):          # the snow is in A (and H, I) only
        shadow = render_shadow_mask(scene) if port is None else None
        timed('E')
        with _uniform_light(scene, samples=scene.get('uw_uniform_samples')), \
                moving_exposure(scene, frame, shutter, cam_obj, lamps):
            _render_rgb(scene, files['B.exr'], files['B.png'])
        timed('B')
        positions, normals = render_ground_truth(scene) if port is None else \
            _port_casts(loaded, frame)[:2]
        if shadow is None:
            shadow = _port_shadow(loaded, frame, positions)
    _save_arrays(files, {kind: array.astype(np.float32) for kind, array in (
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
    _tmp(files['done']).write_text(record.to_json())
    os.replace(_tmp(files['done']), files['done'])
    return seconds


def _port_casts(loaded: _Loaded, frame: Frame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def _port_shadow(loaded: _Loaded, frame: Frame, positions: np.ndarray) -> np.ndarray:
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
    _configure(scene, job.settings)
    _add_objects(scene, job.objects)
    lamps = _add_lights(scene, job.lights)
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
            if _abandoned(stale):
                stale.unlink(missing_ok=True)
    snow = add_snow(scene, job.snow) if job.snow is not None else None
    return _Loaded(job, scene, cams, lamps, snow, _vegetation(scene, Path(job.scene_blend)),
                   ports, {name: _port_rays(optics) for name, optics in job.cameras.items()
                           if optics.port is not None})


def _vegetation(scene: Any, blend: Path) -> list[tuple[Any, Any]]:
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


def writer_name() -> str:
    """Who renders here: the Dask worker's name (``UW_DATASET_WORKER``) or host-pid."""
    return os.environ.get('UW_DATASET_WORKER') or f'{socket.gethostname()}-{os.getpid()}'


_WARNED: set[str] = set()


def _warn_once(message: str) -> None:
    if message not in _WARNED:
        _WARNED.add(message)
        sys.stderr.write(message + '\n')


@contextlib.contextmanager
def _claim(files: dict[str, Path]):
    """Hold the frame's lock (``.<stamp>.lock``, flock) while rendering it.

    One renderer per frame, whatever runs them: a render process orphaned by a
    dead Dask worker finishes its frame while the retried task waits here, then
    finds the frame done and skips it -- so no final name is written twice. The
    kernel releases the lock of a killed process. The lock file is removed only
    once the frame is done (whoever takes the lock re-checks that first).
    """
    lock = files['done'].with_name(f'.{files["done"].name.split(".")[0]}.lock')
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, 'a') as stream:
        try:
            fcntl.flock(stream, fcntl.LOCK_EX)
        except OSError as exc:      # e.g. an NFS mount without a lock daemon: ENOLCK
            if exc.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
                raise
            _warn_once(f'uw_dataset: warning: {lock.parent}: no file locks here ({exc.strerror});'
                       ' frames are not protected against two renderers at once')
        try:
            yield
        finally:
            if is_done(files):
                lock.unlink(missing_ok=True)


# the most a frame's files take a pixel (float EXRs of A, B and the passes, the .npy
# ground truth), and its largest file: Blender does not report a failed image write, so
# a frame starts only where it fits, and a full disk stops the render between frames
FRAME_BYTES_PER_PIXEL = 200
FILE_BYTES_PER_PIXEL = 100


def _check_room(folder: Path, width: int, height: int) -> None:
    """Raise JobError unless a ``width`` x ``height`` frame fits the disk and the size limit."""
    import resource
    import shutil
    folder.mkdir(parents=True, exist_ok=True)
    need, free = width * height * FRAME_BYTES_PER_PIXEL, shutil.disk_usage(folder).free
    if free < need:
        raise JobError(f'{folder}: {free / 1e6:.1f} MB free, a {width}x{height} frame needs '
                       f'up to {need / 1e6:.1f} MB (the disk is full): free space and rerun, '
                       'every finished frame is kept')
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    if limit != resource.RLIM_INFINITY and limit < width * height * FILE_BYTES_PER_PIXEL:
        raise JobError(f'{folder}: the file size limit ({limit} bytes) is below what a '
                       f'{width}x{height} frame\'s images need (a file size limit was hit): '
                       'raise it and rerun, every finished frame is kept')


def _render_index(loaded: _Loaded, index: int) -> float | None:
    """Render frame ``index`` of the job unless it is done; its seconds, or None if done."""
    job, scene = loaded.job, loaded.scene
    frame = job.frames[index]
    files = frame_files(Path(job.output_dir), frame.camera, frame.stamp_ns)
    if is_done(files):
        return None
    with _claim(files):
        if is_done(files):                 # rendered by another process while we waited
            return None
        optics = job.cameras[frame.camera]
        _check_room(files['done'].parent, optics.width, optics.height)
        scene.render.resolution_x = optics.width
        scene.render.resolution_y = optics.height
        try:
            return _render_frame(loaded, frame, files)
        except BaseException:               # a full disk, a kill: no half-written file left
            for path in files.values():
                _tmp(path).unlink(missing_ok=True)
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
