# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The sensor rig a VIO estimator needs, read from a dataset's EuRoC folder.

Everything comes from the ``sensor.yaml`` files (so a folder converted from a bag works
as well as one we simulated): imu0 is the body frame B, each ``camK`` its pose in B
(``T_BS``), its published model (a camera behind a housing port: the underwater best
fit, as calibrating it underwater with Kalibr gives) and its clock offset.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.base.naming import MAV_GLOB, mav_name
from uw_dataset.errors import DatasetError
from uw_dataset.io.euroc import camera_lens
from uw_dataset.io.opencv_yaml import node_matrix, read_opencv_yaml

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['RigImu', 'RigCamera', 'Rig', 'read_rig', 'GRAVITY_M_S2']

GRAVITY_M_S2 = 9.81               # the simulation's gravity (core.sensors)


@dataclass(frozen=True)
class RigImu:
    """imu0: rate and the Kalibr noise model (continuous time)."""

    name: str
    topic: str
    rate_hz: float
    gyroscope_noise_density: float      # rad / s / sqrt(Hz)
    gyroscope_random_walk: float        # rad / s^2 / sqrt(Hz)
    accelerometer_noise_density: float  # m / s^2 / sqrt(Hz)
    accelerometer_random_walk: float    # m / s^3 / sqrt(Hz)


@dataclass(frozen=True)
class RigCamera:
    """One camera as an estimator models it."""

    name: str
    topic: str
    rate_hz: float
    resolution: tuple[int, int]               # width, height in pixels
    intrinsics: tuple[float, ...]             # fu, fv, cu, cv in pixels
    model: str                                # Kalibr's name: radtan or equidistant
    coefficients: tuple[float, ...]           # k1 k2 p1 p2 (radtan) or k1..k4
    T_B_C: FloatArray                         # noqa: N815 - camera pose in B (imu0), 4x4
    time_offset_s: float                      # t_imu = t_cam + offset (Kalibr timeshift)
    underwater_fit: bool                      # the model is a port's best fit


@dataclass(frozen=True)
class Rig:
    """The IMU and cameras of one vehicle."""

    imu: RigImu
    cameras: tuple[RigCamera, ...]


def read_rig(out: Path, vehicle: str = '0') -> Rig:
    """Read vehicle ``vehicle``'s rig from ``OUT/mav<vehicle>`` (or an EuRoC ``mav0``).

    Raises:
        DatasetError: no such folder, no imu0 or camera, or a sensor.yaml without the
            keys an estimator needs (named by file and key).
    """
    out = Path(out)
    mav = out / mav_name(vehicle)
    if not mav.is_dir():
        raise DatasetError(f'{mav}: no such vehicle folder (is {out} a dataset?)')
    several = len([p for p in out.glob(MAV_GLOB) if p.is_dir()]) > 1
    prefix = f'/{mav_name(vehicle)}' if several else ''    # as the bag names its topics
    imu = _imu(mav / 'imu0' / 'sensor.yaml', prefix)
    names = sorted((p.name for p in mav.iterdir()
                    if re.fullmatch(r'cam\d+', p.name) and (p / 'sensor.yaml').is_file()),
                   key=lambda n: int(n[3:]))
    if not names:
        raise DatasetError(f'{mav}: no camera folder (cam0/sensor.yaml)')
    return Rig(imu, tuple(_camera(mav / name / 'sensor.yaml', name, prefix) for name in names))


def _key(doc: dict[str, Any], key: str, path: Path) -> object:
    if key not in doc:
        raise DatasetError(f'{path}: {key}: missing (an estimator needs it)')
    return doc[key]


def _imu(path: Path, prefix: str) -> RigImu:
    doc = read_opencv_yaml(path)
    values = {key: float(_key(doc, key, path)) for key in (  # type: ignore[arg-type]
        'rate_hz', 'gyroscope_noise_density', 'gyroscope_random_walk',
        'accelerometer_noise_density', 'accelerometer_random_walk')}
    return RigImu(name='imu0', topic=f'{prefix}/imu0', **values)


def _camera(path: Path, name: str, prefix: str) -> RigCamera:
    doc = read_opencv_yaml(path)
    underwater = 'underwater_intrinsics' in doc
    if underwater:
        intrinsics = tuple(float(v) for v in doc['underwater_intrinsics'])
        model = 'radtan'
        coefficients = tuple(float(v) for v in
                             _key(doc, 'underwater_distortion_coefficients', path))  # type: ignore
    else:
        intrinsics = tuple(float(v) for v in _key(doc, 'intrinsics', path))  # type: ignore
        model, coefficients = camera_lens(doc, path)
    width, height = (int(v) for v in _key(doc, 'resolution', path))  # type: ignore
    if len(intrinsics) != 4:
        raise DatasetError(f'{path}: intrinsics: expected fu, fv, cu, cv')
    return RigCamera(name=name, topic=f'{prefix}/{name}/image_raw',
                     rate_hz=float(_key(doc, 'rate_hz', path)),  # type: ignore[arg-type]
                     resolution=(width, height), intrinsics=intrinsics, model=model,
                     coefficients=tuple(coefficients), T_B_C=node_matrix(_key(doc, 'T_BS', path)),
                     time_offset_s=float(doc.get('time_offset_s', 0.0)),
                     underwater_fit=underwater)
