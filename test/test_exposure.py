# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Auto-exposure of raw renders (thesis 5.5.1)."""
from __future__ import annotations

import numpy as np

from uw_dataset.core.exposure import KEY_VALUE, auto_expose, exposure_gain, srgb_encode


def test_dark_underwater_frame_is_brought_to_the_key_value():
    rng = np.random.default_rng(0)
    dark = rng.uniform(0.001, 0.01, (36, 64, 3)) * [0.2, 0.6, 1.0]    # dim and blue
    gain = exposure_gain(dark)
    lum = 0.2126 * dark[..., 0] + 0.7152 * dark[..., 1] + 0.0722 * dark[..., 2]
    assert abs(np.exp(np.mean(np.log(lum * gain + 1e-6))) - KEY_VALUE) < 1e-3
    out = auto_expose(dark)
    assert out.dtype == np.uint8 and out.shape == dark.shape
    assert out.mean() > 50 and out[..., 2].mean() > out[..., 0].mean()   # colour kept


def test_highlights_limit_the_gain():
    frame = np.full((10, 10, 3), 0.01)
    frame[:2, :2] = 4.0                     # a spotlight hot spot, 4 % of the pixels
    gain = exposure_gain(frame)
    assert gain <= 1.0 / 4.0 + 1e-12
    assert auto_expose(frame)[0, 0].tolist() == [255, 255, 255]


def test_srgb_encoding_reference_points():
    np.testing.assert_allclose(srgb_encode(np.array([0.0, 0.0031308, 0.18, 1.0])),
                               [0.0, 0.04045, 0.4613561, 1.0], atol=1e-5)
