# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The ROS-free logic of the live nodes: decimation, pacing, lockstep, parameters."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import simulated
from helpers import live_scenario, scenario
from uw_dataset.core.live import (Decimator, GateWaits, LockstepGate, Pacer,
                                  parse_node_parameters)
from uw_dataset.core.simulate import ThesisStepper
from uw_dataset.base.timebase import stamps_ns
from uw_dataset.errors import ConfigError


def test_decimator_takes_the_same_samples_as_the_offline_export():
    stamps = stamps_ns(2001, 1000)
    taken = [s for s in stamps if Decimator(1000, 200).takes(int(s))]
    np.testing.assert_array_equal(taken, stamps[::5])
    odd = stamps_ns(301, 300)           # 1e9 / 300 is not an integer number of ns
    np.testing.assert_array_equal([s for s in odd if Decimator(300, 30).takes(int(s))],
                                  odd[::10])
    with pytest.raises(ConfigError):
        Decimator(1000, 300)


def test_pacer_real_time_and_as_fast_as_possible():
    assert Pacer(1000, 1.0).due(0.0105, 10 ** 6) == 10
    assert Pacer(1000, 10.0).due(0.0105, 10 ** 6) == 105
    assert Pacer(1000, 1.0).due(100.0, 500) == 500
    assert Pacer(1000, 0.0).due(0.0, 500) == 500
    with pytest.raises(ConfigError, match='real_time_factor'):
        Pacer(1000, -1.0)


def test_lockstep_gate_waits_for_the_slowest_peer():
    gate = LockstepGate(['imu', 'camera'], window=10)
    assert gate.allowed_until() == -1           # nobody is up yet: publish nothing
    gate.ack('imu', 100)
    assert gate.allowed_until() == -1           # camera has not reported
    gate.ack('camera', 40)
    assert gate.allowed_until() == 50
    gate.ack('camera', 30)                      # out-of-order acks never move it back
    assert gate.allowed_until() == 50
    gate.ack('stranger', 10 ** 9)
    assert gate.allowed_until() == 50
    assert LockstepGate([], 5).allowed_until() > 10 ** 15
    assert gate.slowest() == 'camera' and LockstepGate([], 5).slowest() is None


def test_gate_waits_are_charged_to_the_peer_that_held_the_publisher_back():
    waits = GateWaits()
    waits.update(1.0, None)
    assert waits.summary() == ''                # never waited: nothing to say
    waits.update(2.0, 'recorder')               # held back from 2.0 s
    waits.update(2.5, 'recorder')
    waits.update(3.0, None)                     # 1 s for the recorder
    waits.update(4.0, 'imu')
    waits.update(4.25, 'recorder')              # the imu caught up, the recorder did not
    waits.update(4.5, None)
    assert waits.total_s == {'recorder': 1.25, 'imu': 0.25}
    assert waits.summary() == ('1.500 s held back by the lockstep window (recorder 1.250 s, '
                               'imu 0.250 s)')


def test_stepper_chunks_equal_the_offline_trajectory():
    scenario, traj = simulated('demo.yaml')
    stepper = ThesisStepper(scenario)
    rows = []
    rng = np.random.default_rng(1)
    while not stepper.done:
        buf = np.zeros((int(rng.integers(1, 400)), 24))
        n = stepper.advance(buf)
        rows.append(buf[:n])
    np.testing.assert_array_equal(np.vstack(rows), traj.data)
    assert stepper.events() == traj.events


def test_node_parameters():
    p = parse_node_parameters({'scenario': 'config/demo.yaml', 'real_time_factor': 0,
                               'lockstep_peers': 'imu_simulator,camera_publisher'})
    assert p.real_time_factor == 0.0
    assert p.lockstep_peers == ('imu_simulator', 'camera_publisher')
    for bad, message in (({}, 'parameter scenario'),
                         ({'scenario': 'a', 'real_time_factor': -2}, 'real_time_factor'),
                         ({'scenario': 'a', 'vehicle': -1}, 'parameter vehicle'),
                         ({'scenario': 'a', 'lockstep_window': 0}, 'lockstep_window'),
                         ({'scenario': 'a', 'speed': 2}, 'parameter speed: unknown')):
        with pytest.raises(ConfigError, match=message):
            parse_node_parameters(bad)


def test_ground_truth_step_is_the_gcd_of_the_sensor_decimations():
    from uw_dataset.core.live import ground_truth_step
    sc = live_scenario(1.0)                       # sim 1000 Hz, imu 200 Hz, camera 10 Hz
    assert ground_truth_step(sc) == 5              # imu0's: the offline ground truth's rate
    odd = scenario([[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]],
                   extra={'sensors': {'pressure': [{'rate_hz': 125}]}})
    assert ground_truth_step(odd) == 1             # 200 Hz and 125 Hz: only every step is common


