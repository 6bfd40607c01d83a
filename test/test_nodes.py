# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The node suite on real ROS 2 (rclpy 7.1 Jazzy wheels from PyPI, or a ROS install).

In one process and as six separate processes (``uw-dataset live``, the way the
launch file starts them): the recorder's bag and EuRoC folder equal the offline
``simulate`` + ``bag`` message by message. DDS discovery stays on this host.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from helpers import assert_live_equals_offline, live_scenario
from uw_dataset.cli.main import main
from uw_dataset.config.scenario import dump_scenario_yaml

# before rclpy starts: discovery confined to this host, a domain of our own
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', '87')

rclpy = pytest.importorskip('rclpy', reason="rclpy not installed (pip install -e '.[test]' "
                                            'brings the ROS 2 Jazzy wheels)')


@pytest.fixture(scope='module')
def offline(tmp_path_factory) -> tuple[Path, Path]:
    """The short live scenario simulated and bagged by the CLI: (scenario file, dataset)."""
    root = tmp_path_factory.mktemp('offline')
    path = root / 'short.yaml'
    path.write_text(dump_scenario_yaml(live_scenario(2.0)))
    assert main(['-q', 'simulate', str(path), '-o', str(root / 'out')]) == 0
    assert main(['-q', 'bag', str(root / 'out')]) == 0
    return path, root / 'out'


def _nodes(path: Path, out: Path) -> list:
    from uw_dataset.nodes.camera_publisher import CameraPublisher
    from uw_dataset.nodes.imu_simulator import ImuSimulator
    from uw_dataset.nodes.pressure_simulator import PressureSimulator
    from uw_dataset.nodes.recorder import Recorder
    from uw_dataset.nodes.vehicle_simulator import VehicleSimulator
    from uw_dataset.nodes.waypoint_publisher import WaypointPublisher
    common = {'scenario': str(path)}
    peers = 'imu_simulator,pressure_simulator,camera_publisher,recorder'
    return [Recorder({**common, 'out': str(out)}), WaypointPublisher(common),
            ImuSimulator(common), PressureSimulator(common), CameraPublisher(common),
            VehicleSimulator({**common, 'real_time_factor': 0.0, 'lockstep_peers': peers})]


def test_suite_in_one_process_records_the_offline_bag(offline, tmp_path):
    """All six nodes on one executor, as fast as possible: no sample lost at the end."""
    from rclpy.executors import MultiThreadedExecutor
    path, out = offline
    run = tmp_path / 'run'
    rclpy.init()
    nodes = []
    try:
        nodes = _nodes(path, run)
        executor = MultiThreadedExecutor()
        for node in nodes:
            executor.add_node(node)
        thread = threading.Thread(target=executor.spin, daemon=True)
        thread.start()
        thread.join(timeout=120)
        assert not thread.is_alive(), 'the suite did not finish'
        assert nodes[-1].stepper.done
        # the vehicle ends the shared context once all acknowledged the final step; the
        # recorder, which acknowledged when every stream was complete, may still be writing
        assert nodes[0].finished.wait(120), 'the recorder did not finish its files'
    finally:
        for node in nodes:      # gone from the graph: later runs must not see this vehicle
            node.destroy_node()
        rclpy.try_shutdown()
    assert_live_equals_offline(run / 'bag', out / 'bag')
    assert (run / 'euroc' / 'mav0' / 'imu0' / 'data.csv').exists()


