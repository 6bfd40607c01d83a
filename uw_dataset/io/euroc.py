# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The EuRoC-style folder of one vehicle, ``OUT/mav<id>/`` (docs/design.md, section 5): its writer.

The body frame B of EuRoC is the frame of the vehicle's first IMU (imu0): the
ground truth is the pose of B in the world frame R = W, and each sensor's
``T_BS`` is its pose in B. Every sensor.yaml also carries ``T_base_link_S``,
the sensor's mount on the REP-103 base_link.
"""
from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uw_dataset.config.scenario import Scenario
from uw_dataset.base.lens import EUROC_NAMES, model_named
from uw_dataset.config.sensors import CameraConfig, Mount
from uw_dataset.errors import DatasetError
from uw_dataset.core.dataset import VehicleData
from uw_dataset.base.rotations import matrix_quaternion_wxyz, quaternions_wxyz_matrices
from uw_dataset.base.untrusted import read_data_csv
from uw_dataset.io.fast_csv import (format_table, read_first_column_ns, read_table_file,
                                    write_table_file)
from uw_dataset.io.opencv_yaml import matrix_node, write_opencv_yaml
from uw_dataset.io.output import atomic_write, atomic_write_text

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['IMU_HEADER', 'GT_HEADER', 'CAM_HEADER', 'PRESSURE_HEADER', 'CAM_GT_HEADER',
           'GROUND_TRUTH_FOLDER', 'T_b_s', 'write_vehicle_folder', 'write_sensor_yaml',
           'write_imu_csv', 'write_ground_truth', 'write_pressure_csv', 'write_magnetometer_csv',
           'write_image_list', 'EXPOSURE_HEADER', 'write_camera_exposure',
           'write_camera_ground_truth', 'read_table', 'read_stamped_table',
           'read_camera_ground_truth', 'camera_lens', 'read_exposure_instants']

GROUND_TRUTH_FOLDER = 'state_groundtruth_estimate0'

IMU_HEADER = ('#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],'
              'a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]')
GT_HEADER = ('#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], '
             'q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], '
             'b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], '
             'b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]')
CAM_HEADER = '#timestamp [ns],filename'
PRESSURE_HEADER = '#timestamp [ns],p [Pa],depth [m]'
MAG_HEADER = '#timestamp [ns],m_S_x [T],m_S_y [T],m_S_z [T]'
ALT_HEADER = '#timestamp [ns],range [m],valid []'


def dvl_header(beams: int = 4) -> str:
    """Return the header of a DVL's data.csv (no fix: mode 0; a beam not locked: range -1)."""
    return ('#timestamp [ns],v_S_x [m s^-1],v_S_y [m s^-1],v_S_z [m s^-1],mode [],'
            'altitude [m],' + ','.join(f'range_{i} [m]' for i in range(beams)) + ','
            + ','.join(f'beam_velocity_{i} [m s^-1]' for i in range(beams)))


CAM_GT_HEADER = ('#timestamp [ns],p_RC_R_x [m],p_RC_R_y [m],p_RC_R_z [m],q_RC_w [],q_RC_x [],'
                 'q_RC_y [],q_RC_z []')


def T_b_s(body: Mount, sensor: Mount) -> FloatArray:  # noqa: N802 (the frame names)
    """Pose of ``sensor`` in the frame of ``body`` (both mounted on base_link)."""
    pose: FloatArray = np.linalg.inv(body.matrix) @ sensor.matrix
    return pose


# -- the one writer of every EuRoC file (simulate and convert both use these) -------------
def write_sensor_yaml(folder: Path, kind: str, comment: str, t_bs: FloatArray,
                      t_base_s: FloatArray, extra: list[tuple[str, Any, str]]) -> None:
    """``sensor.yaml``: type, comment, ``T_BS``, ``T_base_link_S`` and ``extra`` entries."""
    write_opencv_yaml(Path(folder) / 'sensor.yaml', [
        ('sensor_type', kind, ''), ('comment', comment, ''),
        ('T_BS', matrix_node(t_bs), 'sensor pose in the body frame B (= imu0)'),
        ('T_base_link_S', matrix_node(t_base_s), 'sensor pose in base_link (REP-103)')]
        + extra)


def write_imu_csv(folder: Path, stamps_ns: IntArray, gyro: FloatArray,
                  accel: FloatArray) -> None:
    """``data.csv`` of an IMU (rad/s, m/s^2 in the sensor frame)."""
    write_table_file(Path(folder) / 'data.csv', IMU_HEADER, stamps_ns, np.hstack([gyro, accel]))


