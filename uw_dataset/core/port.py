# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Rays through a housing port (config/camera_port.py): the exact refractive camera model.

A pixel's ray leaves the entrance pupil (the optical frame's origin) in air along its
pinhole direction, refracts into the glass at the port's inner surface and into the
water at its outer surface (Snell's law in vector form; air 1, ``glass_ior``,
``water_ior``). What leaves the port is the pixel's ray in the water: an origin on the
outer surface and a direction, in the optical frame. A flat port makes an axial camera
(the water rays do not meet in one point: no pinhole reproduces it exactly); a centred
dome keeps every ray through the centre, a decentred one does not.
"""
from __future__ import annotations

import functools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.camera_port import Port

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['port_normal', 'refract', 'trace', 'pixel_rays', 'project', 'camera_rays',
           'best_fit_calibration', 'published_model', 'water_field', 'FIT_DISTANCES_M']


def port_normal(port: Port) -> FloatArray:
    """Return a flat port's unit normal (away from the camera): z turned by the tilt."""
    ax, ay = port.tilt_rad
    rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    return np.asarray(rx @ ry @ np.array([0.0, 0.0, 1.0]), dtype=np.float64)


def refract(v: FloatArray, n: FloatArray, eta: float) -> FloatArray:
    """Return the unit refracted directions of unit ``v`` (N, 3) at normals ``n``.

    ``n`` faces the incoming side (n . v < 0), ``eta`` = n_from / n_to; NaN on total
    internal reflection.
    """
    cos_i = -np.sum(n * v, axis=-1, keepdims=True)
    sin2_t = eta * eta * (1.0 - cos_i * cos_i)
    with np.errstate(invalid='ignore'):
        out = eta * v + (eta * cos_i - np.sqrt(1.0 - sin2_t)) * n
    return np.asarray(out / np.linalg.norm(out, axis=-1, keepdims=True), dtype=np.float64)


def _sphere_exit(origin: FloatArray, v: FloatArray, centre: FloatArray, radius: float
                 ) -> FloatArray:
    """Return where rays from inside a sphere leave it (the far root)."""
    rel = origin - centre
    b = np.sum(v * rel, axis=-1, keepdims=True)
    c = np.sum(rel * rel, axis=-1, keepdims=True) - radius * radius
    with np.errstate(invalid='ignore'):
        s = -b + np.sqrt(b * b - c)
    return np.asarray(origin + s * v, dtype=np.float64)


