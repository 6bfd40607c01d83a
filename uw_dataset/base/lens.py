# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Lens distortion models on normalised image coordinates (Kalibr and OpenCV conventions).

* ``radtan`` [k1, k2, p1, p2]: OpenCV's default model (``cv2.projectPoints`` with those
  four coefficients, k3 = 0) and Kalibr's ``radtan``:
  x_d = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2),
  y_d = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y, r^2 = x^2 + y^2.
* ``equidistant`` [k1, k2, k3, k4]: OpenCV's fisheye model (``cv2.fisheye``) and Kalibr's
  ``equidistant`` (Kannala-Brandt): theta = atan r,
  theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
  (x_d, y_d) = theta_d / r (x, y).

(x, y) = (X / Z, Y / Z) in the optical frame; pixels are u = fx x_d + cx, v = fy y_d + cy.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['MODELS', 'EUROC_NAMES', 'ROS_NAMES', 'model_named', 'distort', 'undistort',
           'radial_fold_radius']

MODELS = ('radtan', 'equidistant')                   # Kalibr's names
EUROC_NAMES = {'radtan': 'radial-tangential', 'equidistant': 'equidistant'}   # sensor.yaml
ROS_NAMES = {'radtan': 'plumb_bob', 'equidistant': 'equidistant'}    # sensor_msgs/CameraInfo


def model_named(name: str) -> str:
    """Return the model (Kalibr's name) of a Kalibr, EuRoC or ROS name; ValueError if none."""
    for model in MODELS:
        if name in (model, EUROC_NAMES[model], ROS_NAMES[model]):
            return model
    raise ValueError(f'unknown distortion model {name!r}')


def distort(model: str, coefficients: tuple[float, ...], x: FloatArray, y: FloatArray
            ) -> tuple[FloatArray, FloatArray]:
    """Return the distorted normalised coordinates of undistorted ones (see module)."""
    if model == 'radtan':
        k1, k2, p1, p2 = coefficients
        r2 = x * x + y * y
        radial = 1.0 + k1 * r2 + k2 * r2 * r2
        return (x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y)
    if model == 'equidistant':
        k1, k2, k3, k4 = coefficients
        r = np.hypot(x, y)
        theta = np.arctan(r)
        t2 = theta * theta
        theta_d = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))))
        scale = np.where(r > 1e-12, theta_d / np.maximum(r, 1e-300), 1.0)
        return x * scale, y * scale
    raise ValueError(f'unknown distortion model {model!r} (known: {", ".join(MODELS)})')


def undistort(model: str, coefficients: tuple[float, ...], xd: FloatArray, yd: FloatArray,
              iterations: int = 30) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Invert :func:`distort` (Newton, numerical Jacobian); return x, y and the residual.

    The residual is |distort(x, y) - (xd, yd)| per point: a point whose residual stays
    large has no undistorted preimage near the optical axis (the model folds there).
    """
    x, y = np.array(xd, dtype=np.float64), np.array(yd, dtype=np.float64)
    h = 1e-7
    for _ in range(iterations):
        fx, fy = distort(model, coefficients, x, y)
        ex, ey = fx - xd, fy - yd
        ax, ay = distort(model, coefficients, x + h, y)
        bx, by = distort(model, coefficients, x, y + h)
        j11, j21 = (ax - fx) / h, (ay - fy) / h
        j12, j22 = (bx - fx) / h, (by - fy) / h
        det: FloatArray = j11 * j22 - j12 * j21
        safe = np.where(np.abs(det) > 1e-12, det, 1e-12)
        dx = (j22 * ex - j12 * ey) / safe
        dy = (-j21 * ex + j11 * ey) / safe
        step = np.maximum(1.0, np.hypot(dx, dy) / 0.5)   # at most 0.5 per step
        x, y = x - dx / step, y - dy / step
    fx, fy = distort(model, coefficients, x, y)
    return x, y, np.hypot(fx - xd, fy - yd)


def radial_fold_radius(model: str, coefficients: tuple[float, ...], r_max: float,
                       samples: int = 4000) -> float | None:
    """Return the first undistorted radius <= r_max where the model folds, or None.

    Folding: the distorted radius stops growing with the undistorted one along some
    direction (the Jacobian's determinant reaches 0), so two rays meet in one pixel.
    Checked along 16 directions (tangential terms make it direction-dependent).
    """
    r = np.linspace(0.0, r_max, samples)[1:]
    for angle in np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False):
        c, s = np.cos(angle), np.sin(angle)
        h = 1e-7
        fx, fy = distort(model, coefficients, r * c, r * s)
        ax, ay = distort(model, coefficients, r * c + h, r * s)
        bx, by = distort(model, coefficients, r * c, r * s + h)
        det = ((ax - fx) * (by - fy) - (bx - fx) * (ay - fy)) / (h * h)
        bad = np.nonzero(det <= 0.0)[0]
        if len(bad):
            return float(r[bad[0]])
    return None
