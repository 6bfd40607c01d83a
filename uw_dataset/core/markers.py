# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""ArUco platform geometry: where every marker corner is in the world.

Platform local frame: the plate in the x-y plane, normal +z, centre at the
origin. Markers sit in a 2 x 2 grid, centres at (+-size/4, +-size/4), ids in the
order top-left, top-right, bottom-left, bottom-right as seen looking down the
normal with local x to the right and local y up -- the orientation of the
texture image. Corners follow OpenCV's order for a marker image: top-left,
top-right, bottom-right, bottom-left.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.scene import MarkerPlatform
from uw_dataset.base.rotations import euler_xyz_matrix

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['marker_centres_local', 'marker_corners_world', 'platform_matrix',
           'checkerboard_corners_local', 'checkerboard_corners_world']


def marker_centres_local(platform: MarkerPlatform) -> FloatArray:
    """(4, 2) marker centres in the platform plane, in id order."""
    q = platform.size_m / 4.0
    return np.array([[-q, q], [q, q], [-q, -q], [q, -q]])


def platform_matrix(platform: MarkerPlatform) -> FloatArray:
    """4x4 world pose of the platform."""
    out = np.eye(4)
    out[:3, :3] = euler_xyz_matrix(np.array(platform.pose[3:]))
    out[:3, 3] = platform.pose[:3]
    return out


def marker_corners_world(platform: MarkerPlatform) -> FloatArray:
    """(4 markers, 4 corners, 3) world coordinates, corners in OpenCV order."""
    h = platform.marker_size_m / 2.0
    offsets = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
    matrix = platform_matrix(platform)
    corners = []
    for centre in marker_centres_local(platform):
        local = np.column_stack([centre + offsets, np.zeros(4), np.ones(4)])
        corners.append((local @ matrix.T)[:, :3])
    return np.array(corners)


def checkerboard_corners_local(platform: MarkerPlatform) -> FloatArray:
    """Return the (rows x cols, 2) inner corners of a checkerboard in the plate plane.

    Row by row from the top left (image x = local x, image down = local -y), as
    OpenCV's findChessboardCorners lists them for an upright board; the board is
    centred on the plate.
    """
    cols, rows = platform.inner_corners
    step = platform.square_m
    x = (np.arange(cols) - (cols - 1) / 2.0) * step
    y = ((rows - 1) / 2.0 - np.arange(rows)) * step
    gx, gy = np.meshgrid(x, y)
    return np.column_stack([gx.ravel(), gy.ravel()])


def checkerboard_corners_world(platform: MarkerPlatform) -> FloatArray:
    """Return the (rows x cols, 3) inner corners of a checkerboard plate in the world."""
    local = checkerboard_corners_local(platform)
    points = np.column_stack([local, np.zeros(len(local)), np.ones(len(local))])
    return (points @ platform_matrix(platform).T)[:, :3]
