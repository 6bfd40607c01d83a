# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""A CMOS colour sensor behind the rendered light: RGGB Bayer RAW, noise, ADC, auto-exposure.

Per pixel of colour c (RGGB: R at row 0 column 0) and frame k, with the scene-linear
value L_c of the render, exposure t and analog gain g (config/camera_sensor.py):

    signal electrons   s = L_c sensitivity t eta (1 + prnu a)          a ~ N(0, 1), fixed
    dark electrons     d = max(0, dark_current + dsnu b) t             b ~ N(0, 1), fixed
    collected          n = min(Poisson(s + d), full_well)
    read               n + N(0, read_noise^2)
    code (DN)          clip(round(K (n + read) + black_level), 0, 2^bits - 1)

with the conversion gain K = g (2^bits - 1) / full_well and eta the shutter curve's mean
opening (1 for a box). The fixed patterns a, b are drawn
from (seed, vehicle, camera) alone; the temporal noise of frame k from (seed, vehicle,
camera, k): the same frame is the same bytes in any run, order or shard. Hence the photon
transfer curve: var(DN) = K (mean DN - black) + K^2 read_noise^2 + 1/12.

The 8-bit image is OpenCV's bilinear demosaicing of the RAW, (DN - black) / (white -
black) clipped to [0, 1], sRGB-encoded (no white balance: the render's RGB is the
sensor's).

Auto-exposure (closed loop, :class:`AutoExposure`): frame k is exposed with the settings
chosen after frame k - 1. The level m of a frame is its mean (DN - black) / (white -
black) over all pixels. The next exposure product E = t g is E (target / m)^(1/2)
(half the correction per frame: no oscillation on a sudden change), limited to
[min_exposure_s gain, exposure_s max_gain]; the time is raised first (up to the camera's
exposure_s) and the gain only beyond it, and lowered in the reverse order. Frame 0 has the
longest exposure at the configured gain.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.camera_sensor import SensorNoise
from uw_dataset.core.exposure import srgb8
from uw_dataset.core.noise import sensor_rng

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['BAYER_PATTERN', 'SensorSettings', 'CameraSensor', 'AutoExposure', 'bayer_mosaic',
           'demosaic_8bit', 'raw_level']

BAYER_PATTERN = 'rggb'
FIXED_PATTERN_STREAM = 37           # sensor_rng sub-streams (camera_timing uses 31)
TEMPORAL_STREAM = 38


@dataclasses.dataclass(frozen=True)
class SensorSettings:
    """What one frame was exposed with."""

    exposure_s: float
    gain: float


def bayer_mosaic(rgb: FloatArray) -> FloatArray:
    """Return the (H, W) RGGB sample of an (H, W, 3) RGB image (R at row 0, column 0)."""
    mosaic = rgb[:, :, 1].copy()
    mosaic[0::2, 0::2] = rgb[0::2, 0::2, 0]
    mosaic[1::2, 1::2] = rgb[1::2, 1::2, 2]
    return mosaic


def raw_level(raw: NDArray[np.uint16], noise: SensorNoise) -> float:
    """Return the mean of (DN - black) / (white - black): auto-exposure's measure."""
    span = noise.white_level_dn - noise.black_level_dn
    return float(np.mean(raw, dtype=np.float64) - noise.black_level_dn) / span


def demosaic_8bit(raw: NDArray[np.uint16], noise: SensorNoise) -> NDArray[np.uint8]:
    """Return the 8-bit sRGB RGB image (H, W, 3) of an RGGB RAW (uint16 DN)."""
    import cv2
    rgb = cv2.cvtColor(raw, cv2.COLOR_BayerBG2RGB)       # OpenCV names RGGB 'BG'
    span = noise.white_level_dn - noise.black_level_dn
    return srgb8((rgb.astype(np.float64) - noise.black_level_dn) / span)


class CameraSensor:
    """The sensor of one camera: its fixed pattern, and each frame's RAW (see module).

    ``exposure_s`` is the camera's integration time (with auto-exposure, the longest);
    ``shutter_efficiency`` the mean opening of its shutter curve (the light it lets in).
    """

    def __init__(self, noise: SensorNoise, exposure_s: float, seed: int, vehicle_id: str,
                 camera: str, shutter_efficiency: float = 1.0) -> None:
        self.noise = noise
        self.exposure_s = exposure_s
        self.shutter_efficiency = shutter_efficiency
        self._key = (seed, vehicle_id, camera)
        self._fixed: tuple[FloatArray, FloatArray] | None = None

    def fixed_pattern(self, shape: tuple[int, int]) -> tuple[FloatArray, FloatArray]:
        """Return the per-pixel gain (1 + prnu a) and dark current (e-/s) maps."""
        if self._fixed is None or self._fixed[0].shape != shape:
            n = self.noise
            fixed = sensor_rng(*self._key, FIXED_PATTERN_STREAM)
            gain = 1.0 + n.prnu * fixed.standard_normal(shape)
            dark = np.maximum(n.dark_current_e_s + n.dsnu_e_s * fixed.standard_normal(shape),
                              0.0)
            self._fixed = (gain, dark)
        return self._fixed

    def expose(self, rgb_linear: FloatArray, index: int, settings: SensorSettings
               ) -> NDArray[np.uint16]:
        """Return frame ``index``'s RAW (H, W uint16 DN) of a scene-linear RGB render."""
        n = self.noise
        light = np.clip(np.nan_to_num(bayer_mosaic(rgb_linear).astype(np.float64)), 0.0, None)
        gain_map, dark_e_s = self.fixed_pattern((light.shape[0], light.shape[1]))
        signal_e_s = light * n.sensitivity_e_per_s * self.shutter_efficiency * gain_map
        mean_e = (signal_e_s + dark_e_s) * settings.exposure_s
        rng = sensor_rng(*self._key, TEMPORAL_STREAM, index)
        electrons = np.minimum(rng.poisson(mean_e), n.full_well_e)
        electrons = electrons + n.read_noise_e * rng.standard_normal(mean_e.shape)
        dn = np.round(n.conversion_gain_dn_per_e(settings.gain) * electrons + n.black_level_dn)
        return np.asarray(np.clip(dn, 0, n.white_level_dn), dtype=np.uint16)


class AutoExposure:
    """Closed-loop exposure and gain from the previous frame's level (see module)."""

    SPEED = 0.5                     # the fraction of the (log) correction applied per frame

    def __init__(self, noise: SensorNoise, exposure_s: float) -> None:
        self.noise = noise
        self.max_exposure_s = exposure_s
        self.settings = SensorSettings(exposure_s, noise.gain)

    def update(self, level: float) -> SensorSettings:
        """Take the level of the frame just exposed; return the next frame's settings."""
        n = self.noise
        if not n.auto_exposure:
            return self.settings
        product = self.settings.exposure_s * self.settings.gain
        ratio = n.target_level / max(level, 1.0 / n.white_level_dn)
        wanted = float(np.clip(product * ratio ** self.SPEED, n.min_exposure_s * n.gain,
                               self.max_exposure_s * n.max_gain))
        exposure = float(np.clip(wanted / n.gain, n.min_exposure_s, self.max_exposure_s))
        gain = float(np.clip(wanted / exposure, n.gain, n.max_gain))
        self.settings = SensorSettings(exposure, gain)
        return self.settings