def test_a_sample_stream_sends_each_sample_to_a_subscriber_and_batches_to_the_recorder():
    """nodes._common.SampleStream: the topic itself gets each sample while subscribed,
    <topic>/_records every chunk; both as rclpy reads them."""
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import Imu
    from std_msgs.msg import UInt8MultiArray
    from uw_dataset.nodes._common import (RECORD_QOS, SampleStream, imu_row, row_messages,
                                          unpack_records)
    rclpy.init()
    try:
        node = rclpy.create_node('sample_stream_test')
        stream = SampleStream(node, Imu, 'imu_t', RECORD_QOS)
        got: list = []
        batches: list = []
        node.create_subscription(Imu, 'imu_t', got.append, RECORD_QOS)
        node.create_subscription(UInt8MultiArray, 'imu_t/_records', batches.append, RECORD_QOS,
                                 raw=True)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        deadline = time.monotonic() + 20
        while (stream.pub.get_subscription_count() < 1 or
               stream.records.get_subscription_count() < 1) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        template = imu_row(Imu())
        gyro = np.arange(9.0).reshape(3, 3)
        stream.publish(row_messages([7, 8, 1_000_000_009], 'imu0', template,
                                    [(slice(13, 16), gyro), (slice(25, 28), -gyro)]))
        while (len(got) < 3 or not batches) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert [(m.header.stamp.sec, m.header.stamp.nanosec) for m in got] == [
            (0, 7), (0, 8), (1, 9)]
        assert [[m.angular_velocity.x, m.linear_acceleration.z] for m in got] == [
            [0.0, -2.0], [3.0, -5.0], [6.0, -8.0]]
        assert all(m.header.frame_id == 'imu0' and m.orientation.w == 1.0 for m in got)
        assert len(batches) == 1 and len(unpack_records(batches[0])) == 3
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_separate_processes_record_the_offline_bag_and_euroc_folder(offline, tmp_path):
    """``uw-dataset live``: six processes; the recorder finishes and every node leaves."""
    path, out = offline
    run = tmp_path / 'run'
    env = {**os.environ, 'ROS_DOMAIN_ID': str(int(os.environ['ROS_DOMAIN_ID']) + 1)}
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', 'live', str(path),
                           '-o', str(run), '--timeout', '240'], capture_output=True, text=True,
                          timeout=300, env=env)
    assert done.returncode == 0, done.stderr + ''.join(
        p.read_text() for p in (run / 'logs').glob('*.log'))
    assert 'x real time' in done.stderr
    # the bundled discovery profile (cli/live.DISCOVERY_PROFILE) is one Fast DDS reads
    assert not [p.name for p in (run / 'logs').glob('*.log') if 'XMLPARSER' in p.read_text()]
    assert_live_equals_offline(run / 'bag', out / 'bag')
    for folder in ('imu0', 'imu0_clean', 'pressure0', 'pressure0_clean'):
        live = np.loadtxt(run / 'euroc' / 'mav0' / folder / 'data.csv', delimiter=',')
        ours = np.loadtxt(out / 'mav0' / folder / 'data.csv', delimiter=',')
        np.testing.assert_allclose(live, ours, rtol=1e-12, atol=1e-12, err_msg=folder)
    live = np.loadtxt(run / 'euroc' / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv',
                      delimiter=',')
    ours = np.loadtxt(out / 'mav0' / 'state_groundtruth_estimate0' / 'data.csv', delimiter=',')
    np.testing.assert_allclose(live[:, :4], ours[:, :4], atol=1e-12)     # stamps, position
    np.testing.assert_allclose(live[:, 8:11], ours[:, 8:11], atol=1e-12)  # velocity


@pytest.fixture(scope='module')
def two_vehicles(tmp_path_factory) -> tuple[Path, Path]:
    """A two-vehicle scenario simulated and bagged offline: (scenario file, dataset)."""
    import yaml
    root = tmp_path_factory.mktemp('two')
    doc = yaml.safe_load(dump_scenario_yaml(live_scenario(1.5)))
    second = yaml.safe_load(yaml.safe_dump(doc['vehicles'][0]))
    second['id'] = '1'
    second['waypoints']['poses'][1]['pose'] = [-0.4, 0.3, 0.2, -0.1, 0.2, -0.4]
    doc['vehicles'].append(second)
    path = root / 'two.yaml'
    path.write_text(yaml.safe_dump(doc))
    assert main(['-q', 'simulate', str(path), '-o', str(root / 'out')]) == 0
    assert main(['-q', 'bag', str(root / 'out')]) == 0
    return path, root / 'out'