def write_ground_truth(folder: Path, stamps_ns: IntArray, position_m: FloatArray,
                       quaternion_wxyz: FloatArray, velocity_m_s: FloatArray,
                       gyro_bias: FloatArray, accel_bias: FloatArray, comment: str) -> None:
    """``state_groundtruth_estimate0/``: pose and velocity of B in W, the IMU biases."""
    folder = Path(folder)
    write_table_file(folder / 'data.csv', GT_HEADER, stamps_ns,
                     np.hstack([position_m, quaternion_wxyz, velocity_m_s, gyro_bias,
                                accel_bias]))
    write_opencv_yaml(folder / 'sensor.yaml', [
        ('sensor_type', 'visual-inertial', ''), ('comment', comment, ''),
        ('T_BS', matrix_node(np.eye(4)), '')])


def write_pressure_csv(folder: Path, stamps_ns: IntArray, pressure_pa: FloatArray,
                       depth_m: FloatArray) -> None:
    """``data.csv`` of a pressure sensor (absolute Pa and the depth it means)."""
    write_table_file(Path(folder) / 'data.csv', PRESSURE_HEADER, stamps_ns,
                     np.column_stack([pressure_pa, depth_m]))


def write_magnetometer_csv(folder: Path, stamps_ns: IntArray, field_t: FloatArray) -> None:
    """``data.csv`` of a magnetometer (the field in the sensor frame, tesla)."""
    write_table_file(Path(folder) / 'data.csv', MAG_HEADER, stamps_ns, field_t)


def write_image_list(folder: Path, stamps_ns: Any, ext: str = 'png') -> None:
    """``data.csv`` of an image folder: one ``<stamp>.<ext>`` per stamp."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / 'data.csv', CAM_HEADER + '\n'
                      + ''.join(f'{s},{s}.{ext}\n' for s in stamps_ns))


def write_camera_ground_truth(folder: Path, stamps_ns: IntArray, position_m: FloatArray,
                              rotation: FloatArray) -> None:
    """``groundtruth.csv``: the camera's optical frame in the world at its stamps."""
    write_table_file(Path(folder) / 'groundtruth.csv', CAM_GT_HEADER, stamps_ns,
                     np.hstack([position_m, matrix_quaternion_wxyz(rotation)]))


EXPOSURE_HEADER = ('#timestamp [ns],instant [ns],exposure_start [ns],exposure_end [ns],'
                   'first_row_p_x [m],first_row_p_y [m],first_row_p_z [m],first_row_q_w [],'
                   'first_row_q_x [],first_row_q_y [],first_row_q_z [],last_row_p_x [m],'
                   'last_row_p_y [m],last_row_p_z [m],last_row_q_w [],last_row_q_x [],'
                   'last_row_q_y [],last_row_q_z []')


def write_camera_exposure(folder: Path, stamps_ns: IntArray, exposure: Any,
                          start_ns: int = 0) -> None:
    """Write ``exposure.csv``: per frame its instants and first/last row poses.

    The IMU-clock instant its stamp marks, the exposure's first-row start and last-row
    end (ns, fractional), and the optical frame's pose at the first and the last row's
    exposure centre (core/camera_timing.py). ``stamps_ns`` and the instants are sim time;
    ``start_ns`` (``sequence.start_time``) is added to each in exact decimal arithmetic.
    """
    rows = [exposure.marks_s * 1e9, exposure.start_s * 1e9, exposure.end_s * 1e9]
    for motion in (exposure.first_row, exposure.last_row):
        rows += [motion.position_m, matrix_quaternion_wxyz(motion.rotation)]
    body = format_table(np.asarray(stamps_ns, dtype=np.int64) + start_ns, np.column_stack(rows))
    if start_ns:
        body = _shift_instant_columns(body, start_ns, EXPOSURE_INSTANT_COLUMNS)
    data = (EXPOSURE_HEADER + '\n').encode('ascii') + body
    atomic_write(Path(folder) / 'exposure.csv', lambda stream: stream.write(data))


EXPOSURE_INSTANT_COLUMNS = (1, 2, 3)       # instant, exposure_start, exposure_end [ns]


def _shift_instant_columns(body: bytes, start_ns: int, columns: tuple[int, ...]) -> bytes:
    """Add ``start_ns`` to fractional-ns columns, exactly (a float would round to 256 ns)."""
    from decimal import Decimal
    lines = []
    for line in body.decode('ascii').splitlines():
        cells = line.split(',')
        for c in columns:
            cells[c] = format(Decimal(cells[c]) + start_ns, 'f')
        lines.append(','.join(cells) + '\n')
    return ''.join(lines).encode('ascii')


