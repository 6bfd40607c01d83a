# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Platform textures (ArUco via cv2.aruco, checkerboards) and their corner files.

``markers.csv`` (``id,corner,x,y,z``): every ArUco corner in the world;
``checkerboard_<name>.csv`` (``index,x,y,z,board_x,board_y``): every inner corner of a
checkerboard in the world and on the board, in OpenCV's detection order.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.scene import MarkerPlatform
from uw_dataset.core.markers import marker_centres_local, marker_corners_world
from uw_dataset.io.output import atomic_write, atomic_write_text


__all__ = ['platform_texture', 'write_platform_texture', 'write_markers_csv',
           'write_checkerboard_csv', 'MARKERS_HEADER', 'CHECKERBOARD_HEADER']

MARKERS_HEADER = 'id,corner,x,y,z'
_PIXELS_PER_M = 512


def _checkerboard_texture(platform: MarkerPlatform) -> NDArray[np.uint8]:
    """White plate with the board centred: (cols + 1) x (rows + 1) squares, black first."""
    size_px = int(round(platform.size_m * _PIXELS_PER_M))
    image = np.full((size_px, size_px), 255, dtype=np.uint8)
    cols, rows = platform.inner_corners
    square = platform.square_m * _PIXELS_PER_M
    left = (size_px - (cols + 1) * square) / 2.0
    top = (size_px - (rows + 1) * square) / 2.0
    for r in range(rows + 1):
        for c in range(cols + 1):
            if (r + c) % 2 == 0:
                image[int(round(top + r * square)):int(round(top + (r + 1) * square)),
                      int(round(left + c * square)):int(round(left + (c + 1) * square))] = 0
    return image


def platform_texture(platform: MarkerPlatform) -> NDArray[np.uint8]:
    """uint8 grey image of the plate: white, four markers (image x = local x, up = local y)."""
    import cv2
    if platform.pattern == 'checkerboard':
        return _checkerboard_texture(platform)
    size_px = int(round(platform.size_m * _PIXELS_PER_M))
    marker_px = int(round(platform.marker_size_m * _PIXELS_PER_M))
    image = np.full((size_px, size_px), 255, dtype=np.uint8)
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, platform.dictionary))
    for marker_id, centre in zip(platform.ids, marker_centres_local(platform)):
        marker = cv2.aruco.generateImageMarker(dictionary, marker_id, marker_px)
        col = int(round((centre[0] + platform.size_m / 2) * _PIXELS_PER_M - marker_px / 2))
        row = int(round((platform.size_m / 2 - centre[1]) * _PIXELS_PER_M - marker_px / 2))
        image[row:row + marker_px, col:col + marker_px] = marker
    return image


def write_platform_texture(path: Path, platform: MarkerPlatform) -> Path:
    """Write the platform texture as PNG; returns the path."""
    import cv2
    ok, encoded = cv2.imencode('.png', platform_texture(platform))
    if not ok:
        raise OSError(f'{path}: cannot encode PNG')
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write(Path(path), lambda s: s.write(encoded.tobytes()))
    return Path(path)


def write_markers_csv(path: Path, platforms: tuple[MarkerPlatform, ...]) -> None:
    """Every marker corner in world coordinates (m), corners 0-3 in OpenCV order."""
    lines = [MARKERS_HEADER]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    for platform in platforms:
        if platform.pattern == 'checkerboard':
            write_checkerboard_csv(Path(path).with_name(f'checkerboard_{platform.name}.csv'),
                                   platform)
            continue
        for marker_id, corners in zip(platform.ids, marker_corners_world(platform)):
            lines += [f'{marker_id},{k},{c[0]!r},{c[1]!r},{c[2]!r}'
                      for k, c in enumerate(corners)]
    atomic_write_text(Path(path), '\n'.join(lines) + '\n')


CHECKERBOARD_HEADER = 'index,x,y,z,board_x,board_y'


def write_checkerboard_csv(path: Path, platform: MarkerPlatform) -> None:
    """Every inner corner of a checkerboard: world and board coordinates (m)."""
    from uw_dataset.core.markers import checkerboard_corners_local, checkerboard_corners_world
    world = checkerboard_corners_world(platform)
    local = checkerboard_corners_local(platform)
    lines = [CHECKERBOARD_HEADER] + [f'{k},{w[0]!r},{w[1]!r},{w[2]!r},{b[0]!r},{b[1]!r}'
                                     for k, (w, b) in enumerate(zip(world, local))]
    atomic_write_text(Path(path), '\n'.join(lines) + '\n')
