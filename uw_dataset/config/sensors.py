# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Sensor and environment sections of the scenario file.

Frames (docs/design.md, section 4): every sensor hangs off ``base_link`` (REP-103: x
forward, y left, z up) through a mount, the pose of the sensor frame in
base_link. For a camera the sensor frame is its optical frame (z forward, x
right, y down), as in EuRoC's ``T_BS``. The thesis's vehicle frame (z forward,
x right, y down) is base_link rotated by the matrix with columns
[[0, 0, 1], [-1, 0, 0], [0, -1, 0]]; its sensors can be configured by
composing their mounts with it.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from uw_dataset.config.camera_optics import (LensDistortion, Vignetting, optics_to_dict,
                                             parse_distortion, parse_vignetting)
from uw_dataset.config.camera_port import Port, parse_port, port_to_dict
from uw_dataset.config.camera_sensor import SensorNoise, noise_to_dict, parse_sensor_noise
from uw_dataset.config.camera_timing import CameraTiming, parse_camera_timing, timing_to_dict
from uw_dataset.config.nav_sensors import (DEFAULT_FIELD, LOOKING_DOWN, SONAR_TILT,
                                           AltimeterConfig, DvlConfig, MagneticField,
                                           MagnetometerConfig, SonarConfig, altimeter_to_dict,
                                           dvl_to_dict, field_to_dict, magnetometer_to_dict,
                                           parse_altimeter, parse_dvl, parse_magnetic_field,
                                           parse_magnetometer, parse_sonar, sonar_to_dict)
from uw_dataset.config.presets import CAMERA_PRESETS, IMU_NOISE_PRESETS
from uw_dataset.config.reader import Section
from uw_dataset.base.naming import ALPHABET, CAMERA_TYPES
from uw_dataset.base.rotations import euler_xyz_matrix, quaternion_wxyz_matrix
from uw_dataset.base.timebase import divides
from uw_dataset.errors import ConfigError

__all__ = ['Mount', 'ImuNoise', 'ImuConfig', 'PressureConfig', 'CameraConfig', 'SensorsConfig',
           'EnvironmentConfig', 'LightConfig', 'CAMERA_TYPES', 'parse_sensors', 'light_beam',
           'parse_environment',
           'sensors_to_dict', 'environment_to_dict', 'FRONT_OPTICAL', 'IDENTITY_MOUNT',
           'GRAVITY_M_S2', 'WATER_DENSITY_KG_M3', 'ATMOSPHERE_PA']

# the environment's defaults (section ``environment``)
GRAVITY_M_S2 = 9.81
WATER_DENSITY_KG_M3 = 1025.0
ATMOSPHERE_PA = 101325.0
# Optical frame of a camera looking along base_link +x (columns: optical axes in base_link).
FRONT_OPTICAL = ((0.0, 0.0, 1.0), (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0))
_ROTATION_TOLERANCE = 1e-9
_IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


@dataclasses.dataclass(frozen=True)
class Mount:
    """Pose of a sensor frame in base_link: p_B = R p_S + t."""

    translation_m: tuple[float, ...]
    rotation: tuple[tuple[float, ...], ...]

    @property
    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous transform T_BS."""
        out = np.eye(4)
        out[:3, :3] = np.array(self.rotation)
        out[:3, 3] = self.translation_m
        return out


@dataclasses.dataclass(frozen=True)
class ImuNoise:
    """Kalibr continuous-time noise parameters (per axis)."""

    profile: str
    gyroscope_noise_density: float      # rad / s / sqrt(Hz)
    gyroscope_random_walk: float        # rad / s^2 / sqrt(Hz)
    accelerometer_noise_density: float  # m / s^2 / sqrt(Hz)
    accelerometer_random_walk: float    # m / s^3 / sqrt(Hz)


@dataclasses.dataclass(frozen=True)
class ImuConfig:
    """One IMU: mount, rate, noise, resolution and initial biases."""

    name: str
    rate_hz: float
    mount: Mount
    noise: ImuNoise
    gyroscope_resolution_rad_s: float
    accelerometer_resolution_m_s2: float
    initial_gyroscope_bias_rad_s: tuple[float, ...]
    initial_accelerometer_bias_m_s2: tuple[float, ...]


@dataclasses.dataclass(frozen=True)
class PressureConfig:
    """One pressure sensor (depth gauge)."""

    name: str
    rate_hz: float
    mount: Mount
    noise_pa: float
    resolution_pa: float


def pinhole_intrinsics(lens_mm: float, sensor_width_mm: float, resolution: tuple[int, int]
                       ) -> tuple[float, float, float, float]:
    """Return [fu, fv, cu, cv] of Blender's horizontal sensor fit (see CameraConfig)."""
    width, height = resolution
    focal = lens_mm / sensor_width_mm * width
    return (focal, focal, (width - 1) / 2.0, (height - 1) / 2.0)


