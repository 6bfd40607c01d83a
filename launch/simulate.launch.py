# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Start the uw_dataset node suite from one scenario file.

ros2 launch uw_dataset simulate.launch.py scenario:=/path/scenario.yaml out:=/tmp/run
    [real_time_factor:=1.0] [render_folder:=/path/render] [ground_truth_tf:=base_link_gt]
    [namespace:=/auv] [use_sim_time:=false] [record_clock:=false]

Every vehicle of the scenario runs, each in its namespace (core.live.suite_nodes:
the run's namespace for one vehicle, <namespace>/mav<id> for each of several), with
one recorder for all in the run's namespace; an enclosing PushRosNamespace is
honoured. real_time_factor 0 runs as fast as possible; the vehicles then wait for
their sensor nodes (lockstep), so nothing is dropped. At the end of the sequence
every node acknowledges the final step, the recorder closes the bag, writes the
EuRoC folder and exits on its own once the vehicles have left; the launch shuts down
when the recorder exits (so it is never signalled mid-export; sigterm_timeout covers
a long export should the launch be stopped by hand) or when any other node exits
non-zero (the shutdown's reason names it). A vehicle with a DVL, altimeter or
sonar also gets dvl_simulator / sonar_simulator, which cast against
<out>/scene/scene.ply: build it first (uw-dataset scene SCENARIO -o OUT).
"""
import functools
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import (DeclareLaunchArgument, EmitEvent, OpaqueFunction,
                            RegisterEventHandler)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def _run_namespace(context):
    """Return the run's namespace: the argument, inside any namespace pushed around the launch."""
    given = LaunchConfiguration('namespace').perform(context).strip()
    if given.startswith('/'):
        return given
    pushed = context.launch_configurations.get('ros_namespace', '') or ''
    return '/'.join(p for p in (pushed.strip('/'), given.strip('/')) if p)


def _suite(context):
    """Return the nodes the scenario needs (core.live.suite_nodes), the recorder first."""
    from uw_dataset.config.scenario import load_scenario
    from uw_dataset.core.live import run_parameters, suite_nodes
    nodes = suite_nodes(load_scenario(LaunchConfiguration('scenario').perform(context)),
                        _run_namespace(context))
    # typed explicitly: launch would otherwise YAML-parse the strings ('' -> null, '0' -> int)
    scenario = ParameterValue(LaunchConfiguration('scenario'), value_type=str)
    out = ParameterValue(LaunchConfiguration('out'), value_type=str)
    gt_tf = ParameterValue(LaunchConfiguration('ground_truth_tf'), value_type=str)
    sim_time = ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool)
    settings = {       # which node takes which: core.live.RUN_PARAMETERS
        'real_time_factor': ParameterValue(LaunchConfiguration('real_time_factor'),
                                           value_type=float),
        'ground_truth_tf': gt_tf, 'out': out,
        'render_folder': ParameterValue(LaunchConfiguration('render_folder'), value_type=str),
        'record_clock': ParameterValue(LaunchConfiguration('record_clock'), value_type=bool)}
    actions = []
    for suite_node in nodes:
        name = suite_node.executable
        extra = {'sigterm_timeout': '120'} if name == 'recorder' else {}
        node = Node(package='uw_dataset', executable=name, name=name,
                    namespace=suite_node.namespace, output='screen',
                    parameters=[{'scenario': scenario, 'use_sim_time': sim_time,
                                 **dict(suite_node.parameters),
                                 **run_parameters(name, settings)}],
                    **extra)
        actions.append(node)
        # the recorder's exit ends the run; any other node's failure ends it too, named
        actions.append(RegisterEventHandler(OnProcessExit(
            target_action=node, on_exit=functools.partial(_on_exit, suite_node.fqn,
                                                          name == 'recorder'))))
    return actions


def _on_exit(name, is_recorder, event, context):
    """Shut the launch down when the recorder exits or another node fails."""
    if is_recorder or event.returncode != 0:
        reason = f'{name} exited with {event.returncode}'
        return [EmitEvent(event=Shutdown(reason=reason))]
    return []


def generate_launch_description():
    """Declare the arguments and the nodes of the scenario."""
    share = get_package_share_directory('uw_dataset')
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value=os.path.join(share, 'config',
                                                                     'demo.yaml'),
                              description='Scenario YAML file.'),
        DeclareLaunchArgument('out', default_value='/tmp/uw_dataset_run',
                              description='Output folder: OUT/bag and OUT/euroc.'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0',
                              description='Pace of the vehicle; 0 as fast as the peers allow.'),
        DeclareLaunchArgument('render_folder', default_value='',
                              description='A rendered dataset whose images go into the bag.'),
        DeclareLaunchArgument('ground_truth_tf', default_value='base_link_gt',
                              description='Frame the ground truth moves on /tf: base_link_gt, '
                                          'base_link or none.'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='ROS namespace of the run: topics NS/imu0, ...; '
                                          'with several vehicles NS/mav<id>/imu0, ... '
                                          '(relative: inside any pushed namespace).'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='Give every node use_sim_time: their clocks follow '
                                          'the /clock the vehicle publishes (the suite paces '
                                          'itself on the steady clock either way).'),
        DeclareLaunchArgument('record_clock', default_value='false',
                              description='Record /clock in the bag too.'),
        OpaqueFunction(function=_suite),
    ])
