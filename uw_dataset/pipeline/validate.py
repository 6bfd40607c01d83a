# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``uw-dataset validate OUT``: check a dataset folder is complete and consistent.

Checks file presence, exact headers, sample counts, stamps at the declared
rates, ground-truth frames against ``trajectory.csv``, pressure against depth, the
magnetometer field and the DVL's bottom-lock velocity against the ground truth,
and -- the check the thesis asked for in section 6.2 -- integrates the clean
IMU stream from the ground-truth state over 1 s windows and compares the end
state with the ground truth.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.config.scenario import Scenario, load_resolved_scenario
from uw_dataset.base.rotations import euler_xyz_matrix, quaternions_wxyz_matrices
from uw_dataset.base.timebase import decimation, stamps_ns
from uw_dataset.errors import DatasetError, UwDatasetError
from uw_dataset.io.euroc import (ALT_HEADER, CAM_GT_HEADER, CAM_HEADER, EXPOSURE_HEADER,
                                 GROUND_TRUTH_FOLDER, GT_HEADER, IMU_HEADER, MAG_HEADER,
                                 PRESSURE_HEADER, dvl_header, read_exposure_instants,
                                 read_stamped_table)
from uw_dataset.io.opencv_yaml import read_opencv_yaml
from uw_dataset.io.trajectory_csv import read_trajectory
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['Check', 'validate_dataset', 'integrate_windows', 'POSITION_TOLERANCE_M',
           'ROTATION_TOLERANCE_DEG']

POSITION_TOLERANCE_M = 2e-3
ROTATION_TOLERANCE_DEG = 0.05
FRAME_TOLERANCE = 1e-9
WINDOW_S = 1.0


@dataclasses.dataclass
class Check:
    """One line of the report."""

    ok: bool
    what: str
    detail: str = ''


