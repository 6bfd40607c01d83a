# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Per-camera lens distortion and vignetting (absent: a pinhole, evenly lit: as before).

* ``distortion: {model: radtan | equidistant, coefficients: [...]}``: base/lens.py (the
  Kalibr and OpenCV models, four coefficients each). The image is rendered wider through
  a pinhole of the same focal length and distorted exactly with this model
  (pipeline/lens_remap.py); refused when it folds the image or would need a perspective
  render wider than 80 degrees off axis.
* ``vignetting: {cos4: false, coefficients: [a1, a2, a3]}``: the light of the pixel whose
  ray is r = tan(off-axis angle) from the axis is scaled by (cos^4 of that angle, with
  ``cos4``) times (1 + a1 r^2 + a2 r^4 + a3 r^6); refused where it is not in (0, 1].
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from uw_dataset.base.lens import MODELS, radial_fold_radius, undistort
from uw_dataset.config.reader import Section

__all__ = ['LensDistortion', 'Vignetting', 'parse_distortion', 'parse_vignetting',
           'optics_to_dict', 'MAX_OFF_AXIS_DEG']

MAX_OFF_AXIS_DEG = 80.0           # a perspective render stretches without bound towards 90


@dataclasses.dataclass(frozen=True)
class LensDistortion:
    """A distortion model and the render's padding around the image (pixels a side)."""

    model: str
    coefficients: tuple[float, ...]
    padding_px: tuple[int, int] = (0, 0)


@dataclasses.dataclass(frozen=True)
class Vignetting:
    """Light fall-off towards the image edges (see module)."""

    cos4: bool = False
    coefficients: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def factor(self, r: np.ndarray) -> np.ndarray:
        """Return the light factor at undistorted normalised radius ``r``."""
        r2 = r * r
        a1, a2, a3 = self.coefficients
        poly = 1.0 + r2 * (a1 + r2 * (a2 + r2 * a3))
        return poly / (1.0 + r2) ** 2 if self.cos4 else poly


def _border(resolution: tuple[int, int], intrinsics: tuple[float, ...]
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Return the pixel centres on the image border and their normalised coordinates."""
    width, height = resolution
    fx, fy, cx, cy = intrinsics
    us = np.arange(width, dtype=np.float64)
    vs = np.arange(height, dtype=np.float64)
    u = np.concatenate([us, us, np.zeros(height), np.full(height, width - 1.0)])
    v = np.concatenate([np.zeros(width), np.full(width, height - 1.0), vs, vs])
    return u, v, (u - cx) / fx, (v - cy) / fy


def parse_distortion(sec: Section, resolution: tuple[int, int],
                     intrinsics: tuple[float, ...]) -> LensDistortion | None:
    """Read a camera's ``distortion`` (None when absent), checked over its image."""
    if not sec.has('distortion'):
        sec.raw('distortion', None, kind='mapping')
        return None
    d = sec.section('distortion')
    model = d.string('model', 'radtan', choices=MODELS)
    coefficients = d.vector('coefficients', 4, (0.0, 0.0, 0.0, 0.0))
    d.finish()
    u, v, xd, yd = _border(resolution, intrinsics)
    x, y, residual = undistort(model, coefficients, xd, yd)
    worst = int(np.argmax(residual))
    if not residual[worst] < 1e-9:
        raise d.error(f'{list(coefficients)}: no ray reaches pixel ({u[worst]:g}, '
                      f'{v[worst]:g}) ({model}: the model folds the image, or the pixel is '
                      '90 deg or more off axis)', 'coefficients')
    r_max = float(np.max(np.hypot(x, y)))
    fold = radial_fold_radius(model, coefficients, r_max * 1.02)
    if fold is not None:
        raise d.error(f'{list(coefficients)} fold the image {math.degrees(math.atan(fold)):.1f} '
                      f'deg off axis ({model}: two rays meet in one pixel)', 'coefficients')
    if math.degrees(math.atan(r_max)) > MAX_OFF_AXIS_DEG:
        raise d.error(f'the image reaches {math.degrees(math.atan(r_max)):.1f} deg off axis; '
                      f'a perspective render reaches at most {MAX_OFF_AXIS_DEG:g}', 'coefficients')
    fx, fy, cx, cy = intrinsics
    pad = (max(0, math.ceil(float(np.max(np.abs(x))) * fx + 1.0 - cx)),
           max(0, math.ceil(float(np.max(np.abs(y))) * fy + 1.0 - cy)))
    return LensDistortion(model=model, coefficients=tuple(coefficients), padding_px=pad)


def parse_vignetting(sec: Section, resolution: tuple[int, int],
                     intrinsics: tuple[float, ...],
                     distortion: LensDistortion | None) -> Vignetting | None:
    """Read a camera's ``vignetting`` (None when absent), checked over its image."""
    if not sec.has('vignetting'):
        sec.raw('vignetting', None, kind='mapping')
        return None
    s = sec.section('vignetting')
    a1, a2, a3 = s.vector('coefficients', 3, (0.0, 0.0, 0.0))
    vignetting = Vignetting(cos4=s.boolean('cos4', False), coefficients=(a1, a2, a3))
    s.finish()
    _, _, x, y = _border(resolution, intrinsics)
    if distortion is not None:
        x, y, _ = undistort(distortion.model, distortion.coefficients, x, y)
    r = np.linspace(0.0, float(np.max(np.hypot(x, y))), 2000)
    factor = vignetting.factor(r)
    if np.any(factor <= 0.0) or np.any(factor > 1.0 + 1e-12):
        bad = int(np.argmin(factor)) if np.min(factor) <= 0.0 else int(np.argmax(factor))
        raise s.error(f'{list(vignetting.coefficients)} scale the light by {factor[bad]:.3g} '
                      f'{math.degrees(math.atan(r[bad])):.1f} deg off axis (must be in (0, 1])',
                      'coefficients')
    return vignetting


def optics_to_dict(distortion: LensDistortion | None, vignetting: Vignetting | None
                   ) -> dict[str, Any]:
    """Return the resolved scenario's ``distortion``/``vignetting`` keys ({} when absent)."""
    out: dict[str, Any] = {}
    if distortion is not None:
        out['distortion'] = {'model': distortion.model,
                             'coefficients': list(distortion.coefficients)}
    if vignetting is not None:
        out['vignetting'] = {'cos4': vignetting.cos4,
                             'coefficients': list(vignetting.coefficients)}
    return out
