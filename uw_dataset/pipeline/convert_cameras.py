# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Bag -> EuRoC for cameras: Image topics with their CameraInfo become ``camK*/`` folders.

``/camK/image_raw`` is the camera's own folder ``camK/``, ``/camK/<kind>`` its sibling
``camK_<kind>/`` (8/16-bit PNGs in OpenCV's channel order); 32FC1 depth becomes a KITTI
uint16 PNG (256 per metre) plus the exact float32 metres as EXR in ``camK_<kind>_exr/``;
a camera with CameraInfo but no images keeps its ``data.csv`` and ``sensor.yaml``.
"""
from __future__ import annotations

import logging
import re
from pathlib import Path
from typing import Any, Literal

import numpy as np

from uw_dataset.base.lens import EUROC_NAMES, model_named
from uw_dataset.errors import DatasetError
from uw_dataset.io.bag.export import TOPIC_OF_FOLDER
from uw_dataset.io.euroc import write_image_list
from uw_dataset.io.images import KITTI_DEPTH_SCALE, depth_to_kitti
from uw_dataset.pipeline.convert_streams import (deserialized, folder_name, rate_of, stamp_of,
                                                 write_converted_yaml)

__all__ = ['write_cameras', 'write_png']

LOG = logging.getLogger(__name__)

_FOLDER_OF = {topic: folder for folder, topic in TOPIC_OF_FOLDER.items()}


def _camera_groups(conns: list, rename: dict) -> list[tuple[str, list[tuple[str, Any]]]]:
    """Image topics by camera: [(camK, [(folder suffix, connection), ...])], primary first.

    ``/cam0/image_raw`` is the camera's own folder ``cam0/``; ``/cam0/<kind>`` its
    sibling ``cam0_<kind>/`` (our depth, normal, uniform ... streams).
    """
    spaces: dict[str, list[tuple[str, Any]]] = {}
    for conn in conns:
        space, _, leaf = rename.get(conn.topic, conn.topic).rpartition('/')
        spaces.setdefault(space, []).append((leaf, conn))
    groups = []
    for k, space in enumerate(sorted(spaces)):
        leaves = sorted(spaces[space], key=lambda lc: (lc[0] != 'image_raw', lc[0]))
        name = folder_name(space)
        name = name if re.fullmatch(r'cam\d+', name) else f'cam{k}'
        groups.append((name, [('' if i == 0 else '_' + folder_name(_FOLDER_OF.get(leaf, leaf)),
                               conn) for i, (leaf, conn) in enumerate(leaves)]))
    return groups


def _camera_fields(reader: Any, info_conn: Any | None) -> list:
    if info_conn is None:
        return []
    for info in deserialized(reader, info_conn):
        coeffs = [float(v) for v in list(info.d)[:4]]
        try:
            name = EUROC_NAMES[model_named(info.distortion_model or 'plumb_bob')]
        except ValueError:                  # e.g. rational_polynomial: kept as it is
            LOG.warning('%s: distortion_model %r has no EuRoC name; written as it is, with '
                        'all its coefficients', info_conn.topic, info.distortion_model)
            name, coeffs = info.distortion_model, [float(v) for v in info.d]
        return [('resolution', [int(info.width), int(info.height)], ''),
                ('camera_model', 'pinhole', ''),
                ('intrinsics', [float(info.k[0]), float(info.k[4]), float(info.k[2]),
                                float(info.k[5])], ''),
                ('distortion_model', name, ''),
                ('distortion_coefficients', coeffs + [0.0] * (4 - len(coeffs)), '')]
    return []


def _write_image_folder(reader: Any, conn: Any, folder: Path, float_folder: Path) -> list[int]:
    """One Image topic -> ``folder/data/<stamp>.png`` (+ exact float EXRs); returns stamps."""
    stamps = []
    for m in deserialized(reader, conn):
        s = stamp_of(m)
        pixels = _image_pixels(m, conn.topic)
        if pixels.dtype == np.float32:          # depth (REP-118 metres): KITTI PNG + EXR
            (float_folder / 'data').mkdir(parents=True, exist_ok=True)
            write_png(float_folder / 'data' / f'{s}.exr', pixels, conn.topic)
            pixels = depth_to_kitti(pixels)
        (folder / 'data').mkdir(parents=True, exist_ok=True)
        write_png(folder / 'data' / f'{s}.png', pixels, conn.topic)
        stamps.append(s)
    return stamps


def write_png(path: Path, pixels: np.ndarray, topic: str) -> None:
    """Write an image file with OpenCV; DatasetError naming the topic if it cannot."""
    import cv2
    if not cv2.imwrite(str(path), pixels):
        raise DatasetError(f'{topic}: cannot write image {path}')


def _write_camera_info_only(reader: Any, name: str, info: Any, mav: Path, mounts: dict,
                            body_frame: str | None) -> int:
    """Write a camera with CameraInfo but no images (not rendered): data.csv and yaml."""
    stamps, frame = [], ''
    for m in deserialized(reader, info):
        stamps.append(stamp_of(m))
        frame = m.header.frame_id
    folder = mav / name
    write_image_list(folder, stamps)
    write_converted_yaml(folder, 'camera', mounts, frame, body_frame,
                         [('rate_hz', rate_of(stamps), '')] + _camera_fields(reader, info))
    return len(stamps)


def write_cameras(reader: Any, conns: list, infos: dict, mav: Path, mounts: dict,
                  body_frame: str | None, rename: dict, written: dict[str, int]) -> None:
    """Write every camera of the bag (``conns``: its Image topics) into ``mav``."""
    groups = _camera_groups(conns, rename)
    with_images = {members[0][1].topic.rsplit('/', 1)[0] for _, members in groups}
    for space in sorted(set(infos) - with_images):
        name = folder_name(rename.get(space, space))
        if re.fullmatch(r'cam\d+', name) and not (mav / name).exists():
            written[name] = _write_camera_info_only(reader, name, infos[space], mav, mounts,
                                                    body_frame)
    for name, members in groups:
        first = members[0][1]
        fields = _camera_fields(reader, infos.get(first.topic.rsplit('/', 1)[0]))
        frame = ''
        for m in deserialized(reader, first):
            frame = m.header.frame_id
            break
        for suffix, conn in members:
            folder = mav / f'{name}{suffix}'
            float_folder = mav / f'{name}{suffix}_exr'
            stamps = _write_image_folder(reader, conn, folder, float_folder)
            outputs = [(folder, 'png', f'{conn.msgtype} {conn.topic}')]
            if float_folder.exists():
                outputs.append((float_folder, 'exr', f'float32 metres of {conn.topic} '
                                                     '(exact; the PNG is KITTI uint16 256 m)'))
            for out_folder, ext, encoding in outputs:
                write_image_list(out_folder, stamps, ext)
                extra = [('rate_hz', rate_of(stamps), '')] + fields
                if out_folder.name != name:
                    extra.append(('encoding', encoding, ''))
                if out_folder == folder and float_folder.exists():
                    extra.append(('depth_scale', KITTI_DEPTH_SCALE, 'pixel value per metre'))
                write_converted_yaml(out_folder, 'camera', mounts, frame, body_frame, extra)
                written[out_folder.name] = len(stamps)


_PNG_ENCODINGS = {'rgb8': (np.uint8, 3), 'bgr8': (np.uint8, 3), 'mono8': (np.uint8, 1),
                  '8UC1': (np.uint8, 1), '8UC3': (np.uint8, 3), 'rgba8': (np.uint8, 4),
                  'bgra8': (np.uint8, 4), 'rgb16': (np.uint16, 3), 'bgr16': (np.uint16, 3),
                  'mono16': (np.uint16, 1), '16UC1': (np.uint16, 1), '32FC1': (np.float32, 1),
                  'bayer_rggb16': (np.uint16, 1), 'bayer_rggb8': (np.uint8, 1)}


def _image_pixels(msg: Any, topic: str) -> np.ndarray:
    """Image message -> array in OpenCV's channel order (BGR), as written to PNG."""
    import cv2
    if msg.encoding not in _PNG_ENCODINGS:
        raise DatasetError(f'{topic}: image encoding {msg.encoding} has no EuRoC mapping '
                           f'(supported: {", ".join(_PNG_ENCODINGS)}); leave the topic out '
                           'with --topics')
    dtype, channels = _PNG_ENCODINGS[msg.encoding]
    item = np.dtype(dtype).itemsize
    data = bytes(msg.data)
    if msg.step < msg.width * channels * item or len(data) < msg.step * msg.height:
        raise DatasetError(f'{topic}: image {msg.width}x{msg.height} {msg.encoding} with step '
                           f'{msg.step} does not fit its {len(data)} bytes')
    order: Literal['<', '>'] = '>' if msg.is_bigendian else '<'
    rows = np.frombuffer(data[:msg.step * msg.height], dtype=np.uint8).reshape(msg.height,
                                                                               msg.step)
    pixels = rows[:, :msg.width * channels * item].copy().view(np.dtype(dtype).newbyteorder(
        order)).astype(dtype).reshape(msg.height, msg.width, channels)
    if channels == 1:
        return pixels[:, :, 0]
    if msg.encoding.startswith('rgb'):
        return cv2.cvtColor(pixels, cv2.COLOR_RGBA2BGRA if channels == 4 else cv2.COLOR_RGB2BGR)
    return pixels