def test_live_runs_every_vehicle_each_in_its_namespace(two_vehicles, tmp_path):
    """``uw-dataset live`` on two vehicles: 11 processes, /mav0 and /mav1, one recorder;
    the bag equals the offline bag of the scenario, every topic message for message.
    ``--no-fork``: each a fresh interpreter (the other live tests fork them)."""
    path, out = two_vehicles
    run = tmp_path / 'run'
    env = {**os.environ, 'ROS_DOMAIN_ID': str(int(os.environ['ROS_DOMAIN_ID']) + 2)}
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', 'live', str(path),
                           '-o', str(run), '--timeout', '240', '--record-clock', '--no-fork'],
                          capture_output=True, text=True, timeout=300, env=env)
    logs = sorted(p.name for p in (run / 'logs').glob('*.log'))
    assert done.returncode == 0, done.stderr + ''.join(
        p.read_text() for p in (run / 'logs').glob('*.log'))
    assert logs == sorted(['recorder.log'] + [
        f'mav{v}.{n}.log' for v in '01' for n in (
            'waypoint_publisher', 'imu_simulator', 'pressure_simulator', 'camera_publisher',
            'vehicle_simulator')])
    assert_live_equals_offline(run / 'bag', out / 'bag')
    from rosbags.highlevel import AnyReader
    with AnyReader([run / 'bag']) as reader:
        topics = {c.topic: c.msgcount for c in reader.connections}
    for vid in '01':
        for topic in ('imu0', 'imu0_clean', 'pressure', 'cam0/camera_info'):
            assert topics[f'/mav{vid}/{topic}'] > 0, topic
    clock = topics['/clock']                     # recorded on request, from vehicle 0 alone
    assert clock == topics['/mav0/ground_truth/pose'], (clock, topics)
    for vid in '01':
        live = np.loadtxt(run / 'euroc' / f'mav{vid}' / 'imu0' / 'data.csv', delimiter=',')
        ours = np.loadtxt(out / f'mav{vid}' / 'imu0' / 'data.csv', delimiter=',')
        np.testing.assert_allclose(live, ours, rtol=1e-12, atol=1e-12)


def test_a_namespaced_renamed_suite_in_one_process(offline, tmp_path):
    """Relative names: under -r __ns:=/auv every topic is /auv/...; a renamed IMU node
    (-r __node:=imu_x) is its own lockstep peer by fully qualified name; use_sim_time
    does not stall the timers. The recorded bag is still the offline one."""
    from rclpy.executors import MultiThreadedExecutor

    from uw_dataset.nodes.camera_publisher import CameraPublisher
    from uw_dataset.nodes.imu_simulator import ImuSimulator
    from uw_dataset.nodes.pressure_simulator import PressureSimulator
    from uw_dataset.nodes.recorder import Recorder
    from uw_dataset.nodes.vehicle_simulator import VehicleSimulator
    path, out = offline
    run = tmp_path / 'run'
    common = {'scenario': str(path), 'use_sim_time': True}
    ns = ['--ros-args', '-r', '__ns:=/auv']
    peers = 'imu_x,pressure_simulator,/auv/camera_publisher,recorder'
    rclpy.init()
    nodes = []
    try:
        nodes = [Recorder({**common, 'out': str(run)}, cli_args=ns),
                 ImuSimulator(common, cli_args=ns + ['-r', '__node:=imu_x']),
                 PressureSimulator(common, cli_args=ns), CameraPublisher(common, cli_args=ns),
                 VehicleSimulator({**common, 'real_time_factor': 0.0, 'lockstep_peers': peers},
                                  cli_args=ns)]
        names = rclpy.create_node('uw_names_probe')
        executor = MultiThreadedExecutor()
        for node in nodes + [names]:
            executor.add_node(node)
        thread = threading.Thread(target=executor.spin, daemon=True)
        thread.start()
        seen: set[str] = set()
        while thread.is_alive() and '/auv/imu0' not in seen:
            seen |= {t for t, _ in names.get_topic_names_and_types()}
            thread.join(timeout=0.1)
        thread.join(timeout=120)
        assert not thread.is_alive(), 'the suite did not finish'
        assert nodes[0].finished.wait(120), 'the recorder did not finish its files'
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    assert {'/auv/imu0', '/auv/pressure', '/auv/cam0/camera_info', '/auv/ground_truth/odom',
            '/auv/vehicle_simulator/state', '/auv/vehicle_simulator/ack'} <= seen, sorted(seen)
    assert not {'/imu0', '/uw_dataset/state'} & seen
    assert nodes[-1].gate.acked.keys() == {'/auv/imu_x', '/auv/pressure_simulator',
                                           '/auv/camera_publisher', '/auv/recorder'}
    assert_live_equals_offline(run / 'bag', out / 'bag')


