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
    from uw_dataset.core.simulate import build_system, simulate_all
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


def run_render(out: Path, *, scene_blend: Path, blender: Path | None, samples: int | None,
               device: str, progress: Any, preset: str = 'balanced',
               deterministic: bool = False) -> int:
    """Render every camera frame of a simulated dataset inside a Blender scene."""
    import importlib.util
    import json
    import os
    import subprocess
    import sys

    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.core.rotations import quaternions_wxyz_matrices
    from uw_dataset.errors import ConfigError, DatasetError, UwDatasetError
    from uw_dataset.io.euroc import CAM_GT_HEADER, mav_folder
    from uw_dataset.io.fast_csv import read_table_file
    from uw_dataset.io.output import atomic_write_text
    from uw_dataset.io.render_export import export_camera_frames

    out = Path(out)
    if not (out / RESOLVED_FILE).exists():
        raise DatasetError(f'{out}: no {RESOLVED_FILE}; run "uw-dataset simulate" first')
    if not Path(scene_blend).exists():
        raise ConfigError(f'{scene_blend}: no such scene file')
    if blender is None and importlib.util.find_spec('bpy') is None:
        raise ConfigError('no bpy and no Blender binary: pip install "uw_dataset[render]" '
                          '(the bpy 5.0.1 wheel, Python 3.11) or pass --blender PATH')
    scenario = load_scenario(out / RESOLVED_FILE)
    frames, cameras, poses = [], {}, {}
    for spec in scenario.vehicles:
        for cam in spec.sensors.cameras:
            key = f'mav{spec.id}_{cam.name}'
            gt = read_table_file(mav_folder(out, spec.id) / cam.name / 'groundtruth.csv', 8,
                                 header=CAM_GT_HEADER)
            rot = quaternions_wxyz_matrices(gt[:, 4:8])
            poses[key] = (spec, cam, gt[:, 0].astype(np.int64), rot, gt[:, 1:4])
            cameras[key] = {'lens_mm': cam.lens_mm, 'sensor_width_mm': cam.sensor_width_mm,
                            'width': cam.resolution[0], 'height': cam.resolution[1],
                            'f_stop': cam.f_stop, 'focus_distance_m': cam.focus_distance_m}
            frames += [{'camera': key, 'stamp_ns': int(s), 'rotation_world_optical': r.tolist(),
                        'position_m': p.tolist()}
                       for s, r, p in zip(gt[:, 0].astype(np.int64), rot, gt[:, 1:4])]
    render_dir = out / 'render'
    render_dir.mkdir(exist_ok=True)
    objects = []
    if scenario.scene.markers:
        from uw_dataset.core.markers import platform_matrix
        from uw_dataset.io.markers import write_markers_csv, write_platform_texture
        write_markers_csv(out / 'scene' / 'markers.csv', scenario.scene.markers)
        for platform in scenario.scene.markers:
            texture = write_platform_texture(out / 'scene' / f'{platform.name}.png', platform)
            objects.append({'kind': 'image_plane', 'name': platform.name,
                            'image': str(texture.resolve()), 'size_m': platform.size_m,
                            'matrix_world': platform_matrix(platform).tolist()})
    job = {'scene_blend': str(Path(scene_blend).resolve()), 'objects': objects,
           'output_dir': str((render_dir / 'worker').resolve()),
           'settings': {'preset': preset, 'samples': samples, 'device': device,
                        'seed': scenario.seed, 'deterministic': deterministic},
           'cameras': cameras, 'frames': frames}
    job_path = render_dir / 'job.json'
    atomic_write_text(job_path, json.dumps(job, indent=1))
    if blender is not None:
        worker = Path(__file__).resolve().parents[1] / 'render' / 'worker.py'
        env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
        cmd = [str(blender), '--background', '--python-exit-code', '2', '--python',
               str(worker), '--', str(job_path)]
    else:
        env = dict(os.environ)
        cmd = [sys.executable, '-m', 'uw_dataset.render.worker', str(job_path)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)
    done = 0
    for line in proc.stdout:
        if line.startswith('uw_dataset: frame'):
            done += 1
            progress(done, len(frames))
    err = proc.stderr.read()
    code = proc.wait()
    if code != 0:
        last = [x for x in err.splitlines() if x.strip()][-1:] or [f'exit code {code}']
        raise (ConfigError if code == 2 else UwDatasetError)(f'render worker: {last[0]}')
    for key, (spec, cam, stamps, rot, pos) in poses.items():
        export_camera_frames(out, render_dir / 'worker', sequence_id=scenario.sequence.id,
                             vehicle_id=spec.id, camera=cam.name, camera_type=cam.type,
                             camera_number=cam.number, stamps=[int(s) for s in stamps],
                             r_world_optical=rot, p_world_optical=pos, render_key=key)
    LOG.info('rendered %d frames into %s', len(frames), out)
    return 0
