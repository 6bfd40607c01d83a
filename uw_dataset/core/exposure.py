# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Auto-exposure of raw linear renders (thesis 5.5.1), raw EXR kept.

Algorithm (documented, deterministic): the exposure gain puts the scene's
log-average luminance at the photographic key value 0.18 (Reinhard et al. 2002),
limited so that the 99.5th-percentile luminance does not exceed 1 (highlights of
the vehicle's own spotlights are kept). The scaled linear RGB is clipped to
[0, 1] and encoded with the sRGB transfer function.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['KEY_VALUE', 'exposure_gain', 'auto_expose', 'srgb_encode', 'srgb8']

KEY_VALUE = 0.18
HIGHLIGHT_PERCENTILE = 99.5
_EPS = 1e-6


def _luminance(rgb: FloatArray) -> FloatArray:
    return np.asarray(0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2],
                      dtype=np.float64)


def exposure_gain(rgb_linear: FloatArray) -> float:
    """Return the gain :func:`auto_expose` applies to linear RGB (H, W, 3)."""
    lum = np.clip(_luminance(np.nan_to_num(rgb_linear)), 0.0, None)
    log_average = float(np.exp(np.mean(np.log(lum + _EPS))))
    gain = KEY_VALUE / max(log_average, _EPS)
    highlight = float(np.percentile(lum, HIGHLIGHT_PERCENTILE))
    if highlight > 0.0:
        gain = min(gain, 1.0 / highlight)
    return gain


def srgb_encode(linear: FloatArray) -> FloatArray:
    """Apply the sRGB transfer function to values in [0, 1]."""
    return np.where(linear <= 0.0031308, 12.92 * linear,
                    1.055 * np.power(np.clip(linear, 0.0031308, None), 1 / 2.4) - 0.055)


def srgb8(linear: FloatArray) -> NDArray[np.uint8]:
    """Return 8-bit sRGB of linear values (NaN as 0, clipped to [0, 1]), undithered."""
    return np.asarray(np.round(srgb_encode(np.clip(np.nan_to_num(linear), 0.0, 1.0)) * 255.0),
                      dtype=np.uint8)


def auto_expose(rgb_linear: FloatArray) -> NDArray[np.uint8]:
    """Return the 8-bit sRGB image (H, W, 3 uint8, RGB order) of a raw linear render."""
    return srgb8(np.nan_to_num(rgb_linear) * exposure_gain(rgb_linear))