def read_exposure_instants(path: Path, start_ns: int) -> FloatArray:
    """(N, 3) sim-time ns of exposure.csv's instant, exposure_start, exposure_end columns."""
    from decimal import Decimal
    rows = []
    for line in read_data_csv(Path(path)).splitlines()[1:]:
        if line.strip() and not line.startswith('#'):
            cells = line.split(',')
            rows.append([float(Decimal(cells[c]) - start_ns) for c in EXPOSURE_INSTANT_COLUMNS])
    return np.array(rows, dtype=float).reshape(-1, len(EXPOSURE_INSTANT_COLUMNS))


def _timing_fields(cfg: Any) -> list[tuple[str, Any, str]]:
    """Return the sensor.yaml keys of a camera's exposure and clock (none: untimed)."""
    timing = cfg.timing
    if not timing.is_set:
        return []
    return [('exposure_s', timing.exposure_s, 'each row collects light this long'),
            ('exposure_stamp', timing.exposure_stamp, 'the instant of the exposure a stamp '
             'marks (of the middle row)'),
            ('readout_s', timing.readout_s, 'rolling shutter: first to last row'),
            ('line_delay_s', timing.line_delay_s(cfg.resolution[1]),
             'row r is exposed (r - (H - 1) / 2) line_delay_s after the middle row'),
            ('time_offset_s', timing.time_offset_s, 'timeshift_cam_imu: a frame stamped t '
             'was exposed at t + shift of IMU time'),
            ('jitter_s', timing.jitter_s, 'trigger jitter, standard deviation'),
            ('clock_drift_ppm', timing.clock_drift_ppm, 'the camera clock against the IMU\'s'),
            *([('shutter_curve', list(timing.shutter_curve), 'shutter opening from the '
                'exposure start to its end, equally spaced, linear in between')]
              if timing.shutter_curve != (1.0, 1.0) else []),
            ('exposure_file', 'exposure.csv', 'per frame: true instants, first/last row '
             'poses')]


def read_table(path: Path, header: str, *, exact: bool = True) -> FloatArray:
    """Read one of the tables above: its header exactly (ours), or only its columns.

    ``exact=False`` reads other writers' EuRoC files too (the published EuRoC
    sequences spell their headers slightly differently).
    """
    return read_table_file(path, header.count(',') + 1, header=header if exact else None)


def read_stamped_table(path: Path, header: str, *,
                       exact: bool = True) -> tuple[IntArray, FloatArray]:
    """Read a table as (int64 stamps exact to the ns, the float64 table)."""
    table = read_table(path, header, exact=exact)
    return read_first_column_ns(Path(path), table.shape[0]), table


def read_camera_ground_truth(folder: Path) -> tuple[IntArray, FloatArray, FloatArray]:
    """(stamps, rotations world <- optical, positions) of a camera's ``groundtruth.csv``."""
    stamps, gt = read_stamped_table(Path(folder) / 'groundtruth.csv', CAM_GT_HEADER)
    return stamps, quaternions_wxyz_matrices(gt[:, 4:8]), gt[:, 1:4]


def write_vehicle_folder(root: Path, scenario: Scenario, data: VehicleData) -> list[Path]:
    """Write one vehicle's EuRoC folder ``root`` and return the written sensor folders."""
    body = data.spec.sensors.imus[0].mount
    start = scenario.sequence.start_time_ns         # stamps = start + sim time
    return (_write_imus(root, data, body, start) + _write_ground_truth_of(root, data, start)
            + _write_pressures(root, scenario, data, body, start)
            + _write_cameras(root, data, body, start)
            + _write_magnetometers(root, scenario, data, body, start))