@dataclasses.dataclass(frozen=True)
class CameraConfig:
    """A pinhole camera with square pixels and the principal point at the centre.

    Intrinsics follow from the lens and sensor width with Blender's horizontal
    sensor fit: f = lens_mm / sensor_width_mm * width_px; (cu, cv) is the image
    centre in OpenCV's convention (pixel centres at integer coordinates):
    ((width - 1) / 2, (height - 1) / 2).
    """

    name: str
    type: str
    number: str
    preset: str
    rate_hz: float
    resolution: tuple[int, int]
    lens_mm: float
    sensor_width_mm: float
    f_stop: float
    focus_distance_m: float
    mount: Mount
    timing: CameraTiming = CameraTiming()
    noise: SensorNoise | None = None
    distortion: LensDistortion | None = None
    vignetting: Vignetting | None = None
    port: Port | None = None

    @property
    def intrinsics(self) -> tuple[float, ...]:
        """[fu, fv, cu, cv] in pixels."""
        return pinhole_intrinsics(self.lens_mm, self.sensor_width_mm, self.resolution)

    @property
    def lens_model(self) -> tuple[str, tuple[float, ...]]:
        """Return the distortion model (Kalibr's name) and its four coefficients."""
        if self.distortion is None:
            return 'radtan', (0.0, 0.0, 0.0, 0.0)
        return self.distortion.model, self.distortion.coefficients

    @property
    def render_resolution(self) -> tuple[int, int]:
        """Return the rendered image's size: the image's, padded for a distortion model."""
        pad = self.distortion.padding_px if self.distortion is not None else (0, 0)
        return (self.resolution[0] + 2 * pad[0], self.resolution[1] + 2 * pad[1])

    @property
    def render_sensor_width_mm(self) -> float:
        """Return the rendered sensor's width: the same focal length in pixels, wider."""
        if self.render_resolution == self.resolution:
            return self.sensor_width_mm
        return self.sensor_width_mm * self.render_resolution[0] / self.resolution[0]

    @property
    def camera_matrix(self) -> np.ndarray:
        """The 3x3 K matrix."""
        fu, fv, cu, cv = self.intrinsics
        return np.array([[fu, 0.0, cu], [0.0, fv, cv], [0.0, 0.0, 1.0]])


@dataclasses.dataclass(frozen=True)
class LightConfig:
    """A spotlight on the vehicle; its mount frame shines along +z (like an optical frame)."""

    name: str
    power_w: float
    spot_angle_rad: float
    blend: float
    radius_m: float
    color: tuple[float, ...]
    mount: Mount
    beam_angle_deg: float | None = None     # a data sheet's beam angle (render/lamp_beam.py)


@dataclasses.dataclass(frozen=True)
class SensorsConfig:
    """All sensors of one vehicle; imus[0] is the body frame B of the ground truth."""

    imus: tuple[ImuConfig, ...]
    pressures: tuple[PressureConfig, ...]
    cameras: tuple[CameraConfig, ...]
    lights: tuple[LightConfig, ...] = ()
    magnetometers: tuple[MagnetometerConfig, ...] = ()
    dvls: tuple[DvlConfig, ...] = ()
    altimeters: tuple[AltimeterConfig, ...] = ()
    sonars: tuple[SonarConfig, ...] = ()

    @property
    def non_camera(self) -> tuple[Any, ...]:
        """Every sampled sensor but the cameras (IMUs first; lamps are not sensors)."""
        return (self.imus + self.pressures + self.magnetometers + self.dvls + self.altimeters
                + self.sonars)


