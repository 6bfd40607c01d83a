# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Write a whole simulated dataset: trajectories, EuRoC folders, TUM, thesis CSV, Kalibr."""
from __future__ import annotations

from pathlib import Path

from uw_dataset.config.scenario import Scenario
from uw_dataset.core.dataset import VehicleData
from uw_dataset.io.euroc import mav_folder, write_vehicle_folder
from uw_dataset.io.kalibr import write_kalibr
from uw_dataset.io.thesis_csv import write_thesis_depth, write_thesis_imu
from uw_dataset.io.trajectory_csv import write_events, write_trajectory
from uw_dataset.io.tum import relative_to_first, write_tum

__all__ = ['trajectory_file', 'events_file', 'write_dataset']


def trajectory_file(vehicle_id: str, index: int) -> str:
    """``trajectory.csv`` for the first vehicle, ``trajectory_veh<id>.csv`` for the others."""
    return 'trajectory.csv' if index == 0 else f'trajectory_veh{vehicle_id}.csv'


def events_file(vehicle_id: str, index: int) -> str:
    """``waypoint_events.csv`` / ``waypoint_events_veh<id>.csv``."""
    return 'waypoint_events.csv' if index == 0 else f'waypoint_events_veh{vehicle_id}.csv'


def _tum_pair(folder: Path, stem: str, motion, origin_rotation, origin_position) -> None:
    write_tum(folder / f'{stem}.txt', motion.stamps_ns, motion.rotation, motion.position_m)
    rot, pos = relative_to_first(motion.rotation, motion.position_m, origin_rotation,
                                 origin_position)
    write_tum(folder / f'{stem}_ref.txt', motion.stamps_ns, rot, pos)


def write_dataset(out: Path, scenario: Scenario, vehicles: list[VehicleData]) -> None:
    """Write every file of a simulated dataset into ``out``."""
    out = Path(out)
    seq = scenario.sequence.id
    for index, data in enumerate(vehicles):
        vid = data.spec.id
        write_trajectory(out / trajectory_file(vid, index), data.trajectory)
        write_events(out / events_file(vid, index), data.trajectory.events)
        write_vehicle_folder(out, scenario, data)
        write_kalibr(mav_folder(out, vid) / 'kalibr', data)
        tum = out / 'tum'
        base = data.base_link
        origin_r, origin_p = base.rotation[0], base.position_m[0]
        _tum_pair(tum, f'mav{vid}_base_link', base, origin_r, origin_p)
        for imu in data.imus:
            _tum_pair(tum, f'mav{vid}_{imu.config.name}', imu.motion, origin_r, origin_p)
            stem = out / 'thesis' / f'seq{seq}_veh{vid}_{imu.config.name}'
            write_thesis_imu(stem.with_name(stem.name + '.csv'), imu.motion.stamps_ns,
                             imu.gyro, imu.accel)
            write_thesis_imu(stem.with_name(stem.name + '_clean.csv'), imu.motion.stamps_ns,
                             imu.gyro_clean, imu.accel_clean)
        for cam in data.cameras:
            _tum_pair(tum, f'mav{vid}_{cam.config.name}', cam.motion, origin_r, origin_p)
        for pressure in data.pressures:
            write_thesis_depth(out / 'thesis' / f'seq{seq}_veh{vid}_{pressure.config.name}.csv',
                               pressure.stamps_ns, pressure.depth_m)
