# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Where the calibration sequence's vehicle looks at the board from.

``calibrateCamera`` (Zhang's method) learns the focal length from the board's
perspective: the angle between the board and the image plane. A board seen nearly
face-on in the middle of the image leaves the focal length free to trade against the
distance and the radial coefficients (the earlier hand-written views, tilted 11-20 deg,
moved fx by 5 % for 0.004 px of reprojection error). So each view is planned for the
scenario's first camera (its mount, resolution and the model its users get: the
underwater best fit behind a port, :func:`uw_dataset.core.port.published_model`):

* the vehicle turns by ``TILT_RAD`` (40 deg) in yaw, pitch or both, the board's plane
  that far from the image plane;
* the board fills ``FILL`` of the image width (the distance follows) and sits flush
  with a side or corner of the image (``MARGIN`` free), on the side opposite to the
  turn, so that little translation is needed;
* the views go round the image (right top, right, right bottom, ...) so that each is
  close to the last, then back round the other way with the board ``SECOND_TILT_RAD``
  (24 deg) from the image plane and rolled the other way: eighteen views, which the
  default vehicle reaches in about 160 s. The second ring halves the scatter of the
  principal point (the plain OpenCV recipe, k3 fixed, on the demo: cy -0.61 % with the
  first ring alone, +0.09 % with both; docs/camera.md).

A synthetic check of these views (true corners of the simulated camera poses projected
through the exact port model, 0.15 px noise, OpenCV ``calibrateCamera``) is in
test/test_calibration_sequence.py.
"""
from __future__ import annotations

import numpy as np

from uw_dataset.base.lens import distort
from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.core.markers import platform_matrix

__all__ = ['plan_views', 'board_outline_world', 'image_points', 'TILT_RAD', 'SECOND_TILT_RAD',
           'FILL', 'MARGIN']

TILT_RAD = 0.7
FILL = 0.45
MARGIN = 0.12
# (side u, side v) in the image (-1 left/top .. +1 right/bottom) and the roll (rad),
# the first view face-on in the middle, then round the image
_SIDES = ((0, 0, 0.0), (1, 1, 0.25), (1, 0, 0.15), (1, -1, -0.25), (0, -1, -0.15),
          (-1, -1, 0.25), (-1, 0, -0.15), (-1, 1, -0.25), (0, 1, 0.15))
_EDGE_TILT = 1.2          # a view at an edge turns about one axis only: a little more
# the second ring: back round the image the other way, the board 24 deg from the image
# plane and rolled the other way, then face-on rolled 29 deg (nine more views: the
# principal point, which p1 and p2 trade against, scatters half as much)
SECOND_TILT_RAD = 0.42
_SECOND_RING = tuple((su, sv, -roll - 0.3) for su, sv, roll in reversed(_SIDES[1:])) \
    + ((0, 0, 0.5),)


def board_outline_world(board) -> np.ndarray:
    """(4, 3) world corners of a checkerboard's squares (inner corners + one square)."""
    cols, rows = board.inner_corners
    a, b = (cols + 1) / 2 * board.square_m, (rows + 1) / 2 * board.square_m
    local = np.array([[-a, b, 0, 1], [a, b, 0, 1], [a, -b, 0, 1], [-a, -b, 0, 1]])
    return (local @ platform_matrix(board).T)[:, :3]


def image_points(camera, optical: np.ndarray) -> np.ndarray:
    """(N, 2) pixels of optical-frame points through the camera's published model."""
    from uw_dataset.core.port import published_model
    (fx, fy, cx, cy), (model, coefficients) = published_model(camera)
    x, y = optical[:, 0] / optical[:, 2], optical[:, 1] / optical[:, 2]
    if model != 'none':
        x, y = distort(model, coefficients, x, y)
    return np.column_stack([fx * x + cx, fy * y + cy])


def _vehicle_pose(camera, board, pixel: np.ndarray, angles: np.ndarray, range_m: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Place the vehicle so the board's centre is at ``pixel``, ``range_m`` away.

    Returns the vehicle position, the camera's world rotation and position.
    """
    from uw_dataset.core.port import published_model
    fx, fy, cx, cy = published_model(camera)[0]
    body = euler_xyz_matrix(angles)
    mount_r = np.array(camera.mount.rotation)
    mount_t = np.array(camera.mount.translation_m)
    ray = np.array([(pixel[0] - cx) / fx, (pixel[1] - cy) / fy, 1.0])
    ray /= np.linalg.norm(ray)
    position = np.array(board.pose[:3]) - body @ (mount_t + range_m * (mount_r @ ray))
    return position, body @ mount_r, position + body @ mount_t


def _fit_view(camera, board, side: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Return the vehicle position for one view: board flush with ``side``, all in view."""
    from uw_dataset.core.port import published_model
    fx, _, cx, cy = published_model(camera)[0]
    width, height = camera.resolution
    outline = board_outline_world(board)
    low = MARGIN * np.array([width, height])
    room = np.array([width, height]) - 2 * low
    range_m = float(np.linalg.norm(outline[1] - outline[0])) * fx / (FILL * width)
    pixel = np.array([cx, cy])
    for _ in range(100):
        position, rotation, origin = _vehicle_pose(camera, board, pixel, angles, range_m)
        box = image_points(camera, (outline - origin) @ rotation)
        size = box.max(axis=0) - box.min(axis=0)
        grow = float(np.max(size / room))
        if grow > 1.0:                        # does not fit: step back
            range_m *= 1.02 * grow
            continue
        shift = low + (room - size) * (side + 1) / 2 - box.min(axis=0)
        if np.abs(shift).max() < 0.25:
            return position
        pixel = pixel + 0.7 * shift
    raise ValueError(f'camera {camera.name}: no calibration view fits the board in '
                     f'the image (side {side.tolist()})')


def plan_views(camera, board) -> list[list[float]]:
    """Return the vehicle poses [x, y, z, roll, pitch, yaw] of the calibration views."""
    views = []
    for sides, tilt_rad in ((_SIDES, TILT_RAD), (_SECOND_RING, SECOND_TILT_RAD)):
        for su, sv, roll in sides:
            tilt = tilt_rad * (1.0 if su and sv else _EDGE_TILT)
            angles = np.array([roll, -tilt * sv, tilt * su])
            position = _fit_view(camera, board, np.array([su, sv], float), angles)
            views.append([round(float(v), 3) for v in (*position, *angles)])
    return views