@dataclasses.dataclass(frozen=True)
class EnvironmentConfig:
    """Gravity and water: g along world -z; depth = depth_offset_m - z (positive down)."""

    gravity_m_s2: float
    water_density_kg_m3: float
    atmosphere_pa: float
    depth_offset_m: float
    current_m_s: tuple[float, ...] = (0.0, 0.0, 0.0)
    magnetic_field: MagneticField | None = None      # None: DEFAULT_FIELD (not dumped)
    current_field: CurrentField | None = None        # seeded modes on top of current_m_s

    @property
    def field(self) -> MagneticField:
        """The magnetic field in force (the scenario's, else WMM2025 at Trondheim)."""
        return self.magnetic_field or DEFAULT_FIELD


IDENTITY_MOUNT = Mount(translation_m=(0.0, 0.0, 0.0), rotation=_IDENTITY)


def _rotation_from(sec: Section, key: str, default: Any) -> tuple[tuple[float, ...], ...]:
    raw = sec.raw(key, None, kind='mapping')
    where = sec.field(key)
    if raw is None:
        return default
    sub = Section(raw, where, sec.source)
    given = [k for k in ('matrix', 'rpy_rad', 'quaternion_wxyz') if sub.has(k)]
    if len(given) != 1:
        raise ConfigError(f'{sec.source}: {where}: give exactly one of matrix, rpy_rad, '
                          'quaternion_wxyz')
    if given[0] == 'rpy_rad':
        roll, pitch, yaw = sub.vector('rpy_rad', 3)
        matrix = euler_xyz_matrix(np.array([roll, pitch, yaw]))
    elif given[0] == 'quaternion_wxyz':
        quat = np.array(sub.vector('quaternion_wxyz', 4))
        norm = float(np.linalg.norm(quat))
        if abs(norm - 1.0) > 1e-6:
            raise ConfigError(f'{sec.source}: {where}.quaternion_wxyz: not a unit quaternion '
                              f'(norm {norm:.9g})')
        matrix = quaternion_wxyz_matrix(quat / norm)
    else:
        rows = sub.raw('matrix', kind='matrix')
        if not isinstance(rows, list) or len(rows) != 3:
            raise ConfigError(f'{sec.source}: {where}.matrix: expected 3 rows of 3 numbers')
        matrix = np.array([sub.check_vector(r, f'{where}.matrix[{i}]', 3)
                           for i, r in enumerate(rows)])
        error = float(np.max(np.abs(matrix.T @ matrix - np.eye(3))))
        det = float(np.linalg.det(matrix))
        if error > _ROTATION_TOLERANCE or det < 0.0:
            raise ConfigError(f'{sec.source}: {where}.matrix: not a rotation (|R^T R - I| = '
                              f'{error:.3g}, det = {det:.6g}); use rpy_rad or quaternion_wxyz '
                              'for rounded values')
    sub.finish()
    return tuple(tuple(float(v) for v in row) for row in matrix)


def _parse_mount(sec: Section, default_t: tuple[float, ...],
                 default_r: tuple[tuple[float, ...], ...]) -> Mount:
    mount = sec.section('mount')
    translation = mount.vector('translation_m', 3, default_t)
    rotation = _rotation_from(mount, 'rotation', default_r)
    mount.finish()
    return Mount(translation_m=translation, rotation=rotation)


MAX_RESOLUTION_PX = 16384          # a side (16K); docs/reliability.md


def _rate(sec: Section, default: float, sim_hz: int) -> float:
    rate = sec.number('rate_hz', default, exclusive_minimum=0.0)
    if not divides(rate, sim_hz):
        raise sec.error(f'sim_hz ({sim_hz}) must be an integer multiple of rate_hz ({rate:g})',
                        'rate_hz')
    return rate


def _name(sec: Section, default: str, names: set[str]) -> str:
    name = sec.string('name', default)
    if not name or not all(c.isalnum() or c == '_' for c in name):
        raise sec.error(f'must be letters, digits or _, got {name!r}', 'name')
    if name in names:
        raise sec.error(f'duplicate sensor name {name!r}', 'name')
    names.add(name)
    return name


