# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Write a whole simulated dataset: trajectories, EuRoC folders, TUM, thesis CSV, Kalibr."""
from __future__ import annotations

from pathlib import Path

from uw_dataset.config.scenario import Scenario
from uw_dataset.core.dataset import VehicleData
from uw_dataset.io.euroc import write_vehicle_folder
from uw_dataset.io.kalibr import write_kalibr
from uw_dataset.io.thesis_csv import write_thesis_depth, write_thesis_imu
from uw_dataset.io.trajectory_csv import write_events, write_trajectory
from uw_dataset.io.tum import relative_to_first, write_tum
from uw_dataset.pipeline.layout import DatasetLayout

__all__ = ['write_dataset']


def _tum_pair(layout: DatasetLayout, vehicle_id: str, sensor: str, motion, origin_rotation,
              origin_position, start_ns: int) -> None:
    stamps = motion.stamps_ns + start_ns
    write_tum(layout.tum(vehicle_id, sensor), stamps, motion.rotation, motion.position_m)
    rot, pos = relative_to_first(motion.rotation, motion.position_m, origin_rotation,
                                 origin_position)
    write_tum(layout.tum(vehicle_id, sensor, relative=True), stamps, rot, pos)


def write_dataset(out: Path, scenario: Scenario, vehicles: list[VehicleData]) -> None:
    """Write every file of a simulated dataset into ``out``.

    trajectory.csv and the waypoint events keep sim time (from 0); every other file's
    stamps are sim time + ``sequence.start_time``.
    """
    layout = DatasetLayout(out)
    seq, start = scenario.sequence.id, scenario.sequence.start_time_ns
    for index, data in enumerate(vehicles):
        vid = data.spec.id
        write_trajectory(layout.trajectory(vid, index), data.trajectory)
        write_events(layout.events(vid, index), data.trajectory.events)
        write_vehicle_folder(layout.mav(vid), scenario, data)
        write_kalibr(layout.kalibr(vid), data)
        base = data.base_link
        origin_r, origin_p = base.rotation[0], base.position_m[0]
        _tum_pair(layout, vid, 'base_link', base, origin_r, origin_p, start)
        for imu in data.imus:
            name = imu.config.name
            _tum_pair(layout, vid, name, imu.motion, origin_r, origin_p, start)
            stamps = imu.motion.stamps_ns + start
            write_thesis_imu(layout.thesis(seq, vid, name), stamps, imu.gyro, imu.accel)
            write_thesis_imu(layout.thesis(seq, vid, name, '_clean'), stamps,
                             imu.gyro_clean, imu.accel_clean)
        for cam in data.cameras:
            _tum_pair(layout, vid, cam.config.name, cam.motion, origin_r, origin_p, start)
        for pressure in data.pressures:
            write_thesis_depth(layout.thesis(seq, vid, pressure.config.name),
                               pressure.stamps_ns + start, pressure.depth_m)