def test_the_vehicle_names_the_peers_missing_after_its_startup_timeout(offline):
    """A peer that never comes: exit 1 after startup_timeout_s, the peer named."""
    path, _ = offline
    env = {**os.environ, 'ROS_DOMAIN_ID': str(int(os.environ['ROS_DOMAIN_ID']) + 3)}
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.nodes', 'vehicle_simulator',
                           '--ros-args', '-p', f'scenario:={path}', '-p',
                           'lockstep_peers:=imu_simulator', '-p', 'startup_timeout_s:=2'],
                          capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 1, done.stderr
    assert 'lockstep peers not up within startup_timeout_s 2 s: /imu_simulator' in done.stderr


def test_a_vehicle_of_several_outside_its_namespace_is_one_line(two_vehicles):
    path, _ = two_vehicles
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.nodes', 'imu_simulator',
                           '--ros-args', '-p', f'scenario:={path}', '-p', 'vehicle:=1'],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1].startswith(
        'uw_dataset: error: namespace /: vehicle 1 of a scenario with 2 vehicles runs in a '
        'namespace ending in mav1 (--ros-args -r __ns:=/mav1')


_CRASH = """
import os, sys, threading, time
if 'imu_simulator' in sys.orig_argv:     # python -m uw_dataset.nodes imu_simulator ...
    def _crash():
        time.sleep(6.0)
        sys.stderr.write('ERROR injected crash of the imu node\\n')
        sys.stderr.flush()
        os._exit(3)
    threading.Thread(target=_crash, daemon=True).start()
"""


def test_live_stops_the_run_when_a_node_fails_and_keeps_the_part_recorded(tmp_path):
    """The supervision of ``uw-dataset live`` (the launch file's, where launch is missing):
    a node dying mid-run stops every node, is named in one line, exit 1; the recorder keeps
    what it had as OUT/bag.incomplete, and there is no OUT/bag or OUT/euroc."""
    path = tmp_path / 'long.yaml'
    path.write_text(dump_scenario_yaml(live_scenario(30.0)))
    inject = tmp_path / 'inject'
    inject.mkdir()
    (inject / 'sitecustomize.py').write_text(_CRASH)
    run = tmp_path / 'run'
    env = {**os.environ, 'ROS_DOMAIN_ID': str(int(os.environ['ROS_DOMAIN_ID']) + 4),
           'PYTHONPATH': os.pathsep.join([str(inject)] + sys.path)}
    started = time.monotonic()
    done = subprocess.run([sys.executable, '-m', 'uw_dataset.cli.main', 'live', str(path),
                           '-o', str(run), '--real-time-factor', '1', '--timeout', '120',
                           '--no-fork'],            # (the crash is injected at interpreter start)
                          capture_output=True, text=True, timeout=180, env=env)
    assert done.returncode == 1, done.stderr
    assert done.stderr.strip().splitlines()[-1] == (
        'uw-dataset: error: node imu_simulator failed (exit 3): ERROR injected crash of the '
        'imu node'), done.stderr
    assert time.monotonic() - started < 30.0              # not the 30 s of the sequence
    assert not (run / 'bag').exists() and not (run / 'euroc').exists()
    assert (run / 'bag.incomplete' / 'metadata.yaml').exists()
    recorder = (run / 'logs' / 'recorder.log').read_text()
    assert 'stopped before the end: the recorded part is' in recorder, recorder
    assert subprocess.run(['pgrep', '-f', str(path)], capture_output=True).returncode == 1


