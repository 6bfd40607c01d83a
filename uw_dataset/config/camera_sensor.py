# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Per-camera image sensor: photon and read noise, fixed pattern, gain, ADC, auto-exposure.

A camera's ``noise`` mapping (absent: no sensor model, the outputs of before) turns the
rendered scene-linear light into what a CMOS colour sensor delivers (core/camera_sensor.py):

* ``sensitivity_e_per_s`` (2e6): electrons a pixel collects per second of exposure from
  the scene-linear value 1 (the radiometric scale between the render and the sensor);
* ``full_well_e`` (10000), ``bit_depth`` (12), ``gain`` (1): the ADC spans the full well
  at gain 1, so the conversion gain is gain (2^bit_depth - 1) / full_well_e DN per electron;
* ``read_noise_e`` (3), ``dark_current_e_s`` (20): read noise (normal, electrons) and the
  mean dark current;
* ``prnu`` (0.01), ``dsnu_e_s`` (5): fixed per-pixel gain (relative standard deviation)
  and dark-current (standard deviation, e-/s) non-uniformities;
* ``black_level_dn`` (64): the offset every pixel reads in the dark;
* ``auto_exposure`` (false), ``target_level`` (0.18), ``max_gain`` (16),
  ``min_exposure_s`` (1e-5): closed-loop auto-exposure from the previous frame.

The integration time is the camera's ``exposure_s`` (with auto-exposure: the longest it
may choose), so a camera with ``noise`` must set it.
"""
from __future__ import annotations

import dataclasses
from typing import Any

from uw_dataset.config.reader import Section

__all__ = ['SensorNoise', 'parse_sensor_noise', 'noise_to_dict']


@dataclasses.dataclass(frozen=True)
class SensorNoise:
    """The image sensor of one camera (see the module for the keys)."""

    sensitivity_e_per_s: float = 2e6
    full_well_e: float = 10000.0
    bit_depth: int = 12
    gain: float = 1.0
    read_noise_e: float = 3.0
    dark_current_e_s: float = 20.0
    prnu: float = 0.01
    dsnu_e_s: float = 5.0
    black_level_dn: int = 64
    auto_exposure: bool = False
    target_level: float = 0.18
    max_gain: float = 16.0
    min_exposure_s: float = 1e-5

    @property
    def white_level_dn(self) -> int:
        """Return the largest code of the ADC."""
        return 2 ** self.bit_depth - 1

    def conversion_gain_dn_per_e(self, gain: float | None = None) -> float:
        """Return DN per electron at analog ``gain`` (default: the configured one)."""
        return (self.gain if gain is None else gain) * self.white_level_dn / self.full_well_e


def parse_sensor_noise(sec: Section, exposure_s: float) -> SensorNoise | None:
    """Read a camera's ``noise`` mapping (None when absent); ``exposure_s`` is the camera's."""
    if not sec.has('noise'):
        sec.raw('noise', None, kind='mapping')
        return None
    if exposure_s <= 0.0:
        raise sec.error("needs the camera's exposure_s > 0 (the integration time)", 'noise')
    n = sec.section('noise')
    d = SensorNoise()
    bits = n.integer('bit_depth', d.bit_depth, minimum=8, maximum=16)
    gain = n.number('gain', d.gain, minimum=1.0)
    black = n.integer('black_level_dn', d.black_level_dn, minimum=0)
    if black >= 2 ** (bits - 1):
        raise n.error(f'{black} DN is not below half the {bits}-bit range', 'black_level_dn')
    noise = SensorNoise(
        sensitivity_e_per_s=n.number('sensitivity_e_per_s', d.sensitivity_e_per_s,
                                     exclusive_minimum=0.0),
        full_well_e=n.number('full_well_e', d.full_well_e, minimum=1.0),
        bit_depth=bits, gain=gain,
        read_noise_e=n.number('read_noise_e', d.read_noise_e, minimum=0.0),
        dark_current_e_s=n.number('dark_current_e_s', d.dark_current_e_s, minimum=0.0),
        prnu=n.number('prnu', d.prnu, minimum=0.0, maximum=0.5),
        dsnu_e_s=n.number('dsnu_e_s', d.dsnu_e_s, minimum=0.0),
        black_level_dn=black,
        auto_exposure=n.boolean('auto_exposure', d.auto_exposure),
        target_level=n.number('target_level', d.target_level, exclusive_minimum=0.0,
                              maximum=0.9),
        max_gain=n.number('max_gain', d.max_gain, minimum=1.0),
        min_exposure_s=n.number('min_exposure_s', d.min_exposure_s, exclusive_minimum=0.0))
    if noise.max_gain < gain:
        raise n.error(f'{noise.max_gain:g} is below gain {gain:g}', 'max_gain')
    if noise.min_exposure_s > exposure_s:
        raise n.error(f"{noise.min_exposure_s:g} s is longer than the camera's exposure_s "
                      f'{exposure_s:g} s', 'min_exposure_s')
    n.finish()
    return noise


def noise_to_dict(noise: SensorNoise | None) -> dict[str, Any]:
    """Return ``{'noise': {...}}`` for the resolved scenario ({} without a sensor model)."""
    return {} if noise is None else {'noise': dataclasses.asdict(noise)}
