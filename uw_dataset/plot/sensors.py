# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Sensor plots of a dataset folder, after thesis figs. 3.5 / 3.6.

* ``imu0.png`` (one per IMU): specific force with gravity removed (as the thesis
  plots it) and angular velocity, clean stream over the configured one.
* ``depth_pressure.png``: depth and absolute pressure of each pressure sensor.
* ``path_3d.png`` is redrawn with camera frusta along the path.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from uw_dataset.config.scenario import Scenario
from uw_dataset.base.rotations import quaternion_wxyz_matrix, quaternions_wxyz_matrices
from uw_dataset.io.euroc import (CAM_GT_HEADER, GROUND_TRUTH_FOLDER, GT_HEADER, IMU_HEADER,
                                 PRESSURE_HEADER, T_b_s, read_stamped_table)
from uw_dataset.pipeline.layout import DatasetLayout, mav_name

__all__ = ['plot_sensors']

_MAX_FRUSTA = 25
_FRUSTUM_DEPTH_M = 0.4


def _load(path: Path, header: str) -> np.ndarray:
    """Read a table, its stamps made ns since its first sample (every stream starts at 0)."""
    stamps, table = read_stamped_table(path, header)
    if stamps.size:
        table[:, 0] = stamps - stamps[0]
    return table


def _imu_figure(plt, folder: Path, mav: Path, name: str, r_ws: np.ndarray, gravity: float,
                title: str) -> Path:
    """Plot one IMU; ``r_ws`` (N, 3, 3) is its orientation at each sample."""
    clean = _load(mav / f'{name}_clean' / 'data.csv', IMU_HEADER)
    noisy = _load(mav / name / 'data.csv', IMU_HEADER)
    gravity_s = np.einsum('nji,j->ni', r_ws, [0.0, 0.0, -gravity])
    t_s = clean[:, 0] / 1e9
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for j, axis in enumerate('xyz'):
        axes[0].plot(t_s, noisy[:, 4 + j] + gravity_s[:, j], lw=0.4, alpha=0.35,
                     color=f'C{j}')
        axes[0].plot(t_s, clean[:, 4 + j] + gravity_s[:, j], lw=1.2, color=f'C{j}',
                     label=f'a_{axis}')
        axes[1].plot(t_s, noisy[:, 1 + j], lw=0.4, alpha=0.35, color=f'C{j}')
        axes[1].plot(t_s, clean[:, 1 + j], lw=1.2, color=f'C{j}', label=f'w_{axis}')
    axes[0].set_ylabel('specific force + g [m/s$^2$]\n(gravity removed)')
    axes[1].set_ylabel('angular velocity [rad/s]')
    axes[1].set_xlabel('t [s]')
    return _finish(plt, fig, axes, f'{title}: {name} in its own frame (thick: clean, thin: '
                   'configured stream)', folder / f'{mav.name}_{name}.png')


def _finish(plt: Any, fig: Any, axes: Any, suptitle: str, path: Path) -> Path:
    """Grid and legend every axis, title the figure and write it to ``path``."""
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc='best', fontsize=8)
    fig.suptitle(suptitle)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _frusta(ax, cam_gt: np.ndarray, intrinsics: list, resolution: list) -> None:
    fu, fv, cu, cv = intrinsics
    width, height = resolution
    corners = np.array([[(u - cu) / fu, (v - cv) / fv, 1.0] for u, v in
                        ((0, 0), (width, 0), (width, height), (0, height))]) * _FRUSTUM_DEPTH_M
    step = max(1, cam_gt.shape[0] // _MAX_FRUSTA)
    for row in cam_gt[::step]:
        r_wc = quaternion_wxyz_matrix(row[4:8] / np.linalg.norm(row[4:8]))
        centre = row[1:4]
        world = centre + corners @ r_wc.T
        for c in world:
            ax.plot(*np.column_stack([centre, c]), color='C2', lw=0.5)
        loop = np.vstack([world, world[:1]])
        ax.plot(loop[:, 0], loop[:, 1], loop[:, 2], color='C2', lw=0.6)


def plot_sensors(layout: DatasetLayout, scenario: Scenario) -> list[Path]:
    """Write the sensor plots of every vehicle into the plots folder; returns the paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    folder = layout.plots
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    env = scenario.environment
    title = f'sequence {scenario.sequence.id}'
    for spec in scenario.vehicles:
        mav = layout.mav(spec.id)
        gt = _load(mav / GROUND_TRUTH_FOLDER / 'data.csv', GT_HEADER)
        r_wb = quaternions_wxyz_matrices(gt[:, 4:8])   # ground truth: B = the first IMU
        for imu in spec.sensors.imus:
            r_bs = T_b_s(spec.sensors.imus[0].mount, imu.mount)[:3, :3]
            written.append(_imu_figure(plt, folder, mav, imu.name, r_wb @ r_bs,
                                       env.gravity_m_s2, title))
        if spec.sensors.pressures:
            written.append(_pressure_figure(plt, folder, mav, spec, title))
        written.append(_trajectory_figure(plt, folder, mav, spec, gt, title))
    return written


def _pressure_figure(plt: Any, folder: Path, mav: Path, spec: Any, title: str) -> Path:
    """Draw depth and absolute pressure of every pressure sensor of one vehicle."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for i, pressure in enumerate(spec.sensors.pressures):
        rows = _load(mav / pressure.name / 'data.csv', PRESSURE_HEADER)
        axes[0].plot(rows[:, 0] / 1e9, rows[:, 2], color=f'C{i}', label=pressure.name)
        axes[1].plot(rows[:, 0] / 1e9, rows[:, 1] / 1e3, color=f'C{i}',
                     label=pressure.name)
    axes[0].set_ylabel('depth [m] (positive down)')
    axes[0].invert_yaxis()
    axes[1].set_ylabel('absolute pressure [kPa]')
    axes[1].set_xlabel('t [s]')
    return _finish(plt, fig, axes, f'{title}: depth gauge, {mav_name(spec.id)}',
                   folder / f'{mav_name(spec.id)}_depth_pressure.png')


def _trajectory_figure(plt: Any, folder: Path, mav: Path, spec: Any, gt: np.ndarray,
                       title: str) -> Path:
    """Draw the vehicle's 3-D path, its waypoints and its cameras' frusta."""
    from uw_dataset.io.opencv_yaml import read_opencv_yaml
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection='3d')
    ax.plot(gt[:, 1], gt[:, 2], gt[:, 3], lw=1.2, label=f'{spec.sensors.imus[0].name} path')
    wps = np.array([w.pose for w in spec.waypoints.poses])
    ax.scatter(wps[:, 0], wps[:, 1], wps[:, 2], color='C3', s=18, label='waypoints')
    for cam in spec.sensors.cameras:
        yaml_doc = read_opencv_yaml(mav / cam.name / 'sensor.yaml')
        _frusta(ax, _load(mav / cam.name / 'groundtruth.csv', CAM_GT_HEADER),
                yaml_doc['intrinsics'],
                yaml_doc['resolution'])
    ax.plot([], [], color='C2', lw=0.6, label='camera frusta')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    ax.set_box_aspect(np.ptp(np.vstack([gt[:, 1:4], wps[:, :3]]), axis=0) + 0.5)
    ax.legend(loc='best', fontsize=8)
    ax.set_title(f'{title}: {mav_name(spec.id)} trajectory and cameras')
    path = folder / f'{mav_name(spec.id)}_trajectory_3d.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