def _exp_so3(phi: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(phi, axis=1)
    small = angle < 1e-12
    axis = np.where(small[:, None], 0.0, phi / np.where(small, 1.0, angle)[:, None])
    k = np.zeros((phi.shape[0], 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = axis[:, 2], -axis[:, 1], axis[:, 0]
    s = np.sin(angle)[:, None, None]
    c = (1.0 - np.cos(angle))[:, None, None]
    return np.eye(3) + s * k + c * (k @ k)


def integrate_windows(stamps: np.ndarray, gyro: np.ndarray, accel: np.ndarray,
                      rot: np.ndarray, pos: np.ndarray, vel: np.ndarray, gravity_m_s2: float,
                      window: int) -> tuple[np.ndarray, np.ndarray]:
    """Integrate IMU samples over consecutive windows started from the ground truth.

    Trapezoidal rule on SO(3) x R^3 (exact samples, instantaneous values):
    R += Exp(mean gyro dt), v and p with the mean world acceleration.

    Returns:
        (position errors m, rotation errors deg) at each window's end.
    """
    starts = np.arange(0, len(stamps) - window, window)
    if starts.size == 0:
        return np.zeros(0), np.zeros(0)
    g = np.array([0.0, 0.0, -gravity_m_s2])
    r = rot[starts].copy()
    p = pos[starts].copy()
    v = vel[starts].copy()
    for j in range(window):
        k = starts + j
        dt = ((stamps[k + 1] - stamps[k]) * 1e-9)[:, None]
        r_next = r @ _exp_so3(0.5 * (gyro[k] + gyro[k + 1]) * dt)
        a0 = np.einsum('nij,nj->ni', r, accel[k]) + g
        a1 = np.einsum('nij,nj->ni', r_next, accel[k + 1]) + g
        p = p + v * dt + (a0 / 3.0 + a1 / 6.0) * dt ** 2
        v = v + 0.5 * (a0 + a1) * dt
        r = r_next
    end = starts + window
    err_p = np.linalg.norm(p - pos[end], axis=1)
    rel = np.swapaxes(r, 1, 2) @ rot[end]
    err_r = np.degrees(np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0,
                                         -1.0, 1.0)))
    return err_p, err_r


def _stamp_check(name: str, stamps: np.ndarray, expected: np.ndarray) -> Check:
    if stamps.shape != expected.shape:
        return Check(False, f'{name}: sample count', f'{stamps.size} rows, expected '
                                                     f'{expected.size}')
    bad = np.nonzero(stamps != expected)[0]
    if bad.size:
        return Check(False, f'{name}: stamps', f'row {bad[0] + 1}: {stamps[bad[0]]} ns, '
                                               f'expected {expected[bad[0]]}')
    return Check(True, f'{name}: {stamps.size} samples, stamps exact')


class _Vehicle:
    """One vehicle's folder and the stamps its streams must have."""

    def __init__(self, layout: DatasetLayout, scenario: Scenario, index: int) -> None:
        self.spec = scenario.vehicles[index]
        self.scenario = scenario
        self.mav = layout.mav(self.spec.id)
        self.label = self.mav.name
        self.trajectory_file = layout.trajectory(self.spec.id, index)
        self.traj_stamps, self.traj = read_trajectory(self.trajectory_file)
        self.start_ns = scenario.sequence.start_time_ns

    def expected_stamps(self, rate_hz: float) -> np.ndarray:
        """Return the stamps of a stream at ``rate_hz``: its sim steps + the start time."""
        return self.traj_stamps[::decimation(self.scenario.rates.sim_hz, rate_hz)] + \
            self.start_ns


def _trajectory_checks(v: _Vehicle) -> list[Check]:
    sim_hz, n_sim, name = v.scenario.rates.sim_hz, v.traj_stamps.size, v.trajectory_file.name
    if not np.array_equal(v.traj_stamps, stamps_ns(n_sim, sim_hz)):
        return [Check(False, f'{name}: stamps', 'not at sim_hz')]
    return [Check(True, f'{name}: {n_sim} samples at {sim_hz} Hz')]


def _imu_checks(v: _Vehicle) -> tuple[list[Check], dict[str, np.ndarray]]:
    checks, imu_data = [], {}
    for imu in v.spec.sensors.imus:
        for suffix in ('', '_clean'):
            stamps, rows = read_stamped_table(v.mav / f'{imu.name}{suffix}' / 'data.csv',
                                              IMU_HEADER)
            read_opencv_yaml(v.mav / f'{imu.name}{suffix}' / 'sensor.yaml')
            checks.append(_stamp_check(f'{v.label}/{imu.name}{suffix}', stamps,
                                       v.expected_stamps(imu.rate_hz)))
            imu_data[imu.name + suffix] = rows
    return checks, imu_data


def _ground_truth_checks(v: _Vehicle, imu_data: dict[str, np.ndarray]) -> list[Check]:
    imu0 = v.spec.sensors.imus[0]
    gt_stamps, gt = read_stamped_table(v.mav / GROUND_TRUTH_FOLDER / 'data.csv', GT_HEADER)
    checks = [_stamp_check(f'{v.label}/{GROUND_TRUTH_FOLDER}', gt_stamps,
                           v.expected_stamps(imu0.rate_hz))]
    # ground truth = base_link pose from trajectory.csv composed with the imu0 mount
    rows = v.traj[::decimation(v.scenario.rates.sim_hz, imu0.rate_hz)]
    r_wb = euler_xyz_matrix(rows[:, 3:6])
    mount = imu0.mount.matrix
    r_ws = r_wb @ mount[:3, :3]
    p_ws = rows[:, 0:3] + r_wb @ mount[:3, 3]
    r_gt = quaternions_wxyz_matrices(gt[:, 4:8])
    frame_err = max(float(np.max(np.abs(r_gt - r_ws))), float(np.max(np.abs(gt[:, 1:4] - p_ws))))
    checks.append(Check(frame_err < FRAME_TOLERANCE,
                        f'{v.label}: ground truth = {v.trajectory_file.name} pose x imu0 mount',
                        f'largest difference {frame_err:.2e}'))
    clean = imu_data[imu0.name + '_clean']
    window = int(round(WINDOW_S * imu0.rate_hz))
    err_p, err_r = integrate_windows(gt_stamps, clean[:, 1:4], clean[:, 4:7], r_gt, gt[:, 1:4],
                                     gt[:, 8:11], v.scenario.environment.gravity_m_s2, window)
    if err_p.size:
        worst = int(np.argmax(err_p))
        ok = float(err_p.max()) < POSITION_TOLERANCE_M and \
            float(err_r.max()) < ROTATION_TOLERANCE_DEG
        checks.append(Check(ok, f'{v.label}: {imu0.name}_clean integrated over '
                                f'{err_p.size} windows of {WINDOW_S:g} s matches ground truth',
                            f'largest error {err_p.max() * 1e3:.3g} mm (window at '
                            f'{(gt_stamps[worst * window] - v.start_ns) / 1e9:.1f} s), '
                            f'{err_r.max():.3g} deg (limits {POSITION_TOLERANCE_M * 1e3:g} mm, '
                            f'{ROTATION_TOLERANCE_DEG:g} deg)'))
    return checks


def _pressure_checks(v: _Vehicle) -> list[Check]:
    env, checks = v.scenario.environment, []
    for pressure in v.spec.sensors.pressures:
        for suffix in ('', '_clean'):
            stamps, rows_p = read_stamped_table(
                v.mav / f'{pressure.name}{suffix}' / 'data.csv', PRESSURE_HEADER)
            read_opencv_yaml(v.mav / f'{pressure.name}{suffix}' / 'sensor.yaml')
            checks.append(_stamp_check(f'{v.label}/{pressure.name}{suffix}', stamps,
                                       v.expected_stamps(pressure.rate_hz)))
            implied = env.atmosphere_pa + env.water_density_kg_m3 * env.gravity_m_s2 * rows_p[:, 2]
            err = float(np.max(np.abs(implied - rows_p[:, 1]) / rows_p[:, 1]))
            checks.append(Check(err < 1e-12, f'{v.label}/{pressure.name}{suffix}: p = '
                                             'atmosphere + rho g depth',
                                f'largest relative difference {err:.2e}'))
    return checks


def _both_streams(v: _Vehicle, name: str, header: str, rate_hz: float,
                  checks: list[Check]) -> np.ndarray:
    """Check the stamps of ``name`` and ``name_clean``; return the clean stream's rows.

    Both sensor.yaml files must read.
    """
    clean = np.zeros((0, 1))
    for suffix in ('', '_clean'):
        folder = v.mav / f'{name}{suffix}'
        stamps, rows = read_stamped_table(folder / 'data.csv', header)
        read_opencv_yaml(folder / 'sensor.yaml')
        checks.append(_stamp_check(f'{v.label}/{name}{suffix}', stamps,
                                   v.expected_stamps(rate_hz)))
        if suffix:
            clean = rows
    return clean


def _magnetometer_checks(v: _Vehicle) -> list[Check]:
    """Check the clean field is R_WS^T B_W with R_WS from trajectory.csv and the mount."""
    field = np.array(v.scenario.environment.field.vector_t)
    checks: list[Check] = []
    for mag in v.spec.sensors.magnetometers:
        rows_t = v.traj[::decimation(v.scenario.rates.sim_hz, mag.rate_hz)]
        r_ws = euler_xyz_matrix(rows_t[:, 3:6]) @ mag.mount.matrix[:3, :3]
        rows = _both_streams(v, mag.name, MAG_HEADER, mag.rate_hz, checks)
        expected = np.einsum('nji,j->ni', r_ws, field)
        err = float(np.max(np.abs(rows[:, 1:4] - expected))) if rows.size else 0.0
        checks.append(Check(err < 1e-15, f'{v.label}/{mag.name}_clean: = R_WS^T B_W of the '
                                         'ground-truth attitude',
                            f'largest difference {err * 1e9:.2e} nT'))
    return checks


def _acoustic_checks(v: _Vehicle) -> list[Check]:
    """DVL and altimeter stamps; a bottom-locked clean DVL velocity is R_WS^T v_WS."""
    from uw_dataset.core.sensors import body_kinematics, sensor_motion
    checks: list[Check] = []
    sim_hz = v.scenario.rates.sim_hz
    for dvl in v.spec.sensors.dvls:
        rows = _both_streams(v, dvl.name, dvl_header(), dvl.rate_hz, checks)
        motion = sensor_motion(body_kinematics(v.traj_stamps, v.traj,
                                               decimation(sim_hz, dvl.rate_hz)), dvl.mount)
        v_s = np.einsum('nji,nj->ni', motion.rotation, motion.velocity_m_s)
        bottom = rows[:, 4] == 1
        err = float(np.max(np.abs(rows[bottom, 1:4] - v_s[bottom]))) if bottom.any() else 0.0
        checks.append(Check(err < 1e-9, f'{v.label}/{dvl.name}_clean: bottom-lock velocity = '
                                        'the true velocity in the DVL frame',
                            f'{int(bottom.sum())} of {len(rows)} pings locked, largest '
                            f'difference {err:.2e} m/s'))
    for alt in v.spec.sensors.altimeters:
        _both_streams(v, alt.name, ALT_HEADER, alt.rate_hz, checks)
    return checks + _sonar_checks(v)


def _sonar_checks(v: _Vehicle) -> list[Check]:
    """Check a computed sonar (``uw-dataset sonar``): stamps, 16-bit pings, truth files."""
    import cv2
    checks = []
    for sonar in v.spec.sensors.sonars:
        where = f'{v.label}/{sonar.name}'
        folder = v.mav / sonar.name
        if not (folder / 'data.csv').exists():
            checks.append(Check(True, f'{where}: not computed', 'uw-dataset sonar OUT'))
            continue
        entries = _image_list(folder)
        stamps = np.array([int(e[0]) for e in entries], dtype=np.int64)
        checks.append(_stamp_check(where, stamps, v.expected_stamps(sonar.rate_hz)))
        bad = []
        for _, name in entries:
            image = cv2.imread(str(folder / 'data' / name), cv2.IMREAD_UNCHANGED)
            truth = v.mav / f'{sonar.name}_truth' / 'data' / name.replace('.png', '.npz')
            if image is None or image.dtype != np.uint16 or \
                    image.shape != (sonar.bins, sonar.beams) or not truth.is_file():
                bad.append(name)
        checks.append(Check(not bad, f'{where}: 16-bit {sonar.bins} x {sonar.beams} pings and '
                                     'their truth present',
                            f'{len(bad)} bad, first {bad[0]}' if bad
                            else f'{len(entries)} pings'))
    return checks


def _image_list(folder: Path) -> list[list[str]]:
    """Return the [stamp, file name] rows of an image folder's data.csv (CAM_HEADER)."""
    if not (folder / 'data.csv').exists():
        raise DatasetError(f'{folder / "data.csv"}: missing')
    lines = (folder / 'data.csv').read_text().splitlines()
    if not lines or lines[0] != CAM_HEADER:
        raise DatasetError(f'{folder / "data.csv"}: header differs from the format')
    return [line.split(',') for line in lines[1:]]


def _camera_checks(v: _Vehicle) -> list[Check]:
    checks = []
    for cam in v.spec.sensors.cameras:
        folder = v.mav / cam.name
        where = f'{v.label}/{cam.name}'
        read_opencv_yaml(folder / 'sensor.yaml')
        entries = _image_list(folder)
        stamps = np.array([int(e[0]) for e in entries], dtype=np.int64)
        checks.append(_stamp_check(where, stamps, v.expected_stamps(cam.rate_hz)))
        names_ok = all(len(e) == 2 and e[1] == f'{e[0]}.png' for e in entries)
        checks.append(Check(names_ok, f'{where}: file names are <stamp>.png'))
        image_dir = folder / 'data'
        if image_dir.is_dir():
            missing = [e[1] for e in entries if not (image_dir / e[1]).exists()]
            checks.append(Check(not missing, f'{where}/data: images present',
                                f'{len(missing)} missing, first {missing[0]}' if missing
                                else f'{len(entries)} images'))
        else:
            checks.append(Check(True, f'{where}/data: not rendered yet'))
        checks += _image_folder_checks(v.mav, v.label, cam.name, stamps,
                                       rendered=image_dir.is_dir())
        gt_stamps, _ = read_stamped_table(folder / 'groundtruth.csv', CAM_GT_HEADER)
        checks.append(_stamp_check(f'{where}/groundtruth.csv', gt_stamps,
                                   v.expected_stamps(cam.rate_hz)))
        if cam.timing.is_set:
            checks += _exposure_checks(where, folder, cam, v.expected_stamps(cam.rate_hz),
                                       v.start_ns)
    return checks


def _exposure_checks(where: str, folder: Path, cam: Any, stamps: np.ndarray,
                     start_ns: int) -> list[Check]:
    """exposure.csv of a timed camera: its stamps, instants and exposure lengths."""
    read_stamps, _ = read_stamped_table(folder / 'exposure.csv', EXPOSURE_HEADER)
    # instant, exposure start, exposure end of each frame, sim time
    instants = read_exposure_instants(folder / 'exposure.csv', start_ns)
    timing = cam.timing
    checks = [_stamp_check(f'{where}/exposure.csv', read_stamps, stamps)]
    expected = (stamps - start_ns) * 1e-9 * (1.0 + timing.clock_drift_ppm * 1e-6) + \
        timing.time_offset_s
    off = np.abs(instants[:, 0] * 1e-9 - expected) if instants.size else np.zeros(0)
    bound = 6.0 * timing.jitter_s + 1e-9
    checks.append(Check(bool(np.all(off <= bound)), f'{where}/exposure.csv: instants = stamp '
                        '(1 + drift) + offset (+ jitter)',
                        f'largest jitter {float(off.max(initial=0.0)) * 1e6:.1f} us'))
    height = cam.resolution[1]
    span = timing.exposure_s + (timing.readout_s if height > 1 else 0.0)
    err = np.abs((instants[:, 2] - instants[:, 1]) * 1e-9 - span) if instants.size \
        else np.zeros(0)
    checks.append(Check(bool(np.all(err < 1e-9)), f'{where}/exposure.csv: first row start to '
                        'last row end = exposure_s + readout_s',
                        f'{span * 1e3:.3f} ms'))
    return checks


def _validate_vehicle(layout: DatasetLayout, scenario: Scenario, index: int) -> list[Check]:
    v = _Vehicle(layout, scenario, index)
    imu_checks, imu_data = _imu_checks(v)
    return (_trajectory_checks(v) + imu_checks + _ground_truth_checks(v, imu_data)
            + _pressure_checks(v) + _magnetometer_checks(v) + _acoustic_checks(v)
            + _camera_checks(v))


def _image_folder_checks(mav: Path, label: str, camera: str, stamps: np.ndarray, *,
                         rendered: bool) -> list[Check]:
    """Every image folder beside ``camera/`` (depth, normals, ...): rows and files."""
    from uw_dataset.pipeline.export import IMAGE_FOLDERS, SENSOR_FOLDERS, SNOW_FOLDERS
    checks = []
    for suffix, (kind, ext) in {**IMAGE_FOLDERS, **SNOW_FOLDERS, **SENSOR_FOLDERS}.items():
        folder = mav / f'{camera}{suffix}'
        expected = rendered and suffix in IMAGE_FOLDERS     # snow, sensor: where made
        if not suffix or not (expected or folder.exists()):
            continue
        where = f'{label}/{camera}{suffix}'
        if not (folder / 'data.csv').exists():
            checks.append(Check(False, f'{where}: type {kind} images present',
                                'folder or data.csv missing'))
            continue
        lines = (folder / 'data.csv').read_text().splitlines()
        entries = [line.split(',') for line in lines[1:] if line.strip()]
        rows_ok = bool(lines) and lines[0] == CAM_HEADER and \
            [e[0] for e in entries] == [str(int(s)) for s in stamps] and \
            all(len(e) == 2 and e[1] == f'{e[0]}.{ext}' for e in entries)
        missing = [e[-1] for e in entries if not (folder / 'data' / e[-1]).is_file()]
        detail = (f'{len(missing)} missing, first {missing[0]}' if missing
                  else f'{len(entries)} images')
        if not rows_ok:
            detail = f'data.csv rows differ from {camera}/data.csv (<stamp>.{ext}); {detail}'
        checks.append(Check(rows_ok and not missing, f'{where}: type {kind} images present',
                            detail))
    return checks


def validate_dataset(out: Path) -> list[Check]:
    """Run every check on a dataset folder; a missing or malformed file is a failed check."""
    layout = DatasetLayout(out)
    resolved = layout.resolved
    if not resolved.exists():
        return [Check(False, f'{resolved}: missing (not a finished dataset)')]
    try:
        scenario = load_resolved_scenario(resolved)
    except UwDatasetError as exc:
        return [Check(False, resolved.name, str(exc))]
    checks = [Check(True, f'{resolved.name}: sequence {scenario.sequence.id}, '
                          f'{len(scenario.vehicles)} vehicle(s)')]
    for index, spec in enumerate(scenario.vehicles):
        try:
            checks += _validate_vehicle(layout, scenario, index)
        except UwDatasetError as exc:
            checks.append(Check(False, layout.mav(spec.id).name, str(exc)))
    return checks
