# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Turn render-worker output into the EuRoC image folders and the flat thesis-named frames.

For each camera ``camK`` of vehicle ``mav<id>`` (docs/design.md, section 5, issue 6):

* ``camK/data/<stamp>.png``            A, 8-bit RGB (scene view transform)
* ``camK_raw/data/<stamp>.exr``        A, raw linear float RGB
* ``camK_exposed/data/<stamp>.png``    A, auto-exposed from the raw EXR (core.exposure)
* ``camK_uniform/data/<stamp>.png``    B, uniformly lit without water, 8-bit RGB
* ``camK_uniform_raw/data/<stamp>.exr`` B, raw
* ``camK_depth/data/<stamp>.png``      D, z-depth, KITTI uint16 = round(256 m), 0 = invalid
* ``camK_depth_exr/data/<stamp>.exr``  D, float32 metres, NaN = invalid
* ``camK_normal/data/<stamp>.png``     C, world normals, 16-bit (n + 1) / 2 (OpenGL encoding)
* ``camK_normal_exr/data/<stamp>.exr`` C, float32 world normals
* ``camK_shadow/data/<stamp>.png``     E, shadow mask, 8-bit round(255 lit fraction)
* ``camK_shadow_exr/data/<stamp>.exr`` E, float32 lit fraction, NaN = no lamp light
* ``camK_voldirect/data/<stamp>.exr``  F, direct volumetric light of A (half float RGB;
  denoised where the preset splits denoising, render/split_denoise.py)
* ``camK_volindirect/data/<stamp>.exr`` G, indirect volumetric light of A (the same)

with a camera ``noise`` model (core/camera_sensor.py):

* ``camK_bayer/data/<stamp>.png``      A through the sensor: 16-bit RGGB Bayer RAW (DN of
  the ADC, black level included)
* ``camK_sensor/data/<stamp>.png``     that RAW demosaiced, 8-bit sRGB RGB;
  ``camK_sensor/exposure_gain.csv``: each frame's exposure, gain and level

and with marine snow (render/snow.py):

* ``camK_snow/data/<stamp>.png``       H, 8-bit 255 where the pixel centre sees a particle
  first, else 0; ``camK_snow/particles.csv``: every particle whose centre is in view
* ``camK_snow_depth/data/<stamp>.png`` I, first-hit z-depth including the particles,
  KITTI uint16 (``first_hit_depth``; ``camK_snow_depth_exr``: float32 metres)

