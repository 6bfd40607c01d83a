# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Navigation sensors beside the IMU: magnetometer, DVL, altimeter; the magnetic field.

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

import numpy as np

from uw_dataset.config.reader import Section

__all__ = ['MagneticField', 'MagnetometerConfig', 'DEFAULT_FIELD', 'parse_magnetic_field',
           'parse_magnetometer', 'field_to_dict', 'magnetometer_to_dict', 'DvlConfig',
           'AltimeterConfig', 'parse_dvl', 'parse_altimeter', 'dvl_to_dict',
           'altimeter_to_dict', 'LOOKING_DOWN', 'SonarConfig', 'parse_sonar', 'sonar_to_dict',
           'SONAR_TILT', 'DEFAULT_REFLECTIVITY']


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


# -- acoustic: DVL and altimeter ----------------------------------------------------------
# The DVL frame is the one marine_acoustic_msgs/Dvl declares: z along the direction the DVL
# looks, x forward; mounted looking down the default rotation is rpy [pi, 0, 0] (x forward,
# y right, z down). Beam i points at azimuth phi_i about z, beam_angle off it:
# d_i = [sin(a) cos(phi_i), sin(a) sin(phi_i), cos(a)] (Nortek's azimuths by default).
LOOKING_DOWN = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))
NORTEK_AZIMUTHS_DEG = (45.0, -45.0, -135.0, 135.0)


@dataclasses.dataclass(frozen=True)
class DvlConfig:
    """A Doppler velocity log: Janus beams, bottom lock by ray casts, water-track fallback.

    Attributes:
        beam_angle_deg: Angle of every beam off the DVL's z axis.
        beam_azimuths_deg: Azimuth of each of the 4 beams about z.
        min_altitude_m, max_altitude_m: A beam locks on the bottom where its vertical
            range r cos(beam_angle) lies inside; fewer than 3 locked beams: no bottom fix.
        velocity_noise_fraction, velocity_noise_m_s: Per-beam velocity noise sigma =
            fraction |v_beam| + constant.
        range_noise_m: Per-beam range noise sigma.
        water_track: Without a bottom fix, report the velocity relative to the water.
    """

    name: str
    rate_hz: float
    mount: Any
    beam_angle_deg: float
    beam_azimuths_deg: tuple[float, ...]
    min_altitude_m: float
    max_altitude_m: float
    velocity_noise_fraction: float
    velocity_noise_m_s: float
    range_noise_m: float
    water_track: bool

    def beam_directions(self) -> np.ndarray:
        """Return the unit vectors of the beams in the DVL frame, (n, 3)."""
        a = math.radians(self.beam_angle_deg)
        phi = np.radians(np.array(self.beam_azimuths_deg))
        return np.column_stack([np.sin(a) * np.cos(phi), np.sin(a) * np.sin(phi),
                                np.full(phi.shape, np.cos(a))])


@dataclasses.dataclass(frozen=True)
class AltimeterConfig:
    """A single-beam echo sounder along its frame's z axis (sensor_msgs/Range)."""

    name: str
    rate_hz: float
    mount: Any
    min_range_m: float
    max_range_m: float
    noise_m: float
    field_of_view_rad: float


def _limits(sec: Section, what: str, low: float, high: float) -> tuple[float, float]:
    """Read ``min_<what>`` >= 0 and ``max_<what>`` above it."""
    lower = sec.number(f'min_{what}', low, minimum=0.0)
    upper = sec.number(f'max_{what}', high, exclusive_minimum=0.0)
    if upper <= lower:
        raise sec.error(f'max_{what} ({upper:g}) must exceed min_{what} ({lower:g})',
                        f'max_{what}')
    return lower, upper


def parse_dvl(sec: Section, name: str, rate: float, mount: Any) -> DvlConfig:
    """Parse one ``sensors.dvl[]`` entry (name, rate and mount read by the caller)."""
    angle = sec.number('beam_angle_deg', 30.0, exclusive_minimum=0.0)
    if angle >= 90.0:
        raise sec.error(f'must be inside (0, 90) degrees, got {angle:g}', 'beam_angle_deg')
    raw = sec.raw('beam_azimuths_deg', list(NORTEK_AZIMUTHS_DEG), kind='list')
    if not isinstance(raw, list) or len(raw) != 4:
        raise sec.error(f'a Janus DVL has 4 beams (marine_acoustic_msgs/Dvl carries 4), got '
                        f'{raw!r}', 'beam_azimuths_deg')
    azimuths = sec.check_vector(raw, sec.field('beam_azimuths_deg'), len(raw))
    low, high = _limits(sec, 'altitude_m', 0.2, 30.0)
    cfg = DvlConfig(name=name, rate_hz=rate, mount=mount, beam_angle_deg=angle,
                    beam_azimuths_deg=azimuths, min_altitude_m=low, max_altitude_m=high,
                    velocity_noise_fraction=sec.number('velocity_noise_fraction', 0.0,
                                                       minimum=0.0),
                    velocity_noise_m_s=sec.number('velocity_noise_m_s', 0.0, minimum=0.0),
                    range_noise_m=sec.number('range_noise_m', 0.0, minimum=0.0),
                    water_track=sec.boolean('water_track', True))
    sec.finish()
    return cfg


def parse_altimeter(sec: Section, name: str, rate: float, mount: Any) -> AltimeterConfig:
    """Parse one ``sensors.altimeter[]`` entry."""
    low, high = _limits(sec, 'range_m', 0.1, 50.0)
    cfg = AltimeterConfig(name=name, rate_hz=rate, mount=mount, min_range_m=low,
                          max_range_m=high, noise_m=sec.number('noise_m', 0.0, minimum=0.0),
                          field_of_view_rad=sec.number('field_of_view_rad', 0.1,
                                                       exclusive_minimum=0.0))
    sec.finish()
    return cfg