def _write_imus(root: Path, data: VehicleData, body: Mount, start: int) -> list[Path]:
    folders = []
    for imu in data.imus:
        cfg = imu.config
        noise = cfg.noise
        for suffix, gyro, accel, noise_on in (('', imu.gyro, imu.accel, True),
                                              ('_clean', imu.gyro_clean, imu.accel_clean, False)):
            folder = root / f'{cfg.name}{suffix}'
            write_imu_csv(folder, imu.motion.stamps_ns + start, gyro, accel)
            scale = 1.0 if noise_on else 0.0
            what = (f'noise profile {noise.profile}' if noise_on
                    else 'clean: no noise, bias or quantisation')
            fields = [
                ('rate_hz', cfg.rate_hz, ''),
                ('gyroscope_noise_density', scale * noise.gyroscope_noise_density,
                 '[ rad / s / sqrt(Hz) ]'),
                ('gyroscope_random_walk', scale * noise.gyroscope_random_walk,
                 '[ rad / s^2 / sqrt(Hz) ]'),
                ('accelerometer_noise_density', scale * noise.accelerometer_noise_density,
                 '[ m / s^2 / sqrt(Hz) ]'),
                ('accelerometer_random_walk', scale * noise.accelerometer_random_walk,
                 '[ m / s^3 / sqrt(Hz) ]'),
                ('gyroscope_resolution', scale * cfg.gyroscope_resolution_rad_s, '[ rad / s ]'),
                ('accelerometer_resolution', scale * cfg.accelerometer_resolution_m_s2,
                 '[ m / s^2 ]')]
            write_sensor_yaml(folder, 'imu', f'uw_dataset {cfg.name} ({what})',
                              T_b_s(body, cfg.mount), cfg.mount.matrix, fields)
            folders.append(folder)
    return folders


def _write_ground_truth_of(root: Path, data: VehicleData, start: int) -> list[Path]:
    imu0 = data.imus[0]
    gt = root / GROUND_TRUTH_FOLDER
    write_ground_truth(gt, imu0.motion.stamps_ns + start, imu0.motion.position_m,
                       matrix_quaternion_wxyz(imu0.motion.rotation), imu0.motion.velocity_m_s,
                       imu0.gyro_bias, imu0.accel_bias,
                       'uw_dataset exact ground truth: pose and velocity of B (imu0) in the '
                       'world frame, and the simulated biases of the imu0 stream')
    return [gt]


def _write_pressures(root: Path, scenario: Scenario, data: VehicleData,
                     body: Mount, start: int) -> list[Path]:
    folders = []
    env = scenario.environment
    for pressure in data.pressures:
        pcfg = pressure.config
        for suffix, p_pa, depth, noise_on in (
                ('', pressure.pressure_pa, pressure.depth_m, True),
                ('_clean', pressure.pressure_clean_pa, pressure.depth_clean_m, False)):
            folder = root / f'{pcfg.name}{suffix}'
            write_pressure_csv(folder, pressure.stamps_ns + start, p_pa, depth)
            write_sensor_yaml(
                folder, 'pressure', f'uw_dataset {pcfg.name}: absolute pressure = atmosphere + '
                'rho g depth' + ('' if noise_on else ' (clean)'), T_b_s(body, pcfg.mount),
                pcfg.mount.matrix, [
                    ('rate_hz', pcfg.rate_hz, ''),
                    ('noise_pa', pcfg.noise_pa if noise_on else 0.0, '[ Pa ] white noise std'),
                    ('resolution_pa', pcfg.resolution_pa if noise_on else 0.0, '[ Pa ]'),
                    ('water_density_kg_m3', env.water_density_kg_m3, ''),
                    ('gravity_m_s2', env.gravity_m_s2, ''),
                    ('atmosphere_pa', env.atmosphere_pa, ''),
                    ('depth_offset_m', env.depth_offset_m, 'depth = depth_offset_m - z_world'),
                ])
            folders.append(folder)
    return folders


def _write_magnetometers(root: Path, scenario: Scenario, data: VehicleData,
                         body: Mount, start: int) -> list[Path]:
    folders = []
    field = scenario.environment.field
    for mag in data.magnetometers:
        cfg = mag.config
        for suffix, values, noise_on in (('', mag.field_t, True),
                                         ('_clean', mag.field_clean_t, False)):
            folder = root / f'{cfg.name}{suffix}'
            write_magnetometer_csv(folder, mag.stamps_ns + start, values)
            scale = 1.0 if noise_on else 0.0
            write_sensor_yaml(
                folder, 'magnetometer', f'uw_dataset {cfg.name}: the world field R_WS^T B_W '
                '(world x east, y north, z up)' + (' + hard iron + noise' if noise_on
                                                   else ' (clean)'),
                T_b_s(body, cfg.mount), cfg.mount.matrix, [
                    ('rate_hz', cfg.rate_hz, ''),
                    ('noise_density', scale * cfg.noise_density_t, '[ T / sqrt(Hz) ]'),
                    ('random_walk', scale * cfg.random_walk_t, '[ T / s / sqrt(Hz) ]'),
                    ('hard_iron', matrix_node(scale * np.array([cfg.hard_iron_t])),
                     '[ T ] initial bias, sensor frame'),
                    ('resolution', scale * cfg.resolution_t, '[ T ]'),
                    ('field_strength_nt', field.strength_nt, '[ nT ] world field'),
                    ('field_inclination_deg', field.inclination_deg, 'positive down'),
                    ('field_declination_deg', field.declination_deg, 'east of north'),
                ])
            folders.append(folder)
    return folders