def _parse_noise(sec: Section) -> ImuNoise:
    raw = sec.raw('noise', 'adis16448', kind='string')
    where = sec.field('noise')
    if isinstance(raw, str):
        if raw not in IMU_NOISE_PRESETS:
            raise ConfigError(f'{sec.source}: {where}: unknown noise profile {raw!r} (known: '
                              f'{", ".join(IMU_NOISE_PRESETS)})')
        return ImuNoise(profile=raw, **IMU_NOISE_PRESETS[raw])
    sub = Section(raw, where, sec.source)
    profile = sub.string('profile', 'none', choices=tuple(IMU_NOISE_PRESETS))
    base = IMU_NOISE_PRESETS[profile]
    values = {k: sub.number(k, base[k], minimum=0.0) for k in base}
    sub.finish()
    return ImuNoise(profile=profile, **values)


def _parse_imu(sec: Section, index: int, rates: Any, names: set[str]) -> ImuConfig:
    name = _name(sec, f'imu{index}', names)
    rate = _rate(sec, rates.imu_hz, rates.sim_hz)
    mount = _parse_mount(sec, (0.0, 0.0, 0.0), _IDENTITY)
    noise = _parse_noise(sec)
    res = sec.section('resolution')
    gyro_res = res.number('gyroscope_rad_s', 0.0, minimum=0.0)
    acc_res = res.number('accelerometer_m_s2', 0.0, minimum=0.0)
    res.finish()
    bias = sec.section('initial_bias')
    gyro_bias = bias.vector('gyroscope_rad_s', 3, (0.0, 0.0, 0.0))
    acc_bias = bias.vector('accelerometer_m_s2', 3, (0.0, 0.0, 0.0))
    bias.finish()
    sec.finish()
    return ImuConfig(name=name, rate_hz=rate, mount=mount, noise=noise,
                     gyroscope_resolution_rad_s=gyro_res,
                     accelerometer_resolution_m_s2=acc_res,
                     initial_gyroscope_bias_rad_s=gyro_bias,
                     initial_accelerometer_bias_m_s2=acc_bias)


def _parse_pressure(sec: Section, index: int, rates: Any, names: set[str]) -> PressureConfig:
    name = _name(sec, f'pressure{index}', names)
    rate = _rate(sec, rates.imu_hz, rates.sim_hz)
    mount = _parse_mount(sec, (0.0, 0.0, 0.0), _IDENTITY)
    noise = sec.number('noise_pa', 0.0, minimum=0.0)
    resolution = sec.number('resolution_pa', 0.0, minimum=0.0)
    sec.finish()
    return PressureConfig(name=name, rate_hz=rate, mount=mount, noise_pa=noise,
                          resolution_pa=resolution)