def test_stream_completeness_knows_when_every_stream_reached_a_step():
    from uw_dataset.core.live import StreamCompleteness
    done = StreamCompleteness({'/imu0': 5, '/cam0/camera_info': 100, '/tf_static': None})
    assert done.complete_until() == -1
    done.received('/imu0', 0)
    done.received('/cam0/camera_info', 0)
    assert done.complete_until() == -1             # /tf_static not yet
    done.received('/tf_static', 0)
    assert done.complete_until() == 4
    for step in range(5, 105, 5):
        done.received('/imu0', step)
    assert done.complete_until() == 99             # the camera's next frame is due at 100
    assert done.missing(100) == ['/cam0/camera_info']
    done.received('/cam0/camera_info', 100)
    assert done.complete_until() == 104 and done.missing(100) == []


def test_stream_completeness_kept_between_messages_equals_its_definition():
    """The bound it keeps between messages is, after every message, the min over streams."""
    from uw_dataset.core.live import StreamCompleteness
    rng = np.random.default_rng(3)
    steps = {'/imu0': 5, '/imu0_clean': 5, '/pressure': 20, '/cam0/pose': 100, '/tf_static': None}
    done = StreamCompleteness(steps)
    last: dict[str, int] = {}
    for _ in range(3000):                   # streams interleaved at random, some samples twice
        topic = list(steps)[rng.integers(len(steps))]
        step = (last.get(topic, -1) + int(rng.integers(0, 3)) * (steps[topic] or 1))
        done.received(topic, step)
        last[topic] = max(last.get(topic, -1), step)
        expected = -1 if set(last) != set(steps) else min(
            2 ** 62 if d is None else last[t] + d - 1 for t, d in steps.items())
        assert done.complete_until() == expected


def test_a_sparse_stream_is_complete_up_to_its_first_announced_sample_not_received():
    """A DVL's twist exists only with a fix: the Dvl message announces it, in either order."""
    from uw_dataset.core.live import StreamCompleteness
    done = StreamCompleteness({'/dvl0': 100}, sparse=('/dvl0/twist',))
    done.received('/dvl0', 0)
    done.expect('/dvl0/twist', 0)
    assert done.complete_until() == -1 and done.missing(0) == ['/dvl0/twist']
    done.received('/dvl0/twist', 0)
    assert done.complete_until() == 99
    done.received('/dvl0', 100)                    # no fix at 100: no twist is owed
    assert done.complete_until() == 199
    done.received('/dvl0/twist', 200)              # the twist overtook its Dvl message
    done.received('/dvl0', 200)
    done.expect('/dvl0/twist', 200)
    assert done.complete_until() == 299 and done.missing(200) == []
    done.received('/dvl0', 300)
    done.expect('/dvl0/twist', 300)
    assert done.complete_until() == 299 and done.missing(300) == ['/dvl0/twist']


def _peers(nodes) -> list[str]:
    vehicle = [n for n in nodes if n.executable == 'vehicle_simulator']
    return [p for v in vehicle for p in dict(v.parameters)['lockstep_peers'].split(',')]


def test_suite_nodes_add_the_acoustic_nodes_only_for_their_sensors():
    from uw_dataset.core.live import suite_nodes
    nodes = suite_nodes(live_scenario(1.0))
    names = [n.executable for n in nodes]
    assert 'dvl_simulator' not in names and 'sonar_simulator' not in names
    assert names[0] == 'recorder' and names[-1] == 'vehicle_simulator'
    assert {n.namespace for n in nodes} == {'/'}           # one vehicle: today's names
    assert _peers(nodes) == ['/imu_simulator', '/pressure_simulator', '/camera_publisher',
                             '/recorder']
    sonar = scenario([[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]],
                     extra={'sensors': {'sonar': [{}], 'altimeter': [{}]}})
    nodes = suite_nodes(sonar)
    assert {'/dvl_simulator', '/sonar_simulator'} <= set(_peers(nodes)) & {n.fqn for n in nodes}


