# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Turn render-worker output into the EuRoC image folders and the flat thesis-named frames.

For each camera ``camK`` of vehicle ``mav<id>`` (design.md section 5, issue 6):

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

each sibling folder with ``data.csv`` and a ``sensor.yaml`` (the camera's, plus the
encoding). ``OUT/frames/`` holds a hard link per image under its thesis name
(``seq01_veh0_camM0_A-00000000.png``).
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uw_dataset.core.exposure import auto_expose
from uw_dataset.base.naming import format_image_name
from uw_dataset.errors import DatasetError
from uw_dataset.io.euroc import CAM_HEADER
from uw_dataset.io.opencv_yaml import read_opencv_yaml, write_opencv_yaml
from uw_dataset.io.output import atomic_write, atomic_write_text, remove_stale_temporaries
from uw_dataset.render.split_denoise import DENOISED_PASSES

__all__ = ['KITTI_DEPTH_SCALE', 'IMAGE_FOLDERS', 'export_camera_frames', 'depth_to_kitti',
           'normals_to_png16']

KITTI_DEPTH_SCALE = 256.0
# folder suffix after camK -> (thesis image type, file extension); '' is camK/data itself
IMAGE_FOLDERS: dict[str, tuple[str, str]] = {
    '': ('A', 'png'), '_raw': ('A', 'exr'), '_exposed': ('A', 'png'),
    '_uniform': ('B', 'png'), '_uniform_raw': ('B', 'exr'),
    '_depth': ('D', 'png'), '_depth_exr': ('D', 'exr'),
    '_normal': ('C', 'png'), '_normal_exr': ('C', 'exr'),
    '_shadow': ('E', 'png'), '_shadow_exr': ('E', 'exr'),
    '_voldirect': ('F', 'exr'), '_volindirect': ('G', 'exr')}


def depth_to_kitti(depth_m: np.ndarray) -> np.ndarray:
    """uint16 KITTI depth: round(256 d), 0 where invalid or beyond 255.996 m."""
    scaled = np.round(np.nan_to_num(depth_m, nan=0.0) * KITTI_DEPTH_SCALE)
    scaled[(scaled < 1) | (scaled > 65535)] = 0
    return scaled.astype(np.uint16)


def normals_to_png16(normals: np.ndarray) -> np.ndarray:
    """(H, W, 3) unit normals -> uint16 (n + 1) / 2 * 65535; invalid pixels 0."""
    valid = np.all(np.isfinite(normals), axis=2)
    out = np.round((np.nan_to_num(normals) + 1.0) / 2.0 * 65535.0)
    out[~valid] = 0
    return np.clip(out, 0, 65535).astype(np.uint16)


def read_passes(path: Path) -> dict[str, np.ndarray]:
    """Read a Blender 5 multilayer EXR (one part per pass) into {pass name: (H, W, C)}."""
    import OpenEXR
    try:
        with OpenEXR.File(str(path)) as exr:
            out = {}
            for part in exr.parts:
                for name, channel in part.channels.items():   # 'ViewLayer.Volume Direct'
                    out[name.split('.', 1)[1] if '.' in name else name] = \
                        np.asarray(channel.pixels)
    except Exception as exc:  # noqa: BLE001 - OpenEXR raises plain RuntimeErrors
        raise DatasetError(f'{path}: cannot read the passes EXR: {exc}') from None
    return out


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