def _lens_fields(camera: CameraConfig) -> list[tuple[str, Any, str]]:
    """Return a camera's distortion (and vignetting) fields of sensor.yaml."""
    model, coefficients = camera.lens_model
    fields: list[tuple[str, Any, str]] = [
        ('distortion_model', EUROC_NAMES[model], ''),
        ('distortion_coefficients', list(coefficients),
         'k1, k2, p1, p2' if model == 'radtan' else 'k1, k2, k3, k4 (OpenCV fisheye)')]
    if camera.vignetting is not None:
        fields += [('vignetting_cos4', int(camera.vignetting.cos4), ''),
                   ('vignetting_coefficients', list(camera.vignetting.coefficients),
                    'light x (1 + a1 r^2 + a2 r^4 + a3 r^6), r = tan(off-axis angle)')]
    return fields


def camera_lens(doc: dict[str, Any], path: Path) -> tuple[str, tuple[float, ...]]:
    """Return a camera sensor.yaml's distortion model and coefficients (none: a pinhole)."""
    name = doc.get('distortion_model', 'radial-tangential')
    try:
        model = model_named(str(name))
    except ValueError:
        raise DatasetError(f'{path}: distortion_model {name!r} is not radial-tangential or '
                           'equidistant') from None
    coefficients = [float(v) for v in doc.get('distortion_coefficients', [])]
    coefficients = (coefficients + [0.0] * 4)[:4]
    return model, tuple(coefficients)


def _write_cameras(root: Path, data: VehicleData, body: Mount, start: int) -> list[Path]:
    folders = []
    for cam in data.cameras:
        ccfg = cam.config
        folder = root / ccfg.name
        stamps = cam.motion.stamps_ns + start
        write_image_list(folder, stamps)
        write_camera_ground_truth(folder, stamps, cam.motion.position_m, cam.motion.rotation)
        if cam.exposure is not None:
            write_camera_exposure(folder, cam.motion.stamps_ns, cam.exposure, start)
        write_sensor_yaml(
            folder, 'camera', f'uw_dataset {ccfg.name}: type {ccfg.type}{ccfg.number}, preset '
            f'{ccfg.preset}', T_b_s(body, ccfg.mount), ccfg.mount.matrix, [
                ('rate_hz', ccfg.rate_hz, ''),
                ('resolution', list(ccfg.resolution), '[ width, height ] pixels'),
                ('camera_model', 'pinhole', ''),
                ('intrinsics', list(ccfg.intrinsics), 'fu, fv, cu, cv'),
                *_lens_fields(ccfg),
                ('lens_mm', ccfg.lens_mm, ''),
                ('sensor_width_mm', ccfg.sensor_width_mm, ''),
                ('f_stop', ccfg.f_stop, ''),
                ('focus_distance_m', ccfg.focus_distance_m, ''),
            ] + _timing_fields(ccfg) + _port_fields(folder, ccfg))
        folders.append(folder)
    return folders


PORT_RAY_FILES = ('rays_origin.npy', 'rays_direction.npy')


def _port_fields(folder: Path, camera: CameraConfig) -> list[tuple[str, Any, str]]:
    """Write a port camera's per-pixel water rays; return its sensor.yaml port fields."""
    from uw_dataset.config.camera_port import port_to_dict
    from uw_dataset.core.port import best_fit_calibration, camera_rays
    if camera.port is None:
        return []
    for name, array in zip(PORT_RAY_FILES, camera_rays(camera)):
        rays = array.astype(np.float32)
        atomic_write(folder / name, functools.partial(np.save, arr=rays))
    fit = best_fit_calibration(camera)
    fields: list[tuple[str, Any, str]] = [
        (f'port_{k}', v, '') for k, v in port_to_dict(camera.port)['port'].items()]
    return fields + [
        ('port_rays', list(PORT_RAY_FILES), 'per pixel (H x W x 3 float32, optical frame): '
         'the water ray leaving the port, origin (m) and unit direction'),
        ('underwater_intrinsics', fit['intrinsics'], 'best-fit pinhole + radtan of the rays '
         f'at {fit["distances_m"]} m (what calibrating underwater gives)'),
        ('underwater_distortion_coefficients', fit['coefficients'], 'k1, k2, p1, p2'),
        ('underwater_fit_rms_px', fit['rms_px'], 'the rays against that model')]