def test_suite_nodes_run_every_vehicle_in_its_namespace():
    """Two vehicles: each its nodes under /NS/mav<id>, one recorder, one /clock."""
    from uw_dataset.core.live import suite_nodes
    two = live_scenario(1.0)
    two = dataclasses.replace(two, vehicles=(two.vehicles[0], dataclasses.replace(
        two.vehicles[0], id='1')))
    nodes = suite_nodes(two, 'auv')
    assert [n.fqn for n in nodes if n.executable == 'recorder'] == ['/auv/recorder']
    for vid in ('0', '1'):
        ns = f'/auv/mav{vid}'
        mine = [n for n in nodes if n.namespace == ns]
        assert [n.executable for n in mine] == ['waypoint_publisher', 'imu_simulator',
                                                'pressure_simulator', 'camera_publisher',
                                                'vehicle_simulator']
        vehicle = dict(mine[-1].parameters)
        assert vehicle['lockstep_peers'].split(',') == [
            f'{ns}/imu_simulator', f'{ns}/pressure_simulator', f'{ns}/camera_publisher',
            '/auv/recorder']
        assert vehicle['publish_clock'] == (vid == '0')
        assert {dict(n.parameters)['vehicle'] for n in mine} == {int(vid)}
    assert len({n.label for n in nodes}) == len(nodes)      # one log file each


def test_each_node_is_given_the_run_settings_it_takes(tmp_path):
    """One table (core.live.RUN_PARAMETERS) says which node takes which run setting; the
    command lines `live` starts follow it, and every setting is a documented parameter."""
    from uw_dataset.cli.live import _command, _RunOptions
    from uw_dataset.core.live import RUN_PARAMETERS, SuiteNode
    from uw_dataset.nodes.parameters import PARAMETERS
    run = _RunOptions(scenario=tmp_path / 's.yaml', out=tmp_path / 'out', real_time_factor=1,
                      render_folder=None, record_clock=True)

    def given(name):
        args = _command(SuiteNode(name, '/mav0'), run)
        assert args[args.index('-r') + 1] == '__ns:=/mav0'
        return dict(a.split(':=', 1) for a in args[args.index('--ros-args') + 1:]
                    if ':=' in a and not a.startswith('__'))

    assert given('recorder') == {'scenario': str(run.scenario.resolve()),
                                 'ground_truth_tf': 'base_link_gt',
                                 'out': str(run.out.resolve()), 'record_clock': 'true'}
    assert given('vehicle_simulator') == {'scenario': str(run.scenario.resolve()),
                                          'ground_truth_tf': 'base_link_gt',
                                          'real_time_factor': '1.0'}
    assert given('imu_simulator') == {'scenario': str(run.scenario.resolve())}
    assert set(RUN_PARAMETERS) <= set(PARAMETERS)


def test_live_without_rclpy_is_one_line_naming_the_install(tmp_path, capsys, monkeypatch):
    import importlib.util

    from uw_dataset.cli.main import main
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, 'find_spec',
                        lambda name, *a: None if name == 'rclpy' else real(name, *a))
    code = main(['live', 'config/demo.yaml', '-o', str(tmp_path / 'run')])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("uw-dataset: error: ROS 2 package rclpy is not installed: pip "
                             "install 'uw_dataset[ros]'")
    assert not (tmp_path / 'run').exists()


def test_step_of_stamp_inverts_stamp_ns_on_every_grid():
    """The one stamp -> step conversion (base.timebase) is exact where float rounding is not.

    At 1024 Hz a step's stamp is k * 976 562.5 ns rounded half up; ``round()`` of the float
    ratio (what five places computed before) rounds halves to even and loses digits past
    2^53.
    """
    from uw_dataset.base.timebase import stamp_ns, step_of_stamp
    for sim_hz in (1, 7, 200, 1000, 1024, 99_991, 100_000):
        for k in (*range(2000), 10 ** 12 + 3, 2 ** 53 + 1):
            assert step_of_stamp(stamp_ns(k, sim_hz), sim_hz) == k, (sim_hz, k)
    assert stamp_ns(1, 1024) == 976_563 and int(round(1 * 1e9 / 1024)) == 976_562


def test_the_nodes_get_the_discovery_profile_unless_the_user_chose_their_own():
    from uw_dataset.cli.live import DISCOVERY_PROFILE, node_environment
    assert DISCOVERY_PROFILE.is_file()
    env = node_environment({})
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(DISCOVERY_PROFILE)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert node_environment({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})[
        'ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    for own in ({'FASTRTPS_DEFAULT_PROFILES_FILE': '/mine.xml'},
                {'FASTDDS_DEFAULT_PROFILES_FILE': '/mine.xml'}):
        env = node_environment(own)
        assert [env.get(k) for k in own] == ['/mine.xml']
        assert str(DISCOVERY_PROFILE) not in env.values()
    assert 'FASTRTPS_DEFAULT_PROFILES_FILE' not in node_environment(
        {'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'})
