# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""ORB-SLAM3 (v1.0 settings): one file as its ``Monocular-Inertial/EuRoC.yaml``.

``File.version: "1.0"``, the stereo keys of ``src/Settings.cc`` for a pair.

Conventions (src/Settings.cc, src/Tracking.cc): ``IMU.T_b_c1`` is the camera's pose in the
body (IMU) frame (our ``T_BS``); ``Stereo.T_c1_c2`` the second camera's pose in the first;
the IMU noise continuous-time densities and random walks (ORB-SLAM3 multiplies or divides
by sqrt(rate) itself); ``Camera.type`` ``PinHole`` (k1 k2 p1 p2) or ``KannalaBrandt8``
(k1..k4, OpenCV's fisheye). ORB-SLAM3 has no camera-IMU time offset: a dataset with one
gets a warning in the file (shift its image stamps by the offset, or use another stack).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.io.estimators.rig import Rig, RigCamera
from uw_dataset.io.opencv_yaml import OpenCvMatrix, write_opencv_yaml

__all__ = ['write', 'FILES', 'camera_type']

FILES = ('orbslam3.yaml',)


def camera_type(cam: RigCamera) -> str:
    """ORB-SLAM3's ``Camera.type`` of a camera model."""
    return 'KannalaBrandt8' if cam.model == 'equidistant' else 'PinHole'


def _camera(cam: RigCamera, k: int) -> list[tuple[str, Any, str]]:
    fu, fv, cu, cv = cam.intrinsics
    names = ('k1', 'k2', 'k3', 'k4') if cam.model == 'equidistant' else ('k1', 'k2', 'p1', 'p2')
    values = list(zip(('fx', 'fy', 'cx', 'cy'), (fu, fv, cu, cv))) + \
        list(zip(names, cam.coefficients))
    return [(f'Camera{k}.{n}', float(v), '') for n, v in values]


def _fields(rig: Rig, noise_scale: float) -> list[tuple[str, Any, str]]:
    first, imu = rig.cameras[0], rig.imu
    offsets = [c.time_offset_s for c in rig.cameras[:2] if c.time_offset_s]
    note = (f'WARNING - the cameras lag the IMU by {offsets[0]} s, ORB-SLAM3 has no time '
            'offset') if offsets else 'no camera-IMU time offset in this dataset'
    fields: list[tuple[str, Any, str]] = [
        ('File.version', '1.0', note), ('Camera.type', camera_type(first), ''),
        *_camera(first, 1)]
    if len(rig.cameras) > 1:
        second = rig.cameras[1]
        t_c1_c2 = np.linalg.inv(first.T_B_C) @ second.T_B_C
        fields += _camera(second, 2)
        fields += [('Stereo.T_c1_c2', OpenCvMatrix(t_c1_c2, 'f'), 'cam1 pose in cam0'),
                   ('Stereo.ThDepth', 60.0, 'close/far threshold in baselines')]
    fields += [
        ('Camera.width', first.resolution[0], ''), ('Camera.height', first.resolution[1], ''),
        ('Camera.fps', first.rate_hz, ''), ('Camera.RGB', 1, 'our images are rgb8'),
        ('IMU.T_b_c1', OpenCvMatrix(first.T_B_C, 'f'), 'camera pose in the body (imu0) frame'),
        ('IMU.NoiseGyro', imu.gyroscope_noise_density * noise_scale, 'rad / s / sqrt(Hz)'),
        ('IMU.NoiseAcc', imu.accelerometer_noise_density * noise_scale, 'm / s^2 / sqrt(Hz)'),
        ('IMU.GyroWalk', imu.gyroscope_random_walk * noise_scale, 'rad / s^2 / sqrt(Hz)'),
        ('IMU.AccWalk', imu.accelerometer_random_walk * noise_scale, 'm / s^3 / sqrt(Hz)'),
        ('IMU.Frequency', imu.rate_hz, ''),
        ('ORBextractor.nFeatures', 1000, ''), ('ORBextractor.scaleFactor', 1.2, ''),
        ('ORBextractor.nLevels', 8, ''), ('ORBextractor.iniThFAST', 20, ''),
        ('ORBextractor.minThFAST', 7, ''),
        ('Viewer.KeyFrameSize', 0.05, ''), ('Viewer.KeyFrameLineWidth', 1.0, ''),
        ('Viewer.GraphLineWidth', 0.9, ''), ('Viewer.PointSize', 2.0, ''),
        ('Viewer.CameraSize', 0.08, ''), ('Viewer.CameraLineWidth', 3.0, ''),
        ('Viewer.ViewpointX', 0.0, ''), ('Viewer.ViewpointY', -0.7, ''),
        ('Viewer.ViewpointZ', -3.5, ''), ('Viewer.ViewpointF', 500.0, '')]
    return fields


def write(rig: Rig, folder: Path, noise_scale: float = 1.0) -> list[Path]:
    """Write ORB-SLAM3's settings file into ``folder``; returns its path."""
    path = Path(folder) / FILES[0]
    write_opencv_yaml(path, _fields(rig, noise_scale))
    return [path]
