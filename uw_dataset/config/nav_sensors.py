# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Navigation sensors beside the IMU: ``sensors.magnetometer`` and the world's magnetic field.

World frame convention for the field: x east, y north, z up (ENU, REP-103/105). The
default field is the World Magnetic Model WMM2025 at epoch 2025.0 at the thesis's
Trondheim fjord (63.43 N, 10.40 E, 90 m below the surface): strength 52 222 nT,
inclination 74.93 deg (down), declination 4.93 deg (east of north) -- computed with
pygeomag 1.1 (NOAA's WMM2025 coefficients), checked again in test/test_magnetometer.py.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

from uw_dataset.config.reader import Section

__all__ = ['MagneticField', 'MagnetometerConfig', 'DEFAULT_FIELD', 'parse_magnetic_field',
           'parse_magnetometer', 'field_to_dict', 'magnetometer_to_dict']


@dataclasses.dataclass(frozen=True)
class MagneticField:
    """Earth's field: total strength, inclination (positive down), declination (east)."""

    strength_nt: float
    inclination_deg: float
    declination_deg: float

    @property
    def vector_t(self) -> tuple[float, float, float]:
        """The field in the world frame (x east, y north, z up), tesla."""
        f = self.strength_nt * 1e-9
        inc, dec = math.radians(self.inclination_deg), math.radians(self.declination_deg)
        return (f * math.cos(inc) * math.sin(dec), f * math.cos(inc) * math.cos(dec),
                -f * math.sin(inc))


DEFAULT_FIELD = MagneticField(strength_nt=52222.3, inclination_deg=74.929,
                              declination_deg=4.928)


@dataclasses.dataclass(frozen=True)
class MagnetometerConfig:
    """One 3-axis magnetometer (sensor_msgs/MagneticField), Kalibr-style noise.

    Attributes:
        noise_density_t: White noise, T/sqrt(Hz) (discrete sigma = density sqrt(rate)).
        random_walk_t: Bias random walk, T/s/sqrt(Hz).
        hard_iron_t: Constant offset of the vehicle's own magnetism, sensor frame, T.
        resolution_t: Quantisation step (0: none).
    """

    name: str
    rate_hz: float
    mount: Any
    noise_density_t: float
    random_walk_t: float
    hard_iron_t: tuple[float, ...]
    resolution_t: float


def parse_magnetic_field(sec: Section) -> MagneticField:
    """Parse ``environment.magnetic_field`` (the caller reads it only when given)."""
    field = MagneticField(
        strength_nt=sec.number('strength_nt', DEFAULT_FIELD.strength_nt, minimum=0.0,
                               maximum=1e6),
        inclination_deg=sec.number('inclination_deg', DEFAULT_FIELD.inclination_deg,
                                   minimum=-90.0, maximum=90.0),
        declination_deg=sec.number('declination_deg', DEFAULT_FIELD.declination_deg,
                                   minimum=-180.0, maximum=180.0))
    sec.finish()
    return field


def parse_magnetometer(sec: Section, name: str, rate: float, mount: Any) -> MagnetometerConfig:
    """Parse one ``sensors.magnetometer[]`` entry (name, rate and mount read by the caller)."""
    cfg = MagnetometerConfig(
        name=name, rate_hz=rate, mount=mount,
        noise_density_t=sec.number('noise_density_t', 0.0, minimum=0.0),
        random_walk_t=sec.number('random_walk_t', 0.0, minimum=0.0),
        hard_iron_t=sec.vector('hard_iron_t', 3, (0.0, 0.0, 0.0)),
        resolution_t=sec.number('resolution_t', 0.0, minimum=0.0))
    sec.finish()
    return cfg


def field_to_dict(field: MagneticField) -> dict[str, Any]:
    """Return the resolved form of a magnetic field."""
    return dataclasses.asdict(field)


def magnetometer_to_dict(cfg: MagnetometerConfig, mount: dict[str, Any]) -> dict[str, Any]:
    """Return the resolved form of a magnetometer (its mount already as a dict)."""
    return {'name': cfg.name, 'rate_hz': cfg.rate_hz, 'mount': mount,
            'noise_density_t': cfg.noise_density_t, 'random_walk_t': cfg.random_walk_t,
            'hard_iron_t': list(cfg.hard_iron_t), 'resolution_t': cfg.resolution_t}