def _parse_camera(sec: Section, index: int, rates: Any, names: set[str],
                  slots: set[tuple[str, str]]) -> CameraConfig:
    name = _name(sec, f'cam{index}', names)
    cam_type = sec.string('type', 'M')
    if cam_type not in CAMERA_TYPES:
        raise sec.error(f'unknown camera type {cam_type!r} (known: '
                        + ', '.join(f'{k} = {v}' for k, v in CAMERA_TYPES.items()) + ')', 'type')
    number = sec.raw('number', 0, kind='identifier')
    number = str(number) if isinstance(number, int) and not isinstance(number, bool) else number
    if not isinstance(number, str) or len(number) != 1 or number not in ALPHABET:
        raise sec.error(f'must be one character of [0-9a-zA-Z], got {number!r}', 'number')
    if (cam_type, number) in slots:
        raise sec.error(f'a camera {cam_type}{number} already exists on this vehicle', 'number')
    slots.add((cam_type, number))
    preset_name = sec.string('preset', 'eely500', choices=tuple(CAMERA_PRESETS))
    preset = CAMERA_PRESETS[preset_name]
    rate = _rate(sec, rates.camera_hz, rates.sim_hz)
    resolution = sec.vector('resolution', 2, preset['resolution'], exclusive_minimum=0.0)
    if any(v != int(v) for v in resolution):
        raise sec.error(f'must be whole pixels, got {list(resolution)}', 'resolution')
    if max(resolution) > MAX_RESOLUTION_PX:
        raise sec.error(f'at most {MAX_RESOLUTION_PX} pixels a side, got {list(resolution)}',
                        'resolution')
    lens = sec.number('lens_mm', preset['lens_mm'], exclusive_minimum=0.0)
    sensor_width = sec.number('sensor_width_mm', preset['sensor_width_mm'],
                              exclusive_minimum=0.0)
    f_stop = sec.number('f_stop', preset['f_stop'], exclusive_minimum=0.0)
    focus = sec.number('focus_distance_m', preset['focus_distance_m'], exclusive_minimum=0.0)
    mount = _parse_mount(sec, (0.3, 0.0, 0.0), FRONT_OPTICAL)
    timing = parse_camera_timing(sec, rate)
    noise = parse_sensor_noise(sec, timing.exposure_s)
    size = (int(resolution[0]), int(resolution[1]))
    intrinsics = pinhole_intrinsics(lens, sensor_width, size)
    distortion = parse_distortion(sec, size, intrinsics)
    vignetting = parse_vignetting(sec, size, intrinsics, distortion)
    port = parse_port(sec)
    if distortion is not None and timing.readout_s > 0.0:
        raise sec.error('a rolling shutter (readout_s) with a distortion model is not '
                        'supported (the render\'s rows are not the image\'s)', 'distortion')
    sec.finish()
    return CameraConfig(name=name, type=cam_type, number=number, preset=preset_name,
                        rate_hz=rate, resolution=(int(resolution[0]), int(resolution[1])),
                        lens_mm=lens, sensor_width_mm=sensor_width, f_stop=f_stop,
                        focus_distance_m=focus, mount=mount, timing=timing, noise=noise,
                        distortion=distortion, vignetting=vignetting, port=port)


# Default lamps: a pair beside the front camera, 0.25 m to either side, aimed forward.
_DEFAULT_LIGHTS = ({'name': 'light0', 'mount': {'translation_m': [0.3, 0.25, 0.0]}},
                   {'name': 'light1', 'mount': {'translation_m': [0.3, -0.25, 0.0]}})


def _parse_light(sec: Section, index: int, names: set[str]) -> LightConfig:
    name = _name(sec, f'light{index}', names)
    beam = sec.number('beam_angle_deg', None, exclusive_minimum=0.0, maximum=179.0) \
        if sec.has('beam_angle_deg') else None
    if beam is not None:
        for key in ('spot_angle_rad', 'blend'):
            if sec.has(key):
                raise sec.error('give beam_angle_deg (a smooth profile) or spot_angle_rad '
                                'and blend (a cone), not both', key)
    light = LightConfig(
        name=name, power_w=sec.number('power_w', 150.0, minimum=0.0),
        spot_angle_rad=math.pi if beam is not None else sec.number(
            'spot_angle_rad', 1.2, exclusive_minimum=0.0, maximum=math.pi),
        blend=0.0 if beam is not None else sec.number('blend', 0.5, minimum=0.0,
                                                      maximum=1.0),
        radius_m=sec.number('radius_m', 0.05, minimum=0.0),
        color=sec.vector('color', 3, (1.0, 1.0, 1.0), minimum=0.0),
        mount=_parse_mount(sec, (0.3, 0.0, 0.0), FRONT_OPTICAL), beam_angle_deg=beam)
    sec.finish()
    return light


def _items(sec: Section, key: str, default_count: int) -> list[Section]:
    raw = sec.raw(key, None, kind='list')
    if raw is None:
        return [Section({}, f'{sec.field(key)}[{i}]', sec.source) for i in range(default_count)]
    if not isinstance(raw, list):
        raise sec.error(f'expected a list, got {raw!r}', key)
    return [Section(item, f'{sec.field(key)}[{i}]', sec.source) for i, item in enumerate(raw)]


