# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Stage ``simulate``: scenario -> vehicle motion and sensor data -> the dataset folder."""
from __future__ import annotations

import logging
import shutil
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from uw_dataset.config.scenario import Scenario, VehicleSpec
from uw_dataset.core.simulate import Trajectory
from uw_dataset.core.system import System
from uw_dataset.errors import DatasetError
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['simulate', 'load_simulated', 'holds_simulation_of']

LOG = logging.getLogger(__name__)


def load_simulated(out: Path) -> Scenario:
    """Return the resolved scenario of a simulated dataset; DatasetError if there is none."""
    from uw_dataset.config.scenario import load_resolved_scenario
    layout = DatasetLayout(out)
    if not layout.resolved.exists():
        raise DatasetError(f'{out}: no {layout.resolved.name}; run "uw-dataset simulate" first')
    return load_resolved_scenario(layout.resolved)


def holds_simulation_of(out: Path, scenario: Scenario) -> bool:
    """Whether ``out`` holds a finished simulation of exactly this (resolved) scenario."""
    from uw_dataset.config.scenario import dump_scenario_yaml
    try:
        return DatasetLayout(out).resolved.read_text() == dump_scenario_yaml(scenario)
    except OSError:
        return False


def _controller_summary(system: System) -> dict[str, Any]:
    from uw_dataset.core.fossen_control import FossenDesign
    from uw_dataset.core.vehicle import ThesisModel
    design = system.design
    if isinstance(design, FossenDesign):
        poles = np.sort_complex(design.closed_loop_poles)
        return {'model': 'fossen',
                'lqr_K': [[float(v) for v in row] for row in design.K],
                'closed_loop_poles': [f'{complex(p):.6g}' for p in poles]}
    plant = system.plant
    assert isinstance(plant, ThesisModel)
    return {
        'open_loop_poles': [float(p) for p in np.sort(plant.open_loop_poles.real)],
        'lqr_K_diag_blocks': [[float(design.k_pos[i]), float(design.k_vel[i])]
                              for i in range(6)],
        'feedforward_P_diag': [float(p) for p in design.p_ref],
        'closed_loop_poles': [[f'{complex(p):.6g}' for p in row]
                              for row in design.closed_loop_poles],
    }


def _vehicle_summary(spec: VehicleSpec, system: System, traj: Trajectory) -> dict[str, Any]:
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
        **_controller_summary(system),
    }


def _warn_outside_motion(data: Any) -> None:
    """Say where a camera's exposure reaches past the simulated motion (held there)."""
    t_end = data.trajectory.stamps_ns[-1] * 1e-9
    for cam in data.cameras:
        if cam.exposure is None:
            continue
        late = int(np.sum(cam.exposure.end_s > t_end))
        if late:
            LOG.warning('vehicle %s %s: %d frame(s) exposed up to %.4f s past the end of the '
                        'motion (the last pose is held there; see exposure.csv)', data.spec.id,
                        cam.config.name, late, float(cam.exposure.end_s.max() - t_end))


def simulate(scenario_path: Path, out: Path, *, overwrite: bool,
             progress: Callable[[int, int], None] = lambda done, total: None,
             force: bool = False) -> None:
    """Simulate a scenario and write trajectories, sensor data and the dataset folders.

    OutputError before anything is written if the run will not fit the disk or the
    memory (pipeline/preflight.py) unless ``force``.
    """
    from uw_dataset import __version__
    from uw_dataset.config.scenario import dump_scenario_yaml, load_scenario
    from uw_dataset.core.dataset import synthesize_vehicle
    from uw_dataset.core.simulate import simulate_all
    from uw_dataset.core.system import build_systems
    from uw_dataset.io.output import atomic_write_text, output_folder
    from uw_dataset.pipeline.dataset_writer import write_dataset

    from uw_dataset.pipeline.preflight import check_fits, estimate_simulation
    scenario = load_scenario(scenario_path)
    check_fits(estimate_simulation(scenario), out, 'simulate', force=force)
    systems = build_systems(scenario, str(scenario_path))
    from uw_dataset.pipeline.navigation import check_can_cast, needs_scene, write_acoustic
    check_can_cast(scenario, str(scenario_path), out)
    layout = DatasetLayout(out)
    markers = (layout.resolved.name, layout.trajectory('0').name)
    with output_folder(out, markers=markers, overwrite=overwrite) as folder:
        trajs = simulate_all(scenario, systems=systems, progress=progress)
        vehicles = [synthesize_vehicle(scenario, spec, traj)
                    for spec, traj in zip(scenario.vehicles, trajs)]
        write_dataset(folder, scenario, vehicles)
        if needs_scene(scenario):
            # DVLs and altimeters cast against the world: build it (or reuse OUT/scene)
            from uw_dataset.pipeline.scene import ensure_scene
            ensure_scene(scenario, folder, None, overwrite=overwrite)
            write_acoustic(folder, scenario, vehicles)
        summary = {
            'uw_dataset_version': __version__,
            'samples': int(trajs[0].stamps_ns.size),
            'duration_s': float(trajs[0].stamps_ns[-1] / 1e9),
            'vehicles': [_vehicle_summary(spec, system, traj)
                         for spec, system, traj in zip(scenario.vehicles, systems, trajs)],
        }
        atomic_write_text(layout.summary, yaml.safe_dump(summary, sort_keys=False))
        # the resolved scenario goes last: its presence marks a finished run
        atomic_write_text(layout.resolved, dump_scenario_yaml(scenario))
        if layout.bag.is_dir():
            # a bag of the replaced dataset would contradict the new files
            shutil.rmtree(layout.bag)
            LOG.info('removed %s (built from the replaced dataset)', layout.bag)
    LOG.info('wrote %d samples (%.3f s) to %s', summary['samples'], summary['duration_s'], out)
    for data in vehicles:
        _warn_outside_motion(data)
    for spec, traj in zip(scenario.vehicles, trajs):
        if scenario.sequence.end_at_last_waypoint and not traj.last_waypoint_reached:
            LOG.warning('vehicle %s: the last waypoint was not reached within '
                        'sequence.duration_s', spec.id)
