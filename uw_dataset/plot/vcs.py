# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Plots of the vehicle control system, after thesis figs. 2.3, 2.7 and 2.11.

* ``states.png``: the six pose states with the active waypoint reference and the
  handover instants (vertical lines).
* ``derivatives.png``: first and second derivatives of the pose.
* ``inputs.png``: forces and torques u, tau.
* ``path_3d.png``: the path in space with the waypoints.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from uw_dataset.config.scenario import Scenario
from uw_dataset.core.simulate import WaypointEvent

__all__ = ['plot_vcs']

_POSE_LABELS = ('$s_x$ [m]', '$s_y$ [m]', '$s_z$ [m]',
                r'$\theta_x$ [rad]', r'$\theta_y$ [rad]', r'$\theta_z$ [rad]')
_RATE_LABELS = (r'$\dot s$ [m/s]', r'$\dot\theta$ [rad/s]')
_ACCEL_LABELS = (r'$\ddot s$ [m/s$^2$]', r'$\ddot\theta$ [rad/s$^2$]')
_AXES = ('x', 'y', 'z')
# At most this many points per curve: plots of long runs stay light.
_MAX_POINTS = 20_000


def _decimate(t_s: np.ndarray, data: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    step = max(1, t_s.size // _MAX_POINTS)
    return t_s[::step], data[::step]


def _reference_steps(t_s: np.ndarray, waypoints: np.ndarray,
                     events: Sequence[WaypointEvent]) -> tuple[np.ndarray, np.ndarray]:
    """Active waypoint as a step function of time (hard-handover view)."""
    times = [t_s[0]]
    refs = [waypoints[1]]
    for ev in events:
        if ev.reason == 'final':
            continue
        times.append(ev.stamp_ns / 1e9)
        refs.append(waypoints[min(ev.waypoint_index + 1, len(waypoints) - 1)])
    times.append(t_s[-1])
    refs.append(refs[-1])
    return np.array(times), np.array(refs)


def _mark_events(ax, events: Sequence[WaypointEvent]) -> None:
    for ev in events:
        ax.axvline(ev.stamp_ns / 1e9, color='0.6', lw=0.6, ls=':')


def _states_figure(plt: Any, folder: Path, td: np.ndarray, dd: np.ndarray,
                   events: Sequence[WaypointEvent], title: str, ref_t: np.ndarray,
                   ref: np.ndarray) -> Path:
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for i in range(6):
        ax = axes[i % 3, i // 3]
        ax.plot(td, dd[:, i], lw=1.2, label='state')
        ax.step(ref_t, ref[:, i], where='post', color='C3', lw=0.8, ls='--',
                label='active waypoint')
        _mark_events(ax, events)
        ax.set_ylabel(_POSE_LABELS[i])
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc='best', fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel('t [s]')
    fig.suptitle(f'States, {title}')
    fig.tight_layout()
    path = folder / 'states.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _derivatives_figure(plt: Any, folder: Path, td: np.ndarray, dd: np.ndarray,
                        events: Sequence[WaypointEvent], title: str) -> Path:
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for col, (rate_label, accel_label) in enumerate(zip(_RATE_LABELS, _ACCEL_LABELS)):
        for j in range(3):
            name = ('s' if col == 0 else 'theta') + '_' + _AXES[j]
            axes[0, col].plot(td, dd[:, 6 + 3 * col + j], lw=1.0, label=name)
            axes[1, col].plot(td, dd[:, 12 + 3 * col + j], lw=1.0, label=name)
        axes[0, col].set_ylabel(rate_label)
        axes[1, col].set_ylabel(accel_label)
        for row in range(2):
            _mark_events(axes[row, col], events)
            axes[row, col].grid(alpha=0.3)
            axes[row, col].legend(loc='best', fontsize=8)
        axes[1, col].set_xlabel('t [s]')
    fig.suptitle(f'Derivatives, {title}')
    fig.tight_layout()
    path = folder / 'derivatives.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _inputs_figure(plt: Any, folder: Path, td: np.ndarray, dd: np.ndarray,
                   events: Sequence[WaypointEvent], title: str) -> Path:
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for j in range(3):
        axes[0].plot(td, dd[:, 18 + j], lw=1.0, label=f'u_{_AXES[j]}')
        axes[1].plot(td, dd[:, 21 + j], lw=1.0, label=f'tau_{_AXES[j]}')
    axes[0].set_ylabel('force [N]')
    axes[1].set_ylabel('torque [N m]')
    axes[1].set_xlabel('t [s]')
    for ax in axes:
        _mark_events(ax, events)
        ax.grid(alpha=0.3)
        ax.legend(loc='best', fontsize=8)
    fig.suptitle(f'Inputs, {title}')
    fig.tight_layout()
    path = folder / 'inputs.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _path_figure(plt: Any, folder: Path, dd: np.ndarray, waypoints: np.ndarray,
                 sequence_id: str) -> Path:
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection='3d')
    ax.plot(dd[:, 0], dd[:, 1], dd[:, 2], lw=1.2, label='path')
    ax.scatter(waypoints[:, 0], waypoints[:, 1], waypoints[:, 2], color='C3', s=18,
               label='waypoints')
    for i, p in enumerate(waypoints):
        ax.text(p[0], p[1], p[2], str(i), fontsize=7)
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    ax.legend(loc='best', fontsize=8)
    ax.set_title(f'Path, sequence {sequence_id}')
    path = folder / 'path_3d.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_vcs(folder: Path, scenario: Scenario, stamps_ns: np.ndarray, data: np.ndarray,
             events: Sequence[WaypointEvent]) -> list[Path]:
    """Write the VCS plots into ``folder``; returns the written paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t_s = stamps_ns / 1e9
    waypoints = np.array([w.pose for w in scenario.waypoints.poses])
    td, dd = _decimate(t_s, data)
    ref_t, ref = _reference_steps(t_s, waypoints, events)
    title = (f'sequence {scenario.sequence.id}: {scenario.waypoints.handover} handover'
             + (f', n = {scenario.waypoints.degree}' if scenario.waypoints.handover == 'soft'
                else ''))
    return [_states_figure(plt, folder, td, dd, events, title, ref_t, ref),
            _derivatives_figure(plt, folder, td, dd, events, title),
            _inputs_figure(plt, folder, td, dd, events, title),
            _path_figure(plt, folder, dd, waypoints, scenario.sequence.id)]