def parse_sensors(sec: Section, rates: Any) -> SensorsConfig:
    """Parse ``sensors:``; absent lists default to one imu0, pressure0 and cam0."""
    names: set[str] = set()
    imus = tuple(_parse_imu(s, i, rates, names) for i, s in enumerate(_items(sec, 'imu', 1)))
    if not imus:
        raise sec.error('needs at least one IMU (imu0 is the ground-truth body frame)', 'imu')
    pressures = tuple(_parse_pressure(s, i, rates, names)
                      for i, s in enumerate(_items(sec, 'pressure', 1)))
    slots: set[tuple[str, str]] = set()
    cameras = tuple(_parse_camera(s, i, rates, names, slots)
                    for i, s in enumerate(_items(sec, 'cameras', 1)))
    if sec.raw('lights', None, kind='list') is None:
        light_secs = [Section(d, f'{sec.field("lights")}[{i}]', sec.source)
                      for i, d in enumerate(_DEFAULT_LIGHTS)]
    else:
        light_secs = _items(sec, 'lights', 0)
    lights = tuple(_parse_light(s, i, names) for i, s in enumerate(light_secs))
    mags = tuple(parse_magnetometer(s, _name(s, f'mag{i}', names),
                                    _rate(s, rates.imu_hz, rates.sim_hz),
                                    _parse_mount(s, (0.0, 0.0, 0.0), _IDENTITY))
                 for i, s in enumerate(_items(sec, 'magnetometer', 0)))
    dvls = tuple(parse_dvl(s, _name(s, f'dvl{i}', names), _rate(s, 5.0, rates.sim_hz),
                           _parse_mount(s, (0.0, 0.0, 0.0), LOOKING_DOWN))
                 for i, s in enumerate(_items(sec, 'dvl', 0)))
    alts = tuple(parse_altimeter(s, _name(s, f'alt{i}', names), _rate(s, 10.0, rates.sim_hz),
                                 _parse_mount(s, (0.0, 0.0, 0.0), LOOKING_DOWN))
                 for i, s in enumerate(_items(sec, 'altimeter', 0)))
    sonars = tuple(parse_sonar(s, _name(s, f'sonar{i}', names), _rate(s, 5.0, rates.sim_hz),
                               _parse_mount(s, (0.0, 0.0, 0.0), SONAR_TILT))
                   for i, s in enumerate(_items(sec, 'sonar', 0)))
    sec.finish()
    return SensorsConfig(imus=imus, pressures=pressures, cameras=cameras, lights=lights,
                         magnetometers=mags, dvls=dvls, altimeters=alts, sonars=sonars)


@dataclasses.dataclass(frozen=True)
class CurrentField:
    """A seeded, slowly varying current: horizontal travelling waves (core/fossen.py)."""

    amplitude_m_s: float
    period_s: float
    wavelength_m: float
    modes: int
    seed: int


def parse_current_field(sec: Section, seed: int) -> CurrentField:
    """Parse ``environment.current_field`` (its seed defaults to the scenario's)."""
    own = sec.optional_seed()
    field = CurrentField(
        amplitude_m_s=sec.number('amplitude_m_s', 0.1, exclusive_minimum=0.0, maximum=10.0),
        period_s=sec.number('period_s', 60.0, exclusive_minimum=0.0),
        wavelength_m=sec.number('wavelength_m', 50.0, exclusive_minimum=0.0),
        modes=sec.integer('modes', 4, minimum=1, maximum=64),
        seed=seed if own is None else own)
    sec.finish()
    return field


def parse_environment(sec: Section, seed: int = 0) -> EnvironmentConfig:
    """Parse ``environment:`` (gravity, water density, atmosphere, depth offset)."""
    env = EnvironmentConfig(
        gravity_m_s2=sec.number('gravity_m_s2', GRAVITY_M_S2, exclusive_minimum=0.0),
        water_density_kg_m3=sec.number('water_density_kg_m3', WATER_DENSITY_KG_M3,
                                       exclusive_minimum=0.0),
        atmosphere_pa=sec.number('atmosphere_pa', ATMOSPHERE_PA, minimum=0.0),
        depth_offset_m=sec.number('depth_offset_m', 0.0),
        current_m_s=sec.vector('current_m_s', 3, (0.0, 0.0, 0.0)),
        magnetic_field=parse_magnetic_field(sec.section('magnetic_field'))
        if sec.has('magnetic_field') else None,
        current_field=parse_current_field(sec.section('current_field'), seed)
        if sec.has('current_field') else None,
    )
    sec.finish()
    return env