def trace(port: Port, directions: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return the water rays (origins, unit directions; (N, 3), optical frame) of air rays.

    ``directions``: (N, 3) directions from the entrance pupil. NaN where a ray misses
    the port (a dome's back half) or is totally reflected.
    """
    v = directions / np.linalg.norm(directions, axis=-1, keepdims=True)
    n_g, n_w = port.glass_ior, port.water_ior
    if port.type == 'flat':
        n = port_normal(port)
        cos_v = v @ n
        with np.errstate(divide='ignore', invalid='ignore'):
            p1 = np.where(cos_v[:, None] > 1e-9, v * (port.air_gap_m / cos_v)[:, None], np.nan)
        v2 = refract(v, -n, 1.0 / n_g)
        p2 = p1 + v2 * (port.thickness_m / (v2 @ n))[:, None]
        return p2, refract(v2, -n, n_g / n_w)
    centre = np.asarray(port.decentring_m, dtype=np.float64)
    p1 = _sphere_exit(np.zeros_like(v), v, centre, port.radius_m)
    front = (p1 - centre)[:, 2] > 0.0                 # a hemisphere facing the view
    p1[~front] = np.nan
    v2 = refract(v, -(p1 - centre) / port.radius_m, 1.0 / n_g)
    outer = port.radius_m + port.thickness_m
    p2 = _sphere_exit(p1, v2, centre, outer)
    return p2, refract(v2, -(p2 - centre) / outer, n_g / n_w)


def _grid_rays(port: Port, x: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return the water rays (H, W, 3 origins, directions) of air rays (x, y, 1) on a grid."""
    air = np.stack([x, y, np.ones_like(x)], axis=-1).reshape(-1, 3)
    origins, directions = trace(port, air)
    return origins.reshape(*x.shape, 3), directions.reshape(*x.shape, 3)


def _pixel_grid(intrinsics: tuple[float, ...], size: tuple[int, int]
                ) -> tuple[FloatArray, FloatArray]:
    """Return every pixel centre's normalised pinhole coordinates (H, W each)."""
    width, height = size
    fx, fy, cx, cy = intrinsics
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    return (u - cx) / fx, (v - cy) / fy


def pixel_rays(port: Port, intrinsics: tuple[float, ...], size: tuple[int, int]
               ) -> tuple[FloatArray, FloatArray]:
    """Return every pixel centre's water ray of a pinhole: origins and directions (H, W, 3)."""
    return _grid_rays(port, *_pixel_grid(intrinsics, size))


def project(port: Port, intrinsics: tuple[float, ...], points: FloatArray,
            iterations: int = 20) -> FloatArray:
    """Return the pixels (N, 2) whose water rays pass through optical-frame ``points``.

    Gauss-Newton on the pixel (numerical Jacobian), from the paraxial guess (the
    pinhole with focal length times water_ior / 1).
    """
    fx, fy, cx, cy = intrinsics
    pts = np.asarray(points, dtype=np.float64)
    scale = port.water_ior
    uv = np.column_stack([fx * pts[:, 0] / pts[:, 2] * scale + cx,
                          fy * pts[:, 1] / pts[:, 2] * scale + cy])

    def miss(pixels: FloatArray) -> FloatArray:
        air = np.column_stack([(pixels[:, 0] - cx) / fx, (pixels[:, 1] - cy) / fy,
                               np.ones(len(pixels))])
        origin, direction = trace(port, air)
        rel = pts - origin
        return np.asarray(rel - np.sum(rel * direction, axis=1, keepdims=True) * direction,
                          dtype=np.float64)

    h = 1e-4
    for _ in range(iterations):
        r = miss(uv)
        ju = (miss(uv + [h, 0.0]) - r) / h
        jv = (miss(uv + [0.0, h]) - r) / h
        jac = np.stack([ju, jv], axis=2)                            # (N, 3, 2)
        jtj = np.einsum('nki,nkj->nij', jac, jac)
        jtr = np.einsum('nki,nk->ni', jac, r)
        uv = uv - np.linalg.solve(jtj, jtr[:, :, None])[:, :, 0]
    return uv


def water_field(port: Port, intrinsics: tuple[float, ...], size: tuple[int, int]
                ) -> tuple[tuple[float, float], float]:
    """Return what a pinhole behind ``port`` sees of the water: half-field tangents, reach.

    The tangents (x, y) bound the water rays' directions along the image border (so a
    frustum of them from the entrance pupil holds every pixel's ray but for the
    rays' centimetre offsets); the reach is the farthest point of the port's outer
    surface that a pixel's ray leaves from (m from the entrance pupil): nothing nearer
    is in the water.
    """
    width, height = size
    x, y = _pixel_grid(intrinsics, size)
    border = np.concatenate([x[0], x[-1], x[:, 0], x[:, -1]]), \
        np.concatenate([y[0], y[-1], y[:, 0], y[:, -1]])
    origins, directions = _grid_rays(port, *border)
    tangents = np.abs(directions[:, :2] / directions[:, 2:3]).max(axis=0)
    centre, _ = _grid_rays(port, np.zeros(1), np.zeros(1))
    reach = max(float(np.linalg.norm(origins, axis=1).max()), float(np.linalg.norm(centre)))
    return (float(tangents[0]), float(tangents[1])), reach


def camera_rays(camera: Any) -> tuple[FloatArray, FloatArray]:
    """Return a camera's per-pixel water rays (H, W, 3 origins and directions, optical).

    The pixel's air ray is its pinhole ray undistorted with the camera's lens model
    (base/lens.py), traced through the camera's port.
    """
    from uw_dataset.base.lens import undistort
    x, y = _pixel_grid(camera.intrinsics, camera.resolution)
    if camera.distortion is not None:
        x, y, _ = undistort(camera.distortion.model, camera.distortion.coefficients, x, y)
    return _grid_rays(camera.port, x, y)


FIT_DISTANCES_M = (1.0, 1.5, 2.0, 3.0)      # where a user holds a calibration target


@functools.lru_cache(maxsize=16)        # simulate's sensor.yaml, Kalibr and camera_info
def best_fit_calibration(camera: Any, step_px: int = 8) -> dict[str, Any]:
    """Return the pinhole + radtan model OpenCV fits to the port's rays (what a user gets).

    Points along every ``step_px``-th pixel's water ray at FIT_DISTANCES_M from the
    entrance pupil (a target held 1 to 3 m away), fitted with ``cv2.calibrateCamera``
    (k1, k2, p1, p2; k3 fixed at 0) as one non-planar view (planes at the distances
    alone would leave focal length and distance ambiguous).
    Returns intrinsics, coefficients, the rms reprojection error (px) and the distances.
    """
    import cv2
    origins, directions = camera_rays(camera)
    height, width = origins.shape[:2]
    rows, cols = np.mgrid[0:height:step_px, 0:width:step_px]
    o = origins[rows, cols].reshape(-1, 3)
    d = directions[rows, cols].reshape(-1, 3)
    pixels = np.column_stack([cols.ravel(), rows.ravel()]).astype(np.float32)
    keep = np.all(np.isfinite(o) & np.isfinite(d), axis=1)
    objects, images = [], []
    for distance in FIT_DISTANCES_M:
        s = (distance - o[keep, 2]) / d[keep, 2]
        objects.append(o[keep] + s[:, None] * d[keep])
        images.append(pixels[keep])
    objects = [np.concatenate(objects).astype(np.float32)]
    images = [np.concatenate(images)]
    fx, fy, cx, cy = camera.intrinsics
    guess = np.array([[fx * camera.port.water_ior, 0, cx], [0, fy * camera.port.water_ior, cy],
                      [0, 0, 1.0]])
    flags = cv2.CALIB_USE_INTRINSIC_GUESS | cv2.CALIB_FIX_K3
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    rms, k, dist, _, _ = cv2.calibrateCamera(objects, images, (width, height), guess,
                                             np.zeros(5), flags=flags, criteria=criteria)
    return {'intrinsics': [float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2])],
            'coefficients': [float(c) for c in dist.ravel()[:4]], 'rms_px': float(rms),
            'distances_m': list(FIT_DISTANCES_M)}


def published_model(camera: Any) -> tuple[tuple[float, ...], tuple[str, tuple[float, ...]]]:
    """Return the intrinsics and lens model a camera's consumers get (Kalibr, camera_info).

    A camera behind a port: the underwater best fit (what calibrating it in the water
    gives, :func:`best_fit_calibration`); otherwise its own pinhole and lens model.
    """
    if camera.port is None:
        return tuple(camera.intrinsics), camera.lens_model
    fit = best_fit_calibration(camera)
    return tuple(fit['intrinsics']), ('radtan', tuple(fit['coefficients']))
