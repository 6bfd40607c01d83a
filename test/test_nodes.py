# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The rclpy nodes, where ROS 2 is installed (skipped, with the reason, elsewhere).

The logic they run (stepper, decimation, lockstep, noise stream, message
building) is tested without ROS in test_live.py, test_noise.py and test_bag.py.
"""
from __future__ import annotations

import shutil
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

from helpers import live_scenario
from uw_dataset.config.scenario import dump_scenario_yaml
from uw_dataset.core.dataset import synthesize_vehicle
from uw_dataset.core.simulate import simulate

rclpy = pytest.importorskip('rclpy', reason='rclpy not installed (ROS 2 Jazzy only; runs in '
                                            '.github/workflows/ros2.yml)')


def _short_scenario(tmp_path: Path) -> tuple[Path, object]:
    sc = live_scenario(2.0)
    path = tmp_path / 'short.yaml'
    path.write_text(dump_scenario_yaml(sc))
    return path, sc


def test_live_imu_equals_the_offline_imu(tmp_path):
    from rclpy.executors import MultiThreadedExecutor
    from uw_dataset.nodes.imu_simulator import ImuSimulator
    from uw_dataset.nodes.vehicle_simulator import VehicleSimulator

    path, sc = _short_scenario(tmp_path)
    rclpy.init()
    try:
        vehicle = VehicleSimulator({'scenario': str(path), 'real_time_factor': 0.0,
                                    'lockstep_peers': 'imu_simulator'})
        imu = ImuSimulator({'scenario': str(path)})
        listener = rclpy.create_node('listener')
        got: dict[str, list] = {'/imu0': [], '/imu0_clean': []}
        from sensor_msgs.msg import Imu
        from uw_dataset.nodes._common import SENSOR_QOS
        for topic in got:
            listener.create_subscription(Imu, topic, lambda m, t=topic: got[t].append(m),
                                         SENSOR_QOS)
        executor = MultiThreadedExecutor()
        for node in (vehicle, imu, listener):
            executor.add_node(node)
        thread = threading.Thread(target=executor.spin, daemon=True)
        thread.start()
        thread.join(timeout=120)
        assert vehicle.stepper.done
    finally:
        if rclpy.ok():
            rclpy.shutdown()
    offline = synthesize_vehicle(sc, sc.vehicles[0], simulate(sc)).imus[0]
    clean = np.array([[m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                       m.linear_acceleration.x, m.linear_acceleration.y,
                       m.linear_acceleration.z] for m in got['/imu0_clean']])
    assert clean.shape[0] == offline.gyro_clean.shape[0]
    np.testing.assert_allclose(clean, np.hstack([offline.gyro_clean, offline.accel_clean]),
                               atol=1e-9)
    noisy = np.array([[m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z]
                      for m in got['/imu0']])
    np.testing.assert_allclose(noisy, offline.gyro, atol=1e-9)


@pytest.mark.skipif(shutil.which('ros2') is None, reason='ros2 CLI not on PATH')
def test_launch_file_records_a_valid_bag_and_euroc_folder(tmp_path):
    path, _ = _short_scenario(tmp_path)
    out = tmp_path / 'run'
    proc = subprocess.run(['ros2', 'launch', 'uw_dataset', 'simulate.launch.py',
                           f'scenario:={path}', f'out:={out}', 'real_time_factor:=0.0'],
                          capture_output=True, text=True, timeout=300, check=False)
    assert (out / 'bag' / 'metadata.yaml').exists(), proc.stdout + proc.stderr
    from rosbags.highlevel import AnyReader
    with AnyReader([out / 'bag']) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts['/imu0'] == 401 and counts['/ground_truth/pose'] == 2001
    assert counts['/tf_static'] == 1
    assert (out / 'euroc' / 'mav0' / 'imu0' / 'data.csv').exists()