def _mount_dict(mount: Mount) -> dict[str, Any]:
    return {'translation_m': list(mount.translation_m),
            'rotation': {'matrix': [list(r) for r in mount.rotation]}}


def light_beam(li: LightConfig) -> dict[str, float]:
    """Return the keys that shape a lamp's beam: its cone, or a data sheet's beam angle."""
    if li.beam_angle_deg is not None:
        return {'beam_angle_deg': li.beam_angle_deg}
    return {'spot_angle_rad': li.spot_angle_rad, 'blend': li.blend}


def _light_dict(li: LightConfig) -> dict[str, Any]:
    return {'name': li.name, 'power_w': li.power_w, **light_beam(li), 'radius_m': li.radius_m,
            'color': list(li.color), 'mount': _mount_dict(li.mount)}


def sensors_to_dict(sensors: SensorsConfig) -> dict[str, Any]:
    """Return the resolved form of a SensorsConfig (loads back to an equal object)."""
    imus = []
    for imu in sensors.imus:
        noise = dataclasses.asdict(imu.noise)
        imus.append({
            'name': imu.name, 'rate_hz': imu.rate_hz, 'mount': _mount_dict(imu.mount),
            'noise': noise,
            'resolution': {'gyroscope_rad_s': imu.gyroscope_resolution_rad_s,
                           'accelerometer_m_s2': imu.accelerometer_resolution_m_s2},
            'initial_bias': {'gyroscope_rad_s': list(imu.initial_gyroscope_bias_rad_s),
                             'accelerometer_m_s2': list(imu.initial_accelerometer_bias_m_s2)},
        })
    pressures = [{'name': p.name, 'rate_hz': p.rate_hz, 'mount': _mount_dict(p.mount),
                  'noise_pa': p.noise_pa, 'resolution_pa': p.resolution_pa}
                 for p in sensors.pressures]
    cameras = [{'name': c.name, 'type': c.type, 'number': c.number, 'preset': c.preset,
                'rate_hz': c.rate_hz, 'resolution': list(c.resolution), 'lens_mm': c.lens_mm,
                'sensor_width_mm': c.sensor_width_mm, 'f_stop': c.f_stop,
                'focus_distance_m': c.focus_distance_m, 'mount': _mount_dict(c.mount),
                **timing_to_dict(c.timing), **noise_to_dict(c.noise),
                **optics_to_dict(c.distortion, c.vignetting), **port_to_dict(c.port)}
               for c in sensors.cameras]
    lights = [_light_dict(li) for li in sensors.lights]
    out = {'imu': imus, 'pressure': pressures, 'cameras': cameras, 'lights': lights}
    if sensors.magnetometers:
        out['magnetometer'] = [magnetometer_to_dict(m, _mount_dict(m.mount))
                               for m in sensors.magnetometers]
    if sensors.dvls:
        out['dvl'] = [dvl_to_dict(d, _mount_dict(d.mount)) for d in sensors.dvls]
    if sensors.altimeters:
        out['altimeter'] = [altimeter_to_dict(a, _mount_dict(a.mount))
                            for a in sensors.altimeters]
    if sensors.sonars:
        out['sonar'] = [sonar_to_dict(s, _mount_dict(s.mount)) for s in sensors.sonars]
    return out


def environment_to_dict(env: EnvironmentConfig) -> dict[str, Any]:
    """Return the resolved form of an EnvironmentConfig (no current: no key, as before)."""
    out = dataclasses.asdict(env)
    if any(env.current_m_s):
        out['current_m_s'] = list(env.current_m_s)
    else:
        del out['current_m_s']
    if env.magnetic_field is None:
        del out['magnetic_field']
    else:
        out['magnetic_field'] = field_to_dict(env.magnetic_field)
    if env.current_field is None:
        del out['current_field']
    return out
