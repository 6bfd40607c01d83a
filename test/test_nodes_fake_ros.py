# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The node suite wired together over an in-process stand-in for rclpy (fake_rclpy).

Not a ROS test (test_nodes.py is): it runs our node code end to end -- vehicle
as fast as possible in lockstep with the sensor nodes, the recorder writing a
bag and an EuRoC folder -- and checks the live data equal the offline CLI's.
"""
from __future__ import annotations

import importlib
import sys
import time

import numpy as np
import pytest

from helpers import live_scenario
from uw_dataset.config.scenario import dump_scenario_yaml
from uw_dataset.core.dataset import synthesize_vehicle
from uw_dataset.core.simulate import simulate

pytest.importorskip('rosbags', reason='rosbags not installed')


@pytest.fixture
def fake_ros(monkeypatch):
    saved = dict(sys.modules)
    import fake_rclpy
    fake_rclpy.BUS.__init__()
    fake_rclpy.install()
    for name in [m for m in sys.modules if m.startswith('uw_dataset.nodes')]:
        del sys.modules[name]
    yield fake_rclpy
    sys.modules.clear()
    sys.modules.update(saved)


def test_suite_records_the_same_data_as_the_cli(fake_ros, tmp_path, monkeypatch):
    sc = live_scenario(1.0)
    path = tmp_path / 's.yaml'
    path.write_text(dump_scenario_yaml(sc))
    out = tmp_path / 'run'
    nodes = importlib.import_module('uw_dataset.nodes')
    assert nodes
    mods = {name: importlib.import_module(f'uw_dataset.nodes.{name}') for name in
            ('waypoint_publisher', 'vehicle_simulator', 'imu_simulator', 'pressure_simulator',
             'camera_publisher', 'recorder')}
    common = {'scenario': str(path)}
    recorder = mods['recorder'].Recorder({**common, 'out': str(out)})
    mods['waypoint_publisher'].WaypointPublisher(common)
    mods['imu_simulator'].ImuSimulator(common)
    mods['pressure_simulator'].PressureSimulator(common)
    mods['camera_publisher'].CameraPublisher(common)
    vehicle = mods['vehicle_simulator'].VehicleSimulator(
        {**common, 'real_time_factor': 0.0,
         'lockstep_peers': 'imu_simulator,pressure_simulator,camera_publisher,recorder'})
    t0 = time.monotonic()
    fake_ros.spin_timers()
    assert vehicle.stepper.done and time.monotonic() - t0 < 120
    recorder.close()

    from rosbags.highlevel import AnyReader
    with AnyReader([out / 'bag']) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        imu = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
               if c.topic == '/imu0']
    assert counts['/ground_truth/pose'] == 1001 and counts['/tf'] == 1001
    assert counts['/imu0'] == counts['/imu0_clean'] == counts['/pressure'] == 201
    assert counts['/cam0/camera_info'] == 11 and counts['/tf_static'] == 1
    offline = synthesize_vehicle(sc, sc.vehicles[0], simulate(sc)).imus[0]
    live = np.array([[m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                      m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z]
                     for m in imu])
    np.testing.assert_allclose(live, np.hstack([offline.gyro, offline.accel]), atol=1e-9)
    euroc = np.loadtxt(out / 'euroc' / 'mav0' / 'imu0_clean' / 'data.csv', delimiter=',',
                       comments='#')
    np.testing.assert_allclose(euroc[:, 4:7], offline.accel_clean, atol=1e-9)
