# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The nodes' ROS parameters (issue 37 item 3) on real rclpy: described, read-only, declared
only where used, an integer accepted where a number is meant, and a bad value one line with
exit 2 (it was an InvalidParameterTypeException traceback)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import live_scenario
from uw_dataset.config.scenario import dump_scenario_yaml

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', '87')

rclpy = pytest.importorskip('rclpy', reason="rclpy not installed (pip install -e '.[test]' "
                                            'brings the ROS 2 Jazzy wheels)')


@pytest.fixture(scope='module')
def scenario(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp('params') / 'short.yaml'
    path.write_text(dump_scenario_yaml(live_scenario(0.5)))
    return path


def _node(module: str, scenario: Path, *params: str, timeout: float = 120.0):
    args = [sys.executable, '-m', 'uw_dataset.nodes', module, '--ros-args',
            '-p', f'scenario:={scenario}']
    for param in params:
        args += ['-p', param]
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, 'ROS_DOMAIN_ID': '88'})


@pytest.mark.parametrize('param, says', [
    ('real_time_factor:=abc', 'parameter real_time_factor: expected a number >= 0'),
    ('vehicle:=-1', 'parameter vehicle:'),
    ('vehicle:=1.5', 'parameter vehicle:'),
    ('publish_clock:=3', 'parameter publish_clock:'),
    ('startup_timeout_s:=-1', 'parameter startup_timeout_s: expected a number >= 0'),
])
def test_a_bad_parameter_is_one_line_and_exit_2(scenario, param, says):
    proc = _node('vehicle_simulator', scenario, param)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert len(lines) == 1 and lines[0].startswith('uw_dataset: error: ') and says in lines[0], \
        lines


def test_an_integer_real_time_factor_runs_the_vehicle(scenario):
    """``real_time_factor:=0`` on the command line is an integer: accepted as 0.0."""
    proc = _node('vehicle_simulator', scenario, 'real_time_factor:=0')
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert 'Traceback' not in proc.stderr


def test_parameters_are_described_read_only_and_declared_where_used(scenario):
    from rcl_interfaces.srv import DescribeParameters, ListParameters
    from rclpy.executors import SingleThreadedExecutor

    from uw_dataset.nodes.vehicle_simulator import VehicleSimulator
    from uw_dataset.nodes.waypoint_publisher import WaypointPublisher
    rclpy.init()
    try:
        vehicle = VehicleSimulator({'scenario': str(scenario), 'real_time_factor': 3})
        waypoints = WaypointPublisher({'scenario': str(scenario)})
        client = rclpy.create_node('uw_param_probe')
        executor = SingleThreadedExecutor()
        for node in (vehicle, waypoints, client):
            executor.add_node(node)

        def call(service_type, name, request):
            cli = client.create_client(service_type, name)
            assert cli.wait_for_service(timeout_sec=20.0), name
            future = cli.call_async(request)
            executor.spin_until_future_complete(future, timeout_sec=20.0)
            return future.result()

        described = call(DescribeParameters, '/vehicle_simulator/describe_parameters',
                         DescribeParameters.Request(names=['real_time_factor', 'vehicle',
                                                           'scenario']))
        by_name = {d.name: d for d in described.descriptors}
        assert all(d.read_only for d in by_name.values())
        assert 'as fast as the lockstep peers allow' in by_name['real_time_factor'].description
        assert by_name['vehicle'].integer_range[0].from_value == 0
        assert vehicle.params.real_time_factor == 3.0          # an integer, taken as a number
        listed = call(ListParameters, '/waypoint_publisher/list_parameters',
                      ListParameters.Request()).result.names
        assert {'scenario', 'vehicle', 'lockstep_window'} <= set(listed)
        assert not {'real_time_factor', 'lockstep_peers', 'out', 'render_folder'} & set(listed)
        from rclpy.parameter import Parameter
        result = vehicle.set_parameters([Parameter('real_time_factor', value=1.0)])[0]
        assert not result.successful                             # read-only
    finally:
        for node in (vehicle, waypoints, client):
            node.destroy_node()
        rclpy.shutdown()


def test_an_unknown_node_name_is_the_usage_line_and_exit_2(scenario):
    """``python -m uw_dataset.nodes NODE``: a name that is no node says which ones are."""
    proc = _node('vehicle_sim', scenario)
    assert proc.returncode == 2
    assert proc.stderr.startswith('usage: python -m uw_dataset.nodes {waypoint_publisher,'
                                  'vehicle_simulator,'), proc.stderr
    assert 'Traceback' not in proc.stderr


def test_every_console_script_is_a_node_of_the_entry_table():
    """setup.py's console scripts and nodes.entry.NODES name the same nodes, each a class."""
    import ast
    import importlib
    from uw_dataset.nodes.entry import NODES, has_package
    setup = (Path(__file__).resolve().parents[1] / 'setup.py').read_text()
    scripts = {node.value.split(' = ')[0]: node.value.split(' = ')[1]
               for node in ast.walk(ast.parse(setup)) if isinstance(node, ast.Constant)
               and isinstance(node.value, str) and ' = uw_dataset.nodes.' in node.value}
    assert scripts == {name: f'uw_dataset.nodes.entry:{name}' for name in NODES}
    for name, (cls, extra) in NODES.items():
        if not all(has_package(pkg) for pkg in extra):    # marine_acoustic_msgs: ros-msgs
            continue
        assert isinstance(getattr(importlib.import_module(f'uw_dataset.nodes.{name}'), cls),
                          type), name