def export_camera_frames(out: Path, render_dir: Path, *, sequence_id: str, vehicle_id: str,
                         camera: str, camera_type: str, camera_number: str,
                         stamps: list[int], r_world_optical: np.ndarray,
                         p_world_optical: np.ndarray, render_key: str | None = None) -> int:
    """Convert the worker's files of one camera; returns the number of frames exported.

    Args:
        r_world_optical, p_world_optical: (N, 3, 3) and (N, 3) camera poses per stamp.
        render_key: The camera's name in the render job (default ``camera``).
    """
    mav = Path(out) / f'mav{vehicle_id}'
    src = Path(render_dir) / (render_key or camera)
    base_yaml = read_opencv_yaml(mav / camera / 'sensor.yaml')
    import cv2
    kinds = IMAGE_FOLDERS
    for suffix in kinds:                       # leftovers of a killed export
        remove_stale_temporaries(mav / f'{camera}{suffix}' / 'data')
        remove_stale_temporaries(mav / f'{camera}{suffix}')
    remove_stale_temporaries(Path(out) / 'frames')
    denoised_volume = False             # F, G denoised by the split denoiser (any frame)
    for k, stamp in enumerate(stamps):
        raw_a = src / f'{stamp}.A.exr'
        if not (src / f'{stamp}.done.json').exists():
            raise DatasetError(f'{src}: frame {stamp} was not rendered')
        positions = np.load(src / f'{stamp}.positions.npy').astype(np.float64)
        normals = np.load(src / f'{stamp}.normals.npy')
        shadow = np.load(src / f'{stamp}.shadow.npy')
        passes = read_passes(src / f'{stamp}.passes.exr')
        optical = (positions - p_world_optical[k]) @ r_world_optical[k]
        depth = optical[:, :, 2].astype(np.float32)
        targets = {'': src / f'{stamp}.A.png', '_raw': raw_a,
                   '_uniform': src / f'{stamp}.B.png', '_uniform_raw': src / f'{stamp}.B.exr'}
        for suffix, kind_ext in kinds.items():
            path = mav / f'{camera}{suffix}' / 'data' / f'{stamp}.{kind_ext[1]}'
            if suffix in targets:
                _link(targets[suffix], path)
            elif suffix == '_exposed':
                raw = cv2.imread(str(raw_a), cv2.IMREAD_UNCHANGED)
                if raw is None:
                    raise DatasetError(f'{raw_a}: cannot read EXR')
                _write_image(path, auto_expose(cv2.cvtColor(raw[:, :, :3], cv2.COLOR_BGR2RGB)))
            elif suffix == '_depth':
                _write_image(path, depth_to_kitti(depth))
            elif suffix == '_depth_exr':
                _write_image(path, depth)
            elif suffix == '_normal':
                _write_image(path, normals_to_png16(normals))
            elif suffix == '_normal_exr':
                _write_image(path, normals.astype(np.float32))
            elif suffix == '_shadow':
                _write_image(path, np.round(np.nan_to_num(shadow) * 255.0).astype(np.uint8))
            elif suffix == '_shadow_exr':
                _write_image(path, shadow.astype(np.float32))
            else:
                name = 'Volume Direct' if suffix == '_voldirect' else 'Volume Indirect'
                name = DENOISED_PASSES[name] if DENOISED_PASSES[name] in passes else name
                denoised_volume = denoised_volume or name in DENOISED_PASSES.values()
                _write_image(path, passes[name][:, :, :3].astype(np.float32))
            if suffix == '_exposed':
                continue                       # the thesis name of A belongs to cam0/data
            name = format_image_name(sequence_id, vehicle_id, camera_type, camera_number,
                                     kind_ext[0], k, kind_ext[1])
            _link(path, Path(out) / 'frames' / name)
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
                                 'type G)'}
    for suffix, kind_ext in kinds.items():
        folder = mav / f'{camera}{suffix}'
        atomic_write_text(folder / 'data.csv', CAM_HEADER + '\n' + ''.join(
            f'{s},{s}.{kind_ext[1]}\n' for s in stamps))
        if suffix:
            fields = [(k, v, '') for k, v in base_yaml.items()
                      if k not in ('comment', 'encoding', 'depth_scale')]
            comment = f'{base_yaml.get("comment", camera)}; {encodings[suffix]}'
            fields.insert(1, ('comment', comment, ''))
            fields.append(('encoding', encodings[suffix], ''))
            if suffix == '_depth':
                fields.append(('depth_scale', KITTI_DEPTH_SCALE, 'pixel value per metre'))
            write_opencv_yaml(folder / 'sensor.yaml', fields)
    return len(stamps)