each sibling folder with ``data.csv`` and a ``sensor.yaml`` (the camera's, plus the
encoding). ``OUT/frames/`` holds a hard link per image under its thesis name
(``seq01_veh0_camM0_A-00000000.png``).
"""
from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.core.camera_sensor import (BAYER_PATTERN, AutoExposure, CameraSensor,
                                           demosaic_8bit, raw_level)
from uw_dataset.core.exposure import auto_expose, srgb8
from uw_dataset.base.naming import format_image_name
from uw_dataset.errors import DatasetError
from uw_dataset.io.euroc import write_image_list
from uw_dataset.io.images import KITTI_DEPTH_SCALE, depth_to_kitti, normals_to_png16, read_passes
from uw_dataset.io.opencv_yaml import read_opencv_yaml, write_opencv_yaml
from uw_dataset.io.output import atomic_write, remove_stale_temporaries
from uw_dataset.pipeline.layout import DatasetLayout, render_key
from uw_dataset.pipeline.lens_remap import LensRemap
from uw_dataset.render.job import MarineSnow, frame_files
from uw_dataset.render.split_denoise import DENOISED_PASSES

__all__ = ['IMAGE_FOLDERS', 'SNOW_FOLDERS', 'PARTICLES_HEADER', 'export_camera_frames']

# folder suffix after camK -> (thesis image type, file extension); '' is camK/data itself
IMAGE_FOLDERS: dict[str, tuple[str, str]] = {
    '': ('A', 'png'), '_raw': ('A', 'exr'), '_exposed': ('A', 'png'),
    '_uniform': ('B', 'png'), '_uniform_raw': ('B', 'exr'),
    '_depth': ('D', 'png'), '_depth_exr': ('D', 'exr'),
    '_normal': ('C', 'png'), '_normal_exr': ('C', 'exr'),
    '_shadow': ('E', 'png'), '_shadow_exr': ('E', 'exr'),
    '_voldirect': ('F', 'exr'), '_volindirect': ('G', 'exr')}
# the same, for datasets with marine snow (the depth ones with first_hit_depth only)
SNOW_FOLDERS: dict[str, tuple[str, str]] = {
    '_snow': ('H', 'png'), '_snow_depth': ('I', 'png'), '_snow_depth_exr': ('I', 'exr')}
# the same, for cameras with a sensor noise model
SENSOR_FOLDERS: dict[str, tuple[str, str]] = {'_bayer': ('A', 'png'), '_sensor': ('A', 'png')}
NO_THESIS_NAME = ('_exposed', '_bayer', '_sensor')     # the thesis name of A is cam0/data's
SETTINGS_HEADER = '#timestamp [ns],exposure [s],gain,conversion_gain [DN/e-],level'
PARTICLES_HEADER = ('#timestamp [ns],id,kind,p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],'
                    'radius [m],inner_radius [m],u [px],v [px],depth [m]')


def _write_image(path: Path, pixels: np.ndarray) -> None:
    import cv2
    path.parent.mkdir(parents=True, exist_ok=True)
    ext = path.suffix
    if pixels.ndim == 3:
        pixels = cv2.cvtColor(pixels, cv2.COLOR_RGB2BGR)
    ok, encoded = cv2.imencode(ext, pixels)
    if not ok:
        raise DatasetError(f'{path}: cannot encode image')
    atomic_write(path, lambda s: s.write(encoded.tobytes()))


def _link(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    if dst.exists():
        dst.unlink()
    os.link(src, dst)


def export_camera_frames(layout: DatasetLayout, *, sequence_id: str, vehicle_id: str,
                         camera: str, camera_type: str, camera_number: str,
                         stamps: list[int], r_world_optical: np.ndarray,
                         p_world_optical: np.ndarray, snow: MarineSnow | None = None,
                         focal_px: float = 0.0, sensor: CameraSensor | None = None,
                         remap: LensRemap | None = None,
                         port_view: tuple[Any, ...] | None = None,
                         start_ns: int = 0) -> int:
    """Convert the worker's files of one camera; returns the number of frames exported.

    Args:
        stamps: The frames' sim-time stamps (the render's file names); the files and
            rows written carry ``start_ns`` + stamp (``sequence.start_time``).
        r_world_optical, p_world_optical: (N, 3, 3) and (N, 3) camera poses per stamp.
        snow, focal_px: the job's marine snow (None: none) and the camera's focal length.
        sensor: the camera's sensor model (None: none); frames go through it in order.
        remap: the camera's lens distortion and vignetting (None: a pinhole, even light).
        port_view: a camera behind a housing port: its particle projection (render/snow.py
            ``visible_particles``' ``through``), in the render's pixels.
    """
    mav = layout.mav(vehicle_id)
    folders = camera_folders(snow, sensor is not None)
    if sensor is not None:
        auto = AutoExposure(sensor.noise, sensor.exposure_s)
    particles: list[str] = []
    settings_rows: list[str] = []
    for suffix in folders:                     # leftovers of a killed export
        remove_stale_temporaries(mav / f'{camera}{suffix}' / 'data')
        remove_stale_temporaries(mav / f'{camera}{suffix}')
    remove_stale_temporaries(layout.frames)
    key = render_key(vehicle_id, camera)
    denoised_volume = False             # F, G denoised by the split denoiser (any frame)
    for k, stamp in enumerate(stamps):
        files = frame_files(layout.frames_raw, key, stamp)
        if not files['done'].exists():
            raise DatasetError(f'{files["done"].parent}: frame {stamp} was not rendered')
        images = _frame_images(files, r_world_optical[k], p_world_optical[k], remap)
        denoised_volume |= images.pop('denoised_volume')
        linear = images.pop('linear')
        if sensor is not None:
            settings_rows.append(_expose(images, sensor, auto, linear, k, start_ns + stamp))
        if snow is not None:
            images.update(_snow_images(files, snow.first_hit_depth, remap))
            particles += _particle_rows(snow, stamp, r_world_optical[k], p_world_optical[k],
                                        focal_px, images['render_depth'], remap, port_view,
                                        start_ns)
        images.pop('render_depth')
        thesis_name = functools.partial(format_image_name, sequence_id, vehicle_id,
                                        camera_type, camera_number)
        _place_frame(layout, mav / camera, folders, images, start_ns + stamp, k, thesis_name)
    _write_folder_files(mav, camera, [start_ns + s for s in stamps], denoised_volume, folders,
                        _sensor_fields(sensor) if sensor is not None else [])
    if sensor is not None:
        text = '\n'.join([SETTINGS_HEADER, *settings_rows]) + '\n'
        atomic_write(mav / f'{camera}_sensor' / 'exposure_gain.csv',
                     lambda s: s.write(text.encode()))
    if snow is not None:
        text = '\n'.join([PARTICLES_HEADER, *particles]) + '\n'
        atomic_write(mav / f'{camera}_snow' / 'particles.csv', lambda s: s.write(text.encode()))
    return len(stamps)


def _place_frame(layout: DatasetLayout, camera_base: Path, folders: dict[str, tuple[str, str]],
                 images: dict[str, Any], stamp: int, k: int, thesis_name: Any) -> None:
    """Write (or link) one frame's images into the camera's folders and the thesis names.

    ``camera_base``: ``mav/<camera>``, each folder ``<camera><suffix>/data``;
    ``thesis_name(kind, k, ext)``: the frame's file name in ``layout.frames``.
    """
    for suffix, (kind, ext) in folders.items():
        path = camera_base.parent / f'{camera_base.name}{suffix}' / 'data' / f'{stamp}.{ext}'
        source = images[suffix]
        if isinstance(source, Path):
            _link(source, path)
        else:
            _write_image(path, source)
        if suffix not in NO_THESIS_NAME:
            _link(path, layout.frames / thesis_name(kind, k, ext))


def camera_folders(snow: MarineSnow | None, sensor: bool) -> dict[str, tuple[str, str]]:
    """Return a camera's image folders (suffix: thesis type, extension) as exported."""
    folders = dict(IMAGE_FOLDERS)
    if snow is not None:
        folders.update({k: v for k, v in SNOW_FOLDERS.items()
                        if snow.first_hit_depth or 'depth' not in k})
    if sensor:
        folders.update(SENSOR_FOLDERS)
    return folders


def _expose(images: dict[str, Any], sensor: CameraSensor, auto: AutoExposure,
            linear: np.ndarray, index: int, stamp: int) -> str:
    """Add frame ``index``'s RAW and demosaiced image; return its exposure_gain.csv row."""
    settings = auto.settings
    raw = sensor.expose(linear, index, settings)
    images['_bayer'], images['_sensor'] = raw, demosaic_8bit(raw, sensor.noise)
    level = raw_level(raw, sensor.noise)
    auto.update(level)
    return (f'{stamp},{settings.exposure_s:.9g},{settings.gain:.9g},'
            f'{sensor.noise.conversion_gain_dn_per_e(settings.gain):.9g},{level:.6f}')


def _snow_images(files: dict[str, Path], first_hit_depth: bool, remap: LensRemap | None
                 ) -> dict[str, Any]:
    """Return the H mask (0 / 255) and, with ``first_hit_depth``, the I depth of a frame."""
    lens = remap.nearest if remap is not None else (lambda image: image)
    images: dict[str, Any] = {'_snow': lens(np.load(files['snow.npy'])).astype(np.uint8) * 255}
    if first_hit_depth:
        depth = lens(np.load(files['snowdepth.npy'])).astype(np.float32)
        images['_snow_depth'], images['_snow_depth_exr'] = depth_to_kitti(depth), depth
    return images


def _particle_rows(snow: MarineSnow, stamp: int, r_world_optical: np.ndarray,
                   p_world_optical: np.ndarray, focal_px: float, depth: np.ndarray,
                   remap: LensRemap | None, port_view: tuple[Any, ...] | None = None,
                   start_ns: int = 0) -> list[str]:
    """Return the ``particles.csv`` rows of one frame: the particles whose centre is in view.

    ``stamp`` is sim time (where the snow is), the rows carry ``start_ns`` + stamp.

    ``depth`` is the render's; through a lens ``remap`` the pixels are the camera's (the
    model applied), and only those inside its image are kept; behind a port
    (``port_view``) the pixels are where the port's rays meet the centres.
    """
    from uw_dataset.render.snow import visible_particles
    height, width = depth.shape
    seen, pixels = visible_particles(snow, stamp * 1e-9, p_world_optical, r_world_optical,
                                     focal_px, (width, height), depth, through=port_view)
    if remap is not None:
        pixels[:, 0], pixels[:, 1] = remap.project(pixels[:, 0], pixels[:, 1])
        w, h = remap.camera.resolution
        inside = (pixels[:, 0] > -0.5) & (pixels[:, 0] < w - 0.5) & \
            (pixels[:, 1] > -0.5) & (pixels[:, 1] < h - 0.5)
        seen, pixels = seen.select(inside), pixels[inside]
    inner = seen.inner_radius_m
    return [f'{start_ns + stamp},{seen.ids[i]},{"flake" if seen.kind[i] else "aggregate"},'
            f'{p[0]:.6f},{p[1]:.6f},{p[2]:.6f},{seen.radius_m[i]:.6g},{inner[i]:.6g},'
            f'{pixels[i, 0]:.3f},{pixels[i, 1]:.3f},{pixels[i, 2]:.6f}'
            for i, p in enumerate(seen.position_m)]


def _read_rgb_exr(path: Path) -> np.ndarray:
    import cv2
    raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if raw is None:
        raise DatasetError(f'{path}: cannot read EXR')
    return cv2.cvtColor(raw[:, :, :3], cv2.COLOR_BGR2RGB)


def _frame_images(files: dict[str, Path], r_world_optical: np.ndarray,
                  p_world_optical: np.ndarray, remap: LensRemap | None) -> dict[str, Any]:
    """Every image folder's image of one frame: a file to link, or pixels to write.

    Also 'linear' (A, scene-linear RGB) and 'render_depth' (the render's z-depth, before
    any lens remap), which are not folders.
    """
    positions = np.load(files['positions.npy']).astype(np.float64)
    normals = np.load(files['normals.npy'])
    shadow = np.load(files['shadow.npy'])
    passes = read_passes(files['passes.exr'])
    linear = _read_rgb_exr(files['A.exr'])
    images: dict[str, Any] = {
        '': files['A.png'], '_raw': files['A.exr'], '_uniform': files['B.png'],
        '_uniform_raw': files['B.exr'], 'denoised_volume': False,
        'render_depth': ((positions - p_world_optical) @ r_world_optical)[:, :, 2]}
    for suffix, name in (('_voldirect', 'Volume Direct'), ('_volindirect', 'Volume Indirect')):
        name = DENOISED_PASSES[name] if DENOISED_PASSES[name] in passes else name
        images['denoised_volume'] |= name in DENOISED_PASSES.values()
        images[suffix] = passes[name][:, :, :3].astype(np.float32)
    if remap is not None:                   # the camera's lens: light bilinear, truth nearest
        linear = remap.light(linear)
        uniform = remap.light(_read_rgb_exr(files['B.exr']))
        images.update({'': srgb8(linear), '_raw': linear, '_uniform': srgb8(uniform),
                       '_uniform_raw': uniform, '_voldirect': remap.light(images['_voldirect']),
                       '_volindirect': remap.light(images['_volindirect'])})
        positions, normals = remap.nearest(positions), remap.nearest(normals)
        shadow = remap.nearest(shadow)
    depth = ((positions - p_world_optical) @ r_world_optical)[:, :, 2].astype(np.float32)
    images.update({
        'linear': linear, '_exposed': auto_expose(linear),
        '_depth': depth_to_kitti(depth), '_depth_exr': depth,
        '_normal': normals_to_png16(normals), '_normal_exr': normals.astype(np.float32),
        '_shadow': np.round(np.nan_to_num(shadow) * 255.0).astype(np.uint8),
        '_shadow_exr': shadow.astype(np.float32)})
    return images


def _sensor_fields(sensor: CameraSensor) -> list[tuple[str, Any, str]]:
    """Return the sensor model's ``sensor.yaml`` fields (the RAW and demosaiced folders)."""
    n = sensor.noise
    return [('bayer_pattern', BAYER_PATTERN, 'row 0: R G, row 1: G B'),
            ('bit_depth', n.bit_depth, ''), ('black_level_dn', n.black_level_dn, ''),
            ('white_level_dn', n.white_level_dn, ''), ('full_well_e', n.full_well_e, ''),
            ('gain', n.gain, 'analog gain (auto-exposure: exposure_gain.csv per frame)'),
            ('conversion_gain_dn_per_e', n.conversion_gain_dn_per_e(), 'at gain'),
            ('read_noise_e', n.read_noise_e, ''), ('dark_current_e_s', n.dark_current_e_s, ''),
            ('prnu', n.prnu, 'relative'), ('dsnu_e_s', n.dsnu_e_s, ''),
            ('sensitivity_e_per_s', n.sensitivity_e_per_s,
             'electrons per second of exposure at the scene-linear value 1'),
            ('integration_s', sensor.exposure_s, 'the longest with auto-exposure'),
            ('auto_exposure', int(n.auto_exposure), '')]


def _write_folder_files(mav: Path, camera: str, stamps: list[int], denoised_volume: bool,
                        folders: dict[str, tuple[str, str]],
                        sensor_fields: list[tuple[str, Any, str]]) -> None:
    """``data.csv`` and ``sensor.yaml`` (the camera's, plus the encoding) of every folder."""
    base_yaml = read_opencv_yaml(mav / camera / 'sensor.yaml')
    volume_note = (', denoised apart from the surfaces\' light; raw pass in the render '
                   'folder\'s passes.exr' if denoised_volume else ', not denoised')
    encodings = {'': '8-bit sRGB RGB (type A)', '_raw': 'float RGB, scene linear (type A)',
                 '_exposed': '8-bit sRGB RGB after auto-exposure of the raw EXR (type A; '
                             'key 0.18, 99.5th-percentile highlight limit)',
                 '_uniform': '8-bit sRGB RGB, uniformly lit, no water (type B)',
                 '_uniform_raw': 'float RGB, scene linear, uniformly lit, no water (type B)',
                 '_depth': f'uint16 z-depth * {KITTI_DEPTH_SCALE:g} (KITTI), 0 = invalid (type D)',
                 '_depth_exr': 'float32 z-depth in metres, NaN = invalid (type D)',
                 '_normal': 'uint16 world normals (n + 1) / 2 * 65535, 0 = invalid (type C)',
                 '_normal_exr': 'float32 world normals, NaN = invalid (type C)',
                 '_shadow': '8-bit round(255 x lit fraction of the lamp light), 0 also where '
                            'no lamp light arrives (type E)',
                 '_shadow_exr': 'float32 lit fraction of the lamps\' direct light, 1 = lit, '
                                '0 = shadow, NaN = no lamp light or no surface (type E)',
                 '_voldirect': 'float RGB, scene linear: light single-scattered by the water '
                               f'volume (Cycles Volume Direct pass of A{volume_note}, type F)',
                 '_volindirect': 'float RGB, scene linear: light scattered by the water after '
                                 f'other bounces (Cycles Volume Indirect pass of A{volume_note}, '
                                 'type G)',
                 '_bayer': '16-bit RGGB Bayer RAW through the sensor noise model, DN with the '
                           'black level (type A)',
                 '_sensor': '8-bit sRGB RGB demosaiced from the RAW of the sensor noise model '
                            '(type A)',
                 '_snow': '8-bit 255 where the pixel centre sees a marine snow particle first, '
                          'else 0 (type H)',
                 '_snow_depth': f'uint16 first-hit z-depth including marine snow * '
                                f'{KITTI_DEPTH_SCALE:g} (KITTI), 0 = invalid (type I)',
                 '_snow_depth_exr': 'float32 first-hit z-depth including marine snow in '
                                    'metres, NaN = invalid (type I)'}
    for suffix, (_, ext) in folders.items():
        folder = mav / f'{camera}{suffix}'
        write_image_list(folder, stamps, ext)
        if suffix:
            fields = [(k, v, '') for k, v in base_yaml.items()
                      if k not in ('comment', 'encoding', 'depth_scale')]
            comment = f'{base_yaml.get("comment", camera)}; {encodings[suffix]}'
            fields.insert(1, ('comment', comment, ''))
            fields.append(('encoding', encodings[suffix], ''))
            if suffix in ('_depth', '_snow_depth'):
                fields.append(('depth_scale', KITTI_DEPTH_SCALE, 'pixel value per metre'))
            if suffix in SENSOR_FOLDERS:
                fields += sensor_fields
            write_opencv_yaml(folder / 'sensor.yaml', fields)