def _resolved(cfg: Any, mount: dict[str, Any], **plain: Any) -> dict[str, Any]:
    """Return the dataclass as a dict with its mount (already a dict) and ``plain`` values."""
    return {**dataclasses.asdict(cfg), 'mount': mount, **plain}


def dvl_to_dict(cfg: DvlConfig, mount: dict[str, Any]) -> dict[str, Any]:
    """Return the resolved form of a DVL."""
    return _resolved(cfg, mount, beam_azimuths_deg=list(cfg.beam_azimuths_deg))


def altimeter_to_dict(cfg: AltimeterConfig, mount: dict[str, Any]) -> dict[str, Any]:
    """Return the resolved form of an altimeter."""
    return _resolved(cfg, mount)


# -- forward-looking imaging sonar -----------------------------------------------------------
# Sonar frame: x along the middle beam, y left, z up (REP-103); the default mount tilts it
# 20 degrees down (rpy [0, 0.349, 0]). Defaults after the Oculus M750d at 750 kHz: a
# 130 x 20 degree fan of 512 beams.
SONAR_TILT = ((0.9396926207859084, 0.0, 0.3420201433256687), (0.0, 1.0, 0.0),
              (-0.3420201433256687, 0.0, 0.9396926207859084))
DEFAULT_REFLECTIVITY = {'terrain': 0.3, 'rock': 0.5, 'boulder': 0.5, 'pillar': 0.5,
                        'arch': 0.5, 'pipe': 0.9, 'bend': 0.9, 'flange': 0.9, 'support': 0.8,
                        'bolt': 0.9, 'marker_platform': 0.7, 'growth': 0.4,
                        'vegetation': 0.1}


@dataclasses.dataclass(frozen=True)
class SonarConfig:
    """A forward-looking multibeam imaging sonar: polar image beams x range bins.

    Attributes:
        elevation_rays: Rays cast per beam across the vertical aperture (the elevation
            ambiguity: every elevation of a beam falls into the same polar pixel).
        attenuation_db_per_m: One-way absorption; intensity falls by 2 a r dB.
        speckle: Multiply each pixel by seeded Rayleigh speckle (mean 1).
        noise_floor: Additive seeded noise, in the units of the normalised intensity.
        reflectivity: Backscatter strength per object kind (objects.csv); others 0.5.
    """

    name: str
    rate_hz: float
    mount: Any
    beams: int
    bins: int
    horizontal_fov_deg: float
    vertical_fov_deg: float
    min_range_m: float
    max_range_m: float
    elevation_rays: int
    attenuation_db_per_m: float
    speckle: bool
    noise_floor: float
    gain: float
    reflectivity: tuple[tuple[str, float], ...]

    @property
    def bin_m(self) -> float:
        """Range bin size."""
        return (self.max_range_m - self.min_range_m) / self.bins

    def beam_azimuths_rad(self) -> np.ndarray:
        """Azimuth of every beam, left (+) to right (-) as ProjectedSonarImage lists them."""
        half = math.radians(self.horizontal_fov_deg) / 2
        return np.linspace(half, -half, self.beams) if self.beams > 1 else np.zeros(1)


def parse_sonar(sec: Section, name: str, rate: float, mount: Any) -> SonarConfig:
    """Parse one ``sensors.sonar[]`` entry."""
    beams = sec.integer('beams', 512, minimum=0, maximum=4096)
    bins = sec.integer('bins', 1000, minimum=0, maximum=8192)
    for key, value in (('beams', beams), ('bins', bins)):
        if value == 0:
            raise sec.error(f'a sonar with zero {key} has no image', key)
    low, high = _limits(sec, 'range_m', 0.5, 20.0)
    fovs = {key: sec.number(key, default, exclusive_minimum=0.0, maximum=180.0)
            for key, default in (('horizontal_fov_deg', 130.0), ('vertical_fov_deg', 20.0))}
    raw = sec.raw('reflectivity', {}, kind='mapping')
    if not isinstance(raw, dict):
        raise sec.error(f'expected a mapping of object kind to strength, got {raw!r}',
                        'reflectivity')
    table = dict(DEFAULT_REFLECTIVITY)
    for kind, value in raw.items():
        table[str(kind)] = sec.check_number(value, f'{sec.field("reflectivity")}.{kind}',
                                            minimum=0.0)
    cfg = SonarConfig(
        name=name, rate_hz=rate, mount=mount, beams=beams, bins=bins,
        horizontal_fov_deg=fovs['horizontal_fov_deg'], vertical_fov_deg=fovs['vertical_fov_deg'],
        min_range_m=low, max_range_m=high,
        elevation_rays=sec.integer('elevation_rays', 24, minimum=1, maximum=512),
        attenuation_db_per_m=sec.number('attenuation_db_per_m', 0.05, minimum=0.0),
        speckle=sec.boolean('speckle', True),
        noise_floor=sec.number('noise_floor', 0.002, minimum=0.0),
        gain=sec.number('gain', 1.0, exclusive_minimum=0.0),
        reflectivity=tuple(sorted(table.items())))
    sec.finish()
    return cfg


def sonar_to_dict(cfg: SonarConfig, mount: dict[str, Any]) -> dict[str, Any]:
    """Return the resolved form of a sonar."""
    return _resolved(cfg, mount, reflectivity=dict(cfg.reflectivity))