_FORK = """
import os, sys
from pathlib import Path
from uw_dataset.cli.node_process import can_fork, fork_node
assert can_fork()
tmp = Path(sys.argv[1])
child = fork_node('imu_simulator', ['--ros-args', '-p', f'scenario:={tmp / "missing.yaml"}'],
                  tmp / 'imu.log', dict(os.environ))
assert child.wait(timeout=60) == 2 and child.poll() == 2 and child.returncode == 2
unknown = fork_node('no_such_node', [], tmp / 'x.log', {})
assert unknown.wait(timeout=30) == 1
import rclpy
assert can_fork()               # imported (as live preloads it): forks
rclpy.init()
assert not can_fork()           # initialised: DDS threads would not survive, refused
try:
    fork_node('imu_simulator', [], tmp / 'y.log', {})
except RuntimeError as exc:
    print(exc)
"""


def test_a_forked_node_runs_the_node_and_passes_on_its_exit_and_log(tmp_path):
    """cli/node_process: what ``live`` supervises when it forks the nodes (from a fresh
    Python, as ``uw-dataset live`` is: this process has rclpy initialised, and refuses)."""
    done = subprocess.run([sys.executable, '-c', _FORK, str(tmp_path)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert 'rclpy is initialised in this process' in done.stdout
    log = (tmp_path / 'imu.log').read_text()
    assert f'uw_dataset: error: {tmp_path / "missing.yaml"}' in log, log
    assert 'KeyError' in (tmp_path / 'x.log').read_text()
    assert not (tmp_path / 'y.log').exists()


def test_a_missing_message_package_is_one_line_and_leaves_no_bag(offline, tmp_path):
    path, _ = offline
    run = tmp_path / 'run'
    hide = ("import sys; sys.modules['sensor_msgs'] = sys.modules['sensor_msgs.msg'] = None; "
            "sys.argv = ['recorder', '--ros-args', '-p', 'scenario:=%s', '-p', 'out:=%s']; "
            'from uw_dataset.nodes.entry import recorder; recorder()' % (path, run))
    done = subprocess.run([sys.executable, '-c', hide], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1] == (
        "uw_dataset: error: ROS 2 message package sensor_msgs is not installed: pip install "
        "'uw_dataset[ros]' (ROS 2 Jazzy wheels from PyPI) or apt install ros-jazzy-sensor-msgs")
    assert not run.exists() or not list(run.iterdir())


def test_recorded_tf_types_are_jazzy_s():
    """What the recorder writes without tf2_msgs has Jazzy's type hash."""
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    assert store.hash_rihs01('tf2_msgs/msg/TFMessage').startswith('RIHS01_e369d0f0')


@pytest.mark.skipif(shutil.which('ros2') is None, reason='ros2 CLI not on PATH (a ROS 2 '
                                                         'install; .github/workflows/ros2.yml)')
def test_launch_file_records_a_complete_bag_and_euroc_folder(offline, tmp_path):
    path, out = offline
    run = tmp_path / 'run'
    proc = subprocess.run(['ros2', 'launch', 'uw_dataset', 'simulate.launch.py',
                           f'scenario:={path}', f'out:={run}', 'real_time_factor:=0.0'],
                          capture_output=True, text=True, timeout=300, check=False)
    text = proc.stdout + proc.stderr
    assert (run / 'bag' / 'metadata.yaml').exists(), text
    # the recorder finished on its own: launch never signalled it
    assert re.search(r'\[recorder-\d+\]: process has finished cleanly', text), text
    assert not re.search(r"sending signal '\w+' to process\[recorder", text), text
    assert_live_equals_offline(run / 'bag', out / 'bag')
    for folder in ('imu0', 'imu0_clean', 'pressure0', 'state_groundtruth_estimate0', 'cam0'):
        assert (run / 'euroc' / 'mav0' / folder / 'data.csv').exists(), folder
