# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""From the wider pinhole render to the camera's distorted, vignetted image.

A camera with ``distortion`` renders through a pinhole of the same focal length, padded
so that every image pixel's ray is inside (config/camera_optics.py). Image pixel (u, v)
(OpenCV centres) is the ray (x, y) = undistort((u - cx) / fx, (v - cy) / fy) of the
model (base/lens.py, Newton to 1e-9), found in the render at (fx x + cx', fy y + cy')
with cx', cy' the render's centre:

* light (A, B, their passes F and G): bilinear, times the vignetting factor of the ray;
* ground truth (positions, hence depth; normals; the shadow and snow masks): the nearest
  render pixel, never a blend of two surfaces (each value is an exact first hit of a ray
  at most half a render pixel from the image pixel's).

Without ``distortion`` but with ``vignetting`` only the light is scaled.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from uw_dataset.base.lens import distort, undistort
from uw_dataset.config.sensors import CameraConfig
from uw_dataset.errors import ConfigError

__all__ = ['LensRemap', 'lens_remap']


@dataclasses.dataclass
class LensRemap:
    """Per-pixel lookup of one camera (see module): render coordinates and light factor."""

    camera: CameraConfig
    map_u: np.ndarray | None        # (H, W) float64 render column of each image pixel
    map_v: np.ndarray | None
    light_factor: np.ndarray        # (H, W) float32, 1 without vignetting

    def light(self, image: np.ndarray) -> np.ndarray:
        """Return a light image (H', W'[, C]) of the render as the camera records it.

        Bilinear in float64 weights (cv2.remap rounds positions to 1/32 pixel).
        """
        image = np.asarray(image, dtype=np.float32)
        if self.map_u is not None and self.map_v is not None:
            u0 = np.floor(self.map_u).astype(np.intp)
            v0 = np.floor(self.map_v).astype(np.intp)
            a, b = self.map_u - u0, self.map_v - v0
            if image.ndim == 3:
                a, b = a[:, :, None], b[:, :, None]
            image = ((image[v0, u0] * (1 - a) + image[v0, u0 + 1] * a) * (1 - b)
                     + (image[v0 + 1, u0] * (1 - a) + image[v0 + 1, u0 + 1] * a) * b
                     ).astype(np.float32)
        factor = self.light_factor if image.ndim == 2 else self.light_factor[:, :, None]
        return image * factor

    def nearest(self, image: np.ndarray) -> np.ndarray:
        """Return a ground-truth image of the render at the camera's pixels (nearest)."""
        if self.map_u is None or self.map_v is None:
            return image
        rows = np.rint(self.map_v).astype(np.intp)
        cols = np.rint(self.map_u).astype(np.intp)
        return image[rows, cols]

    def project(self, u_render: np.ndarray, v_render: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """Return the image pixel of render pixel coordinates (the model applied)."""
        fx, fy, cx, cy = self.camera.intrinsics
        width, height = self.camera.render_resolution
        x = (np.asarray(u_render) - (width - 1) / 2.0) / fx
        y = (np.asarray(v_render) - (height - 1) / 2.0) / fy
        if self.camera.distortion is not None:
            d = self.camera.distortion
            x, y = distort(d.model, d.coefficients, x, y)
        return fx * x + cx, fy * y + cy


def lens_remap(camera: CameraConfig) -> LensRemap | None:
    """Return the camera's lookup, or None for a plain pinhole (no distortion, no vignetting)."""
    if camera.distortion is None and camera.vignetting is None:
        return None
    width, height = camera.resolution
    fx, fy, cx, cy = camera.intrinsics
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    x, y = (u - cx) / fx, (v - cy) / fy
    map_u = map_v = None
    if camera.distortion is not None:
        d = camera.distortion
        x, y, residual = undistort(d.model, d.coefficients, x, y)
        if not np.all(residual < 1e-9):       # parse_distortion checked the border
            raise ConfigError(f'{camera.name}: distortion: {list(d.coefficients)} have no '
                              'ray for every pixel')
        render_w, render_h = camera.render_resolution
        map_u = fx * x + (render_w - 1) / 2.0
        map_v = fy * y + (render_h - 1) / 2.0
    factor = np.ones((height, width))
    if camera.vignetting is not None:
        factor = camera.vignetting.factor(np.hypot(x, y))
    return LensRemap(camera=camera, map_u=map_u, map_v=map_v,
                     light_factor=factor.astype(np.float32))
