# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The work behind each subcommand; argument parsing lives in ``main``."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import yaml

__all__ = ['run_simulate', 'run_plot', 'run_validate', 'run_bag', 'run_info']

LOG = logging.getLogger(__name__)

RESOLVED_FILE = 'scenario.resolved.yaml'
SUMMARY_FILE = 'simulation_summary.yaml'


def _vehicle_summary(spec: Any, system: Any, traj: Any) -> dict[str, Any]:
    from uw_dataset.core.metrics import max_step_change

    last = np.array(spec.waypoints.poses[-1].pose)
    jumps = max_step_change(traj.accel)
    return {
        'id': spec.id,
        'end_reason': traj.end_reason,
        'last_waypoint_reached': traj.last_waypoint_reached,
        'final_pose_error': float(np.linalg.norm(traj.pose[-1] - last)),
        'handovers': len(traj.events),
        'max_accel_step_per_sample': {
            'dds_m_s2': float(np.max(jumps[:3])),
            'ddtheta_rad_s2': float(np.max(jumps[3:])),
        },
        'open_loop_poles': [float(p) for p in np.sort(system.plant.open_loop_poles.real)],
        'lqr_K_diag_blocks': [[float(system.design.k_pos[i]), float(system.design.k_vel[i])]
                              for i in range(6)],
        'feedforward_P_diag': [float(p) for p in system.design.p_ref],
        'closed_loop_poles': [[f'{complex(p):.6g}' for p in row]
                              for row in system.design.closed_loop_poles],
    }


def run_simulate(scenario_path: Path, out: Path, *, overwrite: bool, progress: Any) -> int:
    """Simulate a scenario and write trajectories, sensor data and the dataset folders."""
    from uw_dataset import __version__
    from uw_dataset.config.scenario import dump_scenario_yaml, load_scenario
    from uw_dataset.core.dataset import synthesize_vehicle
    from uw_dataset.core.simulate import simulate_all
    from uw_dataset.core.system import build_system
    from uw_dataset.io.dataset_writer import write_dataset
    from uw_dataset.io.output import atomic_write_text, output_folder

    scenario = load_scenario(scenario_path)
    systems = [build_system(scenario, i) for i in range(len(scenario.vehicles))]
    with output_folder(out, markers=(RESOLVED_FILE, 'trajectory.csv'),
                       overwrite=overwrite) as folder:
        trajs = simulate_all(scenario, systems=systems, progress=progress)
        vehicles = [synthesize_vehicle(scenario, spec, traj)
                    for spec, traj in zip(scenario.vehicles, trajs)]
        write_dataset(folder, scenario, vehicles)
        summary = {
            'uw_dataset_version': __version__,
            'samples': int(trajs[0].stamps_ns.size),
            'duration_s': float(trajs[0].stamps_ns[-1] / 1e9),
            'vehicles': [_vehicle_summary(spec, system, traj)
                         for spec, system, traj in zip(scenario.vehicles, systems, trajs)],
        }
        atomic_write_text(folder / SUMMARY_FILE, yaml.safe_dump(summary, sort_keys=False))
        # the resolved scenario goes last: its presence marks a finished run
        atomic_write_text(folder / RESOLVED_FILE, dump_scenario_yaml(scenario))
        stale = folder / 'bag'
        if stale.is_dir():
            # a bag of the replaced dataset would contradict the new files
            import shutil
            shutil.rmtree(stale)
            LOG.info('removed %s (built from the replaced dataset)', stale)
    LOG.info('wrote %d samples (%.3f s) to %s', summary['samples'], summary['duration_s'], out)
    for spec, traj in zip(scenario.vehicles, trajs):
        if scenario.sequence.end_at_last_waypoint and not traj.last_waypoint_reached:
            LOG.warning('vehicle %s: the last waypoint was not reached within '
                        'sequence.duration_s', spec.id)
    return 0


def run_plot(out: Path) -> int:
    """Draw the VCS plots of a simulated dataset into OUT/plots/."""
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.errors import DatasetError
    from uw_dataset.io.trajectory_csv import (EVENTS_FILE, TRAJECTORY_FILE, read_events,
                                              read_trajectory)
    from uw_dataset.plot.vcs import plot_vcs

    out = Path(out)
    if not (out / RESOLVED_FILE).exists():
        raise DatasetError(f'{out}: no {RESOLVED_FILE}; run "uw-dataset simulate" first')
    scenario = load_scenario(out / RESOLVED_FILE)
    stamps, data = read_trajectory(out / TRAJECTORY_FILE)
    events = read_events(out / EVENTS_FILE)
    from uw_dataset.plot.sensors import plot_sensors

    written = plot_vcs(out / 'plots', scenario, stamps, data, events)
    if (out / 'mav0').is_dir() or len(scenario.vehicles) > 1:
        written += plot_sensors(out / 'plots', out, scenario)
    for path in written:
        LOG.info('wrote %s', path)
    return 0


def run_validate(out: Path) -> int:
    """Print the validation report of a dataset folder; 1 if any check failed."""
    import sys

    from uw_dataset.io.validate import validate_dataset

    checks = validate_dataset(out)
    for check in checks:
        mark = 'ok  ' if check.ok else 'FAIL'
        detail = f' -- {check.detail}' if check.detail else ''
        sys.stdout.write(f'{mark} {check.what}{detail}\n')
    failed = sum(not c.ok for c in checks)
    sys.stdout.write(f'{len(checks) - failed} of {len(checks)} checks passed\n')
    return 1 if failed else 0


def run_bag(out: Path, *, compression: str, overwrite: bool, topics: list[str] | None) -> int:
    """Build ``OUT/bag/`` from a dataset folder."""
    from uw_dataset.errors import DatasetError, OutputError
    from uw_dataset.io.bag_export import build_bag

    out = Path(out)
    if not (out / RESOLVED_FILE).exists():
        raise DatasetError(f'{out}: no {RESOLVED_FILE}; run "uw-dataset simulate" first')
    target = out / 'bag'
    if target.exists() and not overwrite:
        raise OutputError(f'{target}: bag already exists; pass --overwrite to rebuild it')
    counts = build_bag(out, target, compression=compression, select=topics,
                       overwrite=overwrite)
    LOG.info('wrote %s: %d messages on %d topics', target, sum(counts.values()), len(counts))
    return 0


def run_info(bag: Path) -> int:
    """Print topics, types, counts, rates and duration of a rosbag2 bag."""
    import sys

    from uw_dataset.io.bag_info import bag_summary

    sys.stdout.write(bag_summary(Path(bag)))
    return 0
